"""The validator behind ``hwire validate``: every rule of ``docs/format.md``.

Checks never raise on bad content: each finding is a :class:`Problem` naming
the file, the house and what is wrong. Unreadable or truncated files are
problems too.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Iterable

import numpy as np

from .components import vertex_components
from .dataset import read_manifest
from .errors import HousewireError
from .files import sha256_file
from .house import SEMANTIC_CAD, SEMANTIC_EXTERIOR, SEMANTIC_NAMES, SEMANTIC_ROOF
from .published import official_files, read_official_file
from .samples import read_samples_manifest
from .shard import is_shard_file, read_shard_arrays, shard_layout_problems

__all__ = [
    "Problem",
    "MAX_ROOM_TYPE",
    "check_geometry",
    "check_semantics",
    "check_published_order",
    "unusable_wireframe",
    "validate_shard_file",
    "validate_official_file",
    "validate_dataset",
    "validate_samples_folder",
    "validate_houses_path",
]

#: The largest RPLAN category code (17, interior door).
MAX_ROOM_TYPE = 17


@dataclass(frozen=True)
class Problem:
    """One finding of the validator."""

    file: str
    message: str
    house: str | None = None

    def __str__(self) -> str:
        where = f"{self.file}: {self.house}" if self.house else self.file
        return f"{where}: {self.message}"


def check_geometry(vertices: np.ndarray, lines: np.ndarray) -> list[str]:
    """Problems of a wireframe's arrays, shape to repeated segments.

    Parameters
    ----------
    vertices : (V, 3) float
    lines : (L, 2) int

    Returns
    -------
    list of str
        One message per defect class found, empty for a valid wireframe.
    """
    out: list[str] = []
    if vertices.ndim != 2 or vertices.shape[1] != 3:
        return [f"vertices have shape {vertices.shape}, expected (V, 3)"]
    if lines.ndim != 2 or lines.shape[1] != 2:
        return [f"lines have shape {lines.shape}, expected (L, 2)"]
    finite = np.isfinite(vertices).all(axis=1)
    if not finite.all():
        out.append(f"{int((~finite).sum())} vertices with non-finite coordinates (first: vertex {int(np.argmin(finite))})")
    elif vertices.size and np.abs(vertices).max() > 1.0:
        bad = np.abs(vertices).max(axis=1) > 1.0
        out.append(
            f"{int(bad.sum())} vertices outside [-1, 1] (first: vertex {int(np.argmax(bad))}, "
            f"max |coordinate| {float(np.abs(vertices).max()):.6g})"
        )
    if len(lines) == 0:
        out.append("no segments")
        return out
    n = len(vertices)
    bad = (lines < 0) | (lines >= n)
    if bad.any():
        row = int(np.argmax(bad.any(axis=1)))
        out.append(
            f"{int(bad.any(axis=1).sum())} segments with vertex indices outside [0, {n}) "
            f"(first: segment {row} = {lines[row].tolist()})"
        )
        return out
    a, b = lines[:, 0], lines[:, 1]
    zero = (a == b) | (np.all(vertices[a] == vertices[b], axis=1) if finite.all() else (a == b))
    if zero.any():
        out.append(f"{int(zero.sum())} zero-length segments (first: segment {int(np.argmax(zero))})")
    pairs = np.sort(lines, axis=1)
    _, first, counts = np.unique(pairs, axis=0, return_index=True, return_counts=True)
    if (counts > 1).any():
        seen = np.zeros(len(lines), dtype=bool)
        seen[first] = True
        dup = int(np.argmin(seen))
        orig = int(np.flatnonzero((pairs == pairs[dup]).all(axis=1))[0])
        out.append(f"{int((counts - 1).sum())} repeated segments (first: segment {dup} repeats segment {orig})")
    return out


def check_semantics(
    n_vertices: int, lines: np.ndarray, semantic: np.ndarray, component: np.ndarray, room_type: np.ndarray,
    contiguous: bool = True,
) -> list[str]:
    """Problems of a house's labels, given geometry that passed :func:`check_geometry`.

    Parameters
    ----------
    n_vertices : int
    lines : (L, 2) int
    semantic : (L,) uint8
    component : (L,) int32
    room_type : (C,) int16
    contiguous : bool
        Require each component's segments to be one run, in component order
        (the ``semantic`` segment order; ``zyx`` interleaves components).
    """
    out: list[str] = []
    L, C = len(lines), len(room_type)
    if semantic.shape != (L,) or component.shape != (L,):
        return [f"semantic {semantic.shape} and component {component.shape} must both have shape ({L},)"]
    unknown = sorted(set(np.unique(semantic).tolist()) - set(SEMANTIC_NAMES))
    if unknown:
        out.append(f"unknown semantic codes {unknown} (known: {sorted(SEMANTIC_NAMES)})")
    if L == 0:
        return out
    if component.min() < 0 or component.max() >= C:
        return out + [f"component indices outside [0, {C}) (room_type has {C} entries)"]
    if contiguous and np.any(np.diff(component) < 0):
        i = int(np.argmax(np.diff(component) < 0))
        out.append(f"segments are not grouped by component in index order (segment {i + 1} goes back from {component[i]} to {component[i + 1]})")
    used = np.unique(component)
    if len(used) != C:
        out.append(f"{C - len(used)} components have no segment")
    labels = vertex_components(n_vertices, lines)[lines[:, 0]]
    pairs = np.unique(np.stack([component, labels], axis=1), axis=0)
    if len(pairs) != len(np.unique(pairs[:, 0])):
        c = int(pairs[np.argmax(np.diff(pairs[:, 0]) == 0), 0]) if len(pairs) > 1 else 0
        out.append(f"component {c} is not connected (its segments form several connected pieces)")
    if len(pairs) != len(np.unique(pairs[:, 1])):
        out.append("segments of different components are connected to each other")
    sem_pairs = np.unique(np.stack([component, semantic.astype(np.int64)], axis=1), axis=0)
    if len(sem_pairs) != len(np.unique(sem_pairs[:, 0])):
        out.append("a component mixes semantic codes")
    elif not unknown:
        per_comp = np.full(C, -1, dtype=np.int64)
        per_comp[sem_pairs[:, 0]] = sem_pairs[:, 1]
        present = per_comp[per_comp >= 0]
        cad = present == SEMANTIC_CAD
        if cad.any() and not cad.all():
            out.append("CAD edges (code 3) share a wireframe with house codes 0-2 (a CAD model has only CAD edges)")
        elif np.any(np.diff(present) < 0):
            out.append("components are not in semantic order (exterior walls, rooms, roof)")
        outer = np.isin(per_comp, [SEMANTIC_EXTERIOR, SEMANTIC_ROOF])
        if np.any(room_type[outer] != -1):
            out.append("room_type must be -1 for exterior and roof components")
        if np.any(room_type[per_comp == SEMANTIC_CAD] != -1):
            out.append("room_type must be -1 for CAD components")
    if room_type.size and (room_type.min() < -1 or room_type.max() > MAX_ROOM_TYPE):
        out.append(f"room_type values outside [-1, {MAX_ROOM_TYPE}]")
    return out


def check_published_order(n_vertices: int, lines: np.ndarray) -> list[str]:
    """The published layout implies semantics by order: each component's
    segments must be contiguous."""
    if len(lines) == 0:
        return []
    raw = vertex_components(n_vertices, lines)[lines[:, 0]]
    runs = np.count_nonzero(np.diff(raw)) + 1
    if runs != len(np.unique(raw)):
        return ["segments of a component are not contiguous, so the component order carries no semantics"]
    return []


def unusable_wireframe(vertices: np.ndarray, lines: np.ndarray) -> str | None:
    """Why a wireframe cannot be used as geometry at all (scored, labelled),
    or None. Generated houses may be untidy (duplicate vertices, zero-length
    segments, slightly outside [-1, 1]); only what makes any use impossible is
    a problem.

    Parameters
    ----------
    vertices : (V, 3) float
    lines : (L, 2) int
    """
    if vertices.ndim != 2 or vertices.shape[1] != 3:
        return f"vertices have shape {vertices.shape}, expected (V, 3)"
    if lines.ndim != 2 or lines.shape[1] != 2 or not np.issubdtype(lines.dtype, np.integer):
        return f"lines have shape {lines.shape} and dtype {lines.dtype}, expected (L, 2) int"
    if len(lines) == 0:
        return "no segments"
    if not np.isfinite(vertices).all():
        return "non-finite (NaN or infinite) coordinates"
    if lines.min() < 0 or lines.max() >= len(vertices):
        return f"segment indices outside [0, {len(vertices)})"
    if not np.any(np.any(vertices[lines[:, 0]] != vertices[lines[:, 1]], axis=1)):
        return "every segment has zero length"
    return None


def validate_shard_file(path: str | Path) -> list[Problem]:
    """Every problem of a format v1 shard or house file."""
    path = Path(path)
    try:
        arrays = read_shard_arrays(path)
    except HousewireError as e:
        return [Problem(str(path), str(e).removeprefix(f"{path}: "))]
    layout = shard_layout_problems(arrays)
    if layout:
        return [Problem(str(path), m) for m in layout]
    out: list[Problem] = []
    order = str(arrays["segment_order"])
    vo, lo, co = arrays["vertex_offsets"], arrays["line_offsets"], arrays["component_offsets"]
    for i in range(len(arrays["source"])):
        v = arrays["vertices"][vo[i] : vo[i + 1]]
        ls = arrays["lines"][lo[i] : lo[i + 1]]
        msgs = check_geometry(v, ls)
        if not any("outside [0," in m for m in msgs) and len(ls):
            msgs += check_semantics(
                len(v), ls, arrays["semantic"][lo[i] : lo[i + 1]], arrays["component"][lo[i] : lo[i + 1]],
                arrays["room_type"][co[i] : co[i + 1]], contiguous=order == "semantic",
            )
        house = f"house {i} (source {int(arrays['source'][i])})"
        out += [Problem(str(path), m, house) for m in msgs]
    return out


def validate_official_file(path: str | Path) -> list[Problem]:
    """Every problem of a published-layout file."""
    path = Path(path)
    try:
        v, ls = read_official_file(path)
    except HousewireError as e:
        return [Problem(str(path), str(e).removeprefix(f"{path}: "))]
    msgs = check_geometry(v, ls)
    if not msgs:
        msgs = check_published_order(len(v), ls)
    return [Problem(str(path), m) for m in msgs]


def validate_dataset(directory: str | Path) -> list[Problem]:
    """A dataset directory: its manifest, each shard's checksum and contents."""
    directory = Path(directory)
    try:
        manifest = read_manifest(directory)
    except HousewireError as e:
        return [Problem(str(directory / "manifest.json"), str(e).split(": ", 1)[-1])]
    out: list[Problem] = []
    per_split: dict[str, int] = {}
    for s in manifest.shards:
        path = directory / s.file
        per_split[s.split] = per_split.get(s.split, 0) + s.houses
        if not path.exists():
            out.append(Problem(str(path), "listed in the manifest but missing"))
            continue
        if sha256_file(path) != s.sha256:
            out.append(Problem(str(path), "sha256 does not match the manifest (the shard changed after it was written)"))
        problems = validate_shard_file(path)
        out += problems
        if not problems:
            with np.load(path, allow_pickle=False) as z:
                n = int(z["source"].shape[0])
            if n != s.houses:
                out.append(Problem(str(path), f"holds {n} houses, the manifest says {s.houses}"))
    for split, ids in manifest.splits.items():
        if per_split.get(split, 0) != len(ids):
            out.append(Problem(str(directory / "manifest.json"), f"split {split!r} lists {len(ids)} houses, its shards hold {per_split.get(split, 0)}"))
    return out


def validate_samples_folder(directory: str | Path) -> list[Problem]:
    """A samples folder: its manifest, its published-layout files (those the
    manifest lists, all present) and the format v1 copy they agree with."""
    directory = Path(directory)
    try:
        manifest = read_samples_manifest(directory)
    except HousewireError as e:
        return [Problem(str(directory / "manifest.json"), str(e).split(": ", 1)[-1])]
    files = official_files(directory)
    out = _validate_files(files)
    names = [f.name for f in files]
    if names != sorted(manifest.files):
        missing = sorted(set(manifest.files) - set(names))
        extra = sorted(set(names) - set(manifest.files))
        out.append(Problem(str(directory / "manifest.json"), "the files do not match the manifest"
                           + (f" (missing: {', '.join(missing[:3])})" if missing else "")
                           + (f" (not listed: {', '.join(extra[:3])})" if extra else "")))
    v1 = directory / manifest.v1
    if not v1.is_dir():
        return out + [Problem(str(v1), "missing (the format v1 copy of the samples)")]
    problems = validate_dataset(v1)
    if not problems:
        n = sum(s.houses for s in read_manifest(v1).shards)
        if n != manifest.written:
            problems.append(Problem(str(v1), f"holds {n} houses, the manifest lists {manifest.written} files"))
    return out + problems


def validate_houses_path(path: str | Path) -> list[Problem]:
    """Validate any housewire input (:func:`~housewire_data.format.open.input_kind`):
    a dataset directory, a samples folder, a shard, a house file, or
    published-layout files."""
    from .open import input_kind

    path = Path(path)
    try:
        kind = input_kind(path)
    except HousewireError as e:
        return [Problem(str(path), str(e).removeprefix(f"{path}: "))]
    if kind == "samples":
        return validate_samples_folder(path)
    if kind == "dataset":
        return validate_dataset(path)
    return _validate_files(official_files(path) if kind == "published-folder" else [path])


def _validate_files(files: Iterable[Path]) -> list[Problem]:
    out: list[Problem] = []
    for f in files:
        out += validate_shard_file(f) if is_shard_file(f) else validate_official_file(f)
    return out

"""Format v1: the only code that touches the bytes of housewire datasets.

The written specification is ``docs/format.md``. In short:

* a **house** is ``vertices (V, 3) float64``, ``lines (L, 2) int32``,
  ``semantic (L,) uint8``, ``component (L,) int32``, ``room_type (C,) int16``
  and an integer ``source`` (the RPLAN plan id, -1 where there is none);
* a **shard** (``train-00000.npz``) packs many houses as flat arrays plus
  offsets; a **house file** is a shard of one house;
* a **dataset** is a directory holding ``manifest.json`` and its shards;
* the **published layout** is a folder of ``NNNNN.npz`` files holding only
  ``vertices`` and ``lines``, as the paper's authors ship their data.

Every write goes to a temporary name in the target's folder and is renamed
into place, so a crash never leaves a half-written file under the real name.
Writes are deterministic: the same houses give the same bytes.
"""

from __future__ import annotations

import dataclasses
import hashlib
import io
import json
import os
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Iterator, Mapping, Sequence

import numpy as np

from . import __version__
from .errors import FormatError, ReadError, VersionError

__all__ = [
    "FORMAT_NAME",
    "FORMAT_VERSION",
    "SAMPLES_FORMAT",
    "is_samples_folder",
    "SEMANTIC_EXTERIOR",
    "SEMANTIC_ROOM",
    "SEMANTIC_ROOF",
    "SEMANTIC_NAMES",
    "SHARD_KEYS",
    "SEGMENT_ORDERS",
    "House",
    "HouseSet",
    "ShardInfo",
    "DroppedInput",
    "Manifest",
    "atomic_write_bytes",
    "sha256_file",
    "encode_shard",
    "write_shard",
    "read_shard",
    "read_shard_arrays",
    "shard_layout_problems",
    "write_manifest",
    "read_manifest",
    "write_dataset",
    "read_dataset",
    "read_official_file",
    "write_official_file",
    "official_files",
    "is_shard_file",
    "check_version",
]

FORMAT_NAME = "housewire"
FORMAT_VERSION = "1.0"
# the "format" of the manifest.json that ``hwire sample`` writes beside its houses
SAMPLES_FORMAT = "housewire-samples"

SEMANTIC_EXTERIOR = 0
SEMANTIC_ROOM = 1
SEMANTIC_ROOF = 2
SEMANTIC_NAMES = {SEMANTIC_EXTERIOR: "exterior wall", SEMANTIC_ROOM: "room wall", SEMANTIC_ROOF: "roof"}

#: Keys of a shard and their dtypes (``None``: a 0-d string array).
SHARD_KEYS: dict[str, Any] = {
    "format_name": None,
    "format_version": None,
    "segment_order": None,
    "vertices": np.float64,
    "lines": np.int32,
    "semantic": np.uint8,
    "component": np.int32,
    "room_type": np.int16,
    "source": np.int64,
    "vertex_offsets": np.int64,
    "line_offsets": np.int64,
    "component_offsets": np.int64,
}

SEGMENT_ORDERS = ("semantic", "zyx")

# A fixed timestamp for zip members: same houses, same bytes.
_ZIP_EPOCH = (1980, 1, 1, 0, 0, 0)


# --------------------------------------------------------------------------- houses


@dataclass(frozen=True, eq=False)
class House:
    """One house wireframe with its semantics.

    Parameters
    ----------
    vertices : (V, 3) float64
        Normalized coordinates ``(x, y, z)`` in [-1, 1].
    lines : (L, 2) int32
        Segments as vertex-index pairs.
    semantic : (L,) uint8
        Per segment: 0 exterior wall, 1 room wall, 2 roof.
    component : (L,) int32
        Per segment, the index of its connected component in semantic order.
    room_type : (C,) int16
        Per component, the RPLAN room category, -1 for the exterior, the roof
        and unknown rooms.
    source : int
        The RPLAN plan id, -1 where there is none.
    """

    vertices: np.ndarray
    lines: np.ndarray
    semantic: np.ndarray
    component: np.ndarray
    room_type: np.ndarray
    source: int = -1

    @property
    def n_components(self) -> int:
        return int(self.room_type.shape[0])

    def equals(self, other: "House") -> bool:
        """Exact equality of every array, dtype included, and of ``source``."""
        return self.source == other.source and all(
            a.dtype == b.dtype and a.shape == b.shape and np.array_equal(a, b)
            for a, b in zip(self._arrays(), other._arrays())
        )

    def _arrays(self) -> tuple[np.ndarray, ...]:
        return (self.vertices, self.lines, self.semantic, self.component, self.room_type)

    @classmethod
    def make(cls, vertices, lines, semantic, component, room_type, source: int = -1) -> "House":
        """Build a house, casting every array to its format dtype."""
        return cls(
            vertices=np.ascontiguousarray(vertices, dtype=np.float64).reshape(-1, 3),
            lines=np.ascontiguousarray(lines, dtype=np.int32).reshape(-1, 2),
            semantic=np.ascontiguousarray(semantic, dtype=np.uint8).reshape(-1),
            component=np.ascontiguousarray(component, dtype=np.int32).reshape(-1),
            room_type=np.ascontiguousarray(room_type, dtype=np.int16).reshape(-1),
            source=int(source),
        )


@dataclass(frozen=True, eq=False)
class HouseSet:
    """Many houses as flat arrays with offsets (house ``i`` owns rows
    ``offsets[i]:offsets[i + 1]`` of each flat array).

    Indexing returns a :class:`House` whose arrays are views, so a set of
    80,000 houses costs one array per field, not 80,000 objects.

    Parameters
    ----------
    vertices : (sum V, 3) float64
    lines : (sum L, 2) int32, indices local to each house
    semantic : (sum L,) uint8
    component : (sum L,) int32
    room_type : (sum C,) int16
    source : (N,) int64
    vertex_offsets, line_offsets, component_offsets : (N + 1,) int64
    """

    vertices: np.ndarray
    lines: np.ndarray
    semantic: np.ndarray
    component: np.ndarray
    room_type: np.ndarray
    source: np.ndarray
    vertex_offsets: np.ndarray
    line_offsets: np.ndarray
    component_offsets: np.ndarray
    #: "semantic" (components contiguous, the published order) or "zyx" (the ablation)
    segment_order: str = "semantic"

    def __len__(self) -> int:
        return int(self.source.shape[0])

    def __getitem__(self, i: int) -> House:
        n = len(self)
        if i < 0:
            i += n
        if not 0 <= i < n:
            raise IndexError(f"house index {i} out of range for {n} houses")
        v0, v1 = self.vertex_offsets[i], self.vertex_offsets[i + 1]
        l0, l1 = self.line_offsets[i], self.line_offsets[i + 1]
        c0, c1 = self.component_offsets[i], self.component_offsets[i + 1]
        return House(
            vertices=self.vertices[v0:v1],
            lines=self.lines[l0:l1],
            semantic=self.semantic[l0:l1],
            component=self.component[l0:l1],
            room_type=self.room_type[c0:c1],
            source=int(self.source[i]),
        )

    def __iter__(self) -> Iterator[House]:
        for i in range(len(self)):
            yield self[i]

    def arrays(self) -> dict[str, np.ndarray]:
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name != "segment_order"}

    @classmethod
    def from_houses(cls, houses: Iterable[House], segment_order: str = "semantic") -> "HouseSet":
        """Pack houses into one set (copies their arrays)."""
        houses = list(houses)

        def offsets(sizes: list[int]) -> np.ndarray:
            out = np.zeros(len(sizes) + 1, dtype=np.int64)
            np.cumsum(sizes, out=out[1:])
            return out

        def cat(name: str, dtype, width: int | None) -> np.ndarray:
            parts = [getattr(h, name) for h in houses]
            if not parts:
                return np.zeros((0, width) if width else (0,), dtype=dtype)
            return np.ascontiguousarray(np.concatenate(parts), dtype=dtype)

        return cls(
            vertices=cat("vertices", np.float64, 3),
            lines=cat("lines", np.int32, 2),
            semantic=cat("semantic", np.uint8, None),
            component=cat("component", np.int32, None),
            room_type=cat("room_type", np.int16, None),
            source=np.array([h.source for h in houses], dtype=np.int64),
            vertex_offsets=offsets([h.vertices.shape[0] for h in houses]),
            line_offsets=offsets([h.lines.shape[0] for h in houses]),
            component_offsets=offsets([h.room_type.shape[0] for h in houses]),
            segment_order=segment_order,
        )

    @classmethod
    def concat(cls, sets: Sequence["HouseSet"]) -> "HouseSet":
        """Join sets end to end without materializing houses."""
        if len(sets) == 1:
            return sets[0]
        if not sets:
            return cls.from_houses([])
        orders = {s.segment_order for s in sets}
        if len(orders) > 1:
            raise FormatError(f"cannot join houses stored in different segment orders {sorted(orders)}")

        def offsets(name: str) -> np.ndarray:
            parts, base = [np.zeros(1, dtype=np.int64)], 0
            for s in sets:
                off = getattr(s, name)
                parts.append(off[1:] + base)
                base += int(off[-1])
            return np.concatenate(parts)

        return cls(
            vertices=np.concatenate([s.vertices for s in sets]),
            lines=np.concatenate([s.lines for s in sets]),
            semantic=np.concatenate([s.semantic for s in sets]),
            component=np.concatenate([s.component for s in sets]),
            room_type=np.concatenate([s.room_type for s in sets]),
            source=np.concatenate([s.source for s in sets]),
            vertex_offsets=offsets("vertex_offsets"),
            line_offsets=offsets("line_offsets"),
            component_offsets=offsets("component_offsets"),
            segment_order=sets[0].segment_order,
        )

    def select(self, indices: Sequence[int]) -> "HouseSet":
        return HouseSet.from_houses((self[int(i)] for i in indices), self.segment_order)


# --------------------------------------------------------------------------- bytes


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder
    and an atomic rename, so ``path`` is either the old file or the new one."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def sha256_file(path: str | os.PathLike) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _encode_npz(arrays: Mapping[str, np.ndarray], compress: bool) -> bytes:
    """An ``.npz`` archive with fixed member timestamps (reproducible bytes)."""
    buf = io.BytesIO()
    method = zipfile.ZIP_DEFLATED if compress else zipfile.ZIP_STORED
    with zipfile.ZipFile(buf, "w", compression=method) as zf:
        for key, arr in arrays.items():
            info = zipfile.ZipInfo(f"{key}.npy", date_time=_ZIP_EPOCH)
            info.compress_type = method
            info.external_attr = 0o644 << 16
            member = io.BytesIO()
            np.lib.format.write_array(member, np.asarray(arr), allow_pickle=False)
            zf.writestr(info, member.getvalue(), compresslevel=1 if compress else None)
    return buf.getvalue()


def _str_array(s: str) -> np.ndarray:
    return np.array(s, dtype=f"<U{max(1, len(s))}")


def encode_shard(houses: HouseSet | Iterable[House], compress: bool = True) -> bytes:
    """The bytes of a format v1 shard holding ``houses``."""
    if not isinstance(houses, HouseSet):
        houses = HouseSet.from_houses(houses)
    arrays: dict[str, np.ndarray] = {
        "format_name": _str_array(FORMAT_NAME),
        "format_version": _str_array(FORMAT_VERSION),
        "segment_order": _str_array(houses.segment_order),
    }
    for key, dtype in SHARD_KEYS.items():
        if dtype is not None:
            arrays[key] = np.ascontiguousarray(getattr(houses, key), dtype=dtype)
    return _encode_npz(arrays, compress)


def write_shard(path: str | os.PathLike, houses: HouseSet | Iterable[House], compress: bool = True) -> str:
    """Write a shard (or, with one house, a house file) atomically.

    Returns
    -------
    str
        The sha256 of the bytes written.
    """
    data = encode_shard(houses, compress)
    atomic_write_bytes(path, data)
    return hashlib.sha256(data).hexdigest()


def check_version(version: Any, where: str) -> None:
    """Refuse a format version whose major part this reader does not know."""
    version = str(version.item() if isinstance(version, np.ndarray) else version)
    major = version.split(".")[0]
    if major != FORMAT_VERSION.split(".")[0]:
        raise VersionError(
            f"{where}: format version {version!r} is not supported "
            f"(this housewire reads {FORMAT_VERSION.split('.')[0]}.x); upgrade housewire"
        )


def _load_npz(path: Path) -> dict[str, np.ndarray]:
    if not path.exists():
        raise ReadError(f"{path}: no such file")
    try:
        with np.load(path, allow_pickle=False) as z:
            return {k: z[k] for k in z.files}
    except (zipfile.BadZipFile, EOFError, OSError, ValueError, KeyError) as e:
        raise ReadError(f"{path}: unreadable or truncated .npz ({type(e).__name__}: {e})") from None


def read_shard_arrays(path: str | os.PathLike) -> dict[str, np.ndarray]:
    """The raw arrays of a shard, after the version check only (for the validator)."""
    path = Path(path)
    arrays = _load_npz(path)
    if "format_version" not in arrays:
        raise FormatError(f"{path}: no 'format_version' key; not a housewire shard")
    name = str(arrays.get("format_name", ""))
    if name != FORMAT_NAME:
        raise FormatError(f"{path}: format_name is {name!r}, expected {FORMAT_NAME!r}")
    check_version(arrays["format_version"], str(path))
    return arrays


def shard_layout_problems(arrays: Mapping[str, np.ndarray]) -> list[str]:
    """Every way the arrays of a shard break the layout (keys, dtypes, shapes,
    offsets, segment order); empty for a well-formed shard."""
    out = []
    for key, dtype in SHARD_KEYS.items():
        if key not in arrays:
            out.append(f"missing array {key!r}")
        elif dtype is not None and arrays[key].dtype != np.dtype(dtype):
            out.append(f"array {key!r} has dtype {arrays[key].dtype}, expected {np.dtype(dtype)}")
    if out:
        return out
    if str(arrays["segment_order"]) not in SEGMENT_ORDERS:
        out.append(f"unknown segment_order {str(arrays['segment_order'])!r} (known: {', '.join(SEGMENT_ORDERS)})")
    for key, width in (("vertices", 3), ("lines", 2)):
        if arrays[key].ndim != 2 or arrays[key].shape[1] != width:
            out.append(f"array {key!r} has shape {arrays[key].shape}, expected (-1, {width})")
    n = arrays["source"].shape[0]
    for key, rows in (("vertex_offsets", "vertices"), ("line_offsets", "lines"), ("component_offsets", "room_type")):
        off = arrays[key]
        if off.shape != (n + 1,) or off[0] != 0 or off[-1] != arrays[rows].shape[0] or np.any(np.diff(off) < 0):
            out.append(f"array {key!r} is not a valid offset array for {n} houses and {arrays[rows].shape[0]} rows")
    for key in ("semantic", "component"):
        if arrays[key].shape != (arrays["lines"].shape[0],):
            out.append(f"array {key!r} has shape {arrays[key].shape}, expected ({arrays['lines'].shape[0]},)")
    return out


def read_shard(path: str | os.PathLike) -> HouseSet:
    """Read a shard or a house file.

    Raises
    ------
    ReadError
        The file is missing or not a readable archive.
    FormatError
        A key is missing or an array has the wrong dtype or shape
        (the first of :func:`shard_layout_problems`).
    VersionError
        The file's major version is unknown.
    """
    path = Path(path)
    arrays = read_shard_arrays(path)
    problems = shard_layout_problems(arrays)
    if problems:
        raise FormatError(f"{path}: {problems[0]}")
    fields = {k: arrays[k] for k, dtype in SHARD_KEYS.items() if dtype is not None}
    return HouseSet(**fields, segment_order=str(arrays["segment_order"]))


# --------------------------------------------------------------------------- manifest


@dataclass
class ShardInfo:
    """One shard as the manifest lists it."""

    file: str
    split: str
    houses: int
    sha256: str

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "ShardInfo":
        return cls(file=str(d["file"]), split=str(d["split"]), houses=int(d["houses"]), sha256=str(d["sha256"]))


@dataclass
class DroppedInput:
    """An input that did not become a house, and why."""

    input: str
    reason: str

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "DroppedInput":
        return cls(input=str(d["input"]), reason=str(d["reason"]))


@dataclass
class Manifest:
    """``manifest.json`` of a dataset directory.

    ``splits`` maps each split to the source ids of its houses in shard order,
    so the split of every house is on record.
    """

    parameters: dict[str, Any] = field(default_factory=dict)
    shards: list[ShardInfo] = field(default_factory=list)
    splits: dict[str, list[int]] = field(default_factory=dict)
    dropped: list[DroppedInput] = field(default_factory=list)
    warnings: list[DroppedInput] = field(default_factory=list)
    format: str = FORMAT_NAME
    format_version: str = FORMAT_VERSION
    writer: str = f"housewire {__version__}"

    @property
    def counts(self) -> dict[str, int]:
        return {split: len(ids) for split, ids in self.splits.items()}

    def to_dict(self) -> dict[str, Any]:
        return {
            "format": self.format,
            "format_version": self.format_version,
            "writer": self.writer,
            "parameters": self.parameters,
            "counts": self.counts,
            "shards": [s.to_dict() for s in self.shards],
            "splits": self.splits,
            "dropped": [d.to_dict() for d in self.dropped],
            "warnings": [w.to_dict() for w in self.warnings],
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], where: str = "manifest") -> "Manifest":
        if d.get("format") != FORMAT_NAME:
            raise FormatError(f"{where}: 'format' is {d.get('format')!r}, expected {FORMAT_NAME!r}")
        check_version(d.get("format_version"), where)
        try:
            return cls(
                format=d["format"],
                format_version=str(d["format_version"]),
                writer=str(d.get("writer", "")),
                parameters=dict(d.get("parameters", {})),
                shards=[ShardInfo.from_dict(s) for s in d.get("shards", [])],
                splits={str(k): [int(x) for x in v] for k, v in d.get("splits", {}).items()},
                dropped=[DroppedInput.from_dict(x) for x in d.get("dropped", [])],
                warnings=[DroppedInput.from_dict(x) for x in d.get("warnings", [])],
            )
        except (KeyError, TypeError, ValueError) as e:
            raise FormatError(f"{where}: malformed manifest ({type(e).__name__}: {e})") from None


def write_manifest(directory: str | os.PathLike, manifest: Manifest) -> None:
    text = json.dumps(manifest.to_dict(), indent=1, sort_keys=False) + "\n"
    atomic_write_bytes(Path(directory) / "manifest.json", text.encode())


def read_manifest(directory: str | os.PathLike) -> Manifest:
    path = Path(directory) / "manifest.json"
    if not path.exists():
        raise ReadError(f"{directory}: no manifest.json; not a housewire dataset")
    try:
        d = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise ReadError(f"{path}: unreadable manifest ({e})") from None
    if not isinstance(d, dict):
        raise FormatError(f"{path}: the manifest is not a JSON object")
    return Manifest.from_dict(d, where=str(path))


def write_dataset(
    directory: str | os.PathLike,
    splits: Mapping[str, HouseSet],
    parameters: Mapping[str, Any] | None = None,
    dropped: Sequence[DroppedInput] = (),
    warnings: Sequence[DroppedInput] = (),
    shard_size: int = 10_000,
    compress: bool = True,
) -> Manifest:
    """Write a dataset directory: shards first, the manifest last (a reader
    never sees a manifest naming shards that are not there yet)."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    manifest = Manifest(parameters=dict(parameters or {}), dropped=list(dropped), warnings=list(warnings))
    for split, houses in splits.items():
        manifest.splits[split] = [int(s) for s in houses.source]
        n = len(houses)
        for k, start in enumerate(range(0, max(n, 1), shard_size)):
            part = houses.select(range(start, min(n, start + shard_size))) if n > shard_size else houses
            name = f"{split}-{k:05d}.npz"
            digest = write_shard(directory / name, part, compress=compress)
            manifest.shards.append(ShardInfo(file=name, split=split, houses=len(part), sha256=digest))
    write_manifest(directory, manifest)
    return manifest


def read_dataset(directory: str | os.PathLike, split: str | None = None, verify: bool = False) -> HouseSet:
    """All houses of a dataset directory, or of one split.

    Parameters
    ----------
    split : str, optional
        ``"train"``, ``"test"``, ... ; ``None`` or ``"all"`` for every split.
    verify : bool
        Check every shard's sha256 against the manifest first.
    """
    directory = Path(directory)
    manifest = read_manifest(directory)
    if split not in (None, "all") and split not in manifest.splits:
        raise FormatError(f"{directory}: no split {split!r} (it has {', '.join(manifest.splits) or 'none'})")
    sets = []
    for s in manifest.shards:
        if split not in (None, "all") and s.split != split:
            continue
        path = directory / s.file
        if verify and sha256_file(path) != s.sha256:
            raise FormatError(f"{path}: sha256 does not match the manifest")
        sets.append(read_shard(path))
    return HouseSet.concat(sets)


# --------------------------------------------------------------------------- published layout


def is_shard_file(path: str | os.PathLike) -> bool:
    """Whether a ``.npz`` is a format v1 shard (it carries ``format_version``)."""
    try:
        with zipfile.ZipFile(path) as zf:
            return "format_version.npy" in zf.namelist()
    except (OSError, zipfile.BadZipFile):
        return False


def read_official_file(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray]:
    """``vertices (V, 3) float64`` and ``lines (L, 2) int32`` of one published-layout file."""
    path = Path(path)
    arrays = _load_npz(path)
    for key in ("vertices", "lines"):
        if key not in arrays:
            raise FormatError(f"{path}: missing array {key!r}")
    v, l = arrays["vertices"], arrays["lines"]
    if v.ndim != 2 or v.shape[1] != 3 or not np.issubdtype(v.dtype, np.floating):
        raise FormatError(f"{path}: 'vertices' has shape {v.shape} and dtype {v.dtype}, expected (V, 3) float")
    if l.ndim != 2 or l.shape[1] != 2 or not np.issubdtype(l.dtype, np.integer):
        raise FormatError(f"{path}: 'lines' has shape {l.shape} and dtype {l.dtype}, expected (L, 2) int")
    return v, l


def write_official_file(path: str | os.PathLike, vertices: np.ndarray, lines: np.ndarray) -> None:
    """Write a published-layout file: ``vertices`` float64 and ``lines`` int32 only."""
    arrays = {
        "vertices": np.ascontiguousarray(vertices, dtype=np.float64),
        "lines": np.ascontiguousarray(lines, dtype=np.int32),
    }
    atomic_write_bytes(path, _encode_npz(arrays, compress=False))


def is_samples_folder(path: str | os.PathLike) -> bool:
    """Whether ``path`` is a folder ``hwire sample`` wrote: published-layout
    houses beside a ``manifest.json`` whose format is :data:`SAMPLES_FORMAT`,
    and the same houses as a format v1 dataset in ``v1/``."""
    try:
        return json.loads((Path(path) / "manifest.json").read_text()).get("format") == SAMPLES_FORMAT
    except (OSError, ValueError, AttributeError):
        return False


def official_files(directory: str | os.PathLike) -> list[Path]:
    """The ``.npz`` files of a published-layout folder, sorted by name."""
    return sorted(p for p in Path(directory).iterdir() if p.suffix == ".npz" and not p.name.startswith("."))

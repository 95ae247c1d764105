"""What ``hwire bench`` scores: houses from a format v1 dataset or a folder of
published-layout files, with every unusable sample listed and left out."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from housewire_data.errors import HousewireError, ReadError
from housewire_data.format import is_shard_file, official_files, read_dataset, read_official_file, read_shard

__all__ = ["Wireframes", "sample_problem", "load_wireframes", "default_reference"]


@dataclass
class Wireframes:
    """Houses as plain ``(vertices, lines)`` pairs, with a name each."""

    houses: list[tuple[np.ndarray, np.ndarray]] = field(default_factory=list)
    names: list[str] = field(default_factory=list)
    invalid: list[dict] = field(default_factory=list)

    def __len__(self) -> int:
        return len(self.houses)


def sample_problem(vertices: np.ndarray, lines: np.ndarray) -> str | None:
    """Why a house cannot be scored, or None. Generated houses may be untidy
    (duplicate vertices, zero-length segments, slightly outside [-1, 1]); only
    what makes scoring impossible is a problem."""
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


def _add(out: Wireframes, name: str, v: np.ndarray, l: np.ndarray) -> None:
    problem = sample_problem(v, l)
    if problem:
        out.invalid.append({"file": name, "reason": problem})
    else:
        out.houses.append((np.asarray(v, np.float64), np.asarray(l, np.int64)))
        out.names.append(name)


def load_wireframes(path: str | Path, split: str | None = None) -> Wireframes:
    """Houses of a dataset directory (one split), a shard, or published-layout files.

    Unreadable files and unusable houses go to ``invalid`` with the reason;
    they never stop the load.
    """
    path = Path(path)
    out = Wireframes()
    if not path.exists():
        raise ReadError(f"{path}: no such file or directory")
    if path.is_dir() and (path / "manifest.json").exists() and _is_dataset(path):
        hs = read_dataset(path, split=split)
        for i, h in enumerate(hs):
            _add(out, f"{path}#{i}", h.vertices, h.lines)
        return out
    files = official_files(path) if path.is_dir() else [path]
    for f in files:
        try:
            if is_shard_file(f):
                for i, h in enumerate(read_shard(f)):
                    _add(out, f"{f}#{i}", h.vertices, h.lines)
            else:
                v, l = read_official_file(f)
                _add(out, str(f), v, l)
        except (HousewireError, OSError, ValueError) as e:
            out.invalid.append({"file": str(f), "reason": str(e).removeprefix(f"{f}: ")})
    return out


def _is_dataset(path: Path) -> bool:
    try:
        return json.loads((path / "manifest.json").read_text()).get("format") == "housewire"
    except (OSError, ValueError):
        return False


def default_reference(samples: str | Path) -> Path:
    """The dataset a samples folder names in its manifest (``hwire sample``
    records it), else ``./dataset``."""
    m = Path(samples) / "manifest.json"
    if m.exists():
        try:
            d = json.loads(m.read_text())
        except (OSError, ValueError):
            d = {}
        ref = d.get("dataset")
        if ref:
            return Path(ref)
    return Path("dataset")

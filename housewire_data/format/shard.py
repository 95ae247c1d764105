"""Shards: many houses of one split as flat arrays in one ``.npz`` (a house
file is a shard of one house); see docs/format.md."""

from __future__ import annotations

import hashlib
import os
import zipfile
from pathlib import Path
from typing import Any, Iterable, Mapping

import numpy as np

from .errors import FormatError
from .files import atomic_write_bytes, encode_npz, load_npz
from .house import ROOF_STYLES, SEGMENT_ORDERS, House, HouseSet
from .version import FORMAT_NAME, FORMAT_VERSION, check_version

__all__ = ["SHARD_KEYS", "LABEL_KEYS", "encode_shard", "write_shard", "read_shard", "read_shard_arrays", "shard_layout_problems",
           "is_shard_file"]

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

#: Per-house labels added in format 1.1, each (N,); a 1.0 shard has none of
#: them and reads as all unknown (-1, NaN).
LABEL_KEYS: dict[str, Any] = {
    "roof_style": np.int8,
    "footprint_area": np.float64,
    "footprint_aspect": np.float64,
}


def _minor(version: Any) -> int:
    version = str(version.item() if isinstance(version, np.ndarray) else version)
    try:
        return int(version.split(".")[1])
    except (IndexError, ValueError):
        return 0


def _str_array(s: str) -> np.ndarray:
    return np.array(s, dtype=f"<U{max(1, len(s))}")


def encode_shard(houses: HouseSet | Iterable[House], compress: bool = True) -> bytes:
    """The bytes of a format v1 shard (of :data:`FORMAT_VERSION`) holding ``houses``."""
    if not isinstance(houses, HouseSet):
        houses = HouseSet.from_houses(houses)
    arrays: dict[str, np.ndarray] = {
        "format_name": _str_array(FORMAT_NAME),
        "format_version": _str_array(FORMAT_VERSION),
        "segment_order": _str_array(houses.segment_order),
    }
    for key, dtype in {**SHARD_KEYS, **LABEL_KEYS}.items():
        if dtype is not None:
            arrays[key] = np.ascontiguousarray(getattr(houses, key), dtype=dtype)
    return encode_npz(arrays, compress)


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


def read_shard_arrays(path: str | os.PathLike) -> dict[str, np.ndarray]:
    """The raw arrays of a shard, after the version check only (for the validator)."""
    path = Path(path)
    arrays = load_npz(path)
    if "format_version" not in arrays:
        raise FormatError(f"{path}: no 'format_version' key; not a housewire shard")
    name = str(arrays.get("format_name", ""))
    if name != FORMAT_NAME:
        raise FormatError(f"{path}: format_name is {name!r}, expected {FORMAT_NAME!r}")
    check_version(arrays["format_version"], str(path))
    return arrays


def shard_layout_problems(arrays: Mapping[str, np.ndarray]) -> list[str]:
    """Every way the arrays of a shard break the layout (keys, dtypes, shapes,
    offsets, segment order, the 1.1 labels); empty for a well-formed shard.

    The labels of :data:`LABEL_KEYS` are required from format 1.1 on and
    checked wherever present."""
    out = []
    required = dict(SHARD_KEYS)
    if "format_version" in arrays and _minor(arrays["format_version"]) >= 1:
        required.update(LABEL_KEYS)
    for key, dtype in {**SHARD_KEYS, **LABEL_KEYS}.items():
        if key not in arrays:
            if key in required:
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
    for key in LABEL_KEYS:
        if key in arrays and arrays[key].shape != (n,):
            out.append(f"array {key!r} has shape {arrays[key].shape}, expected ({n},)")
    if "roof_style" in arrays and arrays["roof_style"].shape == (n,):
        bad = (arrays["roof_style"] < -1) | (arrays["roof_style"] >= len(ROOF_STYLES))
        if bad.any():
            out.append(f"array 'roof_style' has {int(bad.sum())} codes outside -1..{len(ROOF_STYLES) - 1} "
                       f"(first: house {int(np.argmax(bad))})")
    for key, want in (("footprint_area", "> 0"), ("footprint_aspect", ">= 1")):
        if key in arrays and arrays[key].shape == (n,):
            a = arrays[key]
            with np.errstate(invalid="ignore"):
                good = np.isnan(a) | (np.isfinite(a) & ((a > 0) if key == "footprint_area" else (a >= 1)))
            if not good.all():
                out.append(f"array {key!r} has {int((~good).sum())} values neither NaN nor finite {want} "
                           f"(first: house {int(np.argmin(good))})")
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
    fields = {k: arrays[k] for k, dtype in {**SHARD_KEYS, **LABEL_KEYS}.items() if dtype is not None and k in arrays}
    return HouseSet(**fields, segment_order=str(arrays["segment_order"]))


def is_shard_file(path: str | os.PathLike) -> bool:
    """Whether a ``.npz`` is a format v1 shard (it carries ``format_version``)."""
    try:
        with zipfile.ZipFile(path) as zf:
            return "format_version.npy" in zf.namelist()
    except (OSError, zipfile.BadZipFile):
        return False

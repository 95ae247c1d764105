"""A fast reader for ABC feature files in the block style PyYAML writes them in.

libyaml's C loader parses in C but still builds every scalar in Python (about
20 µs each, and a feature file lists every mesh index). This reader takes
only what the wireframe needs: each curve's ``type``, ``sharp``,
``vert_indices`` and ``vert_parameters``, each surface's ``type`` and
``face_indices``. It finds the keys of every entry with one regular
expression and parses the number lists with numpy, skipping every other
value unparsed.

It reads the layout ``yaml.dump(..., default_flow_style=False)`` writes::

    curves:
    - sharp: true
      type: Line
      vert_indices:
      - 0
      - 8

and returns None for anything else (flow style, other indentation, a list
that is not plain numbers), so the caller falls back to a YAML loader.
"""

from __future__ import annotations

import re

import numpy as np

__all__ = ["read_block_features"]

# a key of a top-level entry: "- key: value" (the entry's first) or "  key: value"
_KEY = re.compile(rb"^(- |  )([A-Za-z_][A-Za-z0-9_]*):[ ]?(.*?)[ ]*$", re.MULTILINE)
_SECTION = re.compile(rb"^([A-Za-z_][A-Za-z0-9_]*):[ ]*(.*?)[ ]*$", re.MULTILINE)
_WANTED = {b"curves": {b"type", b"sharp", b"vert_indices", b"vert_parameters"},
           b"surfaces": {b"type", b"face_indices"}}
_LISTS = {b"vert_indices": np.int64, b"vert_parameters": np.float64, b"face_indices": np.int64}
_BOOLS = {b"true": True, b"false": False, b"True": True, b"False": False}


def _numbers(block: bytes, dtype) -> np.ndarray | None:
    """``\\n  - 1\\n  - 2\\n`` to its numbers, or None if the block is anything else."""
    n = block.count(b"\n  - ")
    if not n or block.count(b"\n") - block.endswith(b"\n") != n:
        return None
    try:
        values = np.fromstring(block.replace(b"\n  - ", b" "), sep=" ")
    except ValueError:
        return None
    if values.size != n:
        return None
    if dtype is np.int64:
        ints = values.astype(np.int64)
        return ints if np.array_equal(ints, values) else None
    return values


def read_block_features(data: bytes) -> dict[str, list[dict]] | None:
    """A feature file's wanted values, or None where it is not in PyYAML's block style.

    Parameters
    ----------
    data : bytes
        The file's contents.

    Returns
    -------
    dict or None
        ``{"curves": [...], "surfaces": [...]}``; number lists as int64 or
        float64 arrays, ``type`` as str, ``sharp`` as bool.
    """
    sections = [m for m in _SECTION.finditer(data)]
    if not sections or any(m.group(1) not in _WANTED or m.group(2) not in (b"", b"[]") for m in sections):
        return None
    out: dict[str, list[dict]] = {"curves": [], "surfaces": []}
    bounds = [m.start() for m in sections] + [len(data)]
    for m, end in zip(sections, bounds[1:]):
        name = m.group(1)
        if m.group(2) == b"[]":
            if data[m.end():end].strip():
                return None
            continue
        entries, wanted = out[name.decode()], _WANTED[name]
        # every line an entry's first ("- "), indented below it, or empty
        lines = data.count(b"\n", m.end(), end - 1)
        if lines != sum(data.count(p, m.end(), end) for p in (b"\n- ", b"\n  ", b"\n\n")):
            return None
        keys = list(_KEY.finditer(data, m.end(), end))
        n_items = data.count(b"\n- ", m.end(), end)
        if not n_items or sum(k.group(1) == b"- " for k in keys) != n_items or keys[0].group(1) != b"- ":
            return None
        stops = [k.start() for k in keys[1:]] + [end]
        for k, stop in zip(keys, stops):
            if k.group(1) == b"- ":
                entries.append({})
            key = k.group(2)
            if key not in wanted:
                continue
            value = k.group(3)
            if key in _LISTS:
                if value == b"[]":
                    arr = np.zeros(0, dtype=_LISTS[key])
                elif value:
                    return None  # a flow list: let the YAML loader read it
                else:
                    arr = _numbers(data[k.end():stop], _LISTS[key])
                    if arr is None:
                        return None
                entries[-1][key.decode()] = arr
            elif key == b"sharp":
                if value not in _BOOLS:
                    return None
                entries[-1]["sharp"] = _BOOLS[value]
            else:
                entries[-1]["type"] = value.decode("utf-8", "replace").strip("'\"")
    for entries in out.values():
        if any("type" not in e for e in entries):
            return None
    return out

"""The ABC feature files (``*_features_*.yml``): their curves and surfaces.

Each file is YAML with two lists. ``curves``: ``type`` (``Line``, ``Circle``,
``Ellipse``, ``BSpline``, ...), ``sharp`` (bool), ``vert_indices`` (0-based
into the OBJ's vertices) and ``vert_parameters``. ``surfaces``: ``type``
(``Plane``, ``Cylinder``, ``Cone``, ``Sphere``, ``Torus``, ``Revolution``,
``Extrusion``, ``BSpline``, ...), ``face_indices`` (0-based into its faces)
and ``vert_indices``. The files are large (every mesh index is listed), so
they are read with libyaml's C loader (``yaml.CSafeLoader``, several times
faster than the pure-Python loader), or faster still by
:mod:`housewire_data.abc.fastyaml`, which reads only the values the wireframe
needs from files in PyYAML's block style and leaves the rest to the C loader
(``benchmarks/abc_build.py`` measures all three).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from housewire_data.format.errors import FormatError, ReadError

__all__ = ["LOADERS", "check_face_indices", "read_features", "yaml_loader"]

#: ``fast``: :func:`~housewire_data.abc.fastyaml.read_block_features`, falling back to ``c`` (the
#: default); ``c``: libyaml's ``CSafeLoader``; ``python``: PyYAML's pure-Python ``SafeLoader``.
LOADERS = ("fast", "c", "python")


def yaml_loader(name: str = "c") -> type:
    """The PyYAML loader class ``name`` stands for (``c`` falls back to the pure-Python one
    where PyYAML was built without libyaml)."""
    import yaml

    if name not in LOADERS:
        raise ValueError(f"unknown YAML loader {name!r} (known: {', '.join(LOADERS)})")
    if name in ("c", "fast"):
        return getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    return yaml.SafeLoader


def read_features(path: str | Path, loader: str = "fast") -> dict[str, list[dict[str, Any]]]:
    """A feature file's ``curves`` and ``surfaces``.

    Parameters
    ----------
    path : path
    loader : {"fast", "c", "python"}

    Returns
    -------
    dict
        ``{"curves": [...], "surfaces": [...]}``, each entry a dict with a
        ``type``; with ``fast``, only the keys the wireframe reads, and their
        number lists as numpy arrays.

    Raises
    ------
    ReadError
        The file cannot be read.
    FormatError
        Not YAML, or not the two lists of dicts with a ``type`` each.
    """
    import yaml

    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as e:
        raise ReadError(f"{path}: cannot read ({e.strerror or e})") from None
    if loader == "fast":
        from .fastyaml import read_block_features

        fast = read_block_features(data)
        if fast is not None:
            return fast
    try:
        doc = yaml.load(data, Loader=yaml_loader(loader))
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        raise FormatError(f"{path}: not valid YAML{where}") from None
    if not isinstance(doc, dict):
        raise FormatError(f"{path}: expected a mapping with 'curves' and 'surfaces', got {type(doc).__name__}")
    out = {}
    for key in ("curves", "surfaces"):
        items = doc.get(key)
        if items is None:
            items = []
        if not isinstance(items, list) or not all(isinstance(c, dict) and "type" in c for c in items):
            raise FormatError(f"{path}: '{key}' must be a list of entries with a 'type'")
        out[key] = items
    return out


def check_face_indices(surfaces: list[dict[str, Any]], n_faces: int) -> None:
    """Raise FormatError if a surface lists a face outside ``[0, n_faces)``.

    Parameters
    ----------
    surfaces : list of dict
    n_faces : int
    """
    for k, s in enumerate(surfaces):
        faces = s.get("face_indices")
        if faces is None or len(faces) == 0:
            continue
        try:
            f = np.asarray(faces, dtype=np.int64)
        except (TypeError, ValueError):
            raise FormatError(f"surface {k}: face_indices are not integers") from None
        if f.ndim != 1 or f.min() < 0 or f.max() >= n_faces:
            bad = int(f.max()) if f.max() >= n_faces else int(f.min())
            raise FormatError(f"surface {k}: face index {bad} outside [0, {n_faces}) of the mesh")

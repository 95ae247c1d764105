"""The ABC meshes (``*_trimesh_*.obj``): vertex positions and the face count.

ABC's OBJ files hold ``v x y z``, ``vn x y z`` and triangles ``f a//na b//nb
c//nc`` (1-based). The wireframe needs the vertex positions; the faces are
only counted, to check the feature file's ``face_indices`` against them.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from housewire_data.format.errors import FormatError, ReadError

__all__ = ["read_obj"]


def read_obj(path: str | Path) -> tuple[np.ndarray, int]:
    """The vertices and the number of faces of an OBJ file.

    Parameters
    ----------
    path : path

    Returns
    -------
    vertices : (V, 3) float64
    n_faces : int

    Raises
    ------
    ReadError
        The file cannot be read.
    FormatError
        A vertex line without three numbers, or no vertices.
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as e:
        raise ReadError(f"{path}: cannot read ({e.strerror or e})") from None
    rows = data.split(b"\n")
    vs = [r[2:] for r in rows if r.startswith(b"v ")]
    n_faces = sum(1 for r in rows if r.startswith(b"f "))
    if not vs:
        raise FormatError(f"{path}: no vertices ('v x y z' lines)")
    try:
        flat = np.array(b" ".join(vs).split(), dtype=np.float64)
    except ValueError:
        raise FormatError(f"{path}: a vertex line holds something other than numbers") from None
    if flat.size != 3 * len(vs):
        raise FormatError(f"{path}: {len(vs)} vertex lines hold {flat.size} numbers, expected {3 * len(vs)}")
    return flat.reshape(-1, 3), n_faces

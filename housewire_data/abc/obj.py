"""The ABC meshes (``*_trimesh_*.obj``): vertex positions and the face count.

ABC's OBJ files hold ``v x y z``, ``vn x y z`` and triangles ``f a//na b//nb
c//nc`` (1-based). The wireframe needs the positions of a few vertices (the
curves' ends): the vertex lines are split out in one pass and only those are
parsed. The faces are only counted, to check the feature file's
``face_indices`` against them.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from housewire_data.format.errors import FormatError, ReadError

__all__ = ["ObjMesh", "open_obj", "read_obj"]


@dataclass(frozen=True)
class ObjMesh:
    """An OBJ file's vertex lines, parsed on demand (a wireframe needs a few of its vertices)."""

    path: Path
    lines: list[bytes]  # the "v x y z" lines, in order
    n_faces: int

    @property
    def n_vertices(self) -> int:
        return len(self.lines)

    def positions(self, indices: np.ndarray) -> np.ndarray:
        """``(K, 3) float64``: the vertices ``indices`` (0-based, checked by the caller).

        Raises
        ------
        FormatError
            One of those lines is not three numbers.
        """
        text = b" ".join(self.lines[i][2:] for i in np.asarray(indices).reshape(-1).tolist())
        try:
            flat = np.fromstring(text, sep=" ")
        except ValueError:
            flat = None
        if flat is None or flat.size != 3 * np.size(indices):
            bad = next(int(i) for i in np.asarray(indices).reshape(-1) if len(self.lines[i].split()) != 4)
            raise FormatError(f"{self.path}: vertex {bad + 1} is not three numbers")
        return flat.reshape(-1, 3)


def open_obj(path: str | Path) -> ObjMesh:
    """An OBJ file's vertex lines and face count, without parsing the numbers.

    Raises
    ------
    ReadError
        The file cannot be read.
    FormatError
        No vertices.
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as e:
        raise ReadError(f"{path}: cannot read ({e.strerror or e})") from None
    n_faces = data.count(b"\nf ") + data.startswith(b"f ")
    n_v = data.count(b"\nv ") + data.startswith(b"v ")
    if not n_v:
        raise FormatError(f"{path}: no vertices ('v x y z' lines)")
    start = 0 if data.startswith(b"v ") else data.find(b"\nv ") + 1
    last = data.rfind(b"\nv ") + 1 if n_v > 1 or start else start
    end = data.find(b"\n", last)
    lines = data[start : len(data) if end < 0 else end].split(b"\n")
    if len(lines) != n_v:  # vertex lines not in one block (ABC writes them in one): filter
        lines = [r for r in data.split(b"\n") if r.startswith(b"v ")]
    return ObjMesh(path, lines, n_faces)


def read_obj(path: str | Path) -> tuple[np.ndarray, int]:
    """All vertices and the number of faces of an OBJ file.

    Returns
    -------
    vertices : (V, 3) float64
    n_faces : int

    Raises
    ------
    ReadError, FormatError
        As :func:`open_obj`, and for a vertex line that is not three numbers.
    """
    mesh = open_obj(path)
    return mesh.positions(np.arange(mesh.n_vertices)), mesh.n_faces

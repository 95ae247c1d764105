"""ABC-format fixtures written by the tests, from the format as ABC documents it:
``obj/<id>/<id>_<hash>_trimesh_<v>.obj`` (``v x y z``, ``f a//a b//b c//c``,
1-based) and ``feat/<id>/<id>_<hash>_features_<v>.yml`` (``curves``: type,
sharp, vert_indices, vert_parameters; ``surfaces``: type, face_indices,
vert_indices; every index 0-based). The YAML here is written by hand, in
flow style, not by PyYAML's dumper (``housewire_data.abc.synth`` writes block
style)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["CUBE_FACES", "HASH", "L_SHAPE", "bracket", "cube", "cylinder", "obj_text", "write_model", "write_pair",
           "yml_text"]

HASH = "1ffb81a71e5b402e966b9341"

#: A cube's corners are i = x + 2 y + 4 z; its six faces as corner loops.
CUBE_FACES = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]]
CUBE_EDGES = [(0, 1), (2, 3), (4, 5), (6, 7), (0, 2), (1, 3), (4, 6), (5, 7), (0, 4), (1, 5), (2, 6), (3, 7)]


def _entry(d: dict) -> str:
    def val(x):
        if isinstance(x, bool):
            return "true" if x else "false"
        if isinstance(x, list):
            return "[" + ", ".join(val(y) for y in x) + "]"
        return str(x)

    keys = sorted(d)
    return "".join(("- " if i == 0 else "  ") + f"{k}: {val(d[k])}\n" for i, k in enumerate(keys))


def yml_text(curves: list[dict], surfaces: list[dict]) -> str:
    return ("curves:\n" + "".join(_entry(c) for c in curves) if curves else "curves: []\n") + \
           ("surfaces:\n" + "".join(_entry(s) for s in surfaces) if surfaces else "surfaces: []\n")


def obj_text(vertices: np.ndarray, triangles: list[tuple[int, int, int]]) -> str:
    out = [f"v {x} {y} {z}" for x, y, z in np.asarray(vertices).tolist()]
    out += ["vn 0.0 0.0 1.0" for _ in range(len(vertices))]
    out += [f"f {a + 1}//{a + 1} {b + 1}//{b + 1} {c + 1}//{c + 1}" for a, b, c in triangles]
    return "\n".join(out) + "\n"


def write_pair(root: Path, model_id: int, obj: str | None, yml: str | None) -> Path:
    """Write one model's files; returns its obj path (written or not)."""
    name = f"{model_id:08d}"
    o = root / "obj" / name / f"{name}_{HASH}_trimesh_000.obj"
    f = root / "feat" / name / f"{name}_{HASH}_features_000.yml"
    for p, text in ((o, obj), (f, yml)):
        if text is not None:
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_text(text)
    return o


def _polyhedron(corners: np.ndarray, faces: list[list[int]], edges, sharp_types=None, mid=True):
    """Mesh and features of a polyhedron: one Plane per face (fan triangles), one sharp Line
    per edge through a mid-edge mesh vertex; every other curve's parameters run backwards."""
    verts = [list(map(float, c)) for c in corners]
    curves = []
    for k, (a, b) in enumerate(edges):
        idx = [a, b]
        if mid:
            verts.append(((np.asarray(corners[a], float) + corners[b]) / 2).tolist())
            idx = [a, len(verts) - 1, b]
        par = list(np.linspace(0.0, 1.0, len(idx)))
        if k % 2:
            idx, par = idx[::-1], par[::-1]
        curves.append({"type": (sharp_types or {}).get(k, "Line"), "sharp": True, "vert_indices": idx,
                       "vert_parameters": [round(p, 6) for p in par]})
    tris, surfaces = [], []
    for face in faces:
        first = len(tris)
        tris += [(face[0], face[i], face[i + 1]) for i in range(1, len(face) - 1)]
        surfaces.append({"type": "Plane", "face_indices": list(range(first, len(tris))), "vert_indices": list(face)})
    return np.array(verts), tris, curves, surfaces


def cube(offset=(5.0, -3.0, 1.0), side=2.0, thickness=None):
    """A cube (or, with ``thickness``, a plate ``side x side x thickness``): ``(obj text, curves, surfaces, tris)``.
    Its features also carry a non-sharp line (a face diagonal), which is not a feature edge."""
    t = side if thickness is None else thickness
    corners = np.array([[x * side, y * side, z * t] for z in (0, 1) for y in (0, 1) for x in (0, 1)]) + offset
    v, tris, curves, surfaces = _polyhedron(corners, CUBE_FACES, CUBE_EDGES)
    curves.append({"type": "Line", "sharp": False, "vert_indices": [0, 3], "vert_parameters": [0.0, 1.0]})
    return v, tris, curves, surfaces


#: The L-shaped bracket: this L in the x-z plane, extruded along y from 0 to 2.
L_SHAPE = [(0, 0), (4, 0), (4, 1), (1, 1), (1, 3), (0, 3)]


def bracket(flange=1.0):
    """The L bracket; ``flange`` is the x of its inner corner (1 in ``L_SHAPE``)."""
    shape = [(flange if x == 1 else x, z) for x, z in L_SHAPE]
    corners = np.array([[x, y, z] for y in (0, 2) for x, z in shape], float)
    faces = [list(range(6)), list(range(11, 5, -1))] + [[i, (i + 1) % 6, 6 + (i + 1) % 6, 6 + i] for i in range(6)]
    edges = [(i, (i + 1) % 6) for i in range(6)] + [(6 + i, 6 + (i + 1) % 6) for i in range(6)] + \
            [(i, 6 + i) for i in range(6)]
    return _polyhedron(corners, faces, edges)


def cylinder(n=8):
    """A cylinder: a Cylinder side and two Plane caps, two sharp Circles and a non-sharp seam."""
    ang = 2 * np.pi * np.arange(n) / n
    ring = np.stack([np.cos(ang), np.sin(ang)], 1)
    v = np.concatenate([np.c_[ring, np.zeros(n)], np.c_[ring, np.ones(n)]])
    side = [(i, (i + 1) % n, n + i) for i in range(n)] + [((i + 1) % n, n + (i + 1) % n, n + i) for i in range(n)]
    caps = [(0, i, i + 1) for i in range(1, n - 1)] + [(n, n + i + 1, n + i) for i in range(1, n - 1)]
    tris = side + caps

    def circ(base):
        return {"type": "Circle", "sharp": True, "vert_indices": [base + i for i in range(n)] + [base],
                "vert_parameters": [round(float(a), 6) for a in ang] + [6.283185]}

    curves = [circ(0), circ(n), {"type": "Line", "sharp": False, "vert_indices": [0, n], "vert_parameters": [0.0, 1.0]}]
    surfaces = [{"type": "Cylinder", "face_indices": list(range(2 * n)), "vert_indices": list(range(2 * n))},
                {"type": "Plane", "face_indices": list(range(2 * n, 3 * n - 2)), "vert_indices": list(range(n))},
                {"type": "Plane", "face_indices": list(range(3 * n - 2, 4 * n - 4)), "vert_indices": list(range(n, 2 * n))}]
    return v, tris, curves, surfaces


def write_model(root: Path, model_id: int, parts) -> Path:
    v, tris, curves, surfaces = parts
    return write_pair(root, model_id, obj_text(v, tris), yml_text(curves, surfaces))

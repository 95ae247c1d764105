"""Houses people can open: OBJ, PLY and glTF (GLB) line sets, and with
``mesh=True`` the faces of :mod:`housewire_data.views.mesh`, coloured per part.

* OBJ: ``v x y z r g b`` (vertex colours), one group per component named by
  its part (``exterior``, ``room_3_bathroom``, ``roof``), ``l`` records, and
  ``f`` records with ``mesh``.
* PLY (ASCII): ``vertex`` with colours, ``edge`` with colour, ``semantic``
  and ``component``, and ``face`` with colour, ``semantic`` and ``component``.
* GLB: one node per part, named as in OBJ: a line primitive (glTF LINES) and,
  with ``mesh``, a triangle mesh, both coloured.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from housewire_data.format.files import atomic_write_bytes
from housewire_data.format.house import SEMANTIC_CAD, SEMANTIC_EXTERIOR, SEMANTIC_ROOF, House
from housewire_data.plans.codes import ROOM_TYPE_NAMES

from .mesh import house_mesh, triangulate_faces
from .render import segment_colors

__all__ = ["EXPORT_FORMATS", "part_names", "export_house", "export_houses"]

EXPORT_FORMATS = ("obj", "ply", "glb")


def part_names(house: House) -> list[str]:
    """A name per component: ``exterior``, ``room_<k>_<type>``, ``roof``, ``cad_<k>``."""
    names = []
    for c in range(house.n_components):
        seg = house.component == c
        sem = int(house.semantic[seg][0]) if seg.any() else 1
        if sem == SEMANTIC_EXTERIOR:
            names.append("exterior")
        elif sem == SEMANTIC_ROOF:
            names.append("roof")
        elif sem == SEMANTIC_CAD:
            names.append(f"cad_{c}")
        else:
            t = int(house.room_type[c])
            names.append(f"room_{c}_" + ROOM_TYPE_NAMES.get(t, "unknown").replace(" ", "_").replace("-", "_"))
    return names


def _vertex_components(house: House) -> np.ndarray:
    """The component of every vertex (components share no vertex): (V,) int64."""
    vcomp = np.zeros(len(house.vertices), dtype=np.int64)
    vcomp[house.lines[:, 0]] = house.component
    vcomp[house.lines[:, 1]] = house.component
    return vcomp


def _colors(house: House) -> tuple[np.ndarray, np.ndarray]:
    """uint8 RGB per segment and per component."""
    seg, _ = segment_colors(house)
    seg8 = np.round(np.asarray(seg) * 255).astype(np.uint8)
    comp = np.zeros((house.n_components, 3), dtype=np.uint8)
    for c in range(house.n_components):
        m = house.component == c
        if m.any():
            comp[c] = seg8[m][0]
    return seg8, comp


def _faces(house: House, mesh: bool):
    if not mesh:
        return [], []
    hm = house_mesh(house)
    return hm.faces, hm.open_faces


def _obj(house: House, mesh: bool) -> tuple[bytes, list[str]]:
    _, comp_rgb = _colors(house)
    vcomp = _vertex_components(house)
    faces, problems = _faces(house, mesh)
    names = part_names(house)
    out = io.StringIO()
    out.write(f"# housewire house (source {house.source}): {len(house.lines)} segments, {len(faces)} faces\n")
    for (x, y, z), c in zip(house.vertices.tolist(), vcomp.tolist()):
        r, g, b = (comp_rgb[c] / 255).tolist()
        out.write(f"v {x!r} {y!r} {z!r} {r:.4f} {g:.4f} {b:.4f}\n")
    for c, name in enumerate(names):
        out.write(f"g {name}\n")
        for a, b in house.lines[house.component == c].tolist():
            out.write(f"l {a + 1} {b + 1}\n")
        for f in faces:
            if f.component == c:
                out.write("f " + " ".join(str(i + 1) for i in f.vertices) + "\n")
    return out.getvalue().encode(), problems


def _ply(house: House, mesh: bool) -> tuple[bytes, list[str]]:
    seg_rgb, comp_rgb = _colors(house)
    vcomp = _vertex_components(house)
    faces, problems = _faces(house, mesh)
    sem_of = np.zeros(house.n_components, dtype=np.int64)
    sem_of[house.component] = house.semantic
    head = ["ply", "format ascii 1.0", f"comment housewire house, source {house.source}",
            "comment semantic: 0 exterior wall, 1 room wall, 2 roof",
            f"element vertex {len(house.vertices)}", "property double x", "property double y", "property double z",
            "property uchar red", "property uchar green", "property uchar blue",
            f"element edge {len(house.lines)}", "property int vertex1", "property int vertex2",
            "property uchar red", "property uchar green", "property uchar blue",
            "property uchar semantic", "property int component"]
    if faces:
        head += [f"element face {len(faces)}", "property list uchar int vertex_indices",
                 "property uchar red", "property uchar green", "property uchar blue",
                 "property uchar semantic", "property int component"]
    rows = head + ["end_header"]
    for (x, y, z), c in zip(house.vertices.tolist(), vcomp.tolist()):
        rows.append(f"{x!r} {y!r} {z!r} " + " ".join(map(str, comp_rgb[c].tolist())))
    for (a, b), rgb, s, c in zip(house.lines.tolist(), seg_rgb.tolist(), house.semantic.tolist(), house.component.tolist()):
        rows.append(f"{a} {b} {rgb[0]} {rgb[1]} {rgb[2]} {s} {c}")
    for f in faces:
        rgb = comp_rgb[f.component].tolist()
        rows.append(f"{len(f.vertices)} " + " ".join(map(str, f.vertices)) + f" {rgb[0]} {rgb[1]} {rgb[2]} {sem_of[f.component]} {f.component}")
    return ("\n".join(rows) + "\n").encode(), problems


def _glb(house: House, mesh: bool) -> tuple[bytes, list[str]]:
    import trimesh
    from trimesh.path.entities import Line

    seg_rgb, comp_rgb = _colors(house)
    faces, problems = _faces(house, mesh)
    scene = trimesh.Scene()
    for c, name in enumerate(part_names(house)):
        seg = house.component == c
        if not seg.any():
            continue
        lines = house.lines[seg]
        used = np.unique(lines)
        remap = {int(v): k for k, v in enumerate(used.tolist())}
        ents = [Line([remap[a], remap[b]]) for a, b in lines.tolist()]
        rgba = np.column_stack([seg_rgb[seg], np.full(int(seg.sum()), 255, np.uint8)])
        path = trimesh.path.Path3D(entities=ents, vertices=house.vertices[used], colors=rgba, process=False)
        scene.add_geometry(path, node_name=f"{name}_lines", geom_name=f"{name}_lines")
        fs = [f for f in faces if f.component == c]
        if fs:
            tris, _ = triangulate_faces(house.vertices, fs)
            tm = trimesh.Trimesh(house.vertices, tris, process=False)
            tm.remove_unreferenced_vertices()
            trimesh.repair.fix_normals(tm)  # consistent outward winding where the part is closed
            tm.visual.face_colors = np.append(comp_rgb[c], 255)
            scene.add_geometry(tm, node_name=f"{name}_mesh", geom_name=f"{name}_mesh")
    return scene.export(file_type="glb"), problems


def export_house(house: House, path: str | Path, fmt: str, mesh: bool = False) -> list[str]:
    """Write one house; returns the faces that could not be closed (with ``mesh``)."""
    writers = {"obj": _obj, "ply": _ply, "glb": _glb}
    if fmt not in writers:
        raise ValueError(f"unknown export format {fmt!r} (known: {', '.join(EXPORT_FORMATS)})")
    data, problems = writers[fmt](house, mesh)
    atomic_write_bytes(path, data)
    return problems


def export_houses(path: str | Path, out: str | Path, fmt: str, mesh: bool = False, split: str | None = None,
                  index: int | None = None) -> list[tuple[Path, list[str]]]:
    """Write the houses of any housewire input as ``fmt`` files.

    One file ``out`` for ``index`` (or when the input holds one house and
    ``out`` ends in ``.fmt``), else ``out/NNNNN.fmt`` named by source plan id
    (``house-IIIII.fmt`` without one). Returns each file written with the
    faces that could not be closed (with ``mesh``).
    """
    from housewire_data.format.errors import UsageError
    from housewire_data.format.open import open_houses

    out = Path(out)
    houses = open_houses(path, split=None if split == "all" else split)
    if index is not None:
        if not 0 <= index < len(houses):
            raise UsageError(f"{path}: holds {len(houses)} houses; --index {index} is out of range")
        targets = [(houses[index], out)]
    elif len(houses) == 1 and out.suffix == f".{fmt}":
        targets = [(houses[0], out)]
    else:
        names = [f"{h.source:05d}" if h.source >= 0 else f"house-{i:05d}" for i, h in enumerate(houses)]
        targets = [(h, out / f"{n}.{fmt}") for h, n in zip(houses, names)]
    return [(target, export_house(h, target, fmt, mesh=mesh)) for h, target in targets]


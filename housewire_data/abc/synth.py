"""ABC-format models written from polyhedra, for tests, demos and benchmarks.

A polyhedron (vertices and planar polygon faces) becomes what an ABC chunk
holds for a model: a triangle mesh ``obj/<id>/<id>_<hash>_trimesh_000.obj``
and a feature file ``feat/<id>/<id>_<hash>_features_000.yml`` whose surfaces
are the faces (``Plane``, with their triangles' ``face_indices``) and whose
curves are the edges (``Line``, ``sharp``, ``vert_indices`` along the edge with
``vert_parameters``). Edges can be subdivided and faces given interior mesh
vertices, to reach the sizes of real ABC files.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from housewire_data.format.files import atomic_write_bytes

__all__ = ["block_yaml", "model_paths", "polyhedron_model", "random_prism", "write_model"]


def polyhedron_model(
    vertices: np.ndarray, faces: Sequence[Sequence[int]], subdivide: int = 1, interior: int = 0,
    seed: int | np.random.Generator = 0,
) -> tuple[np.ndarray, np.ndarray, dict[str, list[dict[str, Any]]]]:
    """A polyhedron as an ABC mesh and feature dict.

    Parameters
    ----------
    vertices : (V, 3) float
    faces : list of (K,) int
        Planar polygons, each star-shaped from its first vertex (fan triangulation).
    subdivide : int
        Pieces per edge: ``subdivide - 1`` mesh vertices inside each edge, listed by its curve.
    interior : int
        Extra mesh vertices per face (listed by its surface, in triangles of their own).
    seed : int or Generator
        Where the interior vertices lie.

    Returns
    -------
    mesh_vertices : (M, 3) float64
    triangles : (T, 3) int64, 0-based
    features : dict
        ``{"curves": [...], "surfaces": [...]}`` in ABC's keys.
    """
    rng = np.random.default_rng(seed)
    v = [np.asarray(p, np.float64) for p in np.asarray(vertices, np.float64)]
    tris: list[tuple[int, int, int]] = []
    curves, surfaces, edge_curve = [], [], {}
    for face in faces:
        face = [int(i) for i in face]
        for a, b in zip(face, face[1:] + face[:1]):
            key = (min(a, b), max(a, b))
            if key in edge_curve:
                continue
            idx = [key[0]]
            for t in range(1, subdivide):
                v.append(v[key[0]] + (v[key[1]] - v[key[0]]) * t / subdivide)
                idx.append(len(v) - 1)
            idx.append(key[1])
            length = float(np.linalg.norm(v[key[1]] - v[key[0]]))
            edge_curve[key] = len(curves)
            curves.append({"direction": (v[key[1]] - v[key[0]]).tolist(), "location": v[key[0]].tolist(),
                           "sharp": True, "type": "Line", "vert_indices": idx,
                           "vert_parameters": [length * t / subdivide for t in range(subdivide + 1)]})
        first = len(tris)
        tris += [(face[0], face[k], face[k + 1]) for k in range(1, len(face) - 1)]
        verts = list(face)
        if interior:
            corners = np.array([v[i] for i in face])
            w = rng.dirichlet(np.ones(3), size=interior)
            k = rng.integers(1, len(face) - 1, size=interior)
            new = w[:, :1] * corners[0] + w[:, 1:2] * corners[k] + w[:, 2:] * corners[k + 1]
            ids = list(range(len(v), len(v) + interior))
            v += list(new)
            verts += ids
            tris += [(face[0], face[int(j)], i) for j, i in zip(k, ids)]
        surfaces.append({"face_indices": list(range(first, len(tris))), "type": "Plane", "vert_indices": verts})
    return np.array(v), np.array(tris, dtype=np.int64).reshape(-1, 3), {"curves": curves, "surfaces": surfaces}


def random_prism(seed: int | np.random.Generator, sides: tuple[int, int] = (3, 12)) -> tuple[np.ndarray, list[list[int]]]:
    """A random star-shaped polygon extruded along a random direction: a planar polyhedron.

    Returns
    -------
    vertices : (2 K, 3) float64
    faces : list of int lists (bottom, top, K sides)
    """
    rng = np.random.default_rng(seed)
    k = int(rng.integers(sides[0], sides[1] + 1))
    ang = np.sort(rng.uniform(0, 2 * np.pi, k))
    r = rng.uniform(0.4, 1.0, k)
    base = np.stack([r * np.cos(ang), r * np.sin(ang), np.zeros(k)], axis=1)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    verts = np.concatenate([base, base + [0, 0, rng.uniform(0.2, 1.5)]]) @ q.T * rng.uniform(1, 100)
    # a star-shaped polygon fans from the centre, not from its first vertex: triangles are drawn from
    # the polygon's own order, which is all the reader checks
    faces = [list(range(k))[::-1], list(range(k, 2 * k))]
    faces += [[i, (i + 1) % k, k + (i + 1) % k, k + i] for i in range(k)]
    return verts, faces


def _scalar(x: Any) -> str:
    if isinstance(x, bool):
        return "true" if x else "false"
    if isinstance(x, float):
        r = repr(x)
        return r.replace("e", ".0e") if "e" in r and "." not in r else r  # YAML 1.1 floats need a dot
    return str(x)


def block_yaml(doc: dict[str, list[dict[str, Any]]]) -> str:
    """``yaml.dump(doc, default_flow_style=False)`` for a feature dict (sections of entries whose
    values are scalars or lists of scalars), without PyYAML's slow emitter."""
    out = []
    for section in sorted(doc):
        entries = doc[section]
        if not entries:
            out.append(f"{section}: []")
            continue
        out.append(f"{section}:")
        for entry in entries:
            lead = "- "
            for key in sorted(entry):
                value = entry[key]
                if isinstance(value, (list, tuple)):
                    if len(value):
                        out.append(f"{lead}{key}:")
                        out += [f"  - {_scalar(x)}" for x in value]
                    else:
                        out.append(f"{lead}{key}: []")
                else:
                    out.append(f"{lead}{key}: {_scalar(value)}")
                lead = "  "
    return "\n".join(out) + "\n"


def model_paths(root: str | Path, model_id: int, digest: str = "0" * 24) -> tuple[Path, Path]:
    """``(mesh, features)`` paths of a model in an ABC chunk."""
    name = f"{model_id:08d}"
    root = Path(root)
    return (root / "obj" / name / f"{name}_{digest}_trimesh_000.obj",
            root / "feat" / name / f"{name}_{digest}_features_000.yml")


def write_model(root: str | Path, model_id: int, mesh_vertices: np.ndarray, triangles: np.ndarray,
                features: dict, digest: str = "0" * 24) -> tuple[Path, Path]:
    """Write one model into an ABC chunk ``root`` (``obj/`` and ``feat/``), as ABC lays it out.

    Returns
    -------
    (mesh, features) : paths written
    """
    obj, feat = model_paths(root, model_id, digest)
    for p in (obj, feat):
        os.makedirs(p.parent, exist_ok=True)
    lines = [f"v {x!r} {y!r} {z!r}" for x, y, z in np.asarray(mesh_vertices, np.float64).tolist()]
    lines += [f"f {a + 1}//{a + 1} {b + 1}//{b + 1} {c + 1}//{c + 1}" for a, b, c in np.asarray(triangles).tolist()]
    atomic_write_bytes(obj, ("\n".join(lines) + "\n").encode())
    atomic_write_bytes(feat, block_yaml(features).encode())
    return obj, feat

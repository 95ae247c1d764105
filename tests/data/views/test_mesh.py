"""Wireframe to mesh: exact faces, watertight prisms, planar roof faces, open faces reported."""

import numpy as np
import pytest
import shapely
import trimesh

from housewire_data.build.house import BuildParams, build_house
from housewire_data.format.dataset import read_dataset
from housewire_data.format.house import SEMANTIC_ROOF, House
from housewire_data.views.mesh import house_mesh, triangulate_faces
from tests.helpers import make_plan

P = BuildParams(wall_height=30.0)


@pytest.fixture(scope="module")
def l_house():
    inside = [(100, 179, 90, 129), (140, 179, 130, 169)]
    mask = np.zeros((256, 256), bool)
    for r0, r1, c0, c1 in inside:
        mask[r0 : r1 + 1, c0 : c1 + 1] = True
    return build_house(make_plan(inside, [(mask, 0)]), P)[0]


def test_exact_faces_of_prisms_and_roof(rect_house, l_house):
    m = house_mesh(rect_house)
    assert m.open_faces == []
    for c in (0, 1, 2):  # exterior and two rectangular rooms: 6 faces each
        kinds = sorted(f.kind for f in m.by_component(c))
        assert kinds == ["ceiling", "floor"] + ["wall"] * 4
    roof = m.by_component(3)
    assert sorted(len(f.vertices) for f in roof) == [3, 3, 4, 4]  # a hip roof on a rectangle
    ml = house_mesh(l_house)
    assert [len(ml.by_component(c)) for c in (0, 1)] == [8, 8]  # floor, ceiling, 6 walls
    # one roof face per eave edge, tiling the eave polygon seen from above
    from shapely.geometry import Polygon
    roof = ml.by_component(2)
    assert len(roof) == 6
    eave = Polygon([(79, 89), (140, 89), (140, 129), (180, 129), (180, 190), (79, 190)])
    area = sum(Polygon(l_house.vertices[list(f.vertices), :2] * 128).area for f in roof)
    assert area == pytest.approx(eave.area, rel=1e-12)


@pytest.fixture(scope="module")
def mixed_houses(plans_dir, tmp_path_factory):
    """The session's 150 synthetic plans built with a roof style drawn per plan (hip, gable, mansard)."""
    from housewire_data.build.pool import DatasetOptions, build_dataset

    out = tmp_path_factory.mktemp("mixed") / "ds"
    build_dataset(plans_dir, out, BuildParams(roof="mixed"), DatasetOptions(chunk_size=200), workers=1, progress=False)
    houses = list(read_dataset(out))
    assert {h.roof_style for h in houses} == {"hip", "gable", "mansard"}
    return houses


def _eave_polygons(h) -> list:
    """The polygons the roof's lowest horizontal segments (its eave) enclose, from above."""
    from shapely.geometry import MultiLineString

    v, l = h.vertices, h.lines[h.semantic == SEMANTIC_ROOF]
    z0 = v[np.unique(l), 2].min()
    eave = l[(np.abs(v[l[:, 0], 2] - z0) < 1e-9) & (np.abs(v[l[:, 1], 2] - z0) < 1e-9)]
    return list(shapely.polygonize(MultiLineString(v[eave][:, :, :2].tolist()).geoms).geoms)


def _eave_area(h) -> float:
    """The eave polygons' area."""
    return sum(p.area for p in _eave_polygons(h))


def test_gable_roof_faces_tile_the_eave():
    """Seen from above a gable end's edges lie along its eave edge: the sloped and flat faces beside it
    are still found (an L: two slopes, the flat cap at the hip ridge height, and its own slope)."""
    from shapely.geometry import Polygon

    inside = [(100, 179, 90, 129), (140, 179, 130, 169)]
    mask = np.zeros((256, 256), bool)
    for r0, r1, c0, c1 in inside:
        mask[r0 : r1 + 1, c0 : c1 + 1] = True
    h = build_house(make_plan(inside, [(mask, 0)]), BuildParams(wall_height=30.0, roof="gable"))[0]
    m = house_mesh(h)
    assert m.open_faces == []
    roof = [f for f in m.by_component(2) if f.kind == "roof"]
    assert sorted(len(f.vertices) for f in roof) == [4, 4, 4, 5]
    # and its three gable ends, each in a vertical plane: the short wing's triangle, and the two ends whose top
    # is cut by the flat cap (quads)
    gables = [f for f in m.by_component(2) if f.kind == "gable"]
    assert sorted(len(f.vertices) for f in gables) == [3, 4, 4]
    for f in gables:
        p = h.vertices[list(f.vertices)]
        assert np.linalg.svd(p[:, :2] - p[:, :2].mean(0), compute_uv=False)[-1] < 1e-12  # a line from above
        assert np.ptp(p[:, 2]) > 0
    area = sum(Polygon(h.vertices[list(f.vertices), :2] * 128).area for f in roof)
    eave = Polygon([(79, 89), (140, 89), (140, 129), (180, 129), (180, 190), (79, 190)])
    assert area == pytest.approx(eave.area, rel=1e-12)


def test_prisms_watertight_roof_faces_planar(rect_house, mixed_houses):
    for h in [rect_house, *mixed_houses]:
        m = house_mesh(h)
        for c in range(h.n_components - 1):
            tris, _ = triangulate_faces(h.vertices, m.by_component(c))
            tm = trimesh.Trimesh(h.vertices, tris, process=True)
            assert tm.is_watertight, (h.source, c)
            trimesh.repair.fix_normals(tm)
            assert tm.is_volume and tm.volume > 0, (h.source, c)
        for f in m.by_component(h.n_components - 1):
            p = h.vertices[list(f.vertices)]
            assert np.linalg.svd(p - p.mean(0), compute_uv=False)[-1] < 1e-9, h.source


def test_built_houses_mesh_without_open_faces(mixed_houses):
    """Every house of every roof style: no open face, and its roof faces seen from above tile the eave
    polygon exactly (a mesh that leaves out any roof face falls short of its area)."""
    from shapely.geometry import Polygon

    for h in mixed_houses:
        m = house_mesh(h)
        assert m.open_faces == [], (h.source, h.roof_style, m.open_faces)
        faces = m.by_component(h.n_components - 1)
        roof = [f for f in faces if f.kind == "roof"]
        gables = [f for f in faces if f.kind == "gable"]
        assert roof and len(roof) + len(gables) == len(faces)
        assert (len(gables) > 0) == (h.roof_style == "gable"), (h.source, h.roof_style)
        area = sum(Polygon(h.vertices[list(f.vertices), :2]).area for f in roof)
        assert area == pytest.approx(_eave_area(h), rel=1e-9), (h.source, h.roof_style)
        # with the eave polygon beneath it the roof closes a volume: no face of it is missing, gable ends included
        tris, _ = triangulate_faces(h.vertices, faces)
        z0 = h.vertices[np.unique(h.lines[h.component == h.n_components - 1]), 2].min()
        eave = [shapely.constrained_delaunay_triangles(p) for p in _eave_polygons(h)]
        under = np.array([[(x, y, z0) for x, y in t.exterior.coords[:3]] for g in eave for t in g.geoms])
        tm = trimesh.Trimesh(np.concatenate([h.vertices[tris].reshape(-1, 3), under.reshape(-1, 3)]),
                             np.arange(3 * (len(tris) + len(under))).reshape(-1, 3), process=True)
        assert tm.is_watertight, (h.source, h.roof_style)


def test_missing_segment_reports_the_open_face_and_keeps_the_rest(rect_house):
    h = rect_house
    drop = int(np.flatnonzero(h.component == 1)[0])  # a floor edge of the first room
    keep = np.ones(len(h.lines), bool)
    keep[drop] = False
    broken = House.make(h.vertices, h.lines[keep], h.semantic[keep], h.component[keep], h.room_type, h.source)
    m = house_mesh(broken)
    assert any("component 1: floor is open" in p for p in m.open_faces)
    assert any("component 1: 1 wall quads open" in p for p in m.open_faces)
    kinds = sorted(f.kind for f in m.by_component(1))
    assert kinds == ["ceiling", "wall", "wall", "wall"]
    assert len(m.by_component(0)) == 6  # the other parts are untouched

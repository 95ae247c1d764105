"""Segmentation, wireframe to mesh, and the OBJ / PLY / GLB exports."""

import json
import struct

import numpy as np
import pytest
import trimesh
from click.testing import CliRunner

from hwire.main import main
from housewire_data.build import BuildParams, build_house
from housewire_data.components import house_from_published_order
from housewire_data.exports import export_house, part_names
from housewire_data.format import SEMANTIC_EXTERIOR, SEMANTIC_ROOF, SEMANTIC_ROOM, House, read_dataset
from housewire_data.mesh import house_mesh, triangulate_faces
from housewire_data.segment import segment_house

from .handmade import make_plan

P = BuildParams(wall_height=30.0)


@pytest.fixture(scope="module")
def rect_house():
    return build_house(make_plan([(100, 139, 90, 169)], [(100, 139, 90, 129, 0), (100, 139, 133, 169, 3)]), P)[0]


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


def test_prisms_watertight_roof_faces_planar(rect_house, plans_dir):

    houses = [rect_house]
    for h in houses:
        m = house_mesh(h)
        for c in range(h.n_components - 1):
            tris, _ = triangulate_faces(h.vertices, m.by_component(c))
            tm = trimesh.Trimesh(h.vertices, tris, process=True)
            assert tm.is_watertight
            trimesh.repair.fix_normals(tm)
            assert tm.is_volume and tm.volume > 0
        for f in m.by_component(h.n_components - 1):
            p = h.vertices[list(f.vertices)]
            assert np.linalg.svd(p - p.mean(0), compute_uv=False)[-1] < 1e-9


def test_built_houses_mesh_without_open_faces(plans_dir, tmp_path):
    from housewire_data.dataset_build import DatasetOptions, build_dataset

    build_dataset(plans_dir, tmp_path / "ds", BuildParams(), DatasetOptions(chunk_size=200), workers=1, progress=False)
    for h in list(read_dataset(tmp_path / "ds"))[:40]:
        m = house_mesh(h)
        assert m.open_faces == [], (h.source, m.open_faces)
        for c in range(h.n_components - 1):
            tris, _ = triangulate_faces(h.vertices, m.by_component(c))
            assert trimesh.Trimesh(h.vertices, tris, process=True).is_watertight, (h.source, c)
        roof = m.by_component(h.n_components - 1)
        # the roof faces cover the eave polygon seen from above
        from shapely.geometry import Polygon
        area = sum(Polygon(h.vertices[list(f.vertices), :2]).area for f in roof)
        ext = h.vertices[np.unique(h.lines[h.semantic == SEMANTIC_ROOF])][:, :2]
        assert area > 0 and area <= (np.ptp(ext[:, 0]) * np.ptp(ext[:, 1])) + 1e-9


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


def test_segmentation_of_published_samples(official_files):
    for f in official_files:
        with np.load(f) as z:
            v, l = z["vertices"], z["lines"]
        ref = house_from_published_order(v, l)
        seg = segment_house(v, l)
        h = seg.house
        per = [int(h.semantic[h.component == c][0]) for c in range(h.n_components)]
        assert per[0] == SEMANTIC_EXTERIOR and per[-1] == SEMANTIC_ROOF
        assert per.count(SEMANTIC_ROOM) == h.n_components - 2 == ref.n_components - 2
        assert seg.unclassified == [] and seg.merged_vertices == 0 and seg.dropped_segments == 0
        # the published order is the semantic order: labels agree segment for segment
        assert np.array_equal(h.vertices, v) and np.array_equal(h.semantic[h.semantic != 2], ref.semantic[ref.semantic != 2])


def test_segmentation_merges_fresh_vertices_of_generated_houses(rect_house):
    h = rect_house
    v = h.vertices[h.lines.reshape(-1)]  # two fresh vertices per segment, as a model writes
    l = np.arange(len(v)).reshape(-1, 2)
    seg = segment_house(v, l)
    assert seg.merged_vertices == len(v) - len(h.vertices)
    assert seg.house.n_components == h.n_components and seg.unclassified == []


def _glb_json(path):
    b = path.read_bytes()
    n = struct.unpack("<I", b[12:16])[0]
    return json.loads(b[20 : 20 + n])


@pytest.mark.parametrize("mesh", [False, True])
def test_exports_reread_with_trimesh(rect_house, tmp_path, mesh):
    h = rect_house
    n_faces = len(house_mesh(h).faces)
    # PLY: edges come back as a path, faces as a mesh
    export_house(h, tmp_path / "h.ply", "ply", mesh=mesh)
    r = trimesh.load(tmp_path / "h.ply", process=False)
    assert len(r.vertices) == len(h.vertices)
    if mesh:
        assert isinstance(r, trimesh.Trimesh) and len(r.faces) == sum(len(f.vertices) - 2 for f in house_mesh(h).faces)
    else:
        assert sum(len(e.points) - 1 for e in r.entities) == len(h.lines)
    text = (tmp_path / "h.ply").read_text()
    assert "property uchar red" in text and f"element edge {len(h.lines)}" in text
    # OBJ: trimesh reads vertices and faces (not 'l' records: counted from the file)
    export_house(h, tmp_path / "h.obj", "obj", mesh=mesh)
    obj = (tmp_path / "h.obj").read_text().splitlines()
    assert sum(x.startswith("l ") for x in obj) == len(h.lines)
    assert sum(x.startswith("f ") for x in obj) == (n_faces if mesh else 0)
    assert [x[2:] for x in obj if x.startswith("g ")] == part_names(h)
    r = trimesh.load(tmp_path / "h.obj", process=False)
    assert len(r.vertices) == len(h.vertices)
    assert len(obj[1].split()) == 7  # v x y z r g b
    # GLB: a node per part, LINES with colours, meshes with colours
    export_house(h, tmp_path / "h.glb", "glb", mesh=mesh)
    scene = trimesh.load(tmp_path / "h.glb", process=False)
    paths = [g for g in scene.geometry.values() if isinstance(g, trimesh.path.Path3D)]
    meshes = [g for g in scene.geometry.values() if isinstance(g, trimesh.Trimesh)]
    assert sum(len(e.points) for p in paths for e in p.entities) == 2 * len(h.lines)  # LINES: two points a segment
    assert len(meshes) == (h.n_components if mesh else 0)
    j = _glb_json(tmp_path / "h.glb")
    assert all("COLOR_0" in p["attributes"] for m in j["meshes"] for p in m["primitives"])
    assert {n["name"] for n in j["nodes"] if "name" in n} >= {f"{p}_lines" for p in part_names(h)}


def test_export_and_segment_cli(plans_dir, tmp_path):
    from housewire_data.dataset_build import DatasetOptions, build_dataset
    from housewire_data.official import export_official

    build_dataset(plans_dir, tmp_path / "ds", BuildParams(), DatasetOptions(chunk_size=200), workers=1, progress=False)
    r = CliRunner().invoke(main, ["export", str(tmp_path / "ds"), "--format", "glb", "--mesh", "--split", "test",
                                  "-o", str(tmp_path / "glb")])
    assert r.exit_code == 0, r.output
    assert "0 open faces reported" in r.output
    r = CliRunner().invoke(main, ["export", str(tmp_path / "ds"), "--format", "obj", "--index", "0",
                                  "-o", str(tmp_path / "one.obj")])
    assert r.exit_code == 0 and (tmp_path / "one.obj").exists()
    export_official(tmp_path / "ds", tmp_path / "npz", split="test")
    r = CliRunner().invoke(main, ["segment", str(tmp_path / "npz"), "-o", str(tmp_path / "lab")])
    assert r.exit_code == 0, r.output
    from housewire_data.validate import validate_path
    assert [str(p) for p in validate_path(tmp_path / "lab")] == []
    a, b = read_dataset(tmp_path / "ds", split="test"), read_dataset(tmp_path / "lab")
    for x, y in zip(a, b):
        assert x.source == y.source and np.array_equal(x.semantic, y.semantic) and np.array_equal(x.vertices, y.vertices)


def _chromium():
    import shutil

    return shutil.which("chromium") or shutil.which("chromium-browser")


def test_html_viewer_in_a_real_browser(rect_house, tmp_path):
    import subprocess

    from PIL import Image

    from housewire_data.viewer import write_house_page

    page = write_house_page(rect_house, tmp_path / "house.html")
    html = page.read_text()
    assert "http://" not in html and "https://" not in html  # self-contained
    browser = _chromium()
    if browser is None:
        pytest.skip("Debian's chromium is not installed (apt-get install chromium)")
    flags = [browser, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
             "--disable-component-update", "--disable-sync", "--no-first-run", f"--user-data-dir={tmp_path / 'profile'}",
             "--window-size=800,600", "--enable-logging=stderr", "--v=0"]
    def console_errors(uri):
        r = subprocess.run(flags + ["--dump-dom", uri], capture_output=True, text=True, timeout=120)
        console = [l for l in r.stderr.splitlines() if "CONSOLE" in l]
        return r.stdout, [l for l in console if "Uncaught" in l or "Error" in l]

    # the check sees errors: a page that throws is caught
    bad = tmp_path / "bad.html"
    bad.write_text("<html><body><script>throw new Error('boom')</script></body></html>")
    assert console_errors(bad.as_uri())[1]
    dom, errors = console_errors(page.as_uri())
    assert errors == []
    assert f'data-drawn="{len(rect_house.lines)}"' in dom
    shot = tmp_path / "shot.png"
    subprocess.run(flags + [f"--screenshot={shot}", page.as_uri()], capture_output=True, timeout=120)
    with Image.open(shot) as im:
        px = np.asarray(im.convert("RGB")).reshape(-1, 3)
    assert (px.min(axis=1) < 200).mean() > 0.002  # coloured lines on white, not a blank page


def test_pyvista_view_renders_off_screen(rect_house, tmp_path):
    from PIL import Image

    from housewire_data.viewer import show_house

    show_house(rect_house, off_screen=True, screenshot=tmp_path / "pv.png")
    with Image.open(tmp_path / "pv.png") as im:
        px = np.asarray(im.convert("RGB")).reshape(-1, 3)
    assert (px.min(axis=1) < 200).mean() > 0.002

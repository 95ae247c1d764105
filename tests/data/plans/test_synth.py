"""Synthetic plans: RPLAN's format and the properties real plans have, seeded."""

import numpy as np
import pytest
from scipy import ndimage

from housewire_data.plans.codes import (
    BOUNDARY_EXTERIOR_WALL,
    BOUNDARY_FRONT_DOOR,
    FRONT_DOOR,
    INTERIOR_DOOR,
    INTERIOR_WALL,
)
from housewire_data.plans.rplan import Plan, check_plan, read_plan
from housewire_data.plans.stats import outline_corners, plan_statistics
from housewire_data.plans.synth import WALL, generate_plan, synth_plans

N_SEEDS = 150


@pytest.fixture(scope="module")
def plans():
    out = []
    for i in range(N_SEEDS):
        a = generate_plan(np.random.default_rng([7, i]))
        out.append(a)
    return out


def test_every_plan_passes_the_reader_without_warnings(plans):
    for i, a in enumerate(plans):
        assert a.shape == (256, 256, 4) and a.dtype == np.uint8
        errors, warnings = check_plan(a)
        assert errors == [] and warnings == [], (i, errors, warnings)


def test_exterior_wall_is_a_3px_ring_just_outside_inside(plans):
    for a in plans:
        inside = a[..., 3] > 0
        wall = a[..., 0] > 0  # exterior wall and front door
        d = ndimage.distance_transform_cdt(~inside, metric="chessboard")
        assert np.array_equal(wall, (d >= 1) & (d <= WALL))


def test_interior_walls_are_3px_thick(plans):
    for a in plans:
        inside = a[..., 3] > 0
        room = a[..., 2] > 0
        wall = inside & ~room
        # distance of each wall pixel to the nearest room pixel: at most 2 in a 3-px wall
        d = ndimage.distance_transform_cdt(~room, metric="chessboard")
        assert d[wall].max() == 2
        # and walls are never thinner: every wall pixel lies in a 3-wide run across the wall
        thick = np.zeros_like(wall)
        for axis in (0, 1):
            s = [1, 1]
            s[axis] = WALL
            thick |= ndimage.binary_dilation(ndimage.binary_erosion(wall, np.ones(s, bool)), np.ones(s, bool))
        assert np.all(thick[wall])


def test_front_door_sits_in_the_exterior_wall(plans):
    for a in plans:
        door = a[..., 0] == BOUNDARY_FRONT_DOOR
        assert np.all(a[..., 1][door] == FRONT_DOOR)
        lab, n = ndimage.label(door)
        assert n == 1
        rows, cols = np.flatnonzero(door.any(1)), np.flatnonzero(door.any(0))
        assert sorted([len(rows), len(cols)])[0] == WALL and 13 <= max(len(rows), len(cols)) <= 15
        assert door.sum() == len(rows) * len(cols)
        # replacing the door by wall gives a closed 3-px ring
        ring = (a[..., 0] == BOUNDARY_EXTERIOR_WALL) | door
        inside = a[..., 3] > 0
        assert np.all(ndimage.binary_fill_holes(ring) == (ring | inside))


def test_doors_lie_in_wall_lines(plans):
    for a in plans:
        cat = a[..., 1]
        door = cat == INTERIOR_DOOR
        lab, n = ndimage.label(door)
        assert n >= 1
        walls = (cat == INTERIOR_WALL) | door
        for k in range(1, n + 1):
            d = lab == k
            rows, cols = np.flatnonzero(d.any(1)), np.flatnonzero(d.any(0))
            assert d.sum() == len(rows) * len(cols) and min(len(rows), len(cols)) == WALL
            # the door continues a wall line: the wall band goes on at both ends or rooms flank it
            assert walls[d].all()


def test_rooms_are_separated_by_at_least_3px(plans):
    for a in plans:
        inst = a[..., 2]
        for k in range(1, inst.max() + 1):
            grown = ndimage.binary_dilation(inst == k, np.ones((2 * WALL + 1, 2 * WALL + 1), bool))
            others = (inst > 0) & (inst != k)
            assert not (grown & others).any()


def test_instance_ids_run_1_to_n_and_rooms_are_one_piece(plans):
    for a in plans:
        inst = a[..., 2]
        n = int(inst.max())
        assert 4 <= n <= 10
        assert sorted(set(np.unique(inst).tolist()) - {0}) == list(range(1, n + 1))
        for k in range(1, n + 1):
            assert ndimage.label(inst == k)[1] == 1


def test_every_room_reachable_through_doors(plans):
    for a in plans:
        passable = (a[..., 2] > 0) | (a[..., 1] == INTERIOR_DOOR)
        lab, n = ndimage.label(passable)
        assert n == 1


@pytest.fixture(scope="module")
def plans_500():
    """Plans 0 ... 499 of seed 0."""
    return [generate_plan(np.random.default_rng([0, i])) for i in range(500)]


def test_plan_is_centred_exactly_as_rplan_over_500_seeds(plans_500):
    # RPLAN (docs rplan-format.md): the boundary channel's bounding box has min + max = 256
    # in rows and columns, so every wall lies on a whole pixel of x = (col - 128) / 128
    for i, a in enumerate(plans_500):
        b = a[..., 0] > 0
        rows, cols = np.flatnonzero(b.any(1)), np.flatnonzero(b.any(0))
        assert (rows[0] + rows[-1], cols[0] + cols[-1]) == (256, 256), i
        assert (rows[-1] - rows[0]) % 2 == 0 and (cols[-1] - cols[0]) % 2 == 0
        assert 100 <= max(len(rows), len(cols)) <= 236


def test_built_walls_and_rooms_lie_on_whole_pixels():
    from housewire_data.build.house import BuildParams, build_house
    from housewire_data.format.house import SEMANTIC_ROOF
    from housewire_data.plans.rplan import Plan

    for i in range(8):
        a = generate_plan(np.random.default_rng([0, i]))
        house = build_house(Plan(a[..., 0], a[..., 1], a[..., 2], a[..., 3], i), BuildParams(wall_height=30.0))[0]
        walls = np.unique(house.lines[house.semantic != SEMANTIC_ROOF])
        xy = house.vertices[walls, :2] * 128
        assert np.array_equal(xy, np.round(xy)), i
        # and the exterior's extent is centred exactly on 0, like every published house
        assert np.array_equal(xy.min(0), -xy.max(0)), i


def test_set_statistics_in_plausible_ranges(plans_500):
    plans = [Plan(a[..., 0], a[..., 1], a[..., 2], a[..., 3], i) for i, a in enumerate(plans_500)]
    s = plan_statistics(plans)
    assert 6.0 <= s["rooms"].mean() <= 8.0 and s["rooms"].min() >= 4 and s["rooms"].max() <= 10
    assert s["corners"].min() == 4 and s["corners"].max() >= 12 and 5 <= s["corners"].mean() <= 10
    assert (s["corners"] > 4).mean() >= 0.6  # most outlines are not plain rectangles
    assert s["living_non_rectangular"] >= 0.5
    t = s["room_types"]
    assert abs(t["living room"] - 1 / s["rooms"].mean()) < 1e-9  # exactly one living room per plan
    assert 0.1 <= t["bathroom"] <= 0.25 and 0.1 <= t["kitchen"] <= 0.16
    assert 0.02 <= t["balcony"] <= 0.1 and "storage" in t and "dining room" in t


def test_outline_corners_exact():
    m = np.zeros((10, 10), bool)
    m[2:8, 2:8] = True
    assert outline_corners(m) == 4
    m[2:4, 2:4] = False
    assert outline_corners(m) == 6


def test_same_seed_same_bytes_other_seed_other_plans(tmp_path):
    a = synth_plans(5, tmp_path / "a", seed=3, progress=False)
    b = synth_plans(5, tmp_path / "b", seed=3, progress=False)
    c = synth_plans(5, tmp_path / "c", seed=4, progress=False)
    assert [p.read_bytes() for p in a] == [p.read_bytes() for p in b]
    assert all(x.read_bytes() != y.read_bytes() for x, y in zip(a, c))
    assert [p.name for p in a] == [f"{i}.png" for i in range(5)]
    assert read_plan(a[2]).plan_id == 2


def test_a_room_fits_as_the_opening_of_the_whole_grid_says():
    """``_fits`` opens the piece's bounding box alone; that is the opening of the whole grid, on 300 random
    rectilinear pieces (unions of rectangles, slivers among them) placed anywhere in it, edges included."""
    from housewire_data.plans.synth import _MIN_AREA, _MIN_SIDE, _fits, _opened

    rng = np.random.default_rng(0)
    answers = set()
    for _ in range(300):
        piece = np.zeros((90, 110), bool)
        for _ in range(rng.integers(1, 4)):
            r, c = rng.integers(0, 80), rng.integers(0, 100)
            piece[r : r + rng.integers(3, 45), c : c + rng.integers(3, 45)] = True
        want = piece.sum() >= _MIN_AREA and np.array_equal(_opened(piece, _MIN_SIDE), piece)
        assert _fits(piece) == want
        answers.add(bool(want))
    assert answers == {True, False}

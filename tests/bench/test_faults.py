"""housewire_bench.faults: exact counts on a hand-made house, and zero on built and published houses."""

import numpy as np

from housewire_bench.faults import fault_summary, off_axis, part_dangling, rooms_outside
from housewire_data.format.components import house_from_published_order
from housewire_data.format.dataset import read_dataset
from housewire_data.format.house import House
from housewire_data.format.published import read_official_file


def hand_house() -> House:
    """A cube of exterior walls (8 corners of degree 3); a room drawn as the open path a-b-c-d, whose
    end d lies 0.2 beyond the exterior; a roof of one segment from a top corner to a free apex, and a
    zero-length segment from the apex to its copy."""
    cube = np.array([[x, y, z] for z in (-0.1, 0.1) for y in (-0.5, 0.5) for x in (-0.5, 0.5)])
    ext = [(0, 1), (1, 3), (3, 2), (2, 0), (4, 5), (5, 7), (7, 6), (6, 4), (0, 4), (1, 5), (2, 6), (3, 7)]
    room = np.array([[-0.4, -0.4, -0.1], [0.4, -0.4, -0.1], [0.4, 0.4, -0.1], [0.7, 0.4, -0.1]])  # 8 .. 11
    roof = np.array([[0.0, 0.0, 0.4], [0.0, 0.0, 0.4]])  # 12, and its copy 13
    copy_a = np.array([[-0.4, -0.4, -0.1]])  # 14: a's coordinates under another id
    v = np.concatenate([cube, room, roof, copy_a])
    rooms = [(8, 9), (9, 10), (10, 11), (14, 10)]  # a (as 8 and 14) has two segments once merged
    roofs = [(7, 12), (12, 13)]
    lines = np.array(ext + rooms + roofs, np.int32)
    semantic = np.array([0] * len(ext) + [1] * len(rooms) + [2] * len(roofs), np.uint8)
    component = np.array([0] * len(ext) + [1] * len(rooms) + [2] * len(roofs), np.int32)
    return House(v, lines, semantic, component, np.array([-1, 3, -1], np.int16))


def test_part_dangling_counts_each_parts_free_ends_exactly():
    h = hand_house()
    dangling, used = part_dangling(h.vertices, h.lines, h.semantic)
    # exterior: 8 corners, none free; rooms: a (merged, two segments), b, c, d: only d is free (c has 3);
    # roof: the corner (4 segments) and the apex, whose zero-length segment to its copy does not count
    assert dangling.tolist() == [0, 1, 1]
    assert used.tolist() == [8, 4, 2]


def test_off_axis_counts_the_slanted_walls_of_each_part():
    h = hand_house()
    off, walls = off_axis(h.vertices, h.lines, h.semantic)
    # the cube's 12 walls each run along one axis; the room's a-c (as 14-10) runs along x and y
    assert off.tolist() == [0, 1] and walls.tolist() == [12, 4]
    v = h.vertices.copy()
    v[7, 0] += 0.05  # a top corner moved along x: of its three walls, the two not along x slant
    assert off_axis(v, h.lines, h.semantic)[0].tolist() == [2, 1]


def test_rooms_outside_counts_room_corners_beyond_the_exterior():
    h = hand_house()
    assert rooms_outside(h.vertices, h.lines, h.semantic) == (1, 4)  # d at x = 0.7 > 0.5
    assert rooms_outside(h.vertices, h.lines, h.semantic, tol=0.25) == (0, 4)
    no_ext = h.semantic != 0
    assert rooms_outside(h.vertices, h.lines[no_ext], h.semantic[no_ext]) == (4, 4)


def test_fault_summary_pools_the_houses():
    h = hand_house()
    s = fault_summary([h, h])
    assert s["houses"] == 2
    assert s["dangling_pct"] == {"exterior": 0.0, "rooms": 25.0, "roof": 50.0}
    assert s["off_axis_pct"] == {"exterior": 0.0, "rooms": 25.0}
    assert s["roof_segments"] == 2.0
    assert s["rooms_outside_pct"] == 25.0 and s["houses_with_rooms_outside_pct"] == 100.0
    assert fault_summary([])["houses"] == 0


def test_built_houses_have_no_faults(tiny_dataset):
    hs = read_dataset(tiny_dataset)
    s = fault_summary(hs)
    assert s["houses"] == len(hs) > 0
    assert s["dangling_pct"] == {"exterior": 0.0, "rooms": 0.0, "roof": 0.0}
    assert s["off_axis_pct"] == {"exterior": 0.0, "rooms": 0.0}
    assert s["rooms_outside_pct"] == 0.0 and s["roof_segments"] > 4


def test_published_houses_have_no_faults(official_files):
    hs = [house_from_published_order(*read_official_file(f)) for f in official_files]
    s = fault_summary(hs)
    assert s["dangling_pct"] == {"exterior": 0.0, "rooms": 0.0, "roof": 0.0}
    assert s["off_axis_pct"] == {"exterior": 0.0, "rooms": 0.0}
    assert s["rooms_outside_pct"] == 0.0

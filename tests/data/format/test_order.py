"""The semantic and z-y-x orders, reproduced on the published houses."""

import numpy as np

from housewire_data.format.components import house_from_published_order
from housewire_data.format.house import House
from housewire_data.format.order import (
    bfs_segments,
    orient_xyz,
    semantic_order,
    zyx_order,
)
from housewire_data.format.published import read_official_file


def shuffled(h, seed):
    rng = np.random.default_rng(seed)
    perm = rng.permutation(len(h.vertices))
    inv = np.argsort(perm)
    sp = rng.permutation(len(h.lines))
    return House.make(h.vertices[perm], inv[h.lines][sp][:, ::-1], h.semantic[sp], h.component[sp], h.room_type)


def test_published_order_and_orientation_reproduced_exactly_from_any_shuffle(official_files):
    for f in official_files:
        v, l = read_official_file(f)
        h = house_from_published_order(v, l)
        roof = h.semantic == 2
        assert np.sum(l[roof, 0] > l[roof, 1]) >= 2  # the published orientation is not lower index first
        for seed in range(3):
            o = semantic_order(shuffled(h, seed))
            # the whole house as published: vertices, every segment in order and orientation, components
            assert np.array_equal(o.vertices, v), f.name
            assert np.array_equal(o.lines, l), (f.name, seed)
            assert np.array_equal(o.component, h.component) and np.array_equal(o.semantic, h.semantic)


def test_every_published_segment_is_oriented_in_xyz_order(official_files):
    for f in official_files:
        v, l = read_official_file(f)
        assert np.array_equal(orient_xyz(v, l), l), f.name


def test_orient_xyz_exact():
    v = np.array([[0.5, 0, 0], [0, 0, 0], [0.5, 0.25, 0], [0.5 + 1e-12, -0.25, 0.5], [0.5, 0.25, -0.5]])
    lines = np.array([[0, 1], [1, 0], [0, 2], [2, 0], [3, 0], [2, 4]])
    # x decides; x equal within 1e-9 (3 and 0): y decides; x and y equal: z decides
    assert orient_xyz(v, lines).tolist() == [[1, 0], [1, 0], [0, 2], [0, 2], [3, 0], [4, 2]]


def test_bfs_exact():
    # a square 0-1-2-3 with a tail 2-4
    lines = np.array([[2, 4], [0, 1], [3, 0], [1, 2], [2, 3]])
    assert bfs_segments(lines, 0).tolist() == [[0, 1], [0, 3], [1, 2], [2, 3], [2, 4]]


def test_zyx_order_sorts_everything(official_files):
    v, l = read_official_file(official_files[0])
    h = house_from_published_order(v, l)
    z = zyx_order(h)
    keys = [tuple(r) for r in z.vertices[:, ::-1]]
    assert keys == sorted(keys)
    assert z.lines.tolist() == sorted(z.lines.tolist()) and np.all(z.lines[:, 0] < z.lines[:, 1])

"""Model inputs on hand-made houses: exact values."""

import numpy as np

from housewire_model.features import segment_features, segment_graph


def square_with_post():
    # a unit square in the plane z = 0 and a vertical post on its first corner
    v = np.array([[0, 0, 0], [0.5, 0, 0], [0.5, 0.5, 0], [0, 0.5, 0], [0, 0, 0.5]], float)
    l = np.array([[0, 1], [1, 2], [2, 3], [3, 0], [0, 4]])
    return v, l


def test_segment_graph_exact():
    _, l = square_with_post()
    g = segment_graph(l)
    # segment 0 = (0,1) touches 1 (at v1), 3 and 4 (at v0); the post 4 touches 0 and 3
    expect = sorted([(0, 1), (0, 3), (0, 4), (1, 0), (1, 2), (2, 1), (2, 3), (3, 2), (3, 0), (3, 4), (4, 0), (4, 3)])
    assert [tuple(x) for x in g.T.tolist()] == expect
    # a repeated segment shares two vertices: not a neighbour
    assert segment_graph(np.array([[0, 1], [1, 0]])).shape == (2, 0)


def test_segment_graph_equals_its_definition_on_random_segment_sets():
    """Every ordered pair (i, j), i != j, whose 2 x 2 endpoint comparisons match exactly once, and no other,
    sorted by (source, target): on 500 random sets with repeated, reversed and degenerate segments."""
    rng = np.random.default_rng(0)
    for _ in range(500):
        l = rng.integers(0, rng.integers(1, 20), size=(rng.integers(0, 30), 2))
        want = [(i, j) for i in range(len(l)) for j in range(len(l))
                if i != j and (l[i][:, None] == l[j][None, :]).sum() == 1]
        g = segment_graph(l)
        assert g.dtype == np.int64 and g.shape == (2, len(want))
        assert [tuple(x) for x in g.T.tolist()] == want


def test_segment_features_exact():
    v, l = square_with_post()
    f = segment_features(v, l)
    assert np.allclose(f["length"], [0.5] * 5)
    # direction signed so the first non-zero component is positive: (3,0) runs -y -> +y
    assert f["direction"].tolist() == [[1, 0, 0], [0, 1, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]
    assert f["midpoint"][4].tolist() == [0, 0, 0.25]
    # segment 0's neighbours 1, 3 (perpendicular in plane), 4 (perpendicular): mean pi/2
    assert np.allclose(f["angle"], np.pi / 2)
    assert f["bins"][1].tolist() == [96, 64, 64, 96, 96, 64]
    assert f["coords"].shape == (5, 6)


def test_angles_fold_into_a_quarter_turn():
    v = np.array([[0, 0, 0], [1, 0, 0], [2, 1, 0]], float)
    l = np.array([[0, 1], [1, 2]])
    f = segment_features(v, l)
    assert np.allclose(f["angle"], np.pi / 4)
    v2 = np.array([[0, 0, 0], [1, 0, 0], [0, 0.1, 0]], float)  # a sharp turn: folded
    f2 = segment_features(v2, l)
    assert 0 <= f2["angle"][0] <= np.pi / 2 and np.isclose(f2["angle"][0], np.arctan(0.1))

import numpy as np
import pytest

from housewire_bench.connectivity import component_count, component_kld, cvp, merged_graph, vertex_degrees
from housewire_bench.normalize import bbox_transform, normalize_points
from housewire_bench.sampling import sample_points, sample_stratified


def test_cvp_100_on_published_samples(official_files):
    houses = []
    for f in official_files:
        with np.load(f) as z:
            houses.append((z["vertices"], z["lines"]))
    assert cvp(houses) == (100.0, 100.0)


def test_cvp_exact_on_crafted_graphs():
    # a path of 3 segments (degrees 1, 2, 2, 1) and a triangle (2, 2, 2)
    v = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]], float)
    path = (v, np.array([[0, 1], [1, 2], [2, 3]]))
    tri = (v[:3], np.array([[0, 1], [1, 2], [0, 2]]))
    assert cvp([path]) == (50.0, 0.0)
    assert cvp([path, tri]) == (100.0 * 5 / 7, 0.0)
    # a model's two fresh vertices per segment are merged first; zero-length segments dropped
    v2 = np.array([[0, 0, 0], [1, 0, 0], [1, 0, 0], [2, 0, 0], [2, 0, 0], [2, 0, 0]], float)
    l2 = np.array([[0, 1], [2, 3], [4, 5]])
    n, l = merged_graph(v2, l2)
    assert n == 3 and l.tolist() == [[0, 1], [1, 2]]
    assert vertex_degrees(v2, l2).tolist() == [1, 2, 1]
    # an unused vertex does not count
    assert cvp([(np.vstack([v, [[9, 9, 9]]]), path[1])]) == (50.0, 0.0)


def test_component_kld_hand_computed():
    assert component_count(np.eye(3), np.array([[0, 1]])) == 1
    p_counts, q_counts = np.array([8, 8, 9, 9]), np.array([8, 9, 9, 9])
    eps = 1e-6
    q8, q9 = (0.25 + eps) / (1 + 2 * eps), (0.75 + eps) / (1 + 2 * eps)
    assert component_kld(p_counts, q_counts) == pytest.approx(0.5 * np.log(0.5 / q8) + 0.5 * np.log(0.5 / q9), rel=1e-12)
    assert component_kld(p_counts, p_counts) == pytest.approx(0.0, abs=1e-5)
    # a count the samples never produce costs a lot, not infinity
    assert np.isfinite(component_kld(np.array([10]), np.array([8])))


def test_stratified_rule_to_the_last_bit():
    v = np.array([[0, 0, 0], [2, 0, 0], [2, 1, 0], [2, 1, 0]], float)
    lines = np.array([[0, 1], [1, 2], [2, 3]])  # lengths 2, 1, 0
    pts = sample_stratified(v, lines, 6)
    # T = 3, t_i = (i + 0.5) / 2: 0.25, 0.75, 1.25, 1.75 on segment 1; 2.25, 2.75 on segment 2
    t = (np.arange(6) + 0.5) * 3.0 / 6
    expect = np.array([[ti, 0, 0] for ti in t[:4]] + [[2, ti - 2.0, 0] for ti in t[4:]])
    assert np.array_equal(pts, expect)


def test_random_sampling_same_seed_same_points():
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0]], float)
    l = np.array([[0, 1], [1, 2]])
    a = sample_points(v, l, 100, "random", seed=3, index=7)
    b = sample_points(v, l, 100, "random", seed=3, index=7)
    c = sample_points(v, l, 100, "random", seed=3, index=8)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    on_seg = (np.isclose(a[:, 1], 0) & (a[:, 0] <= 1)) | (np.isclose(a[:, 0], 1) & (a[:, 1] <= 1))
    assert on_seg.all()


def test_bbox_normalization():
    v = np.array([[0, 0, 0], [4, 2, 1]], float)
    c, s = bbox_transform(v)
    assert c.tolist() == [2, 1, 0.5] and s == 2.0
    assert normalize_points(v, v).tolist() == [[-1, -0.5, -0.25], [1, 0.5, 0.25]]
    assert normalize_points(v, v, "none").tolist() == v.tolist()

"""Augmentation: exact quarter turns and mirrors, semantics kept, seeded."""

import numpy as np
import pytest

from housewire_data.augment import augment_house, random_transform, transform_house
from housewire_data.format.order import semantic_order
from housewire_data.format.validate import check_geometry, check_semantics


def segs(h):
    return {frozenset(map(tuple, np.round(h.vertices[l], 12))) for l in h.lines}


def test_quarter_turn_and_mirror_are_exact(official_dir):
    from housewire_data.format.open import open_houses

    h = open_houses(official_dir)[0]
    rot = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1]], float)
    out = transform_house(h, rot, np.zeros(3))
    expect = {frozenset((-y, x, z) for x, y, z in s) for s in segs(h)}
    assert segs(out) == expect
    # labels move with their segments; the order is the semantic order again
    assert out.equals(semantic_order(out))
    assert sorted(np.bincount(out.component).tolist()) == sorted(np.bincount(h.component).tolist())
    mir = transform_house(h, np.diag([-1.0, 1, 1]), np.zeros(3))
    assert segs(mir) == {frozenset((-x, y, z) for x, y, z in s) for s in segs(h)}


def test_random_augmentations_keep_semantics_and_validate(official_dir):
    from housewire_data.format.open import open_houses

    for h in open_houses(official_dir):
        for j in range(5):
            a = augment_house(h, np.random.default_rng([0, j]))
            assert check_geometry(a.vertices, a.lines) == []
            assert check_semantics(len(a.vertices), a.lines, a.semantic, a.component, a.room_type) == []
            assert np.abs(a.vertices).max() <= 1.0
            assert a.semantic.tolist().count(2) == h.semantic.tolist().count(2)
            assert a.n_components == h.n_components


def test_transform_ranges_and_seed():
    for s in range(50):
        m, t = random_transform(np.random.default_rng(s))
        sc = np.abs(m).sum(axis=1)  # a signed permutation times a diagonal scale
        assert np.all((0.9 <= sc) & (sc <= 1.1)) and np.all(np.abs(t) <= 0.1)
    a = random_transform(np.random.default_rng(3))
    b = random_transform(np.random.default_rng(3))
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])


def test_a_copy_keeps_its_roof_style_and_measures_its_footprint_again(rect_house):
    from housewire_data.condition import classify_roof, house_condition

    out = transform_house(rect_house, np.diag([1.1, 0.9, 1.0]), np.zeros(3))
    assert out.roof_style == rect_house.roof_style == "hip" and classify_roof(out) == "hip"
    assert out.footprint_area == pytest.approx(0.99 * rect_house.footprint_area, rel=1e-9)
    long_, short = sorted([1.1, 0.9], reverse=True)
    assert out.footprint_aspect == pytest.approx(rect_house.footprint_aspect * long_ / short, rel=1e-9)
    assert house_condition(out).roof == "hip"

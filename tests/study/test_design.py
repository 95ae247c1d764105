"""The design: pairs per pairing, seeds, the per-participant order and sides, participant ids."""

import itertools

import numpy as np
import pytest

from housewire_bench.study.design import (
    design_pairs,
    participant_order,
    valid_participant,
)


def test_the_papers_design_has_24_pairs_4_per_pairing():
    pairs = design_pairs([1024, 1024, 1024, 1024], groups=4, seed=5)
    assert len(pairs) == 24
    for a, b in itertools.combinations(range(4), 2):
        mine = [p for p in pairs if (p.method_a, p.method_b) == (a, b)]
        assert [p.group for p in mine] == [0, 1, 2, 3]
        # distinct houses of each method within a pairing
        assert len({p.index_a for p in mine}) == 4 and len({p.index_b for p in mine}) == 4
        assert all(0 <= p.index_a < 1024 and 0 <= p.index_b < 1024 for p in mine)


def test_same_seed_same_pairs_and_another_seed_others():
    assert design_pairs([50, 60, 70], 3, seed=1) == design_pairs([50, 60, 70], 3, seed=1)
    assert design_pairs([50, 60, 70], 3, seed=1) != design_pairs([50, 60, 70], 3, seed=2)


def test_a_method_with_fewer_houses_than_groups_repeats_them():
    pairs = design_pairs([1, 2], groups=5, seed=0)
    assert len(pairs) == 5
    assert {p.index_a for p in pairs} == {0}
    assert {p.index_b for p in pairs} <= {0, 1}


@pytest.mark.parametrize("n, groups", [([3], 1), ([3, 0], 1), ([3, 3], 0)])
def test_impossible_designs_are_refused(n, groups):
    with pytest.raises(ValueError):
        design_pairs(n, groups)


def test_each_participant_has_a_fixed_order_and_sides():
    o1, s1 = participant_order(24, "alice", seed=3)
    o2, s2 = participant_order(24, "alice", seed=3)
    assert np.array_equal(o1, o2) and np.array_equal(s1, s2)
    assert sorted(o1.tolist()) == list(range(24))
    orders = [participant_order(24, f"p{k}", seed=3) for k in range(50)]
    assert len({tuple(o.tolist()) for o, _ in orders}) == 50  # shuffled per participant
    swaps = np.stack([s for _, s in orders])
    assert 0.35 < swaps.mean() < 0.65  # left and right at random
    assert not np.array_equal(participant_order(24, "alice", seed=4)[0], o1)  # the study's seed counts


@pytest.mark.parametrize("pid, ok", [("a", True), ("A-z_09", True), ("x" * 64, True), ("x" * 65, False),
                                     ("", False), ("a b", False), ("é", False), ("a/b", False), ("a\n", False),
                                     (7, False), (None, False)])
def test_participant_ids(pid, ok):
    assert valid_participant(pid) is ok

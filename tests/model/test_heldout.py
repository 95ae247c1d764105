"""The held-out teacher-forced loss (housewire_model.heldout)."""

from __future__ import annotations

import math

import pytest

from housewire_model.heldout import heldout_loss


def test_a_memorizing_run_scores_its_training_houses_far_better_than_unseen_ones(trained_run, tiny_dataset):
    ck = trained_run / "transformer" / "last.pt"
    train = heldout_loss(ck, tiny_dataset, "train")
    test = heldout_loss(ck, tiny_dataset, "test")
    assert (train.houses, test.houses, train.left_out, test.left_out) == (16, 4, 0, 0)
    assert train.loss < 0.5 * test.loss and train.accuracy > test.accuracy
    assert 0 <= test.accuracy <= 1 and math.isfinite(test.loss)


def test_the_loss_is_per_token_so_it_does_not_depend_on_the_batch(trained_run, tiny_dataset):
    ck = trained_run / "transformer" / "last.pt"
    whole = heldout_loss(ck, tiny_dataset, "train", batch=16)
    ones = heldout_loss(ck, tiny_dataset, "train", batch=1)
    odd = heldout_loss(ck, tiny_dataset, "train", batch=5)
    for r in (ones, odd):
        assert r.loss == pytest.approx(whole.loss, rel=1e-5, abs=1e-6)
        assert r.accuracy == pytest.approx(whole.accuracy, rel=1e-5)
    first = heldout_loss(ck, tiny_dataset, "train", n=3, batch=1)
    assert first.houses == 3 and first.loss != pytest.approx(whole.loss, rel=1e-9)

"""PlanLift's occupancy input: its values on a hand-drawn plan, the same features and logits at sampling
time as in training for the same sequence (cached and uncached, with a room program), and a model without
it unchanged."""

from __future__ import annotations

import numpy as np
import pytest

torch = pytest.importorskip("torch")


def test_features_of_a_rectangle_by_hand():
    from housewire_model.planlift.occupancy import N_OCC, RUN_BINS, run_bin, sequence_features
    from housewire_model.planlift.tokens import END, TYPE_BASE

    # the exterior: corners (col, row) (10, 10) (60, 10) (60, 60) (10, 60); a room (20, 20) (40, 20) (40, 30)
    # (20, 30) of code 1, then one (45, 40) (55, 40) (55, 50) (45, 50) of code 3
    seq = np.array([10, 10, 60, 60, TYPE_BASE + 1, 20, 20, 40, 30, TYPE_BASE + 3, 40, 45, 55, 50, END])
    runs, closes, occ = sequence_features(seq)
    none = [RUN_BINS] * 4
    assert runs[0].tolist() == none and runs[1].tolist() == [63, 0, 63, 0]  # at (10, 10): the grid east and south
    # at (10, 60) after the first side: east 195 pixels, west the side just drawn, south 245, north above row 10
    assert run_bin(np.array([0, 31, 32, 35, 36, 195, 10**4])).tolist() == [0, 31, 32, 32, 33, 63, 63]
    assert runs[2].tolist() == [63, 0, 63, 0]
    # at (60, 60): west over the whole grid's row (60 pixels: the runs and the map read the grid, not the
    # exterior's margin, a rule of the mask), north the side drawn
    assert runs[3].tolist() == [63, run_bin(60), 63, 0] and closes[:4].tolist() == [0, 0, 0, 1]
    assert runs[4].tolist() == none and closes[4] == 0
    # the occupancy: the grid while the exterior is drawn, then its 51 x 51 pixels (rows and columns 10-60)
    assert (occ[:4] == 1).all() and occ.shape == (15, N_OCC)
    grid = occ[4].reshape(16, 16)
    assert grid[0, 0] == 36 / 256 and grid[1, 1] == grid[2, 2] == 1 and grid[3, 3] == 13 * 13 / 256
    assert grid[3, 0] == 13 * 6 / 256
    assert grid[4:].sum() == 0 and grid[:, 4:].sum() == 0
    # inside the room's walk: at (40, 20) east 20 pixels to the exterior's wall at 60, west the side drawn,
    # south 40 pixels to row 60, north above the room's first row
    assert runs[7].tolist() == [20, 0, run_bin(40), 0]
    # the first room closed (the second begun): its 21 x 11 pixels leave the exterior
    g = occ[9].reshape(16, 16)
    assert g[1, 1] == (256 - 11 * 12) / 256  # of the block's rows 16-31 x cols 16-31 the room takes 20-30 x 20-31
    assert runs[9].tolist() == none


def _tiny_model(seed=0):
    from housewire_model.planlift.config import load_planlift_config
    from housewire_model.planlift.model import PlanTransformer

    cfg = load_planlift_config("tiny", {"plan.dim": 32, "plan.depth": 2, "plan.heads": 2, "plan.dim_head": 16,
                                        "plan.occupancy": True})
    torch.manual_seed(seed)
    return PlanTransformer(cfg.plan).eval()


@pytest.mark.parametrize("cache", [True, False])
def test_sampling_reads_what_training_reads(cache):
    """Step by step, a sampler's grammar's features equal the replay of the finished sequence, and each
    step's logits equal the teacher-forced forward's, at every position, with a room program."""
    from housewire_model.planlift.grammar import PlanGrammar
    from housewire_model.planlift.model import features_tensor, sequence_features_tensor
    from housewire_model.planlift.occupancy import state_features
    from housewire_model.planlift.tokens import END, TYPE_BASE
    from housewire_model.sampling import choose

    m = _tiny_model()
    gen = torch.Generator().manual_seed(0)
    for asked in (None, {"bedroom": 2, "bathroom": 1}):
        with torch.no_grad():
            grammars = [PlanGrammar(asked, 96, 6, 24) for _ in range(3)]
            state = m.init_state(3, "cpu")
            steps, live = [], []
            for _ in range(95):
                logits = m.next_logits(state, cache=cache)
                steps.append(logits)
                allowed = torch.from_numpy(np.stack([g.allowed() for g in grammars]))
                # the draw favours closing an outline where it may (so that the walks cross outlines)
                bonus = torch.zeros_like(logits)
                bonus[:, TYPE_BASE:] = 8.0
                tok = choose((logits + bonus).masked_fill(~allowed, float("-inf")), 1.0, None, gen)
                for g, t in zip(grammars, tok.tolist()):
                    g.push(t)
                f = [state_features(g) for g in grammars]
                live.append(f)
                m.push(state, tok, cache=cache, features=features_tensor(
                    np.stack([x[0] for x in f]), np.array([x[1] for x in f]), np.stack([x[2] for x in f])))
                if all(g.done for g in grammars):
                    break
            seqs = torch.stack(state.tokens, 1)
            replay = sequence_features_tensor(seqs, m.cfg)  # what training reads for these sequences
            for i in range(seqs.shape[1]):
                for b in range(3):
                    assert replay["runs"][b, i].tolist() == live[i][b][0].tolist()
                    assert int(replay["closes"][b, i]) == live[i][b][1]
                    assert torch.equal(replay["occupancy"][b, i], torch.from_numpy(live[i][b][2]))
            forced = m.logits(seqs[:, :-1], {k: v[:, :-1] for k, v in replay.items()})
            torch.testing.assert_close(forced, torch.stack(steps, 1), atol=1e-5, rtol=1e-5)
        # the walks cross outlines: a room begun, so the occupancy changed on the way
        assert ((seqs >= TYPE_BASE) & (seqs < END)).any()


def test_the_features_move_the_logits_and_off_is_the_model_without_them():
    """A model with the occupancy input reads it (other features, other logits); without it the model
    has no such weights and its forward is unchanged by features it does not read."""
    import dataclasses

    from housewire_model.planlift.model import PlanTransformer, sequence_features_tensor
    from housewire_model.planlift.tokens import END

    m = _tiny_model()
    seq = torch.tensor([[10, 10, 60, 60, 257, 20, 20, 40, 30, END]])
    f = sequence_features_tensor(seq, m.cfg)
    with torch.no_grad():
        a = m.logits(seq[:, :-1], {k: v[:, :-1] for k, v in f.items()})
        g = {k: v[:, :-1].clone() for k, v in f.items()}
        g["occupancy"] = torch.zeros_like(g["occupancy"])
        assert not torch.allclose(a, m.logits(seq[:, :-1], g))
    off = PlanTransformer(dataclasses.replace(m.cfg, occupancy=False)).eval()
    assert not any(k.startswith(("runs", "closes", "occupancy")) for k in off.state_dict())
    assert set(m.state_dict()) - set(off.state_dict()) == {"runs.weight", "closes.weight", "occupancy.weight",
                                                           "occupancy.bias"}
    off.load_state_dict({k: v for k, v in m.state_dict().items() if k in off.state_dict()})
    with torch.no_grad():
        mask = torch.ones_like(seq, dtype=torch.bool)
        assert torch.equal(off.logits(seq[:, :-1]), off.logits(seq[:, :-1], None))
        assert off(seq, mask).loss.item() == pytest.approx(off(seq, mask, f).loss.item(), abs=0)

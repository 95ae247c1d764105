"""The transformer's training loss with the fine stage over the groups that have a target equals the loss over
every group of the padded batch (benchmarks/fine_padding.py's baseline, the earlier code), with the same
gradients: with and without the fine stage's context, on rows of different lengths; and the script runs."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest
import torch

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "fine_padding.py"


def _script():
    spec = importlib.util.spec_from_file_location("fine_padding", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.parametrize("context", [0, 3])
def test_live_groups_give_the_loss_and_gradients_of_every_group(context):
    from housewire_model.config import preset
    from housewire_model.transformer import build_transformer

    cfg = preset("tiny")
    cfg.transformer.fine_context = context
    torch.manual_seed(0)
    model = build_transformer(cfg.transformer, 64)
    lengths = [7, 1, 12, 4]  # the longest row has no padding, the others up to 11 padded segments
    S = max(lengths)
    g = torch.Generator().manual_seed(1)
    tokens = torch.randint(0, 64, (len(lengths), S, 4), generator=g)  # the padding holds junk too: never read
    mask = torch.arange(S)[None] < torch.tensor(lengths)[:, None]
    baseline = _script().all_groups_loss
    grads, losses = [], []
    for f in (lambda: model(tokens, mask), lambda: baseline(model, tokens, mask)):
        model.zero_grad(set_to_none=True)
        out = f()
        out.loss.backward()
        losses.append((out.loss.item(), out.accuracy))
        grads.append({n: p.grad.clone() for n, p in model.named_parameters() if p.grad is not None})
    assert losses[0][0] == pytest.approx(losses[1][0], rel=1e-6) and losses[0][1] == losses[1][1]
    assert grads[0].keys() == grads[1].keys() and len(grads[0]) > 10
    for n in grads[0]:
        assert torch.allclose(grads[0][n], grads[1][n], rtol=1e-4, atol=1e-7), n


def test_the_script_prints_both_ways_and_their_ratio(capsys):
    threads = torch.get_num_threads()
    try:
        assert _script().main(["--config", "tiny", "--lengths", "5,9,3", "--steps", "1"]) == 0
    finally:
        torch.set_num_threads(threads)
    out = capsys.readouterr().out
    assert "live groups" in out and "every group" in out and "ratio:" in out
    assert "batch of 3, 9 segments padded (63 % real)" in out

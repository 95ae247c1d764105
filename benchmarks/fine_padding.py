"""A coarse-to-fine training step with the fine stage over the groups that have a target (what
``CoarseToFineTransformer.forward`` does) against the same step over every group of the padded batch
(what it did before: a row's padding after its end token went through the fine stage too).

    .venv/bin/python benchmarks/fine_padding.py [--config tiny|small|paper] [--lengths 60,120,180,240,...]
        [--steps 10] [--seed 0]

Random weights and tokens (seeded), one batch of houses of the given segment counts (default: eight counts
spread as a dataset's are, 60 to 240); each way runs forward and backward ``--steps`` times, interleaved, on one
thread. The two losses must agree (they differ only in the order of a float sum); it prints the CPU seconds a
step of each and their ratio. Target: at least 1.15x on the tiny and small presets.
"""

from __future__ import annotations

import argparse
import time

__all__ = ["all_groups_loss", "main"]


def all_groups_loss(model, tokens, mask):
    """The loss of ``model(tokens, mask)`` (an unconditional coarse-to-fine transformer without geometry
    input) computed over every group of the padded batch, as before the fine stage skipped the padding."""
    import torch

    from housewire_model.transformer import TOKENS_PER_SEGMENT, _loss, _targets

    B, S, _ = tokens.shape
    d = model.cfg.dim
    tok = tokens.masked_fill(~mask[..., None], 0)
    plain = model.embed.segments(tok)
    emb = model.placed(plain, None)
    prev = torch.cat([model.start.expand(B, 1, d), model.coarse_stage(emb)], dim=1)
    emb_pad = torch.cat([plain, emb.new_zeros(B, 1, TOKENS_PER_SEGMENT, d)], dim=1)
    groups = torch.cat([prev[:, :, None], emb_pad[:, :, : TOKENS_PER_SEGMENT - 1]], dim=2)
    context = None
    if model.window:
        W = model.window
        hist = torch.cat([emb.new_zeros(B, W, TOKENS_PER_SEGMENT, d), emb], dim=1)
        idx = torch.arange(S + 1)[:, None] + torch.arange(W)
        context = hist[:, idx].reshape(B * (S + 1), W * TOKENS_PER_SEGMENT, d)
    logits = model.fine_stage(groups.reshape(B * (S + 1), TOKENS_PER_SEGMENT, d), context)
    return _loss(logits.reshape(B, -1, model.vocab), _targets(tokens, mask, model.end).reshape(B, -1))


def main(argv=None) -> int:
    import torch

    from housewire_model.config import preset
    from housewire_model.transformer import build_transformer

    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--config", default="small")
    p.add_argument("--lengths", default="60,90,120,140,160,180,210,240")
    p.add_argument("--steps", type=int, default=10)
    p.add_argument("--seed", type=int, default=0)
    a = p.parse_args(argv)
    torch.set_num_threads(1)
    cfg = preset(a.config)
    lengths = [int(x) for x in a.lengths.split(",")]
    torch.manual_seed(a.seed)
    model = build_transformer(cfg.transformer, cfg.autoencoder.codebook_size)
    B, S = len(lengths), max(lengths)
    g = torch.Generator().manual_seed(a.seed)
    tokens = torch.randint(0, cfg.autoencoder.codebook_size, (B, S, 4), generator=g)
    mask = torch.arange(S)[None] < torch.tensor(lengths)[:, None]
    ways = {"live groups": lambda: model(tokens, mask), "every group": lambda: all_groups_loss(model, tokens, mask)}
    with torch.no_grad():
        losses = {k: f().loss.item() for k, f in ways.items()}
    assert abs(losses["live groups"] - losses["every group"]) <= 1e-5 * abs(losses["every group"]), losses
    spent = dict.fromkeys(ways, 0.0)
    for _ in range(a.steps):
        for k, f in ways.items():
            model.zero_grad(set_to_none=True)
            t = time.process_time()
            f().loss.backward()
            spent[k] += time.process_time() - t
    real = sum(lengths) / (B * S)
    print(f"{a.config}: batch of {B}, {S} segments padded ({100 * real:.0f} % real), loss {losses['live groups']:.6f} "
          f"both ways")
    for k, v in spent.items():
        print(f"  {k:>12}: {v / a.steps:.3f} s of CPU a step (forward and backward)")
    print(f"  ratio: {spent['every group'] / spent['live groups']:.2f}x (target >= 1.15x)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

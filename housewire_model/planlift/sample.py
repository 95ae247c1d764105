"""Drawing plan sequences from a plan transformer, masked by the grammar
(:class:`~.grammar.PlanGrammar`), batched, with or without the key/value
cache. Tokens are drawn with :func:`housewire_model.sampling.choose` (top-k,
nucleus, temperature, the Gumbel-max trick on a seeded ``torch.Generator``),
so the same weights, seed and batch give the same plans."""

from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np
import torch

from ..sampling import choose
from .grammar import PlanGrammar
from .model import features_tensor
from .occupancy import sequence_features, state_features
from .tokens import END, TYPE_BASE

__all__ = ["sample_plan_tokens"]


def _features(model, grammars: list[PlanGrammar], device):
    """The batch's state after its last token (:mod:`.occupancy`), for a model that reads it; else None."""
    if not model.cfg.occupancy:
        return None
    runs, closes, occ = zip(*(state_features(g) for g in grammars))
    return features_tensor(np.stack(runs), np.asarray(closes), np.stack(occ), device=device)


def _draw(model, grammars: list[PlanGrammar], prefix: list[int], generator, temperature, top_k, top_p, cache,
          device, limit: int) -> None:
    """Drive ``grammars`` (each already fed ``prefix``) to their end, drawing from ``model``."""
    state = model.init_state(len(grammars), device)
    c = model.cfg
    # the kept tokens' features, for a model that reads them (replayed as training replays a plan)
    feats = sequence_features(np.asarray(prefix), c.max_tokens, c.max_rooms, c.max_corners) if c.occupancy else None
    for i, t in enumerate(prefix):  # the kept tokens, through the model (the cache protocol: logits, then push)
        model.next_logits(state, cache=cache)
        f = None if feats is None else features_tensor(*(np.repeat(v[i][None], len(grammars), 0) for v in feats),
                                                       device=device)
        model.push(state, torch.full((len(grammars),), t, dtype=torch.long, device=device), cache=cache,
                   features=f)
    for _ in range(len(prefix), limit):
        logits = model.next_logits(state, cache=cache).float()
        allowed = torch.from_numpy(np.stack([g.allowed() for g in grammars])).to(logits.device)
        tok = choose(logits.masked_fill(~allowed, float("-inf")), temperature, top_k, generator, top_p)
        for g, t in zip(grammars, tok.tolist()):
            g.push(t)
        if all(g.done for g in grammars):
            break
        model.push(state, tok, cache=cache, features=_features(model, grammars, device))


@torch.inference_mode()
def sample_plan_tokens(model, batch: int, generator: torch.Generator, temperature: float = 1.0,
                       top_k: int | None = None, top_p: float | None = None,
                       asked: Sequence[Mapping[str, int] | None] | None = None, cache: bool = True,
                       device="cpu", max_tokens: int | None = None, redraws: int = 0,
                       used: list | None = None, footprints: Sequence[str | None] | None = None) -> list[np.ndarray]:
    """Sample ``batch`` plan sequences.

    Parameters
    ----------
    model : PlanTransformer
    generator : torch.Generator
    temperature, top_k, top_p : sampling controls (0: the argmax; None: no filter)
    asked : list of mappings, optional
        Per sequence, the rooms asked per class (:class:`~.grammar.PlanGrammar`).
    footprints : list of str or None, optional
        Per sequence, the exterior's asked footprint bucket (:class:`~.grammar.PlanGrammar`).
    cache : bool
        Use the key/value cache; False recomputes the whole prefix every step.
    max_tokens : int, optional
        End every sequence by this many tokens (default: the model's ``max_tokens``).
    redraws : int
        A sequence the grammar cut short is drawn again from the start of the
        outline it got stuck in (its earlier outlines and the room's type
        kept), one sequence at a time after the batch, up to this many times
        (0: never; the model's own rate).
    used : list, optional
        Filled with the redraws each sequence took.

    Returns
    -------
    list of (T_i,) int64
        Each sequence up to and including its end token; without it where
        the grammar allowed no end (:attr:`~.grammar.PlanGrammar.cut`: the
        last outline open, or the room program not met), so that no plan
        cut short is taken for a whole one.
    """
    model.eval()
    c = model.cfg
    asked = [None] * batch if asked is None else list(asked)
    footprints = [None] * batch if footprints is None else list(footprints)
    limit = c.max_tokens if max_tokens is None else min(int(max_tokens), c.max_tokens)
    grammars = [PlanGrammar(a, limit, c.max_rooms, c.max_corners, footprint=f) for a, f in zip(asked, footprints)]
    _draw(model, grammars, [], generator, temperature, top_k, top_p, cache, device, limit)
    counts = [0] * batch
    for b in range(batch):
        while grammars[b].cut and counts[b] < redraws:
            counts[b] += 1
            t = grammars[b].tokens
            marks = [i for i, v in enumerate(t) if TYPE_BASE <= v < END]
            keep = t[: marks[-1] + 1] if marks else []
            g = PlanGrammar(asked[b], limit, c.max_rooms, c.max_corners, footprint=footprints[b])
            for v in keep:
                g.push(v)
            _draw(model, [g], keep, generator, temperature, top_k, top_p, cache, device, limit)
            grammars[b] = g
    if used is not None:
        used[:] = counts
    out = []
    for g in grammars:
        t = np.asarray(g.tokens, np.int64)
        end = np.flatnonzero(t == END)
        # a sequence the grammar cut short (stuck, or at the length limit) is returned without its end token
        out.append(t[: end[0] + (0 if g.cut else 1)] if len(end) else t)
    return out

"""Autoregressive sampling of token sequences, batched, with or without a
key/value cache.

Each step masks the end token except at segment boundaries, keeps the top-k
logits, divides by the temperature and draws with the Gumbel-max trick from a
seeded ``torch.Generator``; so the same weights and seed give the same tokens
with and without the cache. Temperature 0 is the argmax.

A model with room-type tokens may start a segment with a marker (never
inside one); the marker's segment is then four copies of it. A conditional
model samples with classifier-free guidance: the next token's logits are
``u + s (c - u)`` for the logits ``c`` given the condition and ``u`` given
none, ``s`` the guidance (1: ``c`` alone, 0: ``u`` alone, each from one
pass; otherwise both, in two states). With ``cap_rooms`` the sampler never
starts a room of a class that already has as many rooms as the condition
asks for: a marker that would exceed an asked count is masked, as the end
token is inside a segment (fewer rooms than asked are still possible).
A model with ``geometry_input`` reads each complete segment's coordinates
from ``geometry`` (:class:`~housewire_model.geometry.DecodedGeometry`: the
decoded ones), in both states of guidance the same.
"""

from __future__ import annotations

import numpy as np
import torch

from .conditioning import count_markers
from .transformer import TOKENS_PER_SEGMENT

__all__ = ["default_top_k", "choose", "sample_tokens"]


def default_top_k(vocab: int) -> int:
    """The paper's filter: keep 10 % of the vocabulary."""
    return max(1, int(0.1 * vocab))


def choose(logits: torch.Tensor, temperature: float, top_k: int | None, generator: torch.Generator,
           top_p: float | None = None) -> torch.Tensor:
    """One token per row of logits (B, V).

    ``top_k`` keeps the k likeliest tokens; ``top_p`` (nucleus, as PolyGen
    samples) then keeps the likeliest tokens whose probability at this
    temperature, summed before each, stays within ``p`` (the likeliest token
    always stays). The uniform noise is always drawn (B, V), so every step
    consumes the same random numbers whatever the settings.
    """
    u = torch.rand(logits.shape, generator=generator, device=logits.device, dtype=torch.float64)
    logits = logits.double()
    if top_k is not None and top_k < logits.shape[-1]:
        kth = torch.topk(logits, top_k, dim=-1).values[:, -1:]
        logits = logits.masked_fill(logits < kth, float("-inf"))
    if temperature <= 0:
        return logits.argmax(-1)
    if top_p is not None and top_p < 1.0:
        probs, order = torch.sort(torch.softmax(logits / temperature, dim=-1), dim=-1, descending=True)
        drop_sorted = (torch.cumsum(probs, dim=-1) - probs) > top_p
        drop = torch.zeros_like(drop_sorted).scatter(-1, order, drop_sorted)
        logits = logits.masked_fill(drop, float("-inf"))
    exp1 = (-torch.log(u.clamp(min=1e-300))).clamp(min=1e-300)  # Exp(1) draws
    gumbel = -torch.log(exp1)
    return (logits / temperature + gumbel).argmax(-1)


@torch.inference_mode()
def sample_tokens(
    model,
    batch: int,
    generator: torch.Generator,
    temperature: float = 1.0,
    top_k: int | None = None,
    max_segments: int | None = None,
    min_segments: int = 0,
    prefix: np.ndarray | None = None,
    cache: bool = True,
    device="cpu",
    condition: torch.Tensor | None = None,
    guidance: float = 1.0,
    cap_rooms: tuple[torch.Tensor, torch.Tensor] | None = None,
    geometry=None,
    inside=None,
) -> list[np.ndarray]:
    """Sample ``batch`` token sequences.

    Parameters
    ----------
    model : CoarseToFineTransformer or FlatTransformer
    generator : torch.Generator
    temperature, top_k : sampling controls (``top_k`` None keeps all tokens)
    max_segments : int, optional
        Stop a sequence here (default: the model's ``max_segments``).
    min_segments : int
        Forbid the end token before this many segments (for timing fixed lengths).
    prefix : (P, 4) int, optional
        Segments every sequence starts with (completion).
    cache : bool
        Use the key/value cache; False recomputes the whole prefix every step.
    condition : (batch, A) int64, optional
        A conditional model's condition per sequence (None: every slot free).
    guidance : float
        Classifier-free guidance scale (1: conditional, 0: unconditional).
    cap_rooms : (asked (batch, R) int64, classes (markers, R) bool), optional
        Per sequence the rooms asked per room slot (-1 free), and which slots
        each marker counts for (:func:`~housewire_model.conditioning.asked_rooms`,
        :func:`~housewire_model.conditioning.marker_classes`): markers that
        would exceed an asked count are never drawn.
    geometry : reader or list of readers, optional
        For a model that reads coordinates (required there): each reads a
        complete segment's coordinates (``start(batch)``, then
        ``read(segment (B, 4), live (B,)) -> (B, K)``), joined in order:
        :class:`~housewire_model.geometry.DecodedGeometry` for
        ``geometry_input`` (12), then
        :class:`~housewire_model.footprint.DecodedFootprint` for
        ``footprint_input`` (6).
    inside : InsideExterior, optional
        The constrained sampler's rule (:mod:`~housewire_model.inside`; batch
        1, not with ``geometry``): each complete segment is handed to it, and
        the sequence is taken back to the segment it names and drawn again
        from there (the model's states kept from each segment on, back to the
        rule's horizon). A prefix is given: never taken back.

    Returns
    -------
    list of (S_i, 4) int64 arrays, the segments before each end token.
    """
    model.eval()
    end = model.end
    max_segments = model.cfg.max_segments if max_segments is None else min(max_segments, model.cfg.max_segments)
    if condition is not None and not getattr(model, "conditional", False):
        raise ValueError("a condition was given to a transformer that is not conditional")
    if getattr(model, "conditional", False):
        free = torch.zeros(batch, len(model.condition_sizes), dtype=torch.long, device=device)
        cond = free if condition is None else torch.as_tensor(condition, dtype=torch.long, device=device)
        if guidance == 0:
            states = [model.init_state(batch, device, free)]
        elif guidance == 1:
            states = [model.init_state(batch, device, cond)]
        else:
            states = [model.init_state(batch, device, cond), model.init_state(batch, device, free)]
    else:
        states = [model.init_state(batch, device)]
    state = states[0]

    def logits_of():
        out = [model.next_logits(st, cache=cache).float() for st in states]
        return out[0] if len(out) == 1 else out[1] + guidance * (out[0] - out[1])

    reads = bool(getattr(model, "reads_coords", False))
    readers = [] if geometry is None else list(geometry) if isinstance(geometry, (list, tuple)) else [geometry]
    if reads:
        if not readers:
            raise ValueError("this transformer reads its vertices' coordinates: sample it with a geometry reader "
                             "(housewire_model.geometry.DecodedGeometry, housewire_model.footprint.DecodedFootprint)")
        for r in readers:
            r.start(batch)

    def push(tok, live=None):
        if not reads:
            for st in states:
                model.push(st, tok, cache=cache)
            return
        coords = None
        if len(state.tokens) % TOKENS_PER_SEGMENT == TOKENS_PER_SEGMENT - 1:
            segment = torch.stack([*state.tokens[-(TOKENS_PER_SEGMENT - 1):], tok], 1)
            coords = torch.cat([r.read(segment, live) for r in readers], dim=1)
        for st in states:
            model.push(st, tok, cache=cache, coords=coords)

    if inside is not None:
        if batch != 1 or reads:
            raise ValueError("the inside rule takes one sequence at a time (batch 1), of a model that reads no "
                             "coordinates (geometry_input, footprint_input)")
        inside.start()
    saved: dict[int, list] = {}  # with the rule: segment -> the states before it

    def segment_done(seg):
        """With the rule, after a segment's last token: the segment to draw again from, or None."""
        if inside is None:
            return None
        return inside.segment(seg, torch.stack(state.tokens[-TOKENS_PER_SEGMENT:], 1)[0].cpu().numpy())

    markers = getattr(model, "markers", 0)
    base = end + 1
    n_pre = 0
    if prefix is not None and len(prefix):
        pre = torch.as_tensor(np.asarray(prefix, np.int64), device=device).reshape(-1)
        n_pre = len(pre)
        for i, t in enumerate(pre):
            if cache:  # a cached model may do its work for a position in next_logits: keep the protocol
                for st in states:
                    model.next_logits(st, cache=True)
            push(t.expand(batch).clone())
            if (i + 1) % TOKENS_PER_SEGMENT == 0:
                segment_done(i // TOKENS_PER_SEGMENT)
        if inside is not None:
            inside.give()
    if cap_rooms is not None:
        if not markers:
            raise ValueError("cap_rooms needs a model with room-type tokens")
        asked = torch.as_tensor(cap_rooms[0], dtype=torch.long, device=device)
        classes = torch.as_tensor(cap_rooms[1], dtype=torch.long, device=device)  # (markers, R)
    done = torch.zeros(batch, dtype=torch.bool, device=device)
    length = torch.full((batch,), max_segments, dtype=torch.long, device=device)
    first = state.tokens[-(n_pre % TOKENS_PER_SEGMENT)] if n_pre % TOKENS_PER_SEGMENT else None
    pos = n_pre
    while pos < max_segments * TOKENS_PER_SEGMENT + 1:
        seg, j = divmod(pos, TOKENS_PER_SEGMENT)
        back = None
        if inside is not None and j == 0:
            horizon = inside.horizon()
            saved = {k: v for k, v in saved.items() if k >= horizon}
            saved[seg] = [st.copy() for st in states]
        logits = logits_of()
        if j == 0 and seg == max_segments:
            tok = torch.full((batch,), end, dtype=torch.long, device=device)
        else:
            if seg < min_segments or j != 0:
                logits[:, end] = float("-inf")
            if markers and (j != 0 or seg + 1 == max_segments):  # a marker starts a segment, never the last one
                logits[:, base:] = float("-inf")
            elif cap_rooms is not None:  # j == 0: no marker of a class already at its asked count
                # the rooms begun so far, a prefix's included, counted as the model counts them (ended
                # sequences push 0, which counts nothing)
                counted = (count_markers(torch.stack(state.tokens[::TOKENS_PER_SEGMENT], 1), classes, base)[:, -1]
                           if seg else torch.zeros_like(asked))
                full = (asked >= 0) & (counted >= asked)  # (B, R)
                excess = (full.long() @ classes.T) > 0  # (B, markers)
                logits[:, base:base + markers] = logits[:, base:base + markers].masked_fill(excess, float("-inf"))
            tok = choose(logits, temperature, top_k, generator)
            if markers and j != 0:  # a marker's segment is four copies of it
                tok = torch.where(first >= base, first, tok)
        if j == 0:
            first = tok
            back = inside.finish(seg) if inside is not None and bool(tok[0] == end) else None
            if back is None:
                ended = (tok == end) & ~done
                length[ended] = seg
                done |= ended
        if back is None and bool(done.all()):
            break
        if back is None:
            push(tok.masked_fill(done | (tok == end), 0), ~done)
            if j == TOKENS_PER_SEGMENT - 1:
                back = segment_done(seg)
        if back is not None:  # draw again from segment `back`, in the states saved before it
            states[:] = [st.copy() for st in saved[back]]
            state = states[0]
            pos = back * TOKENS_PER_SEGMENT
            continue
        pos += 1
    seqs = torch.stack(state.tokens, 1).reshape(batch, -1, TOKENS_PER_SEGMENT) if state.tokens else None
    out = []
    for b in range(batch):
        n = int(length[b])
        out.append(seqs[b, :n].cpu().numpy().astype(np.int64) if seqs is not None and n else np.zeros((0, 4), np.int64))
    return out


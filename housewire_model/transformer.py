"""The coarse-to-fine transformer over autoencoder tokens (x-transformers).

A house of S segments is ``4 S`` tokens, ``[v0 level 0, v0 level 1, v1 level
0, v1 level 1]`` per segment, then one end token. Each token is embedded as
token + quantizer level + endpoint (0/1); the coarse stage adds the segment's
absolute position.

* **Coarse**: each segment's 4 embeddings are concatenated and projected to
  one token per segment, then gate-loop layers and a causal decoder with
  memory key/values give ``c_s`` for each segment prefix ``0..s``.
* **Fine**: group ``s`` reads ``[c_{s-1}, t0, t1, t2]`` of segment ``s``
  (a learned start vector for ``s = 0``) and predicts ``t0 .. t3``; group
  ``S`` predicts the end token at its first position. The end token is only
  allowed at a group's first position.

``coarse_to_fine = False`` (the ablation) is one flat causal decoder over the
token sequence, with the same embeddings.

Options of the coarse-to-fine model (docs/model.md, "Conditional generation"):

* ``room_tokens``: the vocabulary gains 14 room-type markers after the end
  token (:mod:`~housewire_model.roomtokens`);
* ``conditional``: a condition, one integer per attribute slot (0: free),
  becomes learned prefix embeddings in front of the coarse sequence; the
  coarse output at the last prefix position takes the place of the start
  vector, so the fine stage of segment 0 reads the condition too. With every
  slot free the model is unconditional: classifier-free guidance mixes the
  two (:func:`~housewire_model.sampling.sample_tokens`).
* ``remaining_counts`` (conditional, with room tokens): each segment's
  coarse input, and the first input of each segment's fine stage (which
  decides whether a room starts there, and of what type), also carry, per
  room slot of the condition, how many rooms of that class are still to come
  (the asked count less the markers of that class so far; "free" where the
  slot is free, "over" below zero), as sums of learned embeddings (one
  table each) that start at zero. Counting through
  the whole sequence is then no longer the model's job: at each segment it
  reads what is left of the program.
* ``geometry_input``: the tokens of each complete segment also read
  coordinates (:mod:`~housewire_model.geometry`): those of segment
  ``s - geometry_lag`` and those of their own vertices known by then, as
  Fourier features, projected and added to the token embeddings the coarse
  stage and the fine stage's context read (the tokens of the segment being
  written read none).
  ``forward`` takes them as ``coords`` (the house's own, in training) and
  :meth:`push` as each segment completes (decoded, when sampling). The
  projection starts at zero; off, the model is the paper's.
* ``footprint_input``: the tokens of each code segment after the exterior
  also read the exterior's decoded bounding box
  (:mod:`~housewire_model.footprint`), the same way (its own projection,
  zero at first), after the geometry input's coordinates in ``coords``.
* ``vertex_head`` (a weight, 0: none): an auxiliary linear head reads the
  coarse output that predicts each segment and predicts that segment's
  six endpoint bins (``geometry_bins`` classes each); in training its
  cross-entropy, times the weight, is added to the loss (``forward``'s
  ``vertex_bins``). Sampling does not read it: it only asks the coarse
  stage to know where the segment it announces lies.

Both expose the step API the sampler drives (:meth:`init_state`,
:meth:`next_logits`, :meth:`push`), with and without a key/value cache.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import torch
import torch.nn.functional as F
from torch import nn

from .config import TransformerConfig
from .conditioning import count_markers, marker_classes

__all__ = ["TOKENS_PER_SEGMENT", "SequenceLoss", "CoarseToFineTransformer", "FlatTransformer", "build_transformer"]

TOKENS_PER_SEGMENT = 4
IGNORE = -100


@dataclass
class SequenceLoss:
    loss: torch.Tensor
    accuracy: float  # next-token accuracy over real targets
    vertex_loss: float | None = None  # the vertex head's cross-entropy (unweighted), where it was asked for


@dataclass
class StepState:
    """The sampler's per-batch state."""

    tokens: list[torch.Tensor] = field(default_factory=list)  # each (B,)
    cache: object = None  # x-transformers LayerIntermediates
    gate_caches: list = field(default_factory=list)
    coarse_x: torch.Tensor | None = None  # (B, s, dim) gate-loop outputs so far
    prev: torch.Tensor | None = None  # (B, dim) coarse output of the last complete segment
    group: list[torch.Tensor] = field(default_factory=list)  # embeddings (B, dim) of the current group
    window: list[torch.Tensor] = field(default_factory=list)  # embeddings (B, 4, dim) of the last complete segments
    prefix: torch.Tensor | None = None  # (B, P, dim) the condition's embeddings (conditional models)
    condition: torch.Tensor | None = None  # (B, A) the condition's values (remaining_counts models)
    coords: list[torch.Tensor] = field(default_factory=list)  # each (B, coord_width): a complete segment's coordinates
    features: list[dict] = field(default_factory=list)  # each the state after a token (PlanLift's occupancy)

    def copy(self) -> "StepState":
        """A state to come back to: its lists copied, their tensors and the cache shared (a step replaces
        them with new ones, never changes one in place; tested by drawing again from a copy)."""
        return replace(self, tokens=list(self.tokens), gate_caches=list(self.gate_caches), group=list(self.group),
                       window=list(self.window), coords=list(self.coords), features=list(self.features))


def _gateloops(n: int, dim: int) -> nn.ModuleList:
    from gateloop_transformer import SimpleGateLoopLayer

    return nn.ModuleList(SimpleGateLoopLayer(dim) for _ in range(n))


def _decoder(cfg: TransformerConfig, depth: int, mem_kv: int, cross_attend: bool = False):
    from x_transformers import Decoder

    return Decoder(dim=cfg.dim, depth=depth, heads=cfg.heads, attn_dim_head=cfg.dim_head,
                   attn_num_mem_kv=mem_kv, ff_glu=True, rotary_pos_emb=cfg.rotary, cross_attend=cross_attend)


class _Embeddings(nn.Module):
    def __init__(self, cfg: TransformerConfig, vocab: int):
        super().__init__()
        d = cfg.dim
        self.token = nn.Embedding(vocab, d)
        self.level = nn.Embedding(2, d)
        self.vertex = nn.Embedding(2, d)
        self.position = nn.Embedding(cfg.max_segments + 1, d)
        self.register_buffer("_j", torch.arange(TOKENS_PER_SEGMENT), persistent=False)

    def tokens(self, tokens: torch.Tensor, j: torch.Tensor | int) -> torch.Tensor:
        """Embedding of tokens at within-segment positions j: (...,) -> (..., dim)."""
        j = torch.as_tensor(j, device=tokens.device)
        return self.token(tokens) + self.level(j % 2) + self.vertex(j // 2)

    def segments(self, tokens: torch.Tensor) -> torch.Tensor:
        """(B, S, 4) tokens -> (B, S, 4, dim)."""
        return self.tokens(tokens, self._j)


def _check_length(S: int, cfg: TransformerConfig) -> None:
    if S > cfg.max_segments:
        raise ValueError(f"{S} segments: the transformer holds at most {cfg.max_segments} (transformer.max_segments)")


class CoarseToFineTransformer(nn.Module):
    """Parameters
    ----------
    cfg : TransformerConfig
    codebook_size : int
        Tokens ``0 .. codebook_size - 1`` are codes; ``codebook_size`` is the end token;
        with ``cfg.room_tokens`` the room-type markers follow it.
    condition_sizes : tuple of int
        With ``cfg.conditional``: per attribute slot, how many values it takes
        besides 0 (free).
    room_codes : tuple of tuple of int
        With ``cfg.remaining_counts``: per room slot (the first slots of the
        condition), the RPLAN room codes it counts
        (:meth:`~housewire_model.conditioning.ConditionVocab.room_codes`).
    """

    def __init__(self, cfg: TransformerConfig, codebook_size: int, condition_sizes: tuple[int, ...] = (),
                 room_codes: tuple[tuple[int, ...], ...] = ()):
        super().__init__()
        from .roomtokens import N_MARKERS

        self.cfg = cfg
        self.end = codebook_size
        self.marker_base = codebook_size + 1
        self.markers = N_MARKERS if cfg.room_tokens else 0
        self.vocab = codebook_size + 1 + self.markers
        self.conditional = bool(cfg.conditional)
        self.condition_sizes = tuple(int(n) for n in condition_sizes)
        if self.conditional:
            if not self.condition_sizes:
                raise ValueError("a conditional transformer needs its condition's slot sizes")
            offsets = torch.tensor([0, *[n + 1 for n in self.condition_sizes[:-1]]]).cumsum(0)
            self.register_buffer("_cond_offsets", offsets, persistent=False)
            self.condition = nn.Embedding(sum(n + 1 for n in self.condition_sizes), cfg.dim)
        d = cfg.dim
        self.embed = _Embeddings(cfg, self.vocab)
        self.to_coarse = nn.Linear(TOKENS_PER_SEGMENT * d, d)
        self.coarse_gateloops = _gateloops(cfg.coarse_gateloop, d)
        self.coarse = _decoder(cfg, cfg.coarse_depth, cfg.num_mem_kv)
        self.start = nn.Parameter(torch.randn(d) * 0.02)
        self.fine_gateloops = _gateloops(cfg.fine_gateloop, d)
        self.window = cfg.fine_context
        self.fine = _decoder(cfg, cfg.fine_depth, 0, cross_attend=self.window > 0)
        self.to_logits = nn.Linear(d, self.vocab)
        if self.window:  # which previous segment and token a context entry holds
            self.fine_position = nn.Parameter(torch.zeros(TOKENS_PER_SEGMENT * self.window, d))
        # last, so that the other weights draw the same numbers as without it
        self.counts_left = bool(cfg.remaining_counts)
        if self.counts_left:
            if not (self.conditional and self.markers):
                raise ValueError("transformer.remaining_counts needs a conditional model with room_tokens")
            if not room_codes or len(room_codes) > len(self.condition_sizes) - 2:  # the room slots
                raise ValueError("transformer.remaining_counts needs each room slot's RPLAN codes")
            table = torch.from_numpy(marker_classes(room_codes, self.markers)).long()
            self.register_buffer("_marker_class", table, persistent=False)  # (markers, R): a marker's classes
            self._max_count = self.condition_sizes[0] - 1
            values = self._max_count + 3  # free, over, 0 .. max_count left
            self.register_buffer("_left_offsets", torch.arange(len(room_codes)) * values, persistent=False)
            self.left = nn.Embedding(len(room_codes) * values, d)  # into the coarse input of each segment
            self.left_fine = nn.Embedding(len(room_codes) * values, d)  # into the fine stage's first input
            nn.init.zeros_(self.left.weight)  # both start as the model without them
            nn.init.zeros_(self.left_fine.weight)
        self.geometry = bool(cfg.geometry_input)
        if self.geometry:  # last again: the weights above draw what they drew without it
            from .geometry import GeometryEmbedding

            self.geo = GeometryEmbedding(d, cfg.geometry_bins, cfg.geometry_frequencies)  # "now"
            self.geo_delayed = GeometryEmbedding(d, cfg.geometry_bins, cfg.geometry_frequencies)
        self.vertex_weight = float(cfg.vertex_head)
        if self.vertex_weight < 0:
            raise ValueError(f"transformer.vertex_head is {cfg.vertex_head}: a weight, 0 (none) or more")
        if self.vertex_weight:  # last again
            self.vertex_head = nn.Linear(d, 6 * cfg.geometry_bins)
        self.footprint = bool(cfg.footprint_input)
        if self.footprint:  # last again
            from .geometry import GeometryEmbedding

            self.foot = GeometryEmbedding(d, cfg.geometry_bins, cfg.geometry_frequencies)

    @property
    def reads_coords(self) -> bool:
        """Whether complete segments read coordinates (``geometry_input`` or ``footprint_input``)."""
        return self.geometry or self.footprint

    @property
    def coord_width(self) -> int:
        """Columns of a segment's coordinates: 12 for the geometry input, then 6 for the exterior's box."""
        return 12 * self.geometry + 6 * self.footprint

    def placed(self, emb: torch.Tensor, coords: torch.Tensor | None) -> torch.Tensor:
        """Token embeddings (..., 4, dim) of complete segments with their coordinates (..., ``coord_width``)
        added, each set by its own projection: *now* and *delayed*
        (:func:`~housewire_model.geometry.sequence_coords`, ``geometry_input``), then the exterior's box
        (:func:`~housewire_model.footprint.footprint_coords`, ``footprint_input``); unchanged without them."""
        if not self.reads_coords:
            return emb
        if coords is None or coords.shape[-1] != self.coord_width:
            raise ValueError(f"this transformer reads {self.coord_width} coordinates a segment "
                             "(transformer.geometry_input, footprint_input): give coords")
        if self.geometry:
            emb = emb + self.geo(coords[..., :6]) + self.geo_delayed(coords[..., 6:12])
        if self.footprint:
            emb = emb + self.foot(coords[..., -6:])
        return emb

    # ------------------------------------------------------------------ stages

    def _coarse_inputs(self, emb: torch.Tensor, offset: int = 0) -> torch.Tensor:
        """(B, S, 4, dim) -> (B, S, dim), positions from ``offset``."""
        S = emb.shape[1]
        pos = torch.arange(offset, offset + S, device=emb.device)
        return self.to_coarse(emb.flatten(-2)) + self.embed.position(pos)

    def rooms_left(self, first: torch.Tensor, condition: torch.Tensor) -> torch.Tensor:
        """Per segment and room slot, what is left of the asked program (``remaining_counts``).

        Parameters
        ----------
        first : (B, S) int64
            Each segment's first token (a marker starts a room).
        condition : (B, A) int64
            The condition's values (0 free; a room slot's ``c + 1`` asks for
            ``c`` rooms).

        Returns
        -------
        (B, S, R) int64
            After segment ``s`` (its marker counted), per room slot: 0 free,
            1 over (more rooms of the class than asked), ``2 + left`` for
            ``left`` rooms still to come (at most ``max_count``).
        """
        counts = count_markers(first, self._marker_class, self.marker_base)  # (B, S, R)
        R = self._marker_class.shape[1]
        asked = condition[:, None, :R]  # (B, 1, R)
        left = (asked - 1 - counts).clamp(-1, self._max_count) + 2
        return torch.where(asked > 0, left, torch.zeros_like(left))

    def _left_embedding(self, first: torch.Tensor, condition: torch.Tensor) -> torch.Tensor:
        """:meth:`rooms_left` embedded and summed over the room slots: (B, S, dim)."""
        return self.left(self.rooms_left(first, condition) + self._left_offsets).sum(-2)

    def _left_before(self, first: torch.Tensor, condition: torch.Tensor) -> torch.Tensor:
        """What is left before each of segments ``0 .. S`` (the fine stage's view), embedded: (B, S + 1, dim)."""
        first = torch.cat([first.new_zeros(first.shape[0], 1), first], dim=1)  # a code first: nothing counted
        return self.left_fine(self.rooms_left(first, condition) + self._left_offsets).sum(-2)

    def condition_prefix(self, condition: torch.Tensor) -> torch.Tensor:
        """Condition values (B, A) int64 (0 free) to prefix embeddings (B, A, dim)."""
        if condition.shape[-1] != len(self.condition_sizes):
            raise ValueError(f"a condition of {condition.shape[-1]} slots; the model takes {len(self.condition_sizes)}")
        return self.condition(condition + self._cond_offsets)

    def coarse_stage(self, emb: torch.Tensor, prefix: torch.Tensor | None = None,
                     extra: torch.Tensor | None = None) -> torch.Tensor:
        """Coarse outputs (B, P + S, dim) of a prefix (B, P, dim) and segments (B, S, 4, dim), no cache;
        ``extra`` (B, S, dim) is added to the segments' inputs."""
        x = self._coarse_inputs(emb)
        if extra is not None:
            x = x + extra
        if prefix is not None:
            x = torch.cat([prefix, x], dim=1)
        for gl in self.coarse_gateloops:
            x = gl(x) + x
        return self.coarse(x)

    def fine_stage(self, x: torch.Tensor, context: torch.Tensor | None = None) -> torch.Tensor:
        """Groups (G, n <= 4, dim) to logits (G, n, vocab), the end token only at position 0.

        ``context`` (G, 4 * fine_context, dim): the token embeddings of each
        group's previous segments, which the fine decoder cross-attends to
        (``fine_context > 0``).
        """
        for gl in self.fine_gateloops:
            x = gl(x) + x
        if self.window:
            logits = self.to_logits(self.fine(x, context=context + self.fine_position))
        else:
            logits = self.to_logits(self.fine(x))
        n = x.shape[1]
        if n > 1:
            block = torch.zeros(n, self.vocab, device=x.device, dtype=logits.dtype)
            block[1:, self.end] = float("-inf")
            logits = logits + block
        return logits

    # ------------------------------------------------------------------ training

    def forward(self, tokens: torch.Tensor, mask: torch.Tensor, condition: torch.Tensor | None = None,
                coords: torch.Tensor | None = None, vertex_bins: torch.Tensor | None = None) -> SequenceLoss:
        """Cross-entropy of tokens (B, S, 4) with real segments ``mask`` (B, S)
        (each row's real segments first), end token included; ``condition``
        (B, A) int64 for a conditional model (None: every slot free);
        ``coords`` (B, S, 12) int64 (-1: none) for a ``geometry_input`` model
        (:func:`~housewire_model.geometry.sequence_coords`); ``vertex_bins``
        (B, S, 6) int64 (-1: none, as markers and padding), each segment's
        endpoint bins, for a ``vertex_head`` model: its weighted
        cross-entropy is added to ``loss`` (None: the token loss alone, as
        held-out losses are compared)."""
        B, S, _ = tokens.shape
        _check_length(S, self.cfg)
        d = self.cfg.dim
        if coords is not None and not self.reads_coords:
            raise ValueError("this transformer reads no coordinates (transformer.geometry_input and "
                             "footprint_input are off)")
        tok = tokens.masked_fill(~mask[..., None], 0)
        plain = self.embed.segments(tok)  # (B, S, 4, d): what the fine stage's own group reads
        emb = self.placed(plain, None if coords is None else coords.masked_fill(~mask[..., None], -1))
        if self.conditional:
            if condition is None:
                condition = torch.zeros(B, len(self.condition_sizes), dtype=torch.long, device=tokens.device)
            P = condition.shape[1]
            extra = self._left_embedding(tok[:, :, 0], condition) if self.counts_left else None
            prev = self.coarse_stage(emb, self.condition_prefix(condition), extra)[:, P - 1:]  # (B, S + 1, d)
            prev = prev + 0.0 * self.start  # unused here, but DDP wants every parameter in the graph
            if self.counts_left:
                prev = prev + self._left_before(tok[:, :, 0], condition)
        else:
            if condition is not None:
                raise ValueError("this transformer is not conditional")
            c = self.coarse_stage(emb)
            prev = torch.cat([self.start.expand(B, 1, d), c], dim=1)  # (B, S + 1, d)
        emb_pad = torch.cat([plain, emb.new_zeros(B, 1, TOKENS_PER_SEGMENT, d)], dim=1)
        groups = torch.cat([prev[:, :, None], emb_pad[:, :, : TOKENS_PER_SEGMENT - 1]], dim=2)
        # the fine stage reads each group alone: only the groups with a target (each real segment's, and the
        # end token's after them) go through it, not the padding after a row's end
        target = _targets(tokens, mask, self.end)  # (B, S + 1, 4)
        rows, at = (target[..., 0] != IGNORE).nonzero(as_tuple=True)  # (G,) each: the live groups, row-major
        context = None
        if self.window:  # group s reads segments s - W .. s - 1 (zeros before the first)
            W = self.window
            hist = torch.cat([emb.new_zeros(B, W, TOKENS_PER_SEGMENT, d), emb], dim=1)
            idx = at[:, None] + torch.arange(W, device=emb.device)
            context = hist[rows[:, None], idx].reshape(len(rows), W * TOKENS_PER_SEGMENT, d)
        logits = self.fine_stage(groups[rows, at], context)  # (G, 4, vocab)
        out = _loss(logits, target[rows, at])
        if vertex_bins is None:
            return out
        if not self.vertex_weight:
            raise ValueError("this transformer has no vertex head (transformer.vertex_head is 0)")
        if vertex_bins.shape != (B, S, 6):
            raise ValueError(f"vertex_bins of shape {tuple(vertex_bins.shape)}; the tokens need {(B, S, 6)}")
        nb = self.cfg.geometry_bins
        pred = self.vertex_head(prev[:, :S]).float().reshape(B, S, 6, nb)  # prev[:, s] predicts segment s
        target_bins = vertex_bins.masked_fill(~mask[..., None] | (vertex_bins < 0), IGNORE)
        aux = F.cross_entropy(pred.reshape(-1, nb), target_bins.reshape(-1), ignore_index=IGNORE)
        return SequenceLoss(out.loss + self.vertex_weight * aux, out.accuracy, float(aux.detach()))

    # ------------------------------------------------------------------ sampling

    def init_state(self, batch: int, device, condition: torch.Tensor | None = None) -> StepState:
        """The state before the first token; a conditional model runs its
        prefix (``condition`` (B, A), None: every slot free) through the
        coarse stage here, filling the cache."""
        if not self.conditional:
            if condition is not None:
                raise ValueError("this transformer is not conditional")
            return StepState(prev=self.start.expand(batch, -1))
        if condition is None:
            condition = torch.zeros(batch, len(self.condition_sizes), dtype=torch.long, device=device)
        state = StepState()
        state.condition = condition.to(device)
        state.prefix = self.condition_prefix(state.condition)
        state.prev = _cached_step(self.coarse_gateloops, self.coarse, state, state.prefix)
        return state

    def next_logits(self, state: StepState, cache: bool = True) -> torch.Tensor:
        """Logits (B, vocab) of the next token."""
        B, d = state.prev.shape
        if cache:
            prev, group, window = state.prev, state.group, state.window
        else:  # recompute every complete segment, as the published code does
            n = len(state.tokens)
            S = n // TOKENS_PER_SEGMENT
            window = []
            if S:
                seq = torch.stack(state.tokens[: S * TOKENS_PER_SEGMENT], 1).reshape(B, S, TOKENS_PER_SEGMENT)
                emb = self.placed(self.embed.segments(seq), torch.stack(state.coords, 1) if self.reads_coords else None)
                extra = self._left_embedding(seq[:, :, 0], state.condition) if self.counts_left else None
                prev = self.coarse_stage(emb, state.prefix, extra)[:, -1]
                window = list(emb[:, max(0, S - self.window):].unbind(1)) if self.window else []
            elif state.prefix is not None:
                prev = self.coarse_stage(state.prefix.new_zeros(B, 0, TOKENS_PER_SEGMENT, d), state.prefix)[:, -1]
            else:
                prev = self.start.expand(B, -1)
            group = [self.embed.tokens(t, j) for j, t in enumerate(state.tokens[S * TOKENS_PER_SEGMENT:])]
        if self.counts_left:
            S = len(state.tokens) // TOKENS_PER_SEGMENT
            first = (torch.stack(state.tokens[: S * TOKENS_PER_SEGMENT: TOKENS_PER_SEGMENT], 1) if S
                     else state.condition.new_zeros(B, 0))
            prev = prev + self._left_before(first, state.condition)[:, -1]
        x = torch.stack([prev, *group], dim=1)
        context = None
        if self.window:
            missing = self.window - len(window)
            parts = ([x.new_zeros(B, missing, TOKENS_PER_SEGMENT, d)] if missing else []) + [w[:, None] for w in window]
            context = torch.cat(parts, dim=1).reshape(B, self.window * TOKENS_PER_SEGMENT, d)
        return self.fine_stage(x, context)[:, -1]

    def push(self, state: StepState, token: torch.Tensor, cache: bool = True,
             coords: torch.Tensor | None = None) -> None:
        """Append tokens (B,); with ``cache``, run the coarse stage once per complete segment.

        A ``geometry_input`` model takes, with the token that completes a
        segment, the segment's coordinates ``coords`` (B, 12) int64 (-1: none;
        :class:`~housewire_model.geometry.DecodedGeometry`).
        """
        j = len(state.tokens) % TOKENS_PER_SEGMENT
        state.tokens.append(token)
        if self.reads_coords and j == TOKENS_PER_SEGMENT - 1:
            if coords is None:
                raise ValueError("this transformer reads its vertices' coordinates: push a segment's last token "
                                 "with its coords")
            state.coords.append(coords)
        if not cache:
            return
        state.group.append(self.embed.tokens(token, j))
        if len(state.group) < TOKENS_PER_SEGMENT:
            return
        s = len(state.tokens) // TOKENS_PER_SEGMENT - 1
        _check_length(s + 1, self.cfg)
        seg = self.placed(torch.stack(state.group, 1), coords)  # (B, 4, d)
        x = self._coarse_inputs(seg[:, None], offset=s)  # (B, 1, d)
        if self.counts_left:
            x = x + self._left_embedding(torch.stack(state.tokens[::TOKENS_PER_SEGMENT], 1), state.condition)[:, -1:]
        state.prev = _cached_step(self.coarse_gateloops, self.coarse, state, x)
        state.group = []
        if self.window:
            state.window = (state.window + [seg])[-self.window:]


class FlatTransformer(nn.Module):
    """The ablation without coarse-to-fine: one causal decoder over
    ``[start, t_0, ..., t_{4S-1}]`` predicting ``[t_0, ..., t_{4S-1}, end]``."""

    markers = 0  # no room-type tokens
    conditional = False
    geometry = False
    footprint = False
    reads_coords = False

    def __init__(self, cfg: TransformerConfig, codebook_size: int):
        super().__init__()
        if cfg.room_tokens or cfg.conditional or cfg.geometry_input or cfg.vertex_head or cfg.footprint_input:
            raise ValueError("the flat ablation takes no room-type tokens, no condition, no geometry input, no "
                             "exterior's box and no vertex head (coarse-to-fine only)")
        self.cfg = cfg
        self.end = codebook_size
        self.vocab = codebook_size + 1
        self.embed = _Embeddings(cfg, self.vocab)
        self.start = nn.Parameter(torch.randn(cfg.dim) * 0.02)
        self.gateloops = _gateloops(cfg.coarse_gateloop, cfg.dim)
        self.decoder = _decoder(cfg, cfg.coarse_depth + cfg.fine_depth, cfg.num_mem_kv)
        self.to_logits = nn.Linear(cfg.dim, self.vocab)

    def _inputs(self, tokens: torch.Tensor, offset: int = 0) -> torch.Tensor:
        """Flat tokens (B, n) from flat position ``offset`` to embeddings (B, n, dim)."""
        p = torch.arange(offset, offset + tokens.shape[1], device=tokens.device)
        return self.embed.tokens(tokens, p % TOKENS_PER_SEGMENT) + self.embed.position(p // TOKENS_PER_SEGMENT)

    def _end_mask(self, n: int, offset: int, device) -> torch.Tensor:
        """Additive mask (n, vocab): the end token only where the next token starts a segment."""
        p = torch.arange(offset, offset + n, device=device)  # position of the predicted token
        block = torch.zeros(n, self.vocab, device=device)
        block[p % TOKENS_PER_SEGMENT != 0, self.end] = float("-inf")
        return block

    def _run(self, x: torch.Tensor) -> torch.Tensor:
        for gl in self.gateloops:
            x = gl(x) + x
        return self.to_logits(self.decoder(x))

    def forward(self, tokens: torch.Tensor, mask: torch.Tensor) -> SequenceLoss:
        B, S, _ = tokens.shape
        _check_length(S, self.cfg)
        flat = tokens.masked_fill(~mask[..., None], 0).reshape(B, -1)
        x = torch.cat([self.start.expand(B, 1, -1), self._inputs(flat)], 1)
        logits = self._run(x) + self._end_mask(x.shape[1], 0, x.device)
        target = _targets(tokens, mask, self.end).reshape(B, S + 1, TOKENS_PER_SEGMENT)
        target = target.reshape(B, -1)[:, : S * TOKENS_PER_SEGMENT + 1]
        return _loss(logits, target)

    def init_state(self, batch: int, device, condition: torch.Tensor | None = None) -> StepState:
        if condition is not None:
            raise ValueError("the flat ablation is not conditional")
        start = self.start.expand(batch, -1)
        return StepState(prev=start, group=[start])

    def next_logits(self, state: StepState, cache: bool = True) -> torch.Tensor:
        n = len(state.tokens)
        mask = self._end_mask(1, n, state.prev.device)[0]
        if not cache:
            x = state.prev[:, None]
            if n:
                x = torch.cat([x, self._inputs(torch.stack(state.tokens, 1))], 1)
            return self._run(x)[:, -1] + mask
        # the one input not yet seen (start, or the last pushed token) goes
        # through the gate loops with their state and the decoder with its cache
        (new,) = state.group
        out = _cached_step(self.gateloops, self.decoder, state, new[:, None])
        state.group = []
        return self.to_logits(out) + mask

    def push(self, state: StepState, token: torch.Tensor, cache: bool = True) -> None:
        n = len(state.tokens)
        _check_length(n // TOKENS_PER_SEGMENT + 1, self.cfg)
        state.tokens.append(token)
        if cache:
            state.group = [self._inputs(token[:, None], offset=n)[:, 0]]


def _cached_step(gateloops, decoder, state: StepState, x: torch.Tensor, **decoder_kwargs) -> torch.Tensor:
    """One new input (B, 1, dim) through residual gate loops (each with its
    state in ``state.gate_caches``) and a causal decoder with its key/value
    cache (``state.cache``; ``state.coarse_x`` keeps the decoder's inputs).
    Returns the decoder's output for the new position, (B, dim)."""
    caches = state.gate_caches or [None] * len(gateloops)
    new_caches = []
    for gl, gc in zip(gateloops, caches):
        out, gc = gl(x, cache=gc, return_cache=True)
        x = out + x
        new_caches.append(gc)
    state.gate_caches = new_caches
    state.coarse_x = x if state.coarse_x is None else torch.cat([state.coarse_x, x], 1)
    # the whole input goes in (the cache keeps what it has seen): positions count from 0, not from the cache
    out, state.cache = decoder(state.coarse_x, cache=state.cache, return_hiddens=True, seq_pos_offset=0,
                               **decoder_kwargs)
    return out[:, -1]


def _targets(tokens: torch.Tensor, mask: torch.Tensor, end: int) -> torch.Tensor:
    """(B, S + 1, 4): the tokens of real segments, the end token at the first
    position after them, IGNORE elsewhere."""
    B, S, T = tokens.shape
    target = torch.full((B, S + 1, T), IGNORE, dtype=torch.long, device=tokens.device)
    target[:, :S] = tokens.masked_fill(~mask[..., None], IGNORE)
    n = mask.sum(1)
    target[torch.arange(B, device=tokens.device), n, 0] = end
    return target


def _loss(logits: torch.Tensor, target: torch.Tensor) -> SequenceLoss:
    loss = F.cross_entropy(logits.float().reshape(-1, logits.shape[-1]), target.reshape(-1), ignore_index=IGNORE)
    real = target != IGNORE
    acc = (logits.argmax(-1) == target)[real].float().mean().item() if real.any() else 0.0
    return SequenceLoss(loss, acc)


def build_transformer(cfg: TransformerConfig, codebook_size: int, condition_sizes: tuple[int, ...] = (),
                      room_codes: tuple[tuple[int, ...], ...] = ()) -> nn.Module:
    """The configured transformer (coarse-to-fine, or flat for the ablation);
    ``condition_sizes`` for a conditional one, and ``room_codes`` for one with
    ``remaining_counts`` (:class:`CoarseToFineTransformer`)."""
    if not cfg.coarse_to_fine:
        return FlatTransformer(cfg, codebook_size)
    return CoarseToFineTransformer(cfg, codebook_size, condition_sizes, room_codes)

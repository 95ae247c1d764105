"""The plan transformer: a causal decoder over plan sequences (:mod:`.tokens`).

Each token's input is the sum of learned embeddings of the token, its role
(row, column, or a type/end mark), its place in its outline, which outline
it belongs to (the exterior, room 1, ...), the row and the column of the
corner its outline is at after it (:func:`~.tokens.token_roles`: a row
token alone does not say where the pen is), and its absolute position; a
learned start vector comes first. With ``occupancy`` (an ablation, off in the presets) it also
reads the free space after the token (:mod:`.occupancy`): embeddings of the
pen's four free runs and of whether the outline could close there, and a
linear map of the coarse occupancy grid. The decoder is x-transformers' (as every
housewire model's); sampling drives the step API of the other models
(``init_state``, ``next_logits``, ``push``) with the key/value cache of
:func:`housewire_model.transformer._cached_step`.
"""

from __future__ import annotations

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from ..transformer import IGNORE, SequenceLoss, StepState, _cached_step
from .config import PlanModelConfig
from .occupancy import N_OCC, RUN_BINS, sequence_features
from .outlines import GRID
from .tokens import VOCAB, token_roles

__all__ = ["PlanTransformer", "roles_tensor", "features_tensor", "sequence_features_tensor"]


def features_tensor(runs: np.ndarray, closes: np.ndarray, occupancy: np.ndarray, device="cpu") -> dict[str, torch.Tensor]:
    """:mod:`.occupancy` features (any leading shape) as the model's tensors."""
    return {"runs": torch.as_tensor(np.ascontiguousarray(runs), dtype=torch.long, device=device),
            "closes": torch.as_tensor(np.ascontiguousarray(closes), dtype=torch.long, device=device),
            "occupancy": torch.as_tensor(np.ascontiguousarray(occupancy), dtype=torch.float32, device=device)}


def sequence_features_tensor(tokens: torch.Tensor, cfg: PlanModelConfig) -> dict[str, torch.Tensor]:
    """The :mod:`.occupancy` features after each token of sequences (B, T) (END-padded), on their device."""
    t = tokens.detach().cpu().numpy()
    parts = [sequence_features(row, cfg.max_tokens, cfg.max_rooms, cfg.max_corners) for row in t]
    return features_tensor(*(np.stack([p[i] for p in parts]) for i in range(3)), device=tokens.device)


def roles_tensor(tokens: torch.Tensor) -> dict[str, torch.Tensor]:
    """:func:`~.tokens.token_roles` of (B, T) tokens, as tensors on their device."""
    r = token_roles(tokens.detach().cpu().numpy())
    return {k: torch.from_numpy(np.ascontiguousarray(v)).to(tokens.device) for k, v in r.items()}


class PlanTransformer(nn.Module):
    """Parameters
    ----------
    cfg : PlanModelConfig
    """

    def __init__(self, cfg: PlanModelConfig):
        super().__init__()
        from x_transformers import Decoder

        self.cfg = cfg
        d = cfg.dim
        self.vocab = VOCAB
        self.token = nn.Embedding(VOCAB, d)
        self.role = nn.Embedding(3, d)
        self.index = nn.Embedding(cfg.max_corners + 1, d)
        self.outline = nn.Embedding(cfg.max_rooms + 2, d)
        self.row = nn.Embedding(GRID + 1, d)
        self.col = nn.Embedding(GRID + 1, d)
        self.position = nn.Embedding(cfg.max_tokens + 1, d)
        self.start = nn.Parameter(torch.zeros(d))
        if cfg.occupancy:
            self.runs = nn.Embedding(4 * (RUN_BINS + 1), d)  # east, west, south, north: a block of bins each
            self.closes = nn.Embedding(2, d)
            self.occupancy = nn.Linear(N_OCC, d)
        self.decoder = Decoder(dim=d, depth=cfg.depth, heads=cfg.heads, attn_dim_head=cfg.dim_head, ff_mult=cfg.ff_mult,
                               attn_dropout=cfg.dropout, ff_dropout=cfg.dropout)
        self.to_logits = nn.Linear(d, VOCAB)

    def embed(self, tokens: torch.Tensor, roles: dict[str, torch.Tensor], offset: int = 1,
              features: dict[str, torch.Tensor] | None = None) -> torch.Tensor:
        """Tokens (B, n) with their roles (each (B, n)) at positions ``offset ..`` to inputs (B, n, dim);
        ``features`` (with ``occupancy``): ``runs`` (B, n, 4), ``closes`` (B, n), ``occupancy`` (B, n, N_OCC)."""
        c = self.cfg
        p = torch.arange(offset, offset + tokens.shape[1], device=tokens.device).clamp(max=c.max_tokens)
        x = (self.token(tokens) + self.role(roles["role"]) + self.index(roles["index"].clamp(max=c.max_corners))
             + self.outline(roles["outline"].clamp(max=c.max_rooms + 1)) + self.row(roles["row"])
             + self.col(roles["col"]) + self.position(p))
        if c.occupancy:
            if features is None:
                raise ValueError("a model with occupancy reads the features after each token (planlift/occupancy.py)")
            blocks = torch.arange(4, device=tokens.device) * (RUN_BINS + 1)
            x = (x + self.runs(features["runs"] + blocks).sum(-2) + self.closes(features["closes"])
                 + self.occupancy(features["occupancy"]))
        return x

    def forward(self, tokens: torch.Tensor, mask: torch.Tensor,
                features: dict[str, torch.Tensor] | None = None) -> SequenceLoss:
        """Cross-entropy of plan sequences (B, T) (end token included, END after it) with real tokens
        ``mask`` (B, T); ``features``: each token's, for a model with ``occupancy``
        (:func:`sequence_features_tensor`, which None computes)."""
        B, T = tokens.shape
        if T > self.cfg.max_tokens:
            raise ValueError(f"a plan of {T} tokens: the model holds at most {self.cfg.max_tokens} (plan.max_tokens)")
        if self.cfg.occupancy and features is None:
            features = sequence_features_tensor(tokens, self.cfg)
        inp = tokens[:, :-1].masked_fill(~mask[:, :-1], 0)
        f = None if features is None else {k: v[:, :-1] for k, v in features.items()}
        logits = self.logits(inp, f)
        target = tokens.masked_fill(~mask, IGNORE)
        loss = F.cross_entropy(logits.float().reshape(-1, VOCAB), target.reshape(-1), ignore_index=IGNORE)
        real = target != IGNORE
        acc = (logits.argmax(-1) == target)[real].float().mean().item() if real.any() else 0.0
        return SequenceLoss(loss, acc)

    def logits(self, inp: torch.Tensor, features: dict[str, torch.Tensor] | None = None) -> torch.Tensor:
        """Logits (B, n + 1, VOCAB) of the token after the start and after each of ``inp`` (B, n) (teacher
        forcing), with each input token's ``features`` (B, n, ...) for a model with ``occupancy``."""
        B = inp.shape[0]
        x = torch.cat([self.start.expand(B, 1, -1), self.embed(inp, roles_tensor(inp), features=features)], 1)
        return self.to_logits(self.decoder(x))

    # ------------------------------------------------------------------ sampling

    def init_state(self, batch: int, device) -> StepState:
        start = self.start.expand(batch, -1)
        return StepState(prev=start, group=[start])

    def next_logits(self, state: StepState, cache: bool = True) -> torch.Tensor:
        """Logits (B, VOCAB) of the next token."""
        if cache:
            (new,) = state.group
            out = _cached_step([], self.decoder, state, new[:, None])
            state.group = []
        else:
            x = state.prev[:, None]
            if state.tokens:
                t = torch.stack(state.tokens, 1)
                f = ({k: torch.stack([s[k] for s in state.features], 1) for k in state.features[0]}
                     if self.cfg.occupancy else None)
                x = torch.cat([x, self.embed(t, roles_tensor(t), features=f)], 1)
            out = self.decoder(x)[:, -1]
        return self.to_logits(out)

    def push(self, state: StepState, token: torch.Tensor, cache: bool = True,
             features: dict[str, torch.Tensor] | None = None) -> None:
        """Follow the batch by one token (B,); ``features``: the state after it (:func:`features_tensor` of
        one step: ``runs`` (B, 4), ``closes`` (B,), ``occupancy`` (B, N_OCC); with ``occupancy``)."""
        state.tokens.append(token)
        if self.cfg.occupancy:
            if features is None:
                raise ValueError("a model with occupancy reads the features after each token (planlift/occupancy.py)")
            state.features.append(features)
        if cache:
            t = torch.stack(state.tokens, 1)
            roles = {k: v[:, -1:] for k, v in roles_tensor(t).items()}
            f = {k: v[:, None] for k, v in features.items()} if self.cfg.occupancy else None
            state.group = [self.embed(token[:, None], roles, offset=len(state.tokens), features=f)[:, 0]]

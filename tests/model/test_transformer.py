"""The transformers' step API agrees with their training forward; the cache
changes nothing but speed."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from housewire_model.config import preset
from housewire_model.sampling import sample_tokens
from housewire_model.transformer import TOKENS_PER_SEGMENT, build_transformer

from tests.helpers import assert_steps_follow_the_teacher

K = 64  # a small codebook keeps these fast


VARIANTS = {"c2f": ("tiny", True, {}), "flat": ("tiny", False, {}), "small": ("small", True, {"fine_context": 3})}


def _model(variant: str | bool, max_segments: int = 400):
    name, c2f, extra = VARIANTS[variant] if isinstance(variant, str) else ("tiny", variant, {})
    cfg = preset(name).transformer
    cfg.coarse_to_fine = c2f
    cfg.max_segments = max_segments
    for k, v in extra.items():
        setattr(cfg, k, v)
    torch.manual_seed(0)
    m = build_transformer(cfg, K).eval()
    if name == "small":  # the context's position embeddings start at zero: make them matter
        with torch.no_grad():
            m.fine_position.normal_()
    return m


def _teacher_logits(m, tokens):
    """Per-token logits of the training forward (B, 4S + 1, V), by capturing the final projection."""
    seen = {}
    hook = m.to_logits.register_forward_hook(lambda mod, i, o: seen.setdefault("x", o))
    S = tokens.shape[1]
    m(tokens, torch.ones(tokens.shape[:2], dtype=torch.bool))
    hook.remove()
    x = seen["x"]
    if x.shape[1] == TOKENS_PER_SEGMENT:  # coarse-to-fine: (B * (S + 1), 4, V) groups
        x = x.reshape(tokens.shape[0], S + 1, TOKENS_PER_SEGMENT, -1).reshape(tokens.shape[0], -1, x.shape[-1])
    return x[:, : S * TOKENS_PER_SEGMENT + 1]


@pytest.mark.parametrize("c2f", list(VARIANTS))
@pytest.mark.parametrize("cache", [True, False])
def test_step_logits_equal_the_training_forward(c2f, cache):
    m = _model(c2f)
    g = torch.Generator().manual_seed(1)
    tokens = torch.randint(0, K, (2, 5, TOKENS_PER_SEGMENT), generator=g)
    with torch.no_grad():
        teacher = _teacher_logits(m, tokens)
        flat = tokens.reshape(2, -1)
        assert_steps_follow_the_teacher(m, m.init_state(2, "cpu"), teacher[:, : flat.shape[1] + 1], flat, cache,
                                        TOKENS_PER_SEGMENT)


@pytest.mark.parametrize("c2f", list(VARIANTS))
def test_cached_and_uncached_sampling_give_identical_tokens(c2f):
    m = _model(c2f)
    runs = []
    for cache in (True, False):
        g = torch.Generator().manual_seed(7)
        runs.append(sample_tokens(m, 3, g, temperature=1.0, top_k=20, max_segments=24, min_segments=24, cache=cache))
    for a, b in zip(*runs):
        assert a.shape == (24, TOKENS_PER_SEGMENT)
        assert np.array_equal(a, b)


def test_end_token_only_at_segment_boundaries():
    m = _model(True)
    # make the end token overwhelmingly likely everywhere: it must still only end sequences at boundaries
    with torch.no_grad():
        m.to_logits.bias[m.end] = 1e4
    g = torch.Generator().manual_seed(0)
    seqs = sample_tokens(m, 4, g, temperature=1.0, top_k=None, max_segments=10, min_segments=3)
    assert all(s.shape == (3, TOKENS_PER_SEGMENT) for s in seqs)
    assert all((s < K).all() for s in seqs)


def test_sequences_hold_400_segments():
    m = _model(True)
    tokens = torch.randint(0, K, (1, 400, TOKENS_PER_SEGMENT))
    mask = torch.ones(1, 400, dtype=torch.bool)
    assert torch.isfinite(m(tokens, mask).loss)
    with pytest.raises(ValueError, match="at most 400"):
        m(torch.zeros(1, 401, TOKENS_PER_SEGMENT, dtype=torch.long), torch.ones(1, 401, dtype=torch.bool))
    # the sampler stops at max_segments with an end token
    g = torch.Generator().manual_seed(0)
    small = _model(True, max_segments=6)
    assert [s.shape[0] for s in sample_tokens(small, 2, g, min_segments=10)] == [6, 6]

"""The constrained sampler (``hwire sample --inside``): its rule finds the exterior, passes every
built house, takes a sequence back to the segment that put a vertex outside (the tail too, at the end
token) and gives up after its tries; the sampler draws again from the states it kept, exactly as a
sampler without the cache does; the CLI records what it did and refuses what it cannot take."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import torch
from click.testing import CliRunner
from hwire.main import main

from housewire_data.format.dataset import read_dataset
from housewire_data.format.house import SEMANTIC_EXTERIOR, SEMANTIC_ROOM
from housewire_data.format.order import apply_order
from housewire_model.config import preset
from housewire_model.features import segment_features
from housewire_model.inside import InsideExterior
from housewire_model.sampling import sample_tokens
from housewire_model.transformer import TOKENS_PER_SEGMENT, build_transformer

K = 64
SHIPPED = Path(__file__).resolve().parents[2] / "checkpoints" / "synthetic-small.pt"


def _house(tiny_dataset, i=0):
    return apply_order(read_dataset(tiny_dataset, "train")[i], "semantic")


def _exact(house, moved: dict[int, np.ndarray] | None = None):
    """Code segments (L, 4) naming each vertex by its own code pair, and a decoder that gives each vertex its
    bins (the (x, y) of ``moved`` replaced): an autoencoder that decodes exactly."""
    v = np.arange(len(house.vertices))
    pair = np.stack([v % K, v // K], 1)
    lines = np.asarray(house.lines, np.int64)
    tokens = pair[lines].reshape(-1, 4)
    bins = segment_features(house.vertices, house.lines, 128)["bins"].reshape(-1, 2, 3)
    per_vertex = np.zeros((len(v), 3), np.int64)
    per_vertex[lines.ravel()] = bins.reshape(-1, 3)
    for k, xy in (moved or {}).items():
        per_vertex[k, :2] = xy  # its height kept

    def decode(t):
        t = t.numpy().reshape(t.shape[0], t.shape[1], 2, 2)
        return torch.from_numpy(per_vertex[t[..., 0] + K * t[..., 1]].reshape(t.shape[0], t.shape[1], 6))

    return tokens, decode


def _feed(rule, tokens):
    """Each segment in turn, never drawn again: the positions the rule names, by the segment fed."""
    rule.start()
    backs = {}
    for s, t in enumerate(tokens):
        b = rule.segment(s, t)
        if b is not None:
            backs[s] = b
    b = rule.finish(len(tokens))
    if b is not None:
        backs[len(tokens)] = b
    return backs


def test_every_built_house_passes_and_its_exterior_is_found(tiny_dataset):
    for i in range(4):
        house = _house(tiny_dataset, i)
        tokens, decode = _exact(house)
        rule = InsideExterior(decode, tol=0.0, tries=3, lag=8)
        assert _feed(rule, tokens) == {}
        exterior = int(np.sum(house.semantic == SEMANTIC_EXTERIOR))
        assert rule.seq.exterior == exterior
        assert rule.stats.checked == len(tokens) - exterior and rule.stats.redraws == rule.stats.given_up == 0


def _room_vertex(house, last: bool = False):
    """A room vertex and the segment that first uses it (the first room's first, or the last room's last)."""
    lines = np.asarray(house.lines, np.int64)
    rooms = np.flatnonzero(house.semantic == SEMANTIC_ROOM)
    s = int(rooms[-1] if last else rooms[0])
    v = int(lines[s, 1])
    return v, int(np.flatnonzero((lines == v).any(1))[0])


@pytest.mark.parametrize("lag", [2, 8])
def test_a_vertex_outside_takes_the_sequence_back_until_its_tries_are_spent(tiny_dataset, lag):
    house = _house(tiny_dataset)
    tokens, decode = _exact(house)
    ext = segment_features(house.vertices, house.lines, 128)["bins"][house.semantic == SEMANTIC_EXTERIOR]
    hi = ext.reshape(-1, 3)[:, :2].max(0)
    v, first = _room_vertex(house)
    moved = np.r_[hi[0] + 3, hi[1]]
    tokens, decode = _exact(house, {v: moved})
    # 3 bins out: within a tolerance of 3, outside one of 2
    assert _feed(InsideExterior(decode, tol=3.0, tries=2, lag=lag), tokens) == {}
    rule = InsideExterior(decode, tol=2.0, tries=2, lag=lag)
    assert _feed(rule, tokens) == {first + lag: first}
    # drawn again the same, twice: taken back each time, then kept and counted (a new rule: stats add up over
    # the sequences a rule sees)
    rule = InsideExterior(decode, tol=2.0, tries=2, lag=lag)
    seen = []
    s = 0
    while s < len(tokens):
        back = rule.segment(s, tokens[s])
        if back is not None:
            seen.append((s, back))
            s = back
            continue
        s += 1
    assert rule.finish(len(tokens)) is None
    assert seen == [(first + lag, first)] * 2
    assert (rule.stats.redraws, rule.stats.given_up) == (2, 1)


def test_the_tail_is_checked_at_the_end_token(tiny_dataset):
    house = _house(tiny_dataset)
    lines = np.asarray(house.lines, np.int64)
    s = len(lines) - 2  # the roof's next to last segment: fewer than lag segments follow it
    v = int(lines[s, 1])
    first = int(np.flatnonzero((lines == v).any(1))[0])
    if first < len(lines) - 8:
        v = int(lines[-1, 0])
        first = int(np.flatnonzero((lines == v).any(1))[0])
    assert first >= len(lines) - 8, "the fixture house's last vertices appear earlier"
    tokens, decode = _exact(house, {v: np.array([127, 127])})
    rule = InsideExterior(decode, tol=1.0, tries=1, lag=8)
    assert _feed(rule, tokens) == {len(tokens): first}


def _box_decode(t):
    """A decoder for random code segments: a vertex's (x, y) bins from its two codes."""
    t = t.reshape(t.shape[0], t.shape[1], 2, 2)
    xy = (t * 2) % 128
    return torch.cat([xy, torch.zeros_like(xy[..., :1])], -1).reshape(t.shape[0], t.shape[1], 6)


@pytest.mark.parametrize("c2f", [True, False])
def test_the_sampler_draws_again_from_the_states_it_kept(c2f):
    cfg = preset("tiny").transformer
    cfg.coarse_to_fine = c2f
    cfg.max_segments = 12
    torch.manual_seed(0)
    m = build_transformer(cfg, K).eval()
    runs = {}
    for cache in (True, False, True):
        out = []
        rules = []
        for seed in range(2):
            rule = InsideExterior(_box_decode, tol=20.0, tries=2, lag=2)
            g = torch.Generator().manual_seed(seed)
            out.append(sample_tokens(m, 1, g, temperature=1.0, top_k=None, min_segments=10, cache=cache,
                                     inside=rule)[0])
            rules.append(rule)
        runs.setdefault(cache, []).append((out, rules))
    (cached, rules), (again, _) = runs[True]
    (uncached, _), = runs[False]
    assert sum(r.stats.redraws for r in rules) > 0  # the rule took sequences back
    for a, b, c, rule in zip(cached, again, uncached, rules):
        assert a.shape[0] >= 10 and a.shape[1] == TOKENS_PER_SEGMENT
        assert np.array_equal(a, b) and np.array_equal(a, c)  # seeded; the kept states are the uncached ones
        # every segment the sampler settled passes, but those it gave up on
        replay = InsideExterior(_box_decode, tol=20.0, tries=1, lag=2)
        outside = len(_feed(replay, a))
        while replay.finish(len(a)) is not None:  # each further segment of the tail outside, in turn
            outside += 1
        assert outside == rule.stats.given_up


def test_without_the_rule_the_sampler_is_unchanged():
    cfg = preset("tiny").transformer
    cfg.max_segments = 12
    torch.manual_seed(0)
    m = build_transformer(cfg, K).eval()
    a = sample_tokens(m, 2, torch.Generator().manual_seed(4), top_k=None, min_segments=6)
    b = [sample_tokens(m, 1, torch.Generator().manual_seed(4), top_k=None, min_segments=6,
                       inside=InsideExterior(_box_decode, tol=200.0, tries=1, lag=2))[0]]
    # a rule that passes everything draws what batch 1 draws without it
    c = sample_tokens(m, 1, torch.Generator().manual_seed(4), top_k=None, min_segments=6)
    assert np.array_equal(b[0], c[0]) and len(a) == 2
    with pytest.raises(ValueError, match="batch 1"):
        sample_tokens(m, 2, torch.Generator(), inside=InsideExterior(_box_decode))


def test_hwire_sample_inside_records_what_it_did(tmp_path):
    out = tmp_path / "s"

    def args(o):
        return ["sample", "--checkpoint", str(SHIPPED), "-n", "2", "--batch", "2", "--max-segments", "60", "-o", str(o),
                "--inside", "2", "--inside-tol", "1", "-q", "--seed", "3"]

    r = CliRunner().invoke(main, args(out))
    assert r.exit_code == 0, r.output
    m = json.loads((out / "manifest.json").read_text())
    ins = m["inside"]
    assert {k: ins[k] for k in ("tries", "tol_bins", "overhang_bins", "lag", "window")} == {
        "tries": 2, "tol_bins": 1.0, "overhang_bins": 4.0, "lag": 8, "window": 64}
    assert ins["checked"] > 0 and ins["redraws"] >= ins["given_up"] >= 0
    assert f"{ins['redraws']} segments drawn again" in r.output
    # the same seed gives the same bytes
    r = CliRunner().invoke(main, args(tmp_path / "t"))
    assert r.exit_code == 0, r.output
    for f in m["files"]:
        assert (out / f).read_bytes() == (tmp_path / "t" / f).read_bytes()
    for extra, needle in ((["--checkpoint", str(SHIPPED.parent / "synthetic-planlift.pt")], "by construction"),):
        r = CliRunner().invoke(main, ["sample", "-n", "1", "-o", str(tmp_path / "p"), "--inside", "1", "-q",
                                      *extra])
        assert r.exit_code == 1 and needle in r.output and r.output.count("\n") == 1, r.output


def test_a_prefix_is_given_never_taken_back():
    cfg = preset("tiny").transformer
    cfg.max_segments = 14
    torch.manual_seed(0)
    m = build_transformer(cfg, K).eval()
    prefix = np.array([[1, 1, 2, 2], [2, 2, 3, 3], [40, 40, 50, 50]])  # an exterior, then a segment far off its box
    for cache in (True, False):
        rule = InsideExterior(_box_decode, tol=0.0, tries=2, lag=1)
        seq = sample_tokens(m, 1, torch.Generator().manual_seed(1), top_k=None, min_segments=10, prefix=prefix,
                            cache=cache, inside=rule)[0]
        assert np.array_equal(seq[:3], prefix)
        assert rule.seq.exterior == 2 and rule.stats.redraws > 0  # the segments drawn after it were checked
        assert rule.horizon() >= 3

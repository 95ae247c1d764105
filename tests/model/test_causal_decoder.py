"""The causal decoder (autoencoder.causal_decoder): segment s is decoded from
the codes of segments 0 .. s alone (every block: attention, convolutions,
norms, the squeeze-excitation gate), with padding in the batch; so the
geometry reader at lag 0 reads what decoding the whole sequence gives; off,
the decoder is the paper's (its weights and outputs unchanged), and a causal
autoencoder trains and round-trips through its checkpoint."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import torch

from housewire_model.autoencoder import SegmentAutoencoder
from housewire_model.config import preset
from housewire_model.decoder import SegmentDecoder
from housewire_model.geometry import DecodedGeometry

from tests.helpers import assert_cache_samples_the_same


def _decoder(causal: bool, seed: int = 0) -> SegmentDecoder:
    cfg = dataclasses.replace(preset("small").autoencoder, causal_decoder=causal, attn_window=8)
    torch.manual_seed(seed)
    d = SegmentDecoder(cfg).eval()
    with torch.no_grad():  # the squeeze-excitation gate and the norms away from their flat start
        for p in d.parameters():
            p.add_(0.1 * torch.randn_like(p))
    return d


@pytest.mark.parametrize("causal", [True, False])
def test_a_causal_segment_reads_no_later_segment(causal):
    d = _decoder(causal)
    g = torch.Generator().manual_seed(1)
    B, L, s = 2, 40, 17  # windows of 8: s reads across two windows and the blocks' kernels
    codes = torch.randn(B, L, 2, d.project.in_features // 2, generator=g)
    mask = torch.ones(B, L, dtype=torch.bool)
    mask[1, 30:] = False  # padding in the batch
    later = codes.clone()
    later[:, s + 1:] = torch.randn(B, L - s - 1, *codes.shape[2:], generator=g)
    with torch.no_grad():
        a, b = d(codes, mask), d(later, mask)
    earlier = torch.equal(a[:, : s + 1], b[:, : s + 1])
    assert earlier == causal  # the paper's decoder reads both sides
    assert not torch.equal(a[:, s + 1:], b[:, s + 1:])
    if causal:  # and a prefix decoded alone is the whole sequence's
        with torch.no_grad():
            alone = d(codes[:, : s + 1], mask[:, : s + 1])
        assert torch.allclose(alone, a[:, : s + 1], atol=1e-4)  # the same up to float sums in another order


def test_the_reader_at_lag_0_reads_the_whole_decode_with_a_causal_decoder():
    cfg = dataclasses.replace(preset("small").autoencoder, causal_decoder=True, codebook_size=16, attn_window=8)
    torch.manual_seed(0)
    ae = SegmentAutoencoder(cfg).eval()
    g = torch.Generator().manual_seed(2)
    tokens = torch.randint(0, 16, (1, 30, 4), generator=g)
    reader = DecodedGeometry(ae, 0, window=None)
    reader.start(1)
    read = torch.stack([reader.read(tokens[:, s]) for s in range(30)], 1)
    whole = ae.decode_all(tokens)
    assert torch.equal(read[0, :, 6:], whole[0])  # delayed, at lag 0: each segment's own bins, as soon as drawn


def test_off_is_the_papers_decoder():
    """The same modules and weights as before the option existed: the shipped checkpoints' decoders load
    strictly (tests/model/test_shipped_checkpoint.py decodes them), and the keys carry no causal part."""
    paper, causal = _decoder(False), _decoder(True)
    assert isinstance(paper.conv, torch.nn.Conv1d) and paper.conv.padding == (3,)
    assert all(isinstance(b.norm1, torch.nn.GroupNorm) for b in paper.blocks)
    assert paper.state_dict().keys() == causal.state_dict().keys()  # so a causal run's checkpoint has the same layout
    assert [v.shape for v in paper.state_dict().values()] == [v.shape for v in causal.state_dict().values()]


def test_a_causal_run_trains_samples_with_the_geometry_input_at_lag_0_and_round_trips(tiny_dataset, tmp_path):
    from housewire_model.checkpoint import build_models, load_checkpoint
    from housewire_model.config import ModelConfig, load_config
    from housewire_model.train import train

    cfg = load_config("tiny", {"train_autoencoder.steps": 3, "train_transformer.steps": 3, "transformer.max_segments": 400,
                               "autoencoder.causal_decoder": True, "transformer.geometry_input": True,
                               "transformer.geometry_lag": 0,
                               "train_autoencoder.augment": False, "train_transformer.augment": False})
    assert ModelConfig.from_dict(cfg.to_dict()) == cfg
    train(tiny_dataset, tmp_path / "run", cfg, device="cpu", progress=False)
    got, ae, tf = build_models(load_checkpoint(tmp_path / "run" / "transformer" / "last.pt", kind="transformer"))
    assert got.autoencoder.causal_decoder and ae.decoder.causal and tf.geometry and got.transformer.geometry_lag == 0
    assert_cache_samples_the_same(tmp_path / "run", tmp_path)


@pytest.mark.parametrize("markers", [False, True])
def test_decoded_training_coordinates_are_what_the_sampler_reads(tiny_dataset, markers):
    """transformer.geometry_decoded with a causal decoder: training reads, for the same sequence, exactly the
    coordinates the sampler's reader decodes segment by segment (lag 0; repeated code pairs, room markers)."""
    from housewire_data.format.dataset import read_dataset
    from housewire_model.coords import training_coords
    from housewire_model.data import collate
    from housewire_model.roomtokens import insert_markers

    K = 16
    cfg = dataclasses.replace(preset("small").autoencoder, causal_decoder=True, codebook_size=K, attn_window=8)
    torch.manual_seed(0)
    ae = SegmentAutoencoder(cfg).eval()
    tc = dataclasses.replace(preset("small").transformer, geometry_input=True, geometry_lag=0, geometry_decoded=True)
    house = read_dataset(tiny_dataset, "train")[0]
    batch = collate([house], 128, room_tokens=True)
    v = np.arange(len(house.vertices)) % 23  # vertex code pairs, some shared by two vertices
    tokens = torch.from_numpy(np.stack([v % K, v // K], 1)[np.asarray(house.lines, np.int64)].reshape(1, -1, 4))
    starts = batch.room_start if markers else None
    train = training_coords(tc, ae, tokens, batch.bins, batch.mask, starts)
    seq = insert_markers(tokens, batch.mask, batch.room_start, K + 1)[0] if markers else tokens
    reader = DecodedGeometry(ae, 0, K + 1 if markers else None, window=None)
    reader.start(1)
    read = torch.stack([reader.read(seq[:, s]) for s in range(seq.shape[1])], 1)
    assert torch.equal(read, train)
    # and they are the decoder's, not the house's own (a random decoder places nothing where the house is)
    own = training_coords(dataclasses.replace(tc, geometry_decoded=False), ae, tokens, batch.bins, batch.mask, starts)
    assert not torch.equal(own, train)

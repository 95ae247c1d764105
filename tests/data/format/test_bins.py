"""Coordinate bins: exact values at the edges, the round trip, and one convention for every user."""

import numpy as np

from housewire_data.format.bins import N_BINS, dequantize, quantize


def test_quantize_exact():
    assert N_BINS == 128
    assert quantize(np.array([-1.0, -0.99, 0.0, 0.999, 1.0])).tolist() == [0, 0, 64, 127, 127]
    assert quantize(np.array([-1.5, 1.5, -1 + 1 / 64, -1 + 1 / 64 - 1e-12])).tolist() == [0, 127, 1, 0]  # clipped
    assert quantize(np.array([-1.0, -0.75, 0.0, 0.99]), n_bins=8).tolist() == [0, 1, 4, 7]
    assert quantize(np.zeros((2, 3))).shape == (2, 3) and quantize(np.zeros(3)).dtype == np.int64


def test_dequantize_exact_and_the_round_trip():
    assert dequantize(np.array([0, 127])).tolist() == [-1 + 1 / 128, 1 - 1 / 128]
    assert dequantize(np.array([0, 7]), n_bins=8).tolist() == [-0.875, 0.875]
    for n in (8, 128, 256):
        b = np.arange(n)
        assert np.array_equal(quantize(dequantize(b, n), n), b)


def test_the_model_and_the_abc_wireframes_use_these_bins():
    import housewire_data.abc.wireframe as abc
    import housewire_model.features as features

    for module in (abc, features):
        assert module.quantize is quantize and module.dequantize is dequantize and module.N_BINS == N_BINS

"""housewire_model: the reference model (graph autoencoder, residual LFQ,
coarse-to-fine transformer). So far: its inputs (``features``)."""

from .features import N_BINS, dequantize, quantize, segment_features, segment_graph

__all__ = ["N_BINS", "quantize", "dequantize", "segment_graph", "segment_features"]

"""housewire_model: the reference model (graph autoencoder with residual
lookup-free quantization, coarse-to-fine transformer), its training and its
sampling. See docs/model.md.

Heavy imports (torch and the model libraries) happen in the modules that
need them; importing this package only loads the numpy parts.
"""

from .config import ModelConfig, load_config, preset
from .decode import segments_to_house
from .features import N_BINS, dequantize, quantize, segment_features, segment_graph

__all__ = [
    "N_BINS",
    "quantize",
    "dequantize",
    "segment_graph",
    "segment_features",
    "segments_to_house",
    "ModelConfig",
    "load_config",
    "preset",
]

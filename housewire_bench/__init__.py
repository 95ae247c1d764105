"""housewire_bench: the metrics of the paper's Table 1 (COV, MMD, 1-NN on exact CD
and EMD, 2L/3L-CVP, component KLD), computed exactly (see docs/metrics.md)."""

from .chamfer import chamfer_distance
from .connectivity import component_kld, cvp
from .emd import emd_exact
from .evaluate import BenchConfig, evaluate
from .sampling import sample_points

__all__ = ["BenchConfig", "evaluate", "chamfer_distance", "emd_exact", "cvp", "component_kld", "sample_points"]

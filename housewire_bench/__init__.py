"""housewire_bench: the metrics of the paper's Table 1 (COV, MMD, 1-NN, CVP, KLD)."""

__all__: list[str] = []

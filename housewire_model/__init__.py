"""housewire_model: the reference model (graph autoencoder, residual LFQ, coarse-to-fine transformer)."""

__all__: list[str] = []

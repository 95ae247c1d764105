"""The paper's second dataset: planar CAD wireframes from an ABC chunk
(``hwire build-dataset --from abc ABC_DIR``).

``layout`` finds the models, ``obj`` and ``features`` read their files,
``wireframe`` is the pure core (planar filter, curves to segments,
normalization, 128-bin merge, z-y-x order), ``build`` one model and the whole
chunk through the resumable pool, ``synth`` writes ABC-format models for tests
and benchmarks.
"""

from .build import ABC, AbcParams, build_abc_dataset, build_model

__all__ = ["ABC", "AbcParams", "build_abc_dataset", "build_model"]

"""What a benchmark run computes and how: the metrics, the settings of ``hwire bench``,
and the protocols that set several of them at once."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

__all__ = ["EMD_VARIANTS", "METRICS", "PROTOCOLS", "REFERENCE_AUGMENT", "BenchConfig", "resolve_config"]

#: The metric groups of the paper's Table 1: COV / MMD / 1-NN on CD and on
#: EMD, 2L/3L-CVP, and the component-count KLD.
METRICS = ("cd", "emd", "cvp", "kld")

#: What ``EMD`` means (docs/metrics.md): the exact W1, the exact optimum of the
#: squared cost, or PVD's approxmatch on squared distances.
EMD_VARIANTS = ("w1", "w2sq", "approxmatch")

#: Reference augmentation: none, one seeded random copy of the 8 rotations by
#: multiples of 90 degrees about z with or without a mirror (``one``), or all 8 (``all``).
REFERENCE_AUGMENT = ("none", "one", "all")

#: What a protocol sets (explicit options override it). ``paper``: our reading of
#: Ma et al. (ECCV 2024), whose evaluation script is unreleased: 4096 points
#: (random), normalized per shape, PVD's approxmatch EMD, references augmented by
#: rotation and axis flip.
PROTOCOLS = {
    "default": {},
    "paper": {"points": 4096, "sampling": "random", "normalize": "bbox", "emd_variant": "approxmatch",
              "reference_augment": "one"},
}

_EMD_TEXT = {
    "w1": ("exact W1 (mean matched Euclidean distance): shortest augmenting paths from a dual certificate, "
           "each matching proven optimal by its potentials (else POT network simplex); x 10^2"),
    "w2sq": ("exact W2^2 (mean squared matched distance of the optimal one-to-one matching for squared costs), "
             "each matching proven optimal by its potentials (else POT network simplex); x 10^2"),
    "approxmatch": ("PVD's approxmatch (Fan et al.), an approximation: soft matching in 10 rounds, "
                    "sum(match x squared distance) / N, reference cloud first; x 10^2"),
}


@dataclass(frozen=True)
class BenchConfig:
    """The settings of a benchmark run; every report repeats them (:meth:`to_dict`)."""

    points: int = 4096  # points per house, as the paper
    sampling: str = "random"  # random | stratified
    seed: int = 0
    normalize: str = "bbox"  # bbox | none
    metrics: tuple[str, ...] = METRICS
    workers: int | None = None  # processes for exact distances (default: all cores)
    device: str = "cpu"  # cpu | cuda: CD (and approxmatch) in torch on that device
    cache: str | None = None  # folder for the pair-distance cache
    prune: bool = True  # lower-bound pruning (identical results, far fewer exact pairs)
    progress: bool = True
    emd_variant: str = "w1"  # w1 | w2sq | approxmatch (EMD_VARIANTS)
    approx_dtype: str = "float32"  # approxmatch's precision: float32 (as the CUDA kernel) | float64
    approx_check: int = 16  # pairs on which approxmatch is compared with exact w2sq (0: none)
    reference_augment: str = "none"  # none | one | all (REFERENCE_AUGMENT)
    protocol: str = "default"  # the protocol the settings started from (PROTOCOLS)
    scheduler: str | None = None  # a Dask scheduler (tcp://HOST:PORT, or local); None: the process pool
    connect_timeout: float = 30.0  # seconds to wait for the scheduler

    def to_dict(self) -> dict:
        """The settings, and the exact variant of each distance, as JSON values."""
        d = dataclasses.asdict(self)
        d["metrics"] = list(self.metrics)
        d["cd"] = "squared Euclidean, mean per direction, summed (PointFlow); x 10^3"
        d["emd"] = _EMD_TEXT[self.emd_variant]
        return d


def resolve_config(protocol: str = "default", **options) -> BenchConfig:
    """A :class:`BenchConfig` from a protocol and the options given explicitly.

    Parameters
    ----------
    protocol : str
        A key of :data:`PROTOCOLS`.
    **options
        BenchConfig fields; a None value means "not given" (the protocol's value,
        else the default, applies). Explicit values override the protocol's.

    Raises
    ------
    UsageError
        An unknown protocol, EMD variant or augmentation, or options that do not
        go together (one line each).
    """
    from housewire_data.format.errors import UsageError

    if protocol not in PROTOCOLS:
        raise UsageError(f"--protocol: unknown protocol {protocol!r} (known: {', '.join(PROTOCOLS)})")
    given = {k: v for k, v in options.items() if v is not None}
    values = {**PROTOCOLS[protocol], **given, "protocol": protocol}
    if values.get("emd_variant", "w1") not in EMD_VARIANTS:
        raise UsageError(f"--emd: unknown variant {values['emd_variant']!r} (known: {', '.join(EMD_VARIANTS)})")
    if values.get("reference_augment", "none") not in REFERENCE_AUGMENT:
        raise UsageError(f"--reference-augment: unknown {values['reference_augment']!r} "
                         f"(known: {', '.join(REFERENCE_AUGMENT)})")
    metrics = values.get("metrics", METRICS)
    if "emd_variant" in given and "emd" not in metrics:
        raise UsageError(f"--emd {given['emd_variant']} needs emd in --metrics (got {','.join(metrics)})")
    if "approx_dtype" in given and values.get("emd_variant", "w1") != "approxmatch":
        raise UsageError(f"--approx-dtype applies to --emd approxmatch only (EMD here: {values.get('emd_variant', 'w1')})")
    if values.get("approx_dtype", "float32") not in ("float32", "float64"):
        raise UsageError(f"--approx-dtype: unknown precision {values['approx_dtype']!r} (known: float32, float64)")
    if values.get("device", "cpu") != "cpu":
        try:
            import torch

            ok = torch.cuda.is_available()
        except ImportError:
            ok = False
        if not ok:
            raise UsageError(f"--device {values['device']}: no CUDA device is available here (use --device cpu)")
    if "metrics" in values:
        values["metrics"] = tuple(values["metrics"])
    return BenchConfig(**values)

"""One benchmark run, as ``hwire bench`` makes it: read the samples and the
reference split, score them, and gather what the report says (the config it
ran with, notes on invalid inputs and pruning, the novelty against a training
set), in a :class:`BenchReport` that prints and writes itself."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from housewire_data.format.errors import UsageError

from .evaluate import BenchConfig, evaluate
from .inputs import default_reference, load_wireframes
from .report import print_table, write_json, write_markdown

__all__ = ["BenchReport", "conventions", "library_versions", "run_bench"]


@dataclass
class BenchReport:
    """What one run measured and how.

    Attributes
    ----------
    metrics : dict
        The JSON ``metrics`` (the paper's units).
    config : dict
        The bench config, the inputs, the set sizes and library versions.
    notes : list of str
        Lines printed under the table.
    invalid : list of dict
        Samples and references left out, with the reason (references marked).
    info : dict
        Per distance: pairs in all, computed exactly, bounded.
    novelty : dict, optional
        With a training set: each sample's CD to its nearest training house.
    figures : list of Path
        The novelty pictures written.
    conventions : dict
        The passport: every convention the numbers depend on (:func:`conventions`).
    per_shape : dict
        Per distance, each shape's nearest decisions (:func:`.setmetrics.per_shape`).
    published : bool
        Print (and write) the paper's Table 1 rows under ours.
    extra : dict
        Further top-level JSON keys (``conditions`` and ``condition_checks``
        of ``--conditions``).
    """

    metrics: dict
    config: dict
    notes: list[str] = field(default_factory=list)
    invalid: list[dict] = field(default_factory=list)
    info: dict = field(default_factory=dict)
    novelty: dict | None = None
    figures: list[Path] = field(default_factory=list)
    conventions: dict = field(default_factory=dict)
    per_shape: dict = field(default_factory=dict)
    published: bool = False
    extra: dict = field(default_factory=dict)

    def _rows(self) -> list[tuple[str, dict]]:
        """The paper's rows, named and flagged where this run's protocol differs."""
        if not self.published:
            return []
        from .published import TABLE1, protocol_differences

        flag = " (paper's protocol; ours differs)" if protocol_differences(self.conventions) else " (paper)"
        return [(name + flag, row) for name, row in TABLE1.items()]

    def print(self, title: str = "hwire bench") -> None:
        print_table(self.metrics, title, self.notes, self._rows())

    def write_json(self, path: str | Path) -> None:
        extra = {"conventions": self.conventions, "per_shape": self.per_shape, **self.extra}
        if self.published:
            from .published import CITATION, TABLE1, protocol_differences

            extra["published"] = {"source": CITATION, "rows": TABLE1,
                                  "protocol_differs": protocol_differences(self.conventions)}
        write_json(path, self.metrics, self.config, self.invalid, self.info, self.novelty, extra)

    def write_markdown(self, path: str | Path) -> None:
        write_markdown(path, self.metrics, self.config, rows=self._rows(), passport=passport_line(self.conventions))


def library_versions(torch: bool = False) -> dict[str, str | None]:
    """The versions of the packages a result depends on (with ``torch``, torch's too)."""
    import importlib.metadata as md

    out = {}
    for pkg in ("housewire", "numpy", "scipy", "pot") + (("torch",) if torch else ()):
        try:
            out[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            out[pkg] = None
    return out


_AUGMENT_TEXT = {"none": "none", "one": "one seeded random copy of 8 (rotations by k x 90 degrees about z, "
                "with or without a mirror of x) per reference", "all": "all 8 copies (rotations by k x 90 degrees "
                "about z, with or without a mirror of x) per reference"}


def conventions(config: BenchConfig, n_samples: int, n_reference: int, info: dict) -> dict:
    """The conventions passport of a run: what its numbers depend on.

    Parameters
    ----------
    config : BenchConfig
    n_samples, n_reference : int
        Houses scored (references before augmentation).
    info : dict
        :func:`.evaluate.evaluate`'s info (its ``ties`` and the approxmatch check).

    Returns
    -------
    dict
        ``protocol``, ``cd``, ``emd_variant``, ``emd``, ``normalization``,
        ``points``, ``sampling``, ``seed``, ``reference_augmentation`` (and its
        description), ``n_samples``, ``n_reference``, ``n_reference_scored``,
        ``tie_rule``, ``tied_decisions`` (per distance), ``versions``, and with
        approxmatch its precision, argument order and ``approxmatch_vs_w2sq``.
    """
    d = config.to_dict()
    copies = {"none": 1, "one": 1, "all": 8}[config.reference_augment]
    out = {"protocol": config.protocol, "cd": d["cd"], "emd_variant": config.emd_variant, "emd": d["emd"],
           "normalization": config.normalize, "points": config.points, "sampling": config.sampling,
           "seed": config.seed, "reference_augmentation": config.reference_augment,
           "reference_augmentation_text": _AUGMENT_TEXT[config.reference_augment], "n_samples": n_samples,
           "n_reference": n_reference, "n_reference_scored": n_reference * copies,
           "tie_rule": "lowest index (references first in the union)",
           "tied_decisions": {m: i["ties"] for m, i in info.items() if "ties" in i},
           "versions": library_versions(torch=config.emd_variant == "approxmatch" or config.device != "cpu")}
    if config.emd_variant == "approxmatch" and "emd" in config.metrics:
        out["approxmatch"] = {"dtype": config.approx_dtype, "device": config.device,
                              "argument_order": "reference-sample pairs: reference first; reference-reference and "
                                                "sample-sample: full matrices, not symmetrized (PVD compute_all_metrics)"}
        if "approxmatch_vs_w2sq" in info.get("emd", {}):
            out["approxmatch_vs_w2sq"] = info["emd"]["approxmatch_vs_w2sq"]
    return out


def passport_line(c: dict) -> str:
    """The passport in one line, for under a table."""
    if not c:
        return ""
    emd = c["emd_variant"] + (f" ({c['approxmatch']['dtype']})" if "approxmatch" in c else "")
    ties = sum(sum(t.values()) for t in c["tied_decisions"].values())
    versions = ", ".join(f"{k} {v}" for k, v in c["versions"].items() if v)
    return (f"Conventions: protocol {c['protocol']}; CD squared, mean per direction, summed (x10^3); EMD {emd} (x10^2); "
            f"{c['normalization']} normalization; {c['points']} points, {c['sampling']} sampling, seed {c['seed']}; "
            f"reference augmentation {c['reference_augmentation']}; {c['n_samples']} samples vs "
            f"{c['n_reference_scored']} references; ties to the lowest index ({ties} tied decisions); {versions}.")


def _samples_model(samples: Path) -> str | None:
    """The model that sampled a samples folder (its manifest's), None for other inputs."""
    from housewire_data.format.samples import is_samples_folder, read_samples_manifest

    return read_samples_manifest(samples).model if is_samples_folder(samples) else None


def run_bench(samples: str | Path, reference: str | Path | None = None, split: str = "test",
              config: BenchConfig = BenchConfig(), novelty_train: str | Path | None = None,
              novelty_dir: str | Path = "novelty", novelty_show: int = 4, render: Callable | None = None,
              published: bool = False) -> BenchReport:
    """Score the houses at ``samples`` against ``reference``'s ``split``.

    Parameters
    ----------
    samples, reference : path
        Any housewire input; ``reference`` defaults to the dataset the
        samples' manifest names, else ``./dataset``.
    novelty_train : path, optional
        A dataset whose train split each sample is compared with (CD to the
        nearest training house); its pictures go to ``novelty_dir``, drawn by
        ``render`` (:func:`housewire_data.views.render.render_houses`).
    published : bool
        Show the paper's Table 1 rows under ours (flagged where the protocols differ).
    """
    samples = Path(samples)
    reference = Path(reference) if reference is not None else default_reference(samples)
    gen = load_wireframes(samples)
    ref = load_wireframes(reference, split=split)
    if not len(gen):
        raise UsageError(f"{samples}: no valid samples ({len(gen.invalid)} invalid)")
    if not len(ref):
        raise UsageError(f"{reference}: no reference houses in split {split!r}")
    result, info = evaluate(gen.houses, ref.houses, config)
    shapes = {m.upper(): i.pop("per_shape") for m, i in info.items()}
    passport = conventions(config, len(gen), len(ref), info)
    for i in info.values():
        i.pop("ties", None)
    cfg = {**config.to_dict(), "samples": str(samples), "reference": str(reference), "split": split,
           "n_samples": len(gen), "n_reference": len(ref), "versions": library_versions(),
           "model": _samples_model(samples)}
    notes = [f"{len(gen)} samples scored against {len(ref)} reference houses ({reference}, split {split})."]
    if gen.invalid:
        notes.append(f"{len(gen.invalid)} invalid samples left out (listed in --json); first: "
                     f"{gen.invalid[0]['file']}: {gen.invalid[0]['reason']}")
    for m, i in info.items():
        if m == "emd" and config.emd_variant == "approxmatch":
            notes.append(f"approxmatch EMD (PVD's, {config.approx_dtype}, not a metric): all {i['pairs_total']} "
                         "ordered pairs computed, none pruned")
            check = i.get("approxmatch_vs_w2sq")
            if check:
                notes.append(f"approxmatch / exact w2sq on {check['pairs']} reference-sample pairs: median "
                             f"{check['median']:.3f}, max {check['max']:.3f}")
            continue
        bounded = "".join(f", {v} bounded by the {k} certificate" for k, v in i.get("pairs_bounded", {}).items())
        name = "" if m != "emd" else f" ({config.emd_variant})"
        notes.append(f"exact {m.upper()}{name}: {i['pairs_computed']} of {i['pairs_total']} pairs computed "
                     f"(the rest pruned or cached{bounded})")
    if published:
        from .published import CITATION, protocol_differences

        diff = protocol_differences(passport)
        notes.append(f"paper rows: {CITATION}" + (f"; protocol differs: {', '.join(diff)}" if diff else
                                                   "; same protocol as ours, as we read it"))
    notes.append(passport_line(passport))
    report = BenchReport(result, cfg, notes, gen.invalid + [dict(x, reference=True) for x in ref.invalid], info,
                         conventions=passport, per_shape=shapes, published=published)
    if novelty_train is not None:
        from .novelty import novelty, novelty_figures

        if render is None:
            raise UsageError("novelty pictures need a render function (housewire_data.views.render.render_houses)")
        train = load_wireframes(novelty_train, split="train")
        nov = novelty(gen.houses, train.houses, config)
        report.figures = novelty_figures(nov, gen.houses, train.houses, novelty_dir, render, novelty_show)
        nov["samples"] = gen.names
        report.novelty = nov
        notes.append(f"novelty: median CD to the nearest of {len(train)} training houses "
                     f"{np.median(nov['cd_x1e3']):.3f} x 10^3; wrote {', '.join(map(str, report.figures))}")
    return report

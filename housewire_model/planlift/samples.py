"""``hwire sample`` for a PlanLift checkpoint: plans drawn, raised by the
builder, written as every model's samples folder (``OUT/00000.npz`` ...,
``OUT/v1/``, ``OUT/manifest.json``; :mod:`housewire_model.generate`).

House ``i`` is raised with :class:`~housewire_data.build.house.BuildParams`
of ``seed`` and ``roof`` as plan ``i``: its wall height from
``default_rng([seed, i])``, a ``mixed`` roof from ``default_rng([seed, i, 1])``,
as ``hwire build-dataset --seed SEED --roof ROOF`` raises plan ``i``. A
condition's roof style is the builder's parameter for that house, its room
program and footprint the sampler's mask (:mod:`.grammar`).
A sequence whose plan the builder cannot raise is listed in the manifest's
``invalid`` with the builder's reason, and not written.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from housewire_data.build.house import BuildParams
from housewire_data.build.image import write_outlines_image
from housewire_data.format.dataset import write_dataset
from housewire_data.format.errors import UsageError
from housewire_data.format.house import HouseSet
from housewire_data.format.published import write_official_file
from housewire_data.format.samples import SAMPLES_SPLIT, SamplesManifest, write_samples_manifest

from .config import MODEL, STAGE, PlanLiftConfig

__all__ = ["ROOF_CHOICES", "is_planlift_checkpoint", "resolve_planlift", "build_planlift", "sample_planlift"]

#: ``--roof`` choices (the builder's).
ROOF_CHOICES = ("hip", "gable", "mansard", "mixed")


def resolve_planlift(path: str | Path) -> Path | None:
    """The checkpoint file of a PlanLift run directory (``planlift/last.pt``), a file as it is; None for a
    folder that is not a PlanLift run."""
    p = Path(path)
    if p.is_dir():
        return p / STAGE / "last.pt" if (p / STAGE / "last.pt").is_file() else None
    return p


def is_planlift_checkpoint(path: str | Path) -> bool:
    """Whether ``path`` (a run directory or a checkpoint file) is PlanLift's."""
    from ..checkpoint import load_checkpoint

    p = resolve_planlift(path)
    if p is None or not p.is_file():
        return False
    return load_checkpoint(p)["kind"] == STAGE


def build_planlift(ck: dict[str, Any], device="cpu"):
    """The plan transformer of a checkpoint, in eval mode: ``(config, model)``."""
    from .model import PlanTransformer

    cfg = PlanLiftConfig.from_dict(ck["config"])
    model = PlanTransformer(cfg.plan)
    model.load_state_dict({k: v.float() if v.is_floating_point() else v for k, v in ck["model"].items()})
    return cfg, model.to(device).eval()


def _prepare(conditions, n: int, roof: str | None):
    """Per sample: the condition's dict (or None), the rooms it asks, the roof style."""
    from housewire_data.condition import Condition

    if conditions is None:
        dicts = [None] * n
    else:
        conditions = list(conditions)
        if len(conditions) not in (1, n):
            raise UsageError(f"{len(conditions)} conditions for {n} samples: give one, or one per sample")
        dicts = [c if c is None or isinstance(c, dict) else c.to_dict() for c in conditions]
        dicts = dicts * n if len(dicts) == 1 else dicts
    asked, roofs, footprints = [], [], []
    for d in dicts:
        c = Condition.from_dict(d) if d is not None else Condition()
        if roof is not None and c.roof is not None and c.roof != roof:
            raise UsageError(f"--roof {roof} and a condition asking for a {c.roof} roof: give one of them")
        asked.append(dict(c.rooms) or None)
        roofs.append(c.roof or roof or "hip")
        footprints.append(c.footprint)
    return dicts, asked, roofs, footprints


def sample_planlift(checkpoint: str | Path, n: int, out: str | Path, temperature: float = 1.0,
                    top_k: int | None = None, top_p: float | None = None, seed: int = 0, batch: int = 16,
                    device: str | None = None, cache: bool = True, progress: bool = True, overwrite: bool = False,
                    conditions=None, roof: str | None = None, max_tokens: int | None = None,
                    plans: str | Path | None = None, redraws: int = 0):
    """Sample ``n`` houses into ``out`` (see the module docstring); returns a
    :class:`housewire_model.generate.SampleReport`.

    Batch ``k`` draws from a generator seeded with ``(seed, k)`` (as every
    model's sampler): the same checkpoint, seed and batch size give the same
    bytes. ``roof`` (``hip``, ``gable``, ``mansard``, ``mixed``; None: hip,
    the default of ``build-dataset``) is the builder's roof style for every
    house; ``conditions``, one condition or one per sample
    (:class:`~housewire_data.condition.Condition` or its dict).
    ``max_tokens`` ends every sequence by that many tokens (a plan cut short
    is an invalid sample). ``plans``, a folder: also each raised house's plan
    as an RPLAN image ``plans/INDEX.png``
    (:func:`housewire_data.build.image.write_outlines_image`), which
    ``hwire build-dataset plans --seed SEED --roof ROOF`` builds into the
    same houses (a condition's roof aside). ``redraws``: a sequence the
    grammar cut short is drawn again from the outline it got stuck in, up to
    that many times (:func:`~.sample.sample_plan_tokens`); the manifest's
    ``redraws`` lists what each house took (0 draws none: the model's own
    rate of whole plans).
    """
    import time

    import torch
    from tqdm.auto import tqdm

    from ..checkpoint import load_checkpoint
    from ..generate import SampleReport, _prepare_out
    from .lift import lift_plan
    from .sample import sample_plan_tokens

    t0 = time.perf_counter()
    if roof is not None and roof not in ROOF_CHOICES:
        raise UsageError(f"--roof {roof!r}: expected one of {', '.join(ROOF_CHOICES)}")
    path = resolve_planlift(checkpoint)
    if path is None:
        raise UsageError(f"{checkpoint}: a folder without {STAGE}/last.pt; not a PlanLift run directory")
    ck = load_checkpoint(path, kind=STAGE)
    device = device or ("cuda" if torch.cuda.is_available() else "cpu")
    cfg, model = build_planlift(ck, device)
    dicts, asked, roofs, footprints = _prepare(conditions, n, roof)
    out = Path(out)
    _prepare_out(out, overwrite)
    if plans is not None:
        if Path(plans).exists() and any(Path(plans).glob("*.png")) and not overwrite:
            raise UsageError(f"{plans}: already holds plans; pass --overwrite to replace them, or choose another")
        Path(plans).mkdir(parents=True, exist_ok=True)
        for old in Path(plans).glob("*.png"):
            old.unlink()
    rows: list[tuple[int, int, np.ndarray]] = []
    redrawn: list[int] = []
    bar = tqdm(total=n, desc="sample", unit="house", disable=not progress)
    k = 0
    while len(rows) < n:
        b = min(batch, n - len(rows))
        g = torch.Generator(device=device).manual_seed(int(np.random.SeedSequence([seed, k]).generate_state(1)[0]))
        first = len(rows)
        used: list[int] = []
        seqs = sample_plan_tokens(model, b, g, temperature, top_k, top_p, asked[first:first + b], cache, device,
                                  max_tokens, redraws, used, footprints[first:first + b])
        rows += [(k, i, s) for i, s in enumerate(seqs)]
        redrawn += used
        bar.update(b)
        k += 1
    bar.close()
    houses, files, invalid, written_conditions = [], [], [], []
    for index, (k, i, seq) in enumerate(rows):
        lifted = lift_plan(seq, index, BuildParams(seed=seed, roof=roofs[index]))
        cond = {} if conditions is None else {"condition": dicts[index]}
        if lifted.house is None:
            invalid.append({"index": index, "batch": k, "row": i, "tokens": int(len(seq)), "reason": lifted.problem,
                            **cond})
            continue
        if plans is not None:
            write_outlines_image(Path(plans) / f"{index}.png", *lifted.plan.as_builder_input())
        files.append(f"{index:05d}.npz")
        write_official_file(out / files[-1], lifted.house.vertices, lifted.house.lines)
        houses.append(lifted.house)
        if conditions is not None:
            written_conditions.append(dicts[index])
    write_dataset(out / "v1", {SAMPLES_SPLIT: HouseSet.from_houses(houses, "semantic")},
                  parameters={"checkpoint": str(path.resolve()), "seed": seed})
    extra = {"roof": roof or "hip", "top_p": top_p, **({"redraws": redrawn} if redraws else {}), **({"plans": str(Path(plans).resolve())} if plans else {})}
    manifest = SamplesManifest(
        checkpoint=str(path.resolve()), step=int(ck["step"]), config=ck["config"], dataset=ck.get("dataset"),
        split=ck.get("split", "train"), seed=seed, temperature=temperature, top_k=top_k, batch=batch,
        requested=n, files=files, invalid=invalid, model=MODEL, extra=extra,
        **({"conditions": written_conditions} if conditions is not None else {}),
    )
    write_samples_manifest(out, manifest)
    return SampleReport(out, len(houses), invalid, time.perf_counter() - t0)

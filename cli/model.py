"""The model commands: ``hwire train``, ``hwire pack`` (``hwire sample`` is in
:mod:`.sample`), thin commands over :mod:`housewire_model`."""

from __future__ import annotations

from pathlib import Path

import click

from .progress import show_progress

__all__ = ["train_group", "pack_cmd", "DEFAULT_RUNS"]

DEFAULT_RUNS = Path("runs")


_TRAIN_OPTIONS = [
    click.option("--data", "data", type=click.Path(path_type=Path), default=Path("dataset"), show_default=True,
                 help="Format v1 dataset to train on (its train split)."),
    click.option("-o", "--out", type=click.Path(path_type=Path), default=None,
                 help="Run directory (default: runs/CONFIG-NAME)."),
    click.option("--model", "model", type=click.Choice(["3dwire", "meshgpt", "polygen", "planlift"]), default="3dwire",
                 show_default=True, help="The paper's model, or one of its baselines (docs/model.md)."),
    click.option("--config", "config", default="tiny", show_default=True,
                 help="Preset (tiny, paper; small for 3dwire and planlift) or a TOML/YAML file."),
    click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE",
                 help="Override a setting, e.g. --set autoencoder.dim=128 (repeatable)."),
    click.option("--steps", type=click.IntRange(min=1), default=None,
                 help="Steps of each stage run (overrides the config)."),
    click.option("--resume", is_flag=True,
                 help="Continue the run in OUT from its last checkpoint, with its saved config."),
    click.option("--device", default=None, help="cpu, cuda, cuda:1 ... (default: cuda when available)."),
    click.option("--quiet", "-q", is_flag=True, help="No progress bar."),
    click.option("--conditional", is_flag=True, help="3dwire: room-type tokens and a condition (rooms, roof, "
                 "footprint) as prefix embeddings, with condition dropout for guidance; each segment also reads "
                 "the rooms still to come (transformer.remaining_counts)."),
]


def _train_options(f):
    for option in reversed(_TRAIN_OPTIONS):  # click lists options in decoration order, bottom up
        f = option(f)
    return f


def _setup(config: str, overrides, out, resume: bool, model: str = "3dwire", stage: str | None = None,
           conditional: bool = False, init: Path | None = None):
    from housewire_data.format.errors import UsageError
    from housewire_model.config import PRESETS, ModelConfig, apply_overrides, load_config

    if conditional and model != "3dwire":
        raise UsageError("--conditional is for the reference model (--model 3dwire)")
    if conditional:
        # first, so that the user's --set has the last word (transformer.remaining_counts=false: the prefix alone)
        overrides = ["transformer.conditional=true", "transformer.room_tokens=true", "transformer.remaining_counts=true",
                     *overrides]
    if init is not None:  # the starting transformer's config, then the overrides
        from housewire_model.checkpoint import load_checkpoint

        cfg = apply_overrides(ModelConfig.from_dict(load_checkpoint(init, kind="transformer")["config"]), overrides)
        return cfg, out if out is not None else DEFAULT_RUNS / f"{Path(init).stem}-init"
    cfg = load_config(config, overrides, model)
    if stage is not None and stage not in cfg.stages:
        raise UsageError(f"hwire train {stage}: not a stage of {cfg.model}; "
                         f"train it with hwire train --model {cfg.model}")
    name = cfg.name if config in PRESETS[model] else Path(config).stem
    if cfg.model != "3dwire" and config in PRESETS[model]:
        name = f"{cfg.model}-{name}"
    out = out if out is not None else DEFAULT_RUNS / name
    if resume and overrides and any((out / s / "last.pt").exists() for s in cfg.stages):
        click.echo("note: --resume continues the run's saved config; --set is ignored (only --steps applies)", err=True)
    return cfg, out


def _rank() -> int:
    import os

    return int(os.environ.get("RANK", "0"))


def _steps(result) -> str:
    """'step N, S s/step', without the time when this call trained no step (a finished run resumed)."""
    import math

    t = result.seconds_per_step
    return f"step {result.step}" + ("" if math.isnan(t) else f", {t:.3f} s/step")


def _report_autoencoder(result) -> None:
    import json

    if _rank() != 0:
        return
    m = json.loads((result.checkpoint.parent / "metrics.json").read_text())
    click.echo(f"autoencoder: {result.checkpoint} ({_steps(result)}): "
               f"exact bins {m['exact_bins']:.2%}, mean vertex error {m['vertex_error']:.4f}, "
               f"codebook usage {m['codebook_usage']:.1%} on {m['houses']} training houses")


def _report_transformer(result, stage: str = "transformer", last_stage: bool = True) -> None:
    if _rank() != 0:
        return
    last = result.last
    click.echo(f"{stage}: {result.checkpoint} ({_steps(result)})"
               + (f": loss {last['loss']:.4f}, token accuracy {last['accuracy']:.2%}" if last else ""))
    if last_stage:
        click.echo(f"next: hwire sample --checkpoint {result.checkpoint} -n 16 -o samples")


@click.group("train", invoke_without_command=True)
@_train_options
@click.pass_context
def train_group(ctx, data, out, model, config, overrides, steps, resume, device, quiet, conditional):
    """Train a model: the reference model (the autoencoder, then the
    transformer on the frozen EMA autoencoder; or one stage: ``hwire train
    autoencoder``, ``hwire train transformer --autoencoder CKPT``), or a
    baseline (``--model meshgpt``: the same two stages; ``--model polygen``:
    the vertex model, then the segment model; ``--model planlift``: one stage,
    a transformer over floor plans that the builder raises).

    With no options: the tiny preset on ./dataset into runs/tiny (runs/MODEL-tiny
    for a baseline). For several GPUs: torchrun --nproc_per_node N -m hwire train ...
    """
    if ctx.invoked_subcommand is not None:
        return
    if model == "planlift":
        return _train_planlift(data, out, config, overrides, steps, resume, device, quiet, conditional)
    from housewire_model.train import finish_distributed, train

    cfg, out = _setup(config, overrides, out, resume, model, conditional=conditional)
    first, last = train(data, out, cfg, resume=resume, device=device, progress=show_progress(quiet), steps=steps)
    finish_distributed()
    if cfg.model == "polygen":
        _report_transformer(first, "vertex", last_stage=False)
        _report_transformer(last, "segment")
    else:
        _report_autoencoder(first)
        _report_transformer(last)


def _train_planlift(data, out, config, overrides, steps, resume, device, quiet, conditional):
    """``hwire train --model planlift``: its one stage (OUT/planlift/last.pt)."""
    from housewire_data.format.errors import UsageError
    from housewire_model.planlift.config import PLANLIFT_PRESETS, STAGE, load_planlift_config
    from housewire_model.planlift.train import train_planlift
    from housewire_model.train import finish_distributed

    if conditional:
        raise UsageError("--conditional is for the reference model (--model 3dwire); planlift obeys a condition "
                         "by construction (hwire sample --condition)")
    cfg = load_planlift_config(config, overrides)
    out = out if out is not None else DEFAULT_RUNS / (f"planlift-{cfg.name}" if config in PLANLIFT_PRESETS
                                                      else Path(config).stem)
    if resume and overrides and (out / STAGE / "last.pt").exists():
        click.echo("note: --resume continues the run's saved config; --set is ignored (only --steps applies)", err=True)
    result = train_planlift(data, out, cfg, resume=resume, device=device, progress=show_progress(quiet), steps=steps)
    finish_distributed()
    _report_transformer(result, STAGE)


@train_group.command("autoencoder")
@_train_options
def train_autoencoder_cmd(data, out, model, config, overrides, steps, resume, device, quiet, conditional):
    """Train the autoencoder alone (OUT/autoencoder/last.pt)."""
    from housewire_model.train import finish_distributed, train_autoencoder

    cfg, out = _setup(config, overrides, out, resume, model, "autoencoder", conditional)
    result = train_autoencoder(data, out, cfg, resume=resume, device=device, progress=show_progress(quiet), steps=steps)
    finish_distributed()
    _report_autoencoder(result)


@train_group.command("transformer")
@_train_options
@click.option("--autoencoder", "autoencoder", type=click.Path(path_type=Path), default=None,
              help="Autoencoder checkpoint (frozen; its EMA weights).")
@click.option("--init", "init", type=click.Path(path_type=Path), default=None,
              help="Instead of --autoencoder: a transformer checkpoint to start from (its frozen autoencoder, its "
              "config and weights; --conditional extends them).")
def train_transformer_cmd(data, out, model, config, overrides, steps, resume, device, quiet, conditional, autoencoder,
                          init):
    """Train the transformer alone on a trained autoencoder (OUT/transformer/last.pt)."""
    from housewire_data.format.errors import UsageError
    from housewire_model.train import finish_distributed, train_transformer

    if autoencoder is not None and init is not None:
        raise UsageError("hwire train transformer: give --autoencoder CKPT or --init CKPT, not both")
    if autoencoder is None and init is None and not (resume and (Path(out) / "transformer" / "last.pt").exists()):
        raise UsageError("hwire train transformer: give --autoencoder CKPT or --init CKPT (a --resume of a run "
                         "that has transformer/last.pt needs neither: its checkpoint carries its autoencoder)")
    cfg, out = _setup(config, overrides, out, resume, model, "transformer", conditional, init)
    result = train_transformer(data, out, cfg, autoencoder, resume=resume, device=device, progress=show_progress(quiet),
                               steps=steps, init=init)
    finish_distributed()
    _report_transformer(result)


@click.command("pack")
@click.argument("checkpoint", type=click.Path(path_type=Path))
@click.option("-o", "--out", type=click.Path(path_type=Path), required=True, help="The packed checkpoint to write.")
@click.option("--float32", "full", is_flag=True, help="Keep float32 weights (default: float16).")
@click.option("--note", "notes", multiple=True, metavar="KEY=VALUE", help="Recorded in the checkpoint (repeatable).")
def pack_cmd(checkpoint, out, full, notes):
    """Pack a final-stage CHECKPOINT (a transformer's; polygen's segment model's; planlift's) to share: no optimizer,
    float16 weights, the dataset's build parameters and both stages' training summary inside.
    ``hwire sample --checkpoint OUT`` reads it like any checkpoint."""
    from housewire_model.checkpoint import pack_checkpoint

    pairs = {}
    for n in notes:
        if "=" not in n:
            raise click.BadParameter(f"{n!r}: expected KEY=VALUE", param_hint="--note")
        k, v = n.split("=", 1)
        pairs[k.strip()] = v.strip()
    info = pack_checkpoint(checkpoint, out, half=not full, notes=pairs)
    click.echo(f"wrote {out} ({out.stat().st_size / 1e6:.1f} MB, {info['weights']} weights, step {info['step']})")

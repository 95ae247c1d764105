"""PlanLift's configuration: the plan transformer's sizes and its one
training stage, with presets (``tiny`` for tests and the demo, ``small``
for the shipped checkpoint) that a TOML/YAML file or ``--set key=value``
options override, as for the other models (:mod:`housewire_model.config`).
The full config is stored in every checkpoint."""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from housewire_data.format.errors import UsageError

from ..config import TrainConfig, _read_config_file, _update, apply_overrides

__all__ = ["MODEL", "STAGE", "PlanModelConfig", "PlanLiftConfig", "PLANLIFT_PRESETS", "load_planlift_config"]

#: The model's name for ``hwire train --model``.
MODEL = "planlift"
#: Its one stage (the run directory's ``planlift/last.pt``).
STAGE = "planlift"


@dataclass
class PlanModelConfig:
    dim: int = 256
    depth: int = 8  # causal decoder layers
    heads: int = 8
    dim_head: int = 32
    ff_mult: int = 4
    dropout: float = 0.0
    max_tokens: int = 256  # a plan's sequence, end token included (synthetic plans: 27 to 70)
    max_corners: int = 64  # corners of one outline (its index embedding)
    max_rooms: int = 24  # rooms of one plan (the outline embedding)
    occupancy: bool = False  # read the free space after each token (planlift/occupancy.py; an ablation, docs/model.md)


@dataclass
class PlanLiftConfig:
    name: str = "paper"
    model: str = MODEL
    plan: PlanModelConfig = field(default_factory=PlanModelConfig)
    train_planlift: TrainConfig = field(default_factory=lambda: TrainConfig(lr=3e-4, augment=True))

    @property
    def stages(self) -> tuple[str, ...]:
        return (STAGE,)

    def to_dict(self) -> dict[str, Any]:
        return json.loads(json.dumps(dataclasses.asdict(self)))

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "PlanLiftConfig":
        cfg = cls()
        _update(cfg, d, "")
        return cfg


def _tiny() -> PlanLiftConfig:
    return PlanLiftConfig(
        name="tiny", plan=PlanModelConfig(dim=128, depth=3, heads=4, dim_head=32),
        train_planlift=TrainConfig(lr=1e-3, warmup_steps=50, steps=2000, checkpoint_every=200, batch_size=16),
    )


def _small() -> PlanLiftConfig:
    """The shipped checkpoint's: about 1 M weights, 2,500 steps of 32 plans (0.22 s of one CPU core a step,
    9 minutes of CPU in all); ``augment``: the 8 symmetries of the grid, drawn per plan and epoch."""
    return PlanLiftConfig(
        name="small", plan=PlanModelConfig(dim=128, depth=4, heads=4, dim_head=32),
        train_planlift=TrainConfig(lr=1e-3, warmup_steps=200, steps=2500, checkpoint_every=250, snapshot_every=500,
                                   batch_size=32),
    )


#: Presets by name.
PLANLIFT_PRESETS = {"paper": PlanLiftConfig, "small": _small, "tiny": _tiny}


def load_planlift_config(spec: str | Path = "tiny", overrides: Mapping[str, Any] | list[str] = ()) -> PlanLiftConfig:
    """A preset name or a TOML/YAML file (``preset = "tiny"`` names its base,
    default ``paper``), then ``overrides`` (dotted keys)."""
    spec = str(spec)
    if spec in PLANLIFT_PRESETS:
        cfg = PLANLIFT_PRESETS[spec]()
    else:
        path = Path(spec)
        if not path.is_file():
            raise UsageError(f"{path}: no such config file and no preset of that name "
                             f"(presets of planlift: {', '.join(PLANLIFT_PRESETS)})")
        d = _read_config_file(path)
        base = str(d.pop("preset", "paper"))
        if base not in PLANLIFT_PRESETS:
            raise UsageError(f"{path}: unknown preset {base!r} (presets of planlift: {', '.join(PLANLIFT_PRESETS)})")
        if d.pop("model", MODEL) != MODEL:
            raise UsageError(f"{path}: a config of another model; hwire train --model planlift reads planlift's")
        cfg = PLANLIFT_PRESETS[base]()
        try:
            _update(cfg, d, "")
        except UsageError as e:
            raise UsageError(f"{path}: {e}") from None
    return apply_overrides(cfg, overrides)

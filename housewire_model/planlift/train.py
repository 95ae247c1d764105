"""Training PlanLift: its one stage, ``OUT/planlift/``, with the other models'
loop (:func:`housewire_model.train._loop`: AdamW, warm-up and cosine
schedule, clipping, atomic checkpoints every ``checkpoint_every`` steps,
``log.csv``, exact resume).

The plans are read from the dataset's houses (:func:`~.outlines.house_outlines`:
the floor rings of the exterior and room prisms, and ``room_type``); a house
whose plan does not fit (more tokens than ``plan.max_tokens``, more rooms than
``plan.max_rooms``, an outline of more corners than ``plan.max_corners``) is
left out and counted. Batches are a function of ``(seed, step)`` as the other
models' (:class:`housewire_model.data.HouseLoader`'s permutation per epoch);
with ``augment`` each plan is turned by one of the grid's 8 symmetries, drawn
from ``default_rng([seed, epoch, index])``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from housewire_data.format.dataset import read_dataset
from housewire_data.format.errors import HousewireError, UsageError
from housewire_data.format.files import atomic_write_bytes

from ..data import batch_indices
from .config import STAGE, PlanLiftConfig, PlanModelConfig
from .outlines import PlanOutlines, house_outlines, transform_plan
from .tokens import END, plan_tokens

__all__ = ["PlanData", "load_plans", "train_planlift"]


def _fits(plan: PlanOutlines, cfg) -> bool:
    n = len(plan_tokens(plan))
    return (n <= cfg.max_tokens and len(plan.rooms) <= cfg.max_rooms
            and max(len(xy) for xy in [plan.exterior, *[r for r, _ in plan.rooms]]) <= cfg.max_corners)


def load_plans(dataset: str | Path, split: str, cfg) -> tuple[list[PlanOutlines], dict[str, int]]:
    """The plans of a split's houses that fit the model (``cfg``: a
    :class:`~.config.PlanModelConfig`), and the counts left out: ``not_a_plan``
    (walls that are not prisms on the pixel grid), ``too_long``."""
    houses = read_dataset(dataset, split=split)
    plans, skipped = [], {"not_a_plan": 0, "too_long": 0}
    for h in houses:
        try:
            p = house_outlines(h)
        except HousewireError:
            skipped["not_a_plan"] += 1
            continue
        if not _fits(p, cfg):
            skipped["too_long"] += 1
            continue
        plans.append(p)
    return plans, skipped


@dataclass
class PlanData:
    """Deterministic batches of plans: ``batch(step)`` is (tokens (B, T), mask (B, T), features), padded
    with END; ``features`` (with ``model``'s ``occupancy``; else None) the state after each token
    (:func:`~.occupancy.sequence_features`, as :func:`~.model.features_tensor`: ``runs`` (B, T, 4),
    ``closes`` (B, T), ``occupancy`` (B, T, N_OCC))."""

    plans: list[PlanOutlines]
    batch_size: int
    seed: int = 0
    augment: bool = False
    rank: int = 0
    world: int = 1
    model: PlanModelConfig | None = None

    def __post_init__(self):
        self._perm: dict[int, np.ndarray] = {}

    def indices(self, step: int) -> list[tuple[int, int]]:
        """(epoch, plan index) of each plan of this process's batch at ``step`` (as :class:`HouseLoader`)."""
        return batch_indices(len(self.plans), step, self.batch_size, self.seed, self.rank, self.world, self._perm)

    def sequences(self, step: int) -> list[np.ndarray]:
        out = []
        for epoch, i in self.indices(step):
            plan = self.plans[i]
            if self.augment:
                k = int(np.random.default_rng([self.seed, epoch, i]).integers(8))
                try:
                    plan = transform_plan(plan, k)
                except HousewireError:  # turned off the grid: the plan as it is
                    pass
            out.append(plan_tokens(plan))
        return out

    def batch(self, step: int, device="cpu"):
        import torch

        seqs = self.sequences(step)
        T = max(len(s) for s in seqs)
        tok = np.full((len(seqs), T), END, np.int64)
        mask = np.zeros((len(seqs), T), bool)
        for b, s in enumerate(seqs):
            tok[b, : len(s)] = s
            mask[b, : len(s)] = True
        tok, mask = torch.from_numpy(tok).to(device), torch.from_numpy(mask).to(device)
        features = None
        if self.model is not None and self.model.occupancy:
            from .model import sequence_features_tensor

            features = sequence_features_tensor(tok, self.model)
        return tok, mask, features


def train_planlift(dataset: str | Path, out: str | Path, cfg: PlanLiftConfig, resume: bool = False, device=None,
                   stop_at: int | None = None, progress: bool = True, split: str = "train",
                   steps: int | None = None):
    """Train PlanLift on ``dataset``'s split into ``out/planlift/`` (``last.pt``,
    ``log.csv``, ``metrics.json``). ``stop_at``, ``resume`` and ``steps`` as
    for :func:`housewire_model.train.train_autoencoder`: ``resume`` continues
    with the checkpoint's config (``cfg`` is then ignored), ``steps`` sets
    the total steps. Returns a :class:`~housewire_model.train.StageResult`."""
    import dataclasses

    import torch

    from ..train import _device, _dist, _loop, _stage_dir
    from .model import PlanTransformer

    rank, world, local_rank = _dist()
    device = _device(device, local_rank)
    stage_dir, state = _stage_dir(Path(out), STAGE, resume)
    dataset = Path(dataset).resolve()
    if state is not None:
        cfg = PlanLiftConfig.from_dict(state["config"])
    if steps is not None:
        cfg = dataclasses.replace(cfg, train_planlift=dataclasses.replace(cfg.train_planlift, steps=steps))
    tcfg = cfg.train_planlift
    plans, skipped = load_plans(dataset, split, cfg.plan)
    if not plans:
        raise UsageError(f"{dataset}: split {split!r} holds no plans to train on "
                         f"({skipped['not_a_plan']} houses not raised from a plan, {skipped['too_long']} too long)")
    data = PlanData(plans, tcfg.batch_size, tcfg.seed, tcfg.augment, rank, world, cfg.plan)
    torch.manual_seed(tcfg.seed)  # the initial weights: a function of the seed
    model = PlanTransformer(cfg.plan).to(device)
    if state is not None:
        model.load_state_dict(state["model"])

    def step_fn(m, step):
        tokens, mask, features = data.batch(step, device)
        res = m(tokens, mask, features)
        return res.loss, {"accuracy": res.accuracy}

    def payload():
        return {"kind": STAGE, "config": cfg.to_dict(), "dataset": str(dataset), "split": split,
                "plans": len(plans), "skipped": skipped, "model": model.state_dict()}

    result = _loop(kind=STAGE, model=model, ema=None, step_fn=step_fn, tcfg=tcfg, stage_dir=stage_dir,
                   payload=payload, resume_state=state, device=device, world=world, rank=rank, stop_at=stop_at,
                   progress=progress)
    if rank == 0:
        metrics = {k: v for k, v in result.last.items() if k != "step"}
        atomic_write_bytes(stage_dir / "metrics.json", (json.dumps(
            {"step": result.step, "plans": len(plans), **{f"skipped_{k}": v for k, v in skipped.items()},
             **metrics}, indent=2) + "\n").encode())
    return result

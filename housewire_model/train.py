"""Training of every model's stages: for 3dwire and meshgpt the autoencoder,
then the transformer on the frozen EMA autoencoder; for polygen the vertex
model, then the segment model (whose checkpoint carries the vertex model).

AdamW with linear warm-up then a cosine decay to a tenth of the peak rate,
gradient clipping, an EMA of the autoencoder, bf16 autocast on CUDA. Batches
are a function of ``(seed, step)`` (:class:`~housewire_model.data.HouseLoader`)
and torch's generator is re-seeded from ``(seed, step)`` at every step, so
``resume=True`` continues exactly: the next loss equals an uninterrupted
run's. Checkpoints (``STAGE/last.pt``) are written atomically every
``checkpoint_every`` steps and at the end; ``STAGE/log.csv`` gets a row every
``log_every`` steps (and TensorBoard, when installed, the same scalars).

Multi-GPU runs go through torch's DDP: start with ``torchrun --nproc_per_node
N -m hwire train ...``; each process takes its share of every batch and rank
0 writes the checkpoints and logs. With ``HOUSEWIRE_EVERY_RANK_SAVES=1`` in the
environment every other rank ``r`` also writes its own state, as ``last.pt`` is
written, to ``STAGE/last.rank{r}.pt`` (the tests check that the ranks stay in
step).
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from housewire_data.augment import AugmentParams
from housewire_data.format.errors import UsageError
from housewire_data.format.files import atomic_write_bytes

from .checkpoint import build_autoencoder, build_models, load_checkpoint, save_checkpoint
from .config import ModelConfig, TrainConfig

__all__ = ["StageResult", "learning_rate", "train_autoencoder", "train_transformer", "train_vertex", "train_segment",
           "train", "evaluate_autoencoder", "finish_distributed"]


@dataclass
class StageResult:
    checkpoint: Path
    step: int
    last: dict[str, float] = field(default_factory=dict)  # the last logged values
    seconds_per_step: float = float("nan")  # measured over this call's steps


def learning_rate(step: int, t: TrainConfig) -> float:
    """Linear warm-up to ``t.lr`` over ``warmup_steps``, then cosine to ``t.lr / 10`` at ``steps``."""
    if step < t.warmup_steps:
        return t.lr * (step + 1) / t.warmup_steps
    p = min(1.0, (step - t.warmup_steps) / max(1, t.steps - t.warmup_steps))
    return t.lr * (0.1 + 0.9 * 0.5 * (1.0 + math.cos(math.pi * p)))


def _dist():
    """(rank, world, local_rank) from torchrun's environment; initializes the process group."""
    import torch
    import torch.distributed as dist

    world = int(os.environ.get("WORLD_SIZE", "1"))
    if world <= 1:
        return 0, 1, 0
    if not dist.is_initialized():
        dist.init_process_group("nccl" if torch.cuda.is_available() else "gloo")
    return dist.get_rank(), world, int(os.environ.get("LOCAL_RANK", "0"))


def _device(device: str | None, local_rank: int):
    import torch

    if device is None:
        device = "cuda" if torch.cuda.is_available() else "cpu"
    if device == "cuda" and torch.cuda.device_count() > 1:
        device = f"cuda:{local_rank}"
    if str(device).startswith("cuda") and not torch.cuda.is_available():
        raise UsageError("--device cuda: no CUDA device is available here")
    return torch.device(device)


class _Log:
    """The CSV log (and TensorBoard when installed), rank 0 only."""

    def __init__(self, path: Path, start_step: int, enabled: bool):
        self.path, self.enabled = path, enabled
        self.rows: list[dict[str, Any]] = []
        self.tb = None
        if not enabled:
            return
        if path.exists() and start_step > 0:  # keep the rows before the resumed step
            with open(path, newline="") as f:
                self.rows = [r for r in csv.DictReader(f) if int(r["step"]) < start_step]
        try:
            from torch.utils.tensorboard import SummaryWriter

            self.tb = SummaryWriter(str(path.parent / "tensorboard"))
        except ImportError:
            self.tb = None

    def add(self, row: dict[str, Any]) -> None:
        if not self.enabled:
            return
        self.rows.append(row)
        if self.tb is not None:
            for k, v in row.items():
                if k != "step":
                    self.tb.add_scalar(k, float(v), int(row["step"]))

    def flush(self) -> None:
        if not self.enabled or not self.rows:
            return
        keys = list(self.rows[-1].keys())
        buf = io.StringIO()
        w = csv.DictWriter(buf, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        w.writerows(self.rows)
        atomic_write_bytes(self.path, buf.getvalue().encode())
        if self.tb is not None:
            self.tb.flush()


def _loop(
    *,
    kind: str,
    model,
    ema,
    step_fn: Callable[[Any, int], tuple[Any, dict[str, float]]],
    tcfg: TrainConfig,
    stage_dir: Path,
    payload: Callable[[], dict[str, Any]],
    resume_state: dict[str, Any] | None,
    device,
    world: int,
    rank: int,
    stop_at: int | None,
    progress: bool,
) -> StageResult:
    import torch
    from tqdm.auto import tqdm

    opt = torch.optim.AdamW(model.parameters(), lr=tcfg.lr, betas=tuple(tcfg.betas), weight_decay=tcfg.weight_decay)
    start, elapsed0 = 0, 0.0
    if resume_state is not None:
        opt.load_state_dict(resume_state["optimizer"])
        start = int(resume_state["step"])
        elapsed0 = float(resume_state.get("elapsed", 0.0))
    trainable = model
    if world > 1:
        from torch.nn.parallel import DistributedDataParallel

        trainable = DistributedDataParallel(model, device_ids=[device.index] if device.type == "cuda" else None)
    log = _Log(stage_dir / "log.csv", start, rank == 0)
    end = tcfg.steps if stop_at is None else min(stop_at, tcfg.steps)
    ckpt = stage_dir / "last.pt"

    def elapsed() -> float:
        return elapsed0 + time.perf_counter() - t0

    def save(step: int) -> None:
        if rank != 0:
            if os.environ.get("HOUSEWIRE_EVERY_RANK_SAVES") == "1":
                d = payload()
                d.update(step=step, rank=rank, optimizer=opt.state_dict())
                save_checkpoint(stage_dir / f"last.rank{rank}.pt", d)
            return
        d = payload()
        d.update(step=step, elapsed=elapsed())
        if tcfg.snapshot_every and step % tcfg.snapshot_every == 0:
            save_checkpoint(stage_dir / "snapshots" / f"step-{step:06d}.pt", d)
        d["optimizer"] = opt.state_dict()
        save_checkpoint(ckpt, d)
        log.flush()

    bar = tqdm(total=end, initial=start, desc=kind, unit="step", disable=not progress or rank != 0, dynamic_ncols=True)
    last: dict[str, float] = {}
    t0, n_timed = time.perf_counter(), 0
    model.train()
    for step in range(start, end):
        torch.manual_seed(tcfg.seed * 1_000_003 + step)
        lr = learning_rate(step, tcfg)
        for g in opt.param_groups:
            g["lr"] = lr
        with torch.autocast("cuda", dtype=torch.bfloat16, enabled=device.type == "cuda"):
            loss, values = step_fn(trainable, step)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        if tcfg.grad_clip > 0:
            torch.nn.utils.clip_grad_norm_(model.parameters(), tcfg.grad_clip)
        opt.step()
        if ema is not None:
            ema.update()
        n_timed += 1
        last = {"step": step, "loss": float(loss.detach()), "lr": lr, **values}
        if step % tcfg.log_every == 0 or step + 1 == end:
            log.add({**last, "seconds": round(elapsed(), 3)})
        bar.set_postfix({k: f"{v:.4g}" for k, v in last.items() if k in ("loss", "codebook_usage", "exact_bins", "accuracy")})
        bar.update(1)
        if (step + 1) % tcfg.checkpoint_every == 0 or step + 1 == end or (
                tcfg.snapshot_every and (step + 1) % tcfg.snapshot_every == 0):
            save(step + 1)
    bar.close()
    if start == end and rank == 0 and not ckpt.exists():
        save(end)
    if world > 1:
        import torch.distributed as dist

        dist.barrier()  # the checkpoint is written before any rank goes on
    spent = time.perf_counter() - t0
    return StageResult(ckpt, end, last, spent / n_timed if n_timed else float("nan"))


def _stage_dir(out: Path, name: str, resume: bool) -> tuple[Path, dict[str, Any] | None]:
    d = Path(out) / name
    ck = d / "last.pt"
    if ck.exists() and not resume:
        raise UsageError(f"{ck}: a checkpoint is already there; pass --resume to continue it, or choose another -o")
    d.mkdir(parents=True, exist_ok=True)
    return d, (load_checkpoint(ck, kind=name) if ck.exists() else None)


def _with_steps(cfg: ModelConfig, stage: str, steps: int | None) -> ModelConfig:
    """``cfg`` with the stage's total steps set (a copy; ``cfg`` is not touched)."""
    if steps is None:
        return cfg
    return dataclasses.replace(cfg, **{f"train_{stage}": dataclasses.replace(getattr(cfg, f"train_{stage}"), steps=steps)})


@dataclass
class _Model:
    """What differs between the stages: the model, its EMA, one step, and what a checkpoint adds."""

    model: Any
    ema: Any
    step_fn: Callable[[Any, int], tuple[Any, dict[str, float]]]
    extra: Callable[[], dict[str, Any]]


def _autoencoder_model(cfg: ModelConfig, state, loader, device, autoencoder) -> _Model:
    import torch
    from ema_pytorch import EMA

    from .autoencoder import SegmentAutoencoder, reconstruction_metrics

    tcfg = cfg.train_autoencoder
    torch.manual_seed(tcfg.seed)  # the initial weights: a function of the seed
    model = SegmentAutoencoder(cfg.autoencoder).to(device)
    ema = EMA(model, beta=tcfg.ema_decay, update_after_step=0, update_every=1, include_online_model=False)
    if state is not None:
        model.load_state_dict(state["model"])
        ema.load_state_dict(state["ema_state"])
    K = cfg.autoencoder.codebook_size

    def step_fn(m, step):
        batch = loader.batch(step).to(device)
        out = m(batch)
        return out.loss, {"ce": float(out.ce.detach()), "aux": float(out.aux.detach()),
                          **reconstruction_metrics(out, batch, K)}

    return _Model(model, ema, step_fn, lambda: {"ema": ema.ema_model.state_dict(), "ema_state": ema.state_dict()})


def _transformer_model(cfg: ModelConfig, state, loader, device, autoencoder) -> _Model:
    import torch

    from .conditioning import ConditionVocab, default_vocab, drop_condition, house_values
    from .coords import training_coords
    from .geometry import segment_bins
    from .roomtokens import insert_markers
    from .transformer import build_transformer

    tc = cfg.transformer
    ae_blob = state["autoencoder"] if state is not None else autoencoder
    init = None if state is not None else ae_blob.pop("init", None)  # a transformer to start from (--init)
    _, ae = build_autoencoder(ae_blob, device)
    ae.requires_grad_(False)
    vocab = table = None
    if tc.conditional:
        vocab = ConditionVocab.from_dict(state["condition_vocab"]) if state is not None else default_vocab()
        table = torch.from_numpy(house_values(loader.houses, vocab)).to(device)  # each stored house's own condition
    torch.manual_seed(cfg.train_transformer.seed)  # after the frozen autoencoder: its init draws too
    model = build_transformer(tc, ae.cfg.codebook_size, vocab.sizes if vocab else (),
                              vocab.room_codes() if vocab and tc.remaining_counts else ()).to(device)
    if state is not None:
        model.load_state_dict(state["model"])
    elif init is not None:
        _extend_from(model, init)

    if (tc.geometry_input or tc.vertex_head or tc.footprint_input) and tc.geometry_bins != ae.cfg.n_bins:
        raise UsageError(f"transformer.geometry_bins is {tc.geometry_bins}; the autoencoder quantizes to "
                         f"{ae.cfg.n_bins} bins (autoencoder.n_bins)")

    def step_fn(m, step):
        batch = loader.batch(step).to(device)
        tokens, mask = ae.tokens(batch), batch.mask
        # the house's own quantized coordinates and the exterior's decoded box, aligned with the tokens
        # (markers read none)
        coords = training_coords(tc, ae, tokens, batch.bins, mask, batch.room_start if tc.room_tokens else None)
        extra = {} if coords is None else {"coords": coords}
        if tc.vertex_head:  # the vertex head's targets: each segment's own endpoint bins, aligned as the coords
            extra["vertex_bins"] = segment_bins(batch.bins, mask, batch.room_start if tc.room_tokens else None)
        if tc.room_tokens:
            tokens, mask = insert_markers(tokens, mask, batch.room_start, model.marker_base)
        if table is None:
            out = m(tokens, mask, **extra)
        else:
            idx = torch.tensor([i for _, i in loader.indices(step)], device=device)
            out = m(tokens, mask, drop_condition(table[idx], vocab, tc.condition_dropout, tc.attribute_dropout),
                    **extra)
        values = {"accuracy": out.accuracy}
        if out.vertex_loss is not None:
            values["vertex_loss"] = out.vertex_loss
        return out.loss, values

    def extra():
        return {"autoencoder": ae_blob, **({"condition_vocab": vocab.to_dict()} if vocab else {})}

    return _Model(model, None, step_fn, extra)


def _extend_from(model, state: dict[str, Any]) -> None:
    """Start ``model`` from another transformer's weights (``hwire train
    transformer --init``): tensors of the same shape are copied; the token
    embedding and the output layer, grown by room-type markers, keep their
    first rows from ``state`` and the new rows as initialized; what ``state``
    lacks (the condition's embeddings) stays as initialized."""
    import torch

    own = model.state_dict()
    with torch.no_grad():
        for k, v in state.items():
            if k not in own:
                continue
            v = v.to(own[k].dtype)
            if v.shape == own[k].shape:
                own[k].copy_(v)
            elif v.dim() == own[k].dim() and v.shape[1:] == own[k].shape[1:] and v.shape[0] < own[k].shape[0]:
                own[k][: v.shape[0]].copy_(v)
            else:
                raise UsageError(f"--init: {k} has shape {tuple(v.shape)}, this model's {tuple(own[k].shape)}; "
                                 "the transformer must have the same sizes")


def _vertex_model(cfg: ModelConfig, state, loader, device, carried) -> _Model:
    import torch

    from .polygen.vertex import VertexModel

    torch.manual_seed(cfg.train_vertex.seed)
    model = VertexModel(cfg.polygen).to(device)
    if state is not None:
        model.load_state_dict(state["model"])

    def step_fn(m, step):
        batch = loader.batch(step).to(device)
        out = m(batch.vertex_tokens, batch.vertex_token_mask)
        return out.loss, {"accuracy": out.accuracy}

    return _Model(model, None, step_fn, dict)


def _segment_model(cfg: ModelConfig, state, loader, device, carried) -> _Model:
    import torch

    from .polygen.segment import SegmentModel

    vertex_blob = state["vertex"] if state is not None else carried
    torch.manual_seed(cfg.train_segment.seed)
    model = SegmentModel(cfg.polygen).to(device)
    if state is not None:
        model.load_state_dict(state["model"])

    def step_fn(m, step):
        b = loader.batch(step).to(device)
        out = m(b.bins, b.vertex_mask, b.segment_tokens, b.segment_token_mask)
        return out.loss, {"accuracy": out.accuracy}

    return _Model(model, None, step_fn, lambda: {"vertex": vertex_blob})


_MODELS = {"autoencoder": _autoencoder_model, "transformer": _transformer_model, "vertex": _vertex_model,
           "segment": _segment_model}


def _training_set(cfg: ModelConfig, dataset: Path, split: str):
    """The split's houses that fit the model, and how many were left out."""
    from .data import load_training_houses

    if cfg.model != "polygen":
        houses, skipped = load_training_houses(dataset, split, cfg.transformer.max_segments)
        if cfg.transformer.room_tokens:  # the markers count against the sequence's length
            from .roomtokens import marker_count

            keep = [i for i in range(len(houses))
                    if len(houses[i].lines) + marker_count(houses[i]) <= cfg.transformer.max_segments]
            if len(keep) != len(houses):
                skipped += len(houses) - len(keep)
                houses = houses.select(keep)
        return houses, skipped
    from .polygen.batch import fits

    houses, skipped = load_training_houses(dataset, split, cfg.polygen.max_segments)
    keep = [i for i in range(len(houses)) if fits(houses[i], cfg.polygen.max_vertices, cfg.polygen.max_segments)]
    if len(keep) != len(houses):
        skipped += len(houses) - len(keep)
        houses = houses.select(keep)
    return houses, skipped


def _loader(cfg: ModelConfig, houses, tcfg: TrainConfig, rank: int, world: int, stage: str = ""):
    """The stage's batches: 3dwire trains on the stored order, the baselines on their own (``cfg.order``)."""
    import functools

    from .data import HouseLoader, collate

    augment = AugmentParams() if tcfg.augment else None
    if cfg.model == "3dwire":
        fn = None
        if stage == "transformer" and cfg.transformer.room_tokens:
            fn = functools.partial(collate, n_bins=cfg.autoencoder.n_bins, room_tokens=True)
        return HouseLoader(houses, tcfg.batch_size, tcfg.seed, augment, rank, world, cfg.autoencoder.n_bins,
                           collate_fn=fn)
    collate = None
    if cfg.model == "polygen":
        from .polygen.batch import polygen_collate

        collate = functools.partial(polygen_collate, n_bins=cfg.polygen.n_bins)
    return HouseLoader(houses, tcfg.batch_size, tcfg.seed, augment, rank, world, cfg.autoencoder.n_bins,
                       order=cfg.order, collate_fn=collate)


def _train_stage(name: str, dataset: str | Path, out: str | Path, cfg: ModelConfig, autoencoder: dict | None,
                 resume: bool, device, stop_at: int | None, progress: bool, split: str,
                 steps: int | None) -> StageResult:
    """Both stages run here: open the stage's directory (resuming its
    checkpoint and config), build the data and the model, run the loop, and
    write ``metrics.json``."""

    rank, world, local_rank = _dist()
    device = _device(device, local_rank)
    stage_dir, state = _stage_dir(Path(out), name, resume)
    dataset = Path(dataset).resolve()
    if state is not None:
        cfg = ModelConfig.from_dict(state["config"])
    cfg = _with_steps(cfg, name, steps)
    tcfg: TrainConfig = getattr(cfg, f"train_{name}")
    if name not in cfg.stages:
        raise UsageError(f"{name}: not a stage of {cfg.model} (its stages: {', '.join(cfg.stages)})")
    houses, skipped = _training_set(cfg, dataset, split)
    if not len(houses):
        limit = cfg.polygen.max_segments if cfg.model == "polygen" else cfg.transformer.max_segments
        longer = f" ({skipped} longer than {limit} segments left out)" if skipped else ""
        raise UsageError(f"{dataset}: split {split!r} holds no houses to train on{longer}")
    loader = _loader(cfg, houses, tcfg, rank, world, name)
    built = _MODELS[name](cfg, state, loader, device, autoencoder)

    def payload():
        return {"kind": name, "config": cfg.to_dict(), "dataset": str(dataset), "split": split,
                "segment_order": loader.dataset.order, "skipped_long": skipped, "model": built.model.state_dict(),
                **built.extra()}

    result = _loop(kind=name, model=built.model, ema=built.ema, step_fn=built.step_fn, tcfg=tcfg, stage_dir=stage_dir,
                   payload=payload, resume_state=state, device=device, world=world, rank=rank, stop_at=stop_at,
                   progress=progress)
    if rank == 0:
        if name == "autoencoder":
            metrics = evaluate_autoencoder(result.checkpoint, dataset, split, device=device, limit=256)
        else:
            metrics = {k: v for k, v in result.last.items() if k != "step"}
        atomic_write_bytes(stage_dir / "metrics.json", (json.dumps({"step": result.step, **metrics}, indent=2) + "\n").encode())
    return result


def train_autoencoder(dataset: str | Path, out: str | Path, cfg: ModelConfig, resume: bool = False, device=None,
                      stop_at: int | None = None, progress: bool = True, split: str = "train",
                      steps: int | None = None) -> StageResult:
    """Train the autoencoder on ``dataset``'s split into ``out/autoencoder/``
    (``last.pt``, ``log.csv``, ``metrics.json``: the EMA model's
    reconstruction of up to 256 training houses).

    ``stop_at`` ends the run early (at that step) without changing the
    schedule, as an interruption would; ``resume`` continues it with the
    config saved in the checkpoint (``cfg`` is then ignored), except that
    ``steps``, when given, sets the stage's total steps (extending a run
    changes its cosine schedule from there on). ``cfg`` is never modified.
    """
    return _train_stage("autoencoder", dataset, out, cfg, None, resume, device, stop_at, progress, split, steps)


def _first_stage(stage: str, out: str | Path, resume: bool, cfg: ModelConfig | None, checkpoint: str | Path,
                 kind: str, weights: str) -> tuple[ModelConfig | None, dict[str, Any] | None]:
    """The frozen first-stage model a second stage carries (``config``, ``state``
    from the checkpoint's ``weights`` entry, ``checkpoint``), and ``cfg`` or,
    when None, that checkpoint's config; nothing where ``resume`` finds the
    stage's own checkpoint (which carries its first stage already)."""
    if resume and (Path(out) / stage / "last.pt").exists():
        return cfg, None
    ck = load_checkpoint(checkpoint)
    if kind == "autoencoder" and ck["kind"] == "transformer":  # it carries its frozen autoencoder: that one
        carried = ck["autoencoder"]
        state = {k: v.float() if v.is_floating_point() else v for k, v in carried["state"].items()}  # packed: float16
        blob = {"config": carried["config"], "state": state, "checkpoint": str(Path(checkpoint).resolve())}
        return (ModelConfig.from_dict(carried["config"]) if cfg is None else cfg), blob
    if ck["kind"] != kind:
        raise UsageError(f"{checkpoint}: a {ck['kind']} checkpoint, expected a {kind} checkpoint")
    blob = {"config": ck["config"], "state": ck[weights], "checkpoint": str(Path(checkpoint).resolve())}
    return (ModelConfig.from_dict(ck["config"]) if cfg is None else cfg), blob


def train_transformer(dataset: str | Path, out: str | Path, cfg: ModelConfig | None, autoencoder: str | Path | None,
                      resume: bool = False, device=None, stop_at: int | None = None, progress: bool = True,
                      split: str = "train", steps: int | None = None, init: str | Path | None = None) -> StageResult:
    """Train the transformer on the tokens of the frozen EMA autoencoder
    ``autoencoder`` (a checkpoint; a transformer checkpoint gives the
    autoencoder it carries, so a new transformer can be trained from scratch
    on a shipped one's tokens) into ``out/transformer/``. ``cfg`` None
    takes the autoencoder checkpoint's config. ``stop_at``, ``resume`` and
    ``steps`` as for :func:`train_autoencoder`; ``metrics.json`` holds the
    last logged loss and token accuracy.

    ``init``, a transformer checkpoint, instead of ``autoencoder``: its frozen
    autoencoder, and its transformer's weights to start from (extended by
    room-type markers and a condition where ``cfg`` asks for them; the sizes
    must be the same). ``cfg`` None then takes that checkpoint's config."""
    if init is not None and not (resume and (Path(out) / "transformer" / "last.pt").exists()):
        ck = load_checkpoint(init, kind="transformer")
        cfg = ModelConfig.from_dict(ck["config"]) if cfg is None else cfg
        blob = {**ck["autoencoder"], "init": {k: v.float() if v.is_floating_point() else v
                                              for k, v in ck["model"].items()}, "from": str(Path(init).resolve())}
        blob["state"] = {k: v.float() if v.is_floating_point() else v for k, v in blob["state"].items()}
        return _train_stage("transformer", dataset, out, cfg, blob, resume, device, stop_at, progress, split, steps)
    if autoencoder is None and not (resume and (Path(out) / "transformer" / "last.pt").exists()):
        raise UsageError("train_transformer: give an autoencoder checkpoint, or a transformer to start from (init)")
    cfg, blob = _first_stage("transformer", out, resume, cfg, autoencoder, "autoencoder", "ema")
    return _train_stage("transformer", dataset, out, cfg, blob, resume, device, stop_at, progress, split, steps)


def train_vertex(dataset: str | Path, out: str | Path, cfg: ModelConfig, resume: bool = False, device=None,
                 stop_at: int | None = None, progress: bool = True, split: str = "train",
                 steps: int | None = None) -> StageResult:
    """Train PolyGen's vertex model into ``out/vertex/`` (``stop_at``, ``resume``
    and ``steps`` as for :func:`train_autoencoder`)."""
    return _train_stage("vertex", dataset, out, cfg, None, resume, device, stop_at, progress, split, steps)


def train_segment(dataset: str | Path, out: str | Path, cfg: ModelConfig | None, vertex: str | Path,
                  resume: bool = False, device=None, stop_at: int | None = None, progress: bool = True,
                  split: str = "train", steps: int | None = None) -> StageResult:
    """Train PolyGen's segment model into ``out/segment/``; its checkpoint
    carries the vertex model of the checkpoint ``vertex`` (so sampling needs
    that one file). ``cfg`` None takes the vertex checkpoint's config."""
    cfg, blob = _first_stage("segment", out, resume, cfg, vertex, "vertex", "model")
    return _train_stage("segment", dataset, out, cfg, blob, resume, device, stop_at, progress, split, steps)


def train(dataset: str | Path, out: str | Path, cfg: ModelConfig, resume: bool = False, device=None,
          progress: bool = True, steps: int | None = None) -> tuple[StageResult, StageResult]:
    """Both stages of ``cfg.model``: ``out/autoencoder/last.pt``, then
    ``out/transformer/last.pt`` (3dwire, meshgpt), or ``out/vertex/last.pt``,
    then ``out/segment/last.pt`` (polygen). With ``resume``, each stage
    continues from its checkpoint (a finished one just returns it); ``steps``
    sets both stages' total steps."""
    out = Path(out)
    if cfg.model == "polygen":
        v = train_vertex(dataset, out, cfg, resume=resume, device=device, progress=progress, steps=steps)
        s = train_segment(dataset, out, cfg, v.checkpoint, resume=resume, device=device, progress=progress,
                          steps=steps)
        return v, s
    ae = train_autoencoder(dataset, out, cfg, resume=resume, device=device, progress=progress, steps=steps)
    tf = train_transformer(dataset, out, cfg, ae.checkpoint, resume=resume, device=device, progress=progress,
                           steps=steps)
    return ae, tf


def evaluate_autoencoder(checkpoint: str | Path, dataset: str | Path, split: str = "train", batch_size: int = 16,
                         device="cpu", limit: int | None = None) -> dict[str, float]:
    """Reconstruction of a split's stored (not augmented) houses by a checkpoint's
    EMA autoencoder: exact-bin accuracy and mean vertex error over all
    coordinates, and the share of each quantizer level's codebook used over
    the whole split (mean over levels)."""
    import torch

    from housewire_data.format.order import apply_order

    from .autoencoder import ReconstructionTally
    from .data import collate, load_training_houses

    cfg, ae, _ = build_models(load_checkpoint(checkpoint), device)
    houses, _ = load_training_houses(dataset, split, cfg.transformer.max_segments)
    n = len(houses) if limit is None else min(limit, len(houses))
    order = cfg.order if cfg.model != "3dwire" and cfg.order != houses.segment_order else None  # as it trained
    tally = ReconstructionTally()
    with torch.no_grad():
        for s in range(0, n, batch_size):
            some = [houses[i] if order is None else apply_order(houses[i], order)
                    for i in range(s, min(n, s + batch_size))]
            batch = collate(some, ae.cfg.n_bins).to(device)
            tally.add(ae(batch), batch)
    return {"houses": n, **tally.metrics(ae.cfg.codebook_size)}

def finish_distributed() -> None:
    """Tear down torchrun's process group, if one was started."""
    import torch.distributed as dist

    if dist.is_available() and dist.is_initialized():
        dist.destroy_process_group()

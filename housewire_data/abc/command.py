"""``hwire build-dataset --from abc``: the options to a build and its summary line."""

from __future__ import annotations

from pathlib import Path

from housewire_data.build.pool import DatasetOptions

from .build import AbcParams, build_abc_dataset

__all__ = ["build_abc_command"]


def build_abc_command(abc_dir: Path, out: Path, seed: int, max_segments: int, split_by_order: bool, chunk_size: int,
                      workers: int | None, progress: bool, scheduler: str | None = None,
                      connect_timeout: float = 30.0) -> str:
    """Build the ABC dataset and return the line the command prints."""
    m = build_abc_dataset(abc_dir, out, AbcParams(seed=seed, max_segments=max_segments),
                          DatasetOptions(split_by_order=split_by_order, chunk_size=chunk_size),
                          workers=workers, progress=progress, scheduler=scheduler, connect_timeout=connect_timeout)
    counts = ", ".join(f"{k} {v}" for k, v in m.counts.items())
    reasons: dict[str, int] = {}
    for d in m.dropped:
        key = d.reason.split(":", 1)[0]
        reasons[key] = reasons.get(key, 0) + 1
    why = "".join(f"; {n} {k}" for k, n in sorted(reasons.items()))
    return f"wrote {out}: {counts}; {len(m.dropped)} models rejected{why} (see manifest.json)"

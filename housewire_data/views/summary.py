"""Summaries of houses: counts per split, segments and components per house,
room types, and (format 1.1) roof styles and footprint buckets, as a dict and
as text (what ``hwire info`` shows)."""

from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import Mapping

import numpy as np

from housewire_data.condition.vocabulary import FOOTPRINT_BUCKETS, footprint_bucket
from housewire_data.format.dataset import read_manifest
from housewire_data.format.house import ROOF_STYLES, HouseSet
from housewire_data.format.open import input_kind, open_houses
from housewire_data.plans.codes import ROOM_TYPE_NAMES

__all__ = ["summarize", "text_histogram", "format_summary", "describe"]


def summarize(splits: Mapping[str, HouseSet]) -> dict:
    """Counts per split, segments and components per house, room types.

    Returns
    -------
    dict
        ``houses`` per split; ``segments`` and ``components`` as
        ``{"min", "median", "max", "values"}``; ``room_types`` as counts by name;
        ``roof_styles`` and ``footprints`` (buckets) as counts by name, of the
        houses that store them (empty for format 1.0 houses).
    """
    all_sets = [s for s in splits.values() if len(s)]
    segs = np.concatenate([np.diff(s.line_offsets) for s in all_sets]) if all_sets else np.zeros(0, int)
    comps = np.concatenate([np.diff(s.component_offsets) for s in all_sets]) if all_sets else np.zeros(0, int)
    types: Counter = Counter()
    for s in all_sets:
        for t, n in zip(*np.unique(s.room_type, return_counts=True)):
            types[int(t)] += int(n)

    def stats(a: np.ndarray) -> dict:
        if not len(a):
            return {"min": 0, "median": 0, "max": 0, "values": a}
        return {"min": int(a.min()), "median": float(np.median(a)), "max": int(a.max()), "values": a}

    # -1 marks the exterior and the roof of every house (and unknown rooms).
    n_houses = int(len(segs))
    unknown_rooms = types.pop(-1, 0) - 2 * n_houses
    room_types = {ROOM_TYPE_NAMES.get(t, f"type {t}"): n for t, n in sorted(types.items())}
    if unknown_rooms > 0:
        room_types["unknown"] = unknown_rooms
    roofs: Counter = Counter()
    footprints: Counter = Counter()
    for s in all_sets:
        roofs.update(ROOF_STYLES[int(r)] for r in s.roof_style if r >= 0)
        known = ~(np.isnan(s.footprint_area) | np.isnan(s.footprint_aspect))
        footprints.update(footprint_bucket(a, r) for a, r in zip(s.footprint_area[known], s.footprint_aspect[known]))
    return {
        "houses": {k: len(v) for k, v in splits.items()},
        "segments": stats(segs),
        "components": stats(comps),
        "room_types": room_types,
        "roof_styles": {k: roofs[k] for k in ROOF_STYLES if roofs[k]},
        "footprints": {k: footprints[k] for k in FOOTPRINT_BUCKETS if footprints[k]},
    }


def text_histogram(values: np.ndarray, bins: int = 10, width: int = 40) -> list[str]:
    """A small text histogram, one line per bin: ``[lo, hi) count ####``."""
    values = np.asarray(values)
    if not len(values):
        return ["(no values)"]
    lo, hi = int(values.min()), int(values.max()) + 1
    edges = np.unique(np.linspace(lo, hi, min(bins, hi - lo) + 1).round().astype(int))
    counts, _ = np.histogram(values, bins=edges)
    top = max(int(counts.max()), 1)
    pad = len(str(hi))
    return [
        f"  {edges[i]:>{pad}}-{edges[i + 1] - 1:<{pad}} {c:>7} {'#' * int(round(width * c / top))}"
        for i, c in enumerate(counts)
    ]


def format_summary(summary: dict) -> str:
    lines = ["houses: " + ", ".join(f"{k} {v}" for k, v in summary["houses"].items())
             + f" (total {sum(summary['houses'].values())})"]
    for key in ("segments", "components"):
        s = summary[key]
        lines.append(f"{key} per house: min {s['min']}, median {s['median']:g}, max {s['max']}")
        lines += text_histogram(s["values"])
    if summary["room_types"]:
        lines.append("room types:")
        lines += [f"  {name:<14} {n:>8}" for name, n in summary["room_types"].items()]
    for key, title in (("roof_styles", "roof styles"), ("footprints", "footprints")):
        if summary.get(key):
            lines.append(f"{title}: " + ", ".join(f"{k} {n}" for k, n in summary[key].items()))
    return "\n".join(lines)


def describe(path: str | Path) -> str:
    """The summary of any housewire input as text: a dataset per split (and
    how many inputs its build dropped), a samples folder as split
    ``samples``, anything else as ``all``."""
    path = Path(path)
    kind = input_kind(path)
    if kind == "dataset":
        manifest = read_manifest(path)
        text = format_summary(summarize({s: open_houses(path, split=s) for s in manifest.splits}))
        if manifest.dropped:
            text += f"\ndropped inputs: {len(manifest.dropped)} (listed in {path / 'manifest.json'})"
        return text
    return format_summary(summarize({"samples" if kind == "samples" else "all": open_houses(path)}))


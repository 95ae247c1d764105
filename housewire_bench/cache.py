"""Exact pair distances cached on disk by content hash.

A cache file holds one line per pair: ``hash_a hash_b value`` (hashes of the
two point clouds, value as ``repr(float)``, exact). It is appended as pairs
are computed, so an interrupted run resumes, and a second run that changes
only the metrics list reuses every distance.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np

__all__ = ["cloud_hash", "PairCache"]


def cloud_hash(points: np.ndarray) -> str:
    return hashlib.sha1(np.ascontiguousarray(points, dtype=np.float64).tobytes()).hexdigest()[:20]


class PairCache:
    """Distances of one metric by pair of cloud hashes (order-free)."""

    def __init__(self, directory: str | Path | None, metric: str):
        self.values: dict[tuple[str, str], float] = {}
        self.path = None if directory is None else Path(directory) / f"{metric}.pairs"
        if self.path is not None and self.path.exists():
            for line in self.path.read_text().splitlines():
                parts = line.split()
                if len(parts) == 3:  # a line cut by an interruption is skipped
                    try:
                        self.values[(parts[0], parts[1])] = float(parts[2])
                    except ValueError:
                        continue

    @staticmethod
    def key(a: str, b: str) -> tuple[str, str]:
        return (a, b) if a <= b else (b, a)

    def get(self, a: str, b: str) -> float | None:
        return self.values.get(self.key(a, b))

    def add(self, items: list[tuple[str, str, float]]) -> None:
        lines = []
        for a, b, v in items:
            k = self.key(a, b)
            if k not in self.values:
                self.values[k] = v
                lines.append(f"{k[0]} {k[1]} {v!r}\n")
        if self.path is not None and lines:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            with open(self.path, "a") as f:
                f.writelines(lines)

"""What the plan transformer reads of the space a plan has taken (numpy, no torch).

After each token the sampler's grammar (:class:`~.grammar.PlanGrammar`)
knows where the plan may still run; the model reads it too, so that it does
not have to remember which pixels its rooms hold. Per token, the state after
it:

* ``runs`` (4,): how far the pen may run east, west, south and north over
  pixels its outline may still use (free, not yet drawn, below the
  outline's first corner), binned by :func:`run_bin` (to the pixel up to
  31, then 4 pixels a bin up to 155 and more); ``RUN_BINS`` where there is
  no pen yet (an outline's first token, a type or end token);
* ``closes``: 1 where the outline could close here (the two closing sides
  free; the grammar's size and enclosure rules aside), else 0;
* ``occupancy`` (OCC_CELLS * OCC_CELLS,): the share of free pixels (where
  the outline being drawn may lie: the grid for the exterior, then the
  exterior's polygon less the rooms drawn) in each ``GRID / OCC_CELLS``
  square block of the grid, row-major.

The runs and the map read the grid, not the exterior's margin (a rule of
the grammar's mask only, :class:`~.grammar.PlanGrammar`).

Training reads these by replaying the grammar over a plan's own sequence
(:func:`sequence_features`); sampling reads them from the grammar that masks
the draw (:func:`state_features`): the same function of the same state, so
both read the same values for the same sequence.
"""

from __future__ import annotations

import numpy as np

from .grammar import PlanGrammar
from .outlines import GRID
from .tokens import END

__all__ = ["RUN_BINS", "OCC_CELLS", "N_OCC", "run_bin", "state_features", "sequence_features"]

#: The bins of a run (:func:`run_bin`); the bin ``RUN_BINS`` marks "no pen".
RUN_BINS = 64
_EXACT = 32  # runs below this many pixels have a bin each; longer ones share 4 pixels a bin
#: The occupancy map's cells per side.
OCC_CELLS = 16
#: The occupancy map's length.
N_OCC = OCC_CELLS * OCC_CELLS


def run_bin(run: np.ndarray) -> np.ndarray:
    """Runs (any shape, pixels >= 0) to their bins ``0 .. RUN_BINS - 1``."""
    run = np.asarray(run, np.int64)
    return np.minimum(np.where(run < _EXACT, run, _EXACT + (run - _EXACT) // 4), RUN_BINS - 1)


def _run_length(line: np.ndarray) -> int:
    """Leading True values of a bool line."""
    return int(line.argmin()) if len(line) and not line.all() else len(line)


def _occupancy(g: PlanGrammar) -> np.ndarray:
    """The free share per block (N_OCC,) float32, cached on the grammar per outline."""
    key = (g.rooms, len(g.tokens) - g.j)
    cached = getattr(g, "_occupancy_cache", None)
    if cached is None or cached[0] != key:
        k = GRID // OCC_CELLS
        occ = g.free.reshape(OCC_CELLS, k, OCC_CELLS, k).mean((1, 3)).astype(np.float32).reshape(-1)
        g._occupancy_cache = cached = (key, occ)
    return cached[1]


def state_features(g: PlanGrammar) -> tuple[np.ndarray, int, np.ndarray]:
    """The features of a grammar's state (see the module docstring).

    Returns
    -------
    runs : (4,) int64
        East, west, south, north, in ``0 .. RUN_BINS`` (``RUN_BINS``: no pen).
    closes : int
        0 or 1.
    occupancy : (N_OCC,) float32
    """
    occ = _occupancy(g)
    if g.done or g.j < 2:
        return np.full(4, RUN_BINS, np.int64), 0, occ
    avail = g.free & ~g.visited & g._canon
    r, c = g.r, g.c
    runs = np.array([_run_length(avail[r, c + 1:]), _run_length(avail[r, c - 1::-1] if c else avail[r, :0]),
                     _run_length(avail[r + 1:, c]), _run_length(avail[r - 1::-1, c] if r else avail[:0, c])],
                    np.int64)
    return run_bin(runs), int(g.closes_here()), occ


def sequence_features(tokens: np.ndarray, max_tokens: int = 256, max_rooms: int = 24,
                      max_corners: int = 64) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The features after each token of a plan sequence, by replaying the grammar.

    Parameters
    ----------
    tokens : (T,) int
        A sequence of the grammar (tokens after its end token get the end's features).
    max_tokens, max_rooms, max_corners : int
        The model's limits (:class:`~.config.PlanModelConfig`).

    Returns
    -------
    runs : (T, 4) int64
    closes : (T,) int64
    occupancy : (T, N_OCC) float32
    """
    t = np.asarray(tokens, np.int64).reshape(-1)
    g = PlanGrammar(None, max_tokens, max_rooms, max_corners)
    runs = np.empty((len(t), 4), np.int64)
    closes = np.empty(len(t), np.int64)
    occ = np.empty((len(t), N_OCC), np.float32)
    for i, v in enumerate(t):
        if not g.done:
            g.push(int(v))
        runs[i], closes[i], occ[i] = state_features(g)
        if g.done and v == END:  # the rest is padding: the end's features
            runs[i + 1:], closes[i + 1:], occ[i + 1:] = runs[i], closes[i], occ[i]
            break
    return runs, closes, occ

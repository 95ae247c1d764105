"""A constrained sampler's rule: every vertex drawn after the exterior lies inside the exterior's box.

A sampler option, not the model: ``hwire sample --inside N`` (3dwire and
meshgpt checkpoints) draws each house one sequence at a time and, once a
segment's position can be read, takes the sequence back to that segment and
draws it again (up to ``N`` times a segment) where a vertex it introduced
lies outside the exterior walls' decoded (x, y) bounding box by more than
``tol`` bins. Its samples are the model's, given that they pass this test;
they are reported in a row of their own, never as the model's score.

- **The exterior** is the sequence's first component: its first segment, and
  each next segment that shares a vertex code pair with it (in the semantic
  order a component's segments are contiguous and each touches an earlier
  one). The first segment that shares none begins the rest of the house
  (rooms, then the roof); from there on, every new vertex is checked.
- **Where a vertex is.** The autoencoder's decoder reads both sides of a
  segment: decoded from the segments before it alone, a vertex is 8.6 bins
  off on average; with the ``lag`` = 8 segments after it, about one
  (docs/model.md, "Geometry in the sequence"). So segment ``c`` is checked
  when segment ``c + lag`` is complete (the last ``window`` code segments
  decoded), and the sequence is taken back ``lag`` segments when it fails;
  the segments a sequence ends with are checked on the whole sequence when
  the end token is drawn. The box is the exterior's segments decoded with
  ``lag`` segments after the last of them, fixed from then on.
- **Which vertices.** Only the vertices a segment introduces (code pairs not
  seen before in the sequence): a repeated vertex was checked where it
  first appeared. Markers (room-type tokens) are not segments here.
- **Rooms and the roof.** A published roof's eave lies ``overhang`` = 4 bins
  outside its exterior walls (8 pixels of the plan, in every house, real and
  synthetic), so a roof vertex may lie that much further out. A segment
  whose component (the segments joined to it by shared code pairs) has a
  vertex decoded on the exterior's floor, among the segments decoded for
  its check, is a room's; any other is taken for the roof's (a roof has no
  vertex on the floor).
- A segment that fails ``tries`` times is kept as its last draw (counted as
  ``given_up``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .geometry import _pairs

__all__ = ["InsideStats", "InsideExterior"]


@dataclass
class InsideStats:
    """What the rule did over a sampler's sequences.

    Attributes
    ----------
    redraws : int
        Segments taken back and drawn again.
    given_up : int
        Segments kept outside the box after ``tries`` redraws.
    checked : int
        Segments checked (each once it passed or was given up on).
    """

    redraws: int = 0
    given_up: int = 0
    checked: int = 0

    def to_dict(self) -> dict[str, int]:
        return {"redraws": self.redraws, "given_up": self.given_up, "checked": self.checked}


@dataclass
class _Sequence:
    codes: list[np.ndarray] = field(default_factory=list)  # (4,) per code segment
    position: list[int] = field(default_factory=list)  # per code segment, its segment index in the sequence
    first: dict[tuple[int, int], int] = field(default_factory=dict)  # vertex code pair -> code segment of first use
    component: list[int] = field(default_factory=list)  # per code segment, its component (the first one it joins)
    exterior: int | None = None  # code segments of the exterior, once the rest of the house has begun
    box: tuple | None = None  # (lo (2,), hi (2,), floor) bins: the exterior's decoded (x, y) box, its lowest z
    checked: int = 0  # code segments before this one are settled
    tries: dict[int, int] = field(default_factory=dict)  # code segment -> redraws so far


class InsideExterior:
    """The rule, for one sequence at a time (see the module docstring).

    Parameters
    ----------
    decode : callable
        ``decode(tokens (1, S, 4) int64 tensor) -> (1, S, 6)`` bins: the
        autoencoder's decoder (``ae.decode_all``).
    tol : float
        Bins a room's vertex may lie outside the box.
    overhang : float
        Bins more a roof's vertex may (the published eave's offset).
    tries : int
        Redraws of one segment at most.
    lag : int
        Segments after a segment before it is checked.
    window : int
        Code segments decoded for a check (the decoder's attention is local:
        64 decode as the whole prefix does).
    marker_base : int, optional
        Tokens from this one on are room-type markers.
    """

    def __init__(self, decode: Callable, tol: float = 1.0, tries: int = 8, lag: int = 8, window: int = 64,
                 marker_base: int | None = None, overhang: float = 4.0):
        if tries < 1:
            raise ValueError(f"tries {tries}: give at least 1")
        self.decode, self.tol, self.tries, self.lag = decode, float(tol), int(tries), int(lag)
        self.overhang = float(overhang)
        self.window, self.marker_base = max(int(window), self.lag + 1), marker_base
        self.stats = InsideStats()
        self.start()

    def start(self) -> None:
        """Forget the sequence: a new, empty one."""
        self.seq = _Sequence()

    def _bins(self, lo: int, hi: int) -> np.ndarray:
        import torch

        tokens = torch.as_tensor(np.stack(self.seq.codes[lo:hi]), dtype=torch.long)[None]
        return np.asarray(self.decode(tokens)[0].cpu().numpy(), np.int64)  # (hi - lo, 6)

    def _truncate(self, position: int) -> None:
        """Forget the segments from sequence segment ``position`` on (taken back, or drawn again)."""
        s = self.seq
        n = int(np.searchsorted(np.asarray(s.position, np.int64), position)) if s.position else 0
        if n == len(s.codes):
            return
        del s.codes[n:], s.position[n:], s.component[n:]
        s.first = {p: c for p, c in s.first.items() if c < n}
        if s.exterior is not None and s.exterior >= n:
            s.exterior = None
        if s.exterior is None or n < s.exterior + self.lag + 1:
            s.box = None
        s.checked = min(s.checked, n)
        s.tries = {c: t for c, t in s.tries.items() if c <= n}  # slot n is the one drawn again

    def give(self) -> None:
        """The segments so far are given (a prefix to complete): never checked, never taken back."""
        self.seq.checked = len(self.seq.codes)

    def horizon(self) -> int:
        """The earliest sequence segment a later call may take the sequence back to (a sampler keeps its
        states from there on)."""
        s = self.seq
        return s.position[s.checked] if s.checked < len(s.position) else (s.position[-1] + 1 if s.position else 0)

    def _fix_box(self, upto: int) -> None:
        s = self.seq
        xyz = self._bins(0, upto)[: s.exterior].reshape(-1, 3)
        s.box = (xyz[:, :2].min(0), xyz[:, :2].max(0), int(xyz[:, 2].min()))

    def _outside(self, c: int, bins: np.ndarray, lo: int) -> bool:
        """Whether a vertex code segment ``c`` introduced lies outside the box; ``bins`` (n, 6) the decoded
        code segments ``lo .. lo + n - 1`` (``c`` among them)."""
        s = self.seq
        low, high, floor = s.box
        own = bins[c - lo]
        mine = np.asarray(s.component[lo: lo + len(bins)]) == s.component[c]
        room = bool(np.any(bins[mine][:, 2::3] <= floor))
        tol = self.tol if room else self.tol + self.overhang
        for k, p in enumerate(_pairs(s.codes[c])):
            if s.first.get(p) == c:
                xy = own[3 * k: 3 * k + 2]
                if bool(np.any(xy < low - tol) or np.any(xy > high + tol)):
                    return True
        return False

    def _settle(self, c: int, bins: np.ndarray, lo: int) -> int | None:
        """Check code segment ``c`` (``bins`` decoded from code segment ``lo`` on): the sequence segment to
        take the sequence back to, or None (settled)."""
        s = self.seq
        if self._outside(c, bins, lo):
            if s.tries.get(c, 0) < self.tries:
                s.tries[c] = s.tries.get(c, 0) + 1
                self.stats.redraws += 1
                return s.position[c]
            self.stats.given_up += 1
        s.checked = c + 1
        s.tries.pop(c, None)
        self.stats.checked += 1
        return None

    def segment(self, position: int, tokens: np.ndarray) -> int | None:
        """A complete segment: sequence segment ``position`` with ``tokens`` (4,).

        Returns
        -------
        int or None
            The sequence segment to take the sequence back to and draw again
            from, or None to go on.
        """
        self._truncate(position)
        tokens = np.asarray(tokens, np.int64).reshape(4)
        if self.marker_base is not None and tokens[0] >= self.marker_base:
            return None
        s = self.seq
        c = len(s.codes)
        pairs = _pairs(tokens)
        if s.exterior is None and c and not any(p in s.first for p in pairs):
            s.exterior = c  # the first segment that touches nothing before it
        joined = [s.first[p] for p in pairs if p in s.first]
        s.component.append(s.component[min(joined)] if joined else c)
        s.codes.append(tokens)
        s.position.append(int(position))
        for p in pairs:
            s.first.setdefault(p, c)
        if s.exterior is None:
            return None
        if s.box is None and c >= s.exterior + self.lag:
            self._fix_box(c + 1)
        k = c - self.lag
        if s.box is None or k < max(s.checked, s.exterior):
            return None
        lo = max(0, c + 1 - self.window)
        return self._settle(k, self._bins(lo, c + 1), lo)

    def finish(self, position: int) -> int | None:
        """The end token drawn at sequence segment ``position``: the segments not yet checked, on the
        whole sequence. Returns the segment to take the sequence back to, or None (the sequence ends)."""
        self._truncate(position)
        s = self.seq
        if s.exterior is None or s.checked >= len(s.codes):
            return None
        if s.box is None:
            self._fix_box(len(s.codes))
        first = max(s.checked, s.exterior)
        lo = max(0, first - self.window)
        bins = self._bins(lo, len(s.codes))
        for c in range(first, len(s.codes)):
            back = self._settle(c, bins, lo)
            if back is not None:
                return back
        return None

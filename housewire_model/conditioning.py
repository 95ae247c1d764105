"""Conditions as the transformer reads them: one integer per attribute slot.

A :class:`~housewire_data.condition.Condition` becomes ``A`` integers
(:meth:`ConditionVocab.encode`): one slot per room class (0 free, ``c + 1``
for ``c`` rooms, counts above ``max_count`` clamped), then the roof style
(0 free, ``i + 1`` for ``ROOF_STYLES[i]``), then the footprint bucket (the
same). The vocabulary is stored in a conditional checkpoint, so a
checkpoint keeps meaning what it learned.

Training drops conditions for classifier-free guidance
(:func:`drop_condition`): the whole condition with probability
``condition_dropout``, each of rooms, roof and footprint alone with
``attribute_dropout``, and, for half of the houses (``thinning``), each room
class with probability ``1 - q``, ``q`` uniform per house: a user's
condition names a few classes, a house's names all of them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Iterable, Mapping

import numpy as np

from housewire_data.condition.parse import MAX_COUNT  # the largest room count a slot tells apart

if TYPE_CHECKING:
    import torch

__all__ = ["MAX_COUNT", "ConditionVocab", "default_vocab", "encode_conditions", "house_values", "drop_condition",
           "marker_classes", "count_markers", "asked_rooms", "read_condition_file"]


@dataclass(frozen=True)
class ConditionVocab:
    """The slots of a condition.

    Attributes
    ----------
    room_classes : tuple of str
        One slot each, in this order.
    roof_styles, footprints : tuple of str
        The values of the roof slot and of the footprint slot.
    max_count : int
    """

    room_classes: tuple[str, ...]
    roof_styles: tuple[str, ...]
    footprints: tuple[str, ...]
    max_count: int = MAX_COUNT

    @property
    def sizes(self) -> tuple[int, ...]:
        """Per slot, its values besides 0 (free)."""
        return (self.max_count + 1,) * len(self.room_classes) + (len(self.roof_styles), len(self.footprints))

    @property
    def slots(self) -> int:
        return len(self.room_classes) + 2

    def room_codes(self) -> tuple[tuple[int, ...], ...]:
        """Per room slot, the RPLAN room codes (0 .. 12) it counts."""
        from housewire_data.condition import ROOM_CLASS_CODES

        return tuple(tuple(ROOM_CLASS_CODES[name]) for name in self.room_classes)

    def encode(self, condition) -> np.ndarray:
        """A :class:`~housewire_data.condition.Condition` (or its dict) to (A,) int64."""
        d = condition if isinstance(condition, Mapping) else condition.to_dict()
        out = np.zeros(self.slots, np.int64)
        R = len(self.room_classes)
        for name, n in (d.get("rooms") or {}).items():
            if name not in self.room_classes:
                raise ValueError(f"room class {name!r} is not in this model's condition vocabulary "
                                 f"({', '.join(self.room_classes)})")
            out[self.room_classes.index(name)] = min(int(n), self.max_count) + 1
        for k, (key, values) in enumerate((("roof", self.roof_styles), ("footprint", self.footprints))):
            v = d.get(key)
            if v is not None:
                if v not in values:
                    raise ValueError(f"{key} {v!r} is not in this model's condition vocabulary ({', '.join(values)})")
                out[R + k] = values.index(v) + 1
        return out

    def to_dict(self) -> dict[str, Any]:
        return {"room_classes": list(self.room_classes), "roof_styles": list(self.roof_styles),
                "footprints": list(self.footprints), "max_count": self.max_count}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "ConditionVocab":
        return cls(tuple(d["room_classes"]), tuple(d["roof_styles"]), tuple(d["footprints"]),
                   int(d.get("max_count", MAX_COUNT)))


def default_vocab() -> ConditionVocab:
    """The vocabulary of :mod:`housewire_data.condition` and format v1.1's roof styles."""
    from housewire_data.condition import FOOTPRINT_BUCKETS, ROOM_CLASSES
    from housewire_data.format.house import ROOF_STYLES

    return ConditionVocab(tuple(ROOM_CLASSES), tuple(ROOF_STYLES), tuple(FOOTPRINT_BUCKETS))


def marker_classes(room_codes: tuple[tuple[int, ...], ...], markers: int) -> np.ndarray:
    """Which room slots each room-type marker counts for: (markers, R) bool (the unknown marker: none).

    ``room_codes``: per room slot, the RPLAN codes it counts (:meth:`ConditionVocab.room_codes`).
    """
    out = np.zeros((markers, len(room_codes)), bool)
    for r, codes in enumerate(room_codes):
        out[list(codes), r] = True
    return out


def count_markers(first: "torch.Tensor", classes: "torch.Tensor", marker_base: int) -> "torch.Tensor":
    """The rooms of each room slot begun so far, counted from the segments' first tokens.

    The one count both the transformer's remaining counts and the sampler's
    ``cap_rooms`` read, so that the two never disagree.

    Parameters
    ----------
    first : (B, S) int64
        Each segment's first token; a room-type marker is ``marker_base + t``.
    classes : (markers, R) int64
        Which room slots each marker counts for (:func:`marker_classes`).
    marker_base : int
        The first marker's token.

    Returns
    -------
    (B, S, R) int64
        After segment ``s`` (its own marker counted), the markers of each
        slot's classes among segments ``0 .. s``.
    """
    m = first - marker_base
    is_marker = (m >= 0) & (m < classes.shape[0])
    return (classes[m.clamp(0, classes.shape[0] - 1)] * is_marker[..., None]).cumsum(1)


def asked_rooms(values: np.ndarray, vocab: ConditionVocab) -> np.ndarray:
    """Encoded conditions (N, A) to the rooms asked per room slot: (N, R) int64, -1 where the slot is free."""
    rooms = np.asarray(values, np.int64)[:, : len(vocab.room_classes)]
    return np.where(rooms > 0, rooms - 1, -1)


def encode_conditions(conditions: Iterable, vocab: ConditionVocab) -> np.ndarray:
    """Conditions (or their dicts; None is free) to (N, A) int64."""
    rows = [np.zeros(vocab.slots, np.int64) if c is None else vocab.encode(c) for c in conditions]
    return np.stack(rows) if rows else np.zeros((0, vocab.slots), np.int64)


def house_values(houses, vocab: ConditionVocab) -> np.ndarray:
    """Each house's own condition (every room class counted; its roof and
    footprint where known), encoded: (N, A) int64."""
    from housewire_data.condition import house_condition

    return encode_conditions((house_condition(houses[i]) for i in range(len(houses))), vocab)


def drop_condition(values: "torch.Tensor", vocab: ConditionVocab, condition_dropout: float,
                   attribute_dropout: float, thinning: float = 0.5) -> "torch.Tensor":
    """Conditions (B, A) with parts set free (0) at random (see the module docstring).

    Draws from torch's global generator (the training loop seeds it at every step).
    """
    import torch

    B, A = values.shape
    R = len(vocab.room_classes)
    dev = values.device
    keep = torch.ones(B, A, dtype=torch.bool, device=dev)
    whole = torch.rand(B, device=dev) < condition_dropout
    attr = torch.rand(B, 3, device=dev) < attribute_dropout  # rooms, roof, footprint
    group = torch.tensor([0] * R + [1, 2], device=dev)
    keep &= ~attr[:, group]
    q = torch.rand(B, 1, device=dev)
    thin = (torch.rand(B, 1, device=dev) < thinning) & (torch.rand(B, R, device=dev) >= q)
    keep[:, :R] &= ~thin
    keep &= ~whole[:, None]
    return values.masked_fill(~keep, 0)


def read_condition_file(path) -> list:
    """Conditions, one a line: a JSON object (``Condition.to_dict()``) or a
    JSON string in the condition language. Blank lines are skipped.

    Raises
    ------
    ConditionError
        A line that is neither, naming the file and the line.
    """
    import json
    from pathlib import Path

    from housewire_data.condition import Condition, ConditionError, parse_condition
    from housewire_data.format.errors import ReadError

    path = Path(path)
    if not path.is_file():
        raise ReadError(f"{path}: no such condition file")
    out = []
    for n, line in enumerate(path.read_text().splitlines(), 1):
        if not line.strip():
            continue
        try:
            d = json.loads(line)
            out.append(parse_condition(d) if isinstance(d, str) else Condition.from_dict(d))
        except (json.JSONDecodeError, ConditionError, TypeError, AttributeError, ValueError) as e:
            why = str(e).splitlines()[0] if str(e) else type(e).__name__
            raise ConditionError(f"{path}:{n}: not a condition ({why})") from None
    if not out:
        raise ConditionError(f"{path}: holds no conditions")
    return out

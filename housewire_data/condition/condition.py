"""A condition on a house: room counts per class, a roof style, a footprint
bucket; its JSON form and its error."""

from __future__ import annotations

import numbers
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from housewire_data.format.errors import HousewireError
from housewire_data.format.house import ROOF_STYLES

from .vocabulary import FOOTPRINT_BUCKETS, ROOM_CLASSES

__all__ = ["Condition", "ConditionError"]


class ConditionError(HousewireError, ValueError):
    """A condition that cannot be parsed or does not name known classes."""


@dataclass(frozen=True)
class Condition:
    """What a house is asked to be. Every field left out is free.

    Parameters
    ----------
    rooms : mapping of str to int
        Required number of rooms per class of
        :data:`~housewire_data.condition.ROOM_CLASSES`, only the constrained
        classes (stored read-only, in ``ROOM_CLASSES`` order).
    roof : str, optional
        One of ``ROOF_STYLES`` ("hip", "gable", "mansard").
    footprint : str, optional
        One of :data:`~housewire_data.condition.FOOTPRINT_BUCKETS`.

    Examples
    --------
    >>> Condition({"bedroom": 3}, roof="gable").to_dict()
    {'rooms': {'bedroom': 3}, 'roof': 'gable', 'footprint': None}
    """

    rooms: Mapping[str, int] = field(default_factory=dict)
    roof: str | None = None
    footprint: str | None = None

    def __post_init__(self) -> None:
        rooms = dict(self.rooms)
        for name, n in rooms.items():
            if name not in ROOM_CLASSES:
                raise ConditionError(f"unknown room class {name!r} (known: {', '.join(ROOM_CLASSES)})")
            if isinstance(n, bool) or not isinstance(n, numbers.Integral) or n < 0:
                raise ConditionError(f"room count for {name!r} must be an integer >= 0, got {n!r}")
        if self.roof is not None and self.roof not in ROOF_STYLES:
            raise ConditionError(f"unknown roof style {self.roof!r} (known: {', '.join(ROOF_STYLES)})")
        if self.footprint is not None and self.footprint not in FOOTPRINT_BUCKETS:
            raise ConditionError(f"unknown footprint {self.footprint!r} (known: {', '.join(FOOTPRINT_BUCKETS)})")
        ordered = {name: int(rooms[name]) for name in ROOM_CLASSES if name in rooms}
        object.__setattr__(self, "rooms", MappingProxyType(ordered))

    def __hash__(self) -> int:
        return hash((tuple(self.rooms.items()), self.roof, self.footprint))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Condition):
            return NotImplemented
        return dict(self.rooms) == dict(other.rooms) and (self.roof, self.footprint) == (other.roof, other.footprint)

    @property
    def is_free(self) -> bool:
        """Whether the condition constrains nothing (the unconditional case)."""
        return not self.rooms and self.roof is None and self.footprint is None

    def to_dict(self) -> dict[str, Any]:
        """``{"rooms": {name: count}, "roof": str | None, "footprint": str | None}``."""
        return {"rooms": dict(self.rooms), "roof": self.roof, "footprint": self.footprint}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Condition:
        """The inverse of :meth:`to_dict`; missing keys are free.

        Raises
        ------
        ConditionError
            Not an object, an unknown key, class, style or bucket, a bad count.
        """
        if not isinstance(d, Mapping):
            raise ConditionError(f"a condition must be a JSON object, got {type(d).__name__}")
        unknown = set(d) - {"rooms", "roof", "footprint"}
        if unknown:
            raise ConditionError(f"unknown condition key(s) {', '.join(sorted(map(str, unknown)))} "
                                 "(known: rooms, roof, footprint)")
        rooms = d.get("rooms") or {}
        if not isinstance(rooms, Mapping):
            raise ConditionError(f"'rooms' must be an object of counts, got {type(rooms).__name__}")
        return cls(rooms=dict(rooms), roof=d.get("roof"), footprint=d.get("footprint"))

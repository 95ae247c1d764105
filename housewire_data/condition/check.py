"""A house's own condition, and whether a house satisfies a condition."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from housewire_data.format.house import House

from .condition import Condition
from .footprint import wireframe_footprint
from .roof import classify_roof
from .vocabulary import ROOM_CLASS_CODES, ROOM_CLASSES, footprint_bucket

__all__ = ["check_condition", "condition_accuracy", "house_condition", "measured_footprint", "room_counts"]

CHECKED = ("rooms", "roof", "footprint", "all")


def room_counts(room_type: np.ndarray) -> dict[str, int]:
    """Rooms per class of :data:`ROOM_CLASSES`.

    Parameters
    ----------
    room_type : (C,) int
        Per component, the RPLAN room code (-1 for the exterior, the roof and
        unknown rooms, which no class counts).
    """
    rt = np.asarray(room_type)
    return {name: int(np.isin(rt, ROOM_CLASS_CODES[name]).sum()) for name in ROOM_CLASSES}


def measured_footprint(house: House) -> str | None:
    """The footprint bucket of a house's exterior walls (from geometry), None
    where they bound no area."""
    fp = wireframe_footprint(house.vertices, house.lines, house.semantic)
    if fp is None or not np.isfinite(fp[1]):
        return None
    return footprint_bucket(*fp)


def house_condition(house: House) -> Condition:
    """The condition a built house carries: every class of :data:`ROOM_CLASSES`
    counted from ``room_type``, the stored roof style, the bucket of the
    stored footprint (roof and footprint None where not stored)."""
    footprint = None
    if house.footprint_area is not None and house.footprint_aspect is not None:
        footprint = footprint_bucket(house.footprint_area, house.footprint_aspect)
    return Condition(rooms=room_counts(house.room_type), roof=house.roof_style, footprint=footprint)


def check_condition(house: House, condition: Condition) -> dict[str, bool | None]:
    """Whether a house satisfies a condition, per attribute, measured on the
    house: room counts from ``room_type``, the roof style from the roof's
    geometry (:func:`classify_roof`), the footprint bucket from the exterior
    walls' geometry.

    Returns
    -------
    dict
        ``{"rooms": bool, "roof": bool, "footprint": bool, "all": bool}``;
        None for an attribute the condition leaves free; ``all`` is whether
        every constrained attribute holds (True for a free condition).
    """
    out: dict[str, bool | None] = {"rooms": None, "roof": None, "footprint": None}
    if condition.rooms:
        counts = room_counts(house.room_type)
        out["rooms"] = all(counts[name] == n for name, n in condition.rooms.items())
    if condition.roof is not None:
        out["roof"] = classify_roof(house) == condition.roof
    if condition.footprint is not None:
        out["footprint"] = measured_footprint(house) == condition.footprint
    out["all"] = all(v for v in out.values() if v is not None)
    return out


def condition_accuracy(checks: Iterable[dict[str, bool | None]]) -> dict[str, float | None]:
    """Percent of checks that hold, per attribute, over the checks that
    constrain it (None where none does); ``all`` over every check.

    Returns
    -------
    dict
        ``{"rooms": %, "roof": %, "footprint": %, "all": %}`` in [0, 100].
    """
    checks = list(checks)
    out: dict[str, float | None] = {}
    for key in CHECKED:
        vals = [c[key] for c in checks if c.get(key) is not None]
        out[key] = 100.0 * sum(bool(v) for v in vals) / len(vals) if vals else None
    return out

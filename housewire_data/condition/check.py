"""A house's own condition, and whether a house satisfies a condition."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from housewire_data.format.house import House

from .condition import Condition
from .footprint import wireframe_footprint
from .roof import classify_roof
from .vocabulary import ROOM_CLASS_CODES, ROOM_CLASSES, footprint_bucket

__all__ = ["check_condition", "condition_accuracy", "house_condition", "measure_house", "measured_footprint",
           "room_counts"]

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


def measure_house(house: House, attributes: Iterable[str] = ("rooms", "roof", "footprint"),
                  into: dict | None = None) -> dict:
    """What a condition is checked against, measured on the house's geometry.

    Parameters
    ----------
    house : House
    attributes : iterable of str
        Which of ``rooms``, ``roof`` and ``footprint`` to measure (the roof
        classifier and the footprint are the costly ones).
    into : dict, optional
        Measurements already made: those are kept, not made again, and the
        new ones are added to it.

    Returns
    -------
    dict
        ``into`` (or a new dict) with ``rooms``: the counts per class
        (:func:`room_counts`); ``roof``: the classified style
        (:func:`classify_roof`); ``footprint``: the bucket
        (:func:`measured_footprint`); for the attributes asked for.
    """
    out = {} if into is None else into
    want = [a for a in attributes if a not in out]
    if "rooms" in want:
        out["rooms"] = room_counts(house.room_type)
    if "roof" in want:
        out["roof"] = classify_roof(house)
    if "footprint" in want:
        out["footprint"] = measured_footprint(house)
    return out


def check_condition(house: House, condition: Condition, measured: dict | None = None) -> dict[str, bool | None]:
    """Whether a house satisfies a condition, per attribute, measured on the
    house: room counts from ``room_type``, the roof style from the roof's
    geometry (:func:`classify_roof`), the footprint bucket from the exterior
    walls' geometry.

    Parameters
    ----------
    house : House
    condition : Condition
    measured : dict, optional
        Measurements of the house already made (:func:`measure_house`); what
        the condition constrains and it lacks is measured and added to it.

    Returns
    -------
    dict
        ``{"rooms": bool, "roof": bool, "footprint": bool, "all": bool}``;
        None for an attribute the condition leaves free; ``all`` is whether
        every constrained attribute holds (True for a free condition).
    """
    wanted = [k for k, v in (("rooms", condition.rooms), ("roof", condition.roof),
                             ("footprint", condition.footprint)) if v]
    m = measure_house(house, wanted, into=measured)
    out: dict[str, bool | None] = {"rooms": None, "roof": None, "footprint": None}
    if condition.rooms:
        out["rooms"] = all(m["rooms"][name] == n for name, n in condition.rooms.items())
    if condition.roof is not None:
        out["roof"] = m["roof"] == condition.roof
    if condition.footprint is not None:
        out["footprint"] = m["footprint"] == condition.footprint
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

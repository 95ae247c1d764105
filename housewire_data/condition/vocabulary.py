"""The classes a condition counts, the footprint buckets, and the words of the
condition language (docs/conditions.md)."""

from __future__ import annotations

import math

__all__ = [
    "FILLER_WORDS",
    "FOOTPRINT_BUCKETS",
    "FOOTPRINT_LARGE_FROM",
    "FOOTPRINT_SMALL_BELOW",
    "FOOTPRINT_WORDS",
    "NUMBER_WORDS",
    "ROOF_WORDS",
    "ROOM_CLASSES",
    "ROOM_CLASS_CODES",
    "ROOM_SINGULARS",
    "ROOM_WORDS",
    "footprint_bucket",
]

# RPLAN's room categories 0-12 (housewire_data.plans.codes), in code order, then the groups
ROOM_CLASSES = (
    "living room",
    "master room",
    "kitchen",
    "bathroom",
    "dining room",
    "child room",
    "study room",
    "second room",
    "guest room",
    "balcony",
    "entrance",
    "storage",
    "wall-in",
    "bedroom",
)

#: Each class to the RPLAN room codes it counts.
ROOM_CLASS_CODES: dict[str, tuple[int, ...]] = {
    **{name: (code,) for code, name in enumerate(ROOM_CLASSES[:13])},
    "bedroom": (1, 5, 7, 8),  # master, child, second and guest rooms
}

FOOTPRINT_BUCKETS = ("small", "medium", "large")
# near the terciles of 150 synthetic plans (seed 3: 18.0k and 25.9k px²); the six
# published houses measure 16.8k to 25.5k px²
#: Footprint area (square RPLAN pixels) where "medium" starts.
FOOTPRINT_SMALL_BELOW = 18_000.0
#: Footprint area where "large" starts.
FOOTPRINT_LARGE_FROM = 25_000.0


def footprint_bucket(area: float, aspect: float) -> str:
    """The footprint bucket of an exterior outline.

    ``small`` below 18,000 px² (a 134 px square), ``large`` from 25,000 px²
    (a 158 px square), ``medium`` between. Only the area decides the bucket;
    the aspect ratio is checked (it must be >= 1) and recorded beside it.

    Parameters
    ----------
    area : float
        Area of the exterior outline in square RPLAN pixels, > 0.
    aspect : float
        Long side over short side of its bounding box, >= 1.

    Returns
    -------
    str
        One of :data:`FOOTPRINT_BUCKETS`.
    """
    area, aspect = float(area), float(aspect)
    if not (math.isfinite(area) and area > 0):
        raise ValueError(f"footprint area must be finite and > 0, got {area}")
    if not (math.isfinite(aspect) and aspect >= 1):
        raise ValueError(f"footprint aspect must be finite and >= 1, got {aspect}")
    if area < FOOTPRINT_SMALL_BELOW:
        return "small"
    return "medium" if area < FOOTPRINT_LARGE_FROM else "large"


_ROOM_SINGULARS = {
    "living room": "living room", "living": "living room", "lounge": "living room",
    "master room": "master room", "master bedroom": "master room", "master": "master room",
    "kitchen": "kitchen",
    "bathroom": "bathroom", "bath": "bathroom", "washroom": "bathroom", "toilet": "bathroom",
    "dining room": "dining room", "dining": "dining room",
    "child room": "child room", "children's room": "child room", "child bedroom": "child room",
    "kid room": "child room", "kids room": "child room",
    "study room": "study room", "study": "study room", "office": "study room",
    "second room": "second room", "second bedroom": "second room",
    "guest room": "guest room", "guest bedroom": "guest room",
    "balcony": "balcony",
    "entrance": "entrance", "entry": "entrance", "hall": "entrance",
    "storage": "storage", "storage room": "storage", "storeroom": "storage",
    "wall-in": "wall-in", "closet": "wall-in",
    "bedroom": "bedroom", "bed room": "bedroom",
}
#: The singular room phrases (a phrase without a count means one of them).
ROOM_SINGULARS = frozenset(_ROOM_SINGULARS)


def _plurals(phrases: dict[str, str]) -> dict[str, str]:
    out = dict(phrases)
    for phrase, name in phrases.items():
        *head, last = phrase.split(" ")
        if last.endswith("y") and last[-2:] not in ("ay", "ey", "oy", "uy"):
            plural = last[:-1] + "ies"
        elif last.endswith(("s", "sh", "ch", "x")):
            plural = last + "es"
        else:
            plural = last + "s"
        out.setdefault(" ".join([*head, plural]), name)
    return out


#: Room phrases (singular and plural) to their class in :data:`ROOM_CLASSES`.
ROOM_WORDS: dict[str, str] = {**_plurals(_ROOM_SINGULARS), "children rooms": "child room"}

#: Roof phrases to their style (housewire_data.format.house.ROOF_STYLES).
ROOF_WORDS: dict[str, str] = {
    "hip": "hip", "hipped": "hip", "gable": "gable", "gabled": "gable", "mansard": "mansard",
}

#: Footprint words to their bucket.
FOOTPRINT_WORDS: dict[str, str] = {"small": "small", "medium": "medium", "large": "large",
                                   "big": "large", "mid-size": "medium", "midsize": "medium"}

#: Counts as words (and "a", "an", "no").
NUMBER_WORDS: dict[str, int] = {
    "no": 0, "zero": 0, "a": 1, "an": 1, "one": 1, "single": 1, "two": 2, "three": 3, "four": 4, "five": 5,
    "six": 6, "seven": 7, "eight": 8, "nine": 9, "ten": 10, "eleven": 11, "twelve": 12,
}

#: Words that carry no constraint.
FILLER_WORDS = frozenset({
    "and", "with", "the", "of", "plus", "also", "house", "houses", "home", "plan", "roof", "roofs",
    "roofed", "footprint", "sized", "size", "having", "has", "wireframe",
})

"""Conditions on houses (docs/conditions.md): the room program, the roof
style and the footprint a house is asked for, the language they are written
in, and the checks that say whether a house obeys.

=================  =========================================================
module             what it holds
=================  =========================================================
``vocabulary``     room classes and their RPLAN codes, footprint buckets, words
``condition``      :class:`Condition`, its JSON form, :class:`ConditionError`
``parse``          the condition language (:func:`parse_condition`)
``footprint``      area and aspect of an outline or of exterior walls
``roof``           the roof style from the roof's geometry (:func:`classify_roof`)
``check``          a house's own condition, the check, the accuracy
=================  =========================================================
"""

from housewire_data.format.house import ROOF_STYLES

from .check import check_condition, condition_accuracy, house_condition, room_counts
from .condition import Condition, ConditionError
from .parse import condition_text, parse_condition
from .roof import ROOF_UNKNOWN, classify_roof
from .vocabulary import (
    FOOTPRINT_BUCKETS,
    ROOM_CLASS_CODES,
    ROOM_CLASSES,
    footprint_bucket,
)

__all__ = [
    "FOOTPRINT_BUCKETS",
    "ROOF_STYLES",
    "ROOF_UNKNOWN",
    "ROOM_CLASSES",
    "ROOM_CLASS_CODES",
    "Condition",
    "ConditionError",
    "check_condition",
    "classify_roof",
    "condition_accuracy",
    "condition_text",
    "footprint_bucket",
    "house_condition",
    "parse_condition",
    "room_counts",
]

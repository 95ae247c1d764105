"""Conditions: the dataclass and its JSON form, the classes, the footprint buckets, the check."""

import math

import numpy as np
import pytest

from housewire_data.condition import (
    FOOTPRINT_BUCKETS,
    ROOM_CLASS_CODES,
    ROOM_CLASSES,
    Condition,
    ConditionError,
    check_condition,
    condition_accuracy,
    footprint_bucket,
    house_condition,
    room_counts,
)
from housewire_data.condition.footprint import outline_footprint, wireframe_footprint
from housewire_data.condition.vocabulary import (
    FOOTPRINT_LARGE_FROM,
    FOOTPRINT_SMALL_BELOW,
)
from housewire_data.plans.codes import ROOM_TYPE_NAMES, ROOM_TYPES


def test_room_classes_cover_every_rplan_room_and_the_bedroom_group():
    assert ROOM_CLASSES[:13] == tuple(ROOM_TYPE_NAMES[c] for c in ROOM_TYPES)
    assert ROOM_CLASS_CODES["bedroom"] == (1, 5, 7, 8)
    assert set(ROOM_CLASS_CODES) == set(ROOM_CLASSES)
    for code in ROOM_TYPES:
        assert ROOM_CLASS_CODES[ROOM_TYPE_NAMES[code]] == (code,)


def test_to_dict_from_dict_round_trip_and_order():
    c = Condition({"bedroom": 3, "kitchen": 1, "bathroom": 2}, roof="gable", footprint="small")
    d = c.to_dict()
    assert d == {"rooms": {"kitchen": 1, "bathroom": 2, "bedroom": 3}, "roof": "gable", "footprint": "small"}
    assert list(d["rooms"]) == ["kitchen", "bathroom", "bedroom"]
    assert Condition.from_dict(d) == c and hash(Condition.from_dict(d)) == hash(c)
    assert Condition.from_dict({}) == Condition() and Condition().is_free
    numpy_count = Condition({"bedroom": np.int64(2)})
    assert numpy_count.to_dict()["rooms"] == {"bedroom": 2} and type(numpy_count.rooms["bedroom"]) is int
    assert Condition.from_dict({"roof": "hip"}).to_dict() == {"rooms": {}, "roof": "hip", "footprint": None}
    with pytest.raises(TypeError):
        c.rooms["bedroom"] = 4  # read-only


@pytest.mark.parametrize("d, message", [
    ({"rooms": {"garage": 1}}, "unknown room class 'garage'"),
    ({"rooms": {"bedroom": -1}}, "integer >= 0"),
    ({"rooms": {"bedroom": 1.5}}, "integer >= 0"),
    ({"rooms": {"bedroom": True}}, "integer >= 0"),
    ({"roof": "flat"}, "unknown roof style 'flat'"),
    ({"footprint": "huge"}, "unknown footprint 'huge'"),
    ({"colour": "red"}, "unknown condition key(s) colour"),
    ({"rooms": [1, 2]}, "'rooms' must be an object"),
    ([1], "must be a JSON object"),
])
def test_from_dict_errors(d, message):
    with pytest.raises(ConditionError, match=message.replace("(", r"\(").replace(")", r"\)")):
        Condition.from_dict(d)


def test_footprint_buckets_at_their_edges():
    assert FOOTPRINT_BUCKETS == ("small", "medium", "large")
    assert footprint_bucket(1.0, 1.0) == "small"
    assert footprint_bucket(math.nextafter(FOOTPRINT_SMALL_BELOW, 0), 3.0) == "small"
    assert footprint_bucket(FOOTPRINT_SMALL_BELOW, 1.0) == "medium"
    assert footprint_bucket(math.nextafter(FOOTPRINT_LARGE_FROM, 0), 1.0) == "medium"
    assert footprint_bucket(FOOTPRINT_LARGE_FROM, 1.0) == "large"
    for area, aspect in [(0.0, 1.0), (-5.0, 1.0), (float("nan"), 1.0), (100.0, 0.5), (100.0, float("inf"))]:
        with pytest.raises(ValueError):
            footprint_bucket(area, aspect)


def test_outline_and_wireframe_footprints_agree_on_an_l_shape():
    # an L of 100 x 60 px minus a 40 x 30 px notch: 6000 - 1200 = 4800 px², bbox 100 x 60
    xy = np.array([[0, 0], [100, 0], [100, 30], [60, 30], [60, 60], [0, 60]], float)
    assert outline_footprint(xy) == (4800.0, 100 / 60)
    k = len(xy)
    v = np.vstack([np.column_stack([xy / 128, np.full(k, z)]) for z in (-0.1, 0.1)])
    ring = [[i, (i + 1) % k] for i in range(k)]
    lines = np.array(ring + [[a + k, b + k] for a, b in ring] + [[i, i + k] for i in range(k)])
    area, aspect = wireframe_footprint(v, lines, np.zeros(len(lines), np.uint8))
    assert area == pytest.approx(4800.0, rel=1e-12) and aspect == pytest.approx(100 / 60, rel=1e-12)
    assert wireframe_footprint(v, lines, np.full(len(lines), 1, np.uint8)) is None  # no exterior walls


def test_room_counts_and_check_on_a_built_house(rect_house):
    # two rooms: a living room (0) and a bathroom (3); hip roof; 40 x 80 px outline
    counts = room_counts(rect_house.room_type)
    assert counts["living room"] == 1 and counts["bathroom"] == 1 and counts["bedroom"] == 0
    assert sum(counts.values()) == 2
    own = house_condition(rect_house)
    assert own.roof == "hip" and own.footprint == "small" and dict(own.rooms) == counts
    assert check_condition(rect_house, own) == {"rooms": True, "roof": True, "footprint": True, "all": True}
    wrong = Condition({"bathroom": 2}, roof="gable")
    assert check_condition(rect_house, wrong) == {"rooms": False, "roof": False, "footprint": None, "all": False}
    assert check_condition(rect_house, Condition()) == {"rooms": None, "roof": None, "footprint": None, "all": True}
    half = Condition({"bathroom": 1, "bedroom": 1}, footprint="small")
    assert check_condition(rect_house, half) == {"rooms": False, "roof": None, "footprint": True, "all": False}


def test_condition_accuracy_counts_only_constrained_attributes():
    checks = [
        {"rooms": True, "roof": None, "footprint": True, "all": True},
        {"rooms": False, "roof": True, "footprint": None, "all": False},
        {"rooms": True, "roof": False, "footprint": None, "all": False},
        {"rooms": True, "roof": None, "footprint": None, "all": True},
    ]
    assert condition_accuracy(checks) == {"rooms": 75.0, "roof": 50.0, "footprint": 100.0, "all": 50.0}
    assert condition_accuracy([]) == {"rooms": None, "roof": None, "footprint": None, "all": None}


def test_check_condition_measures_what_it_lacks_and_reuses_what_it_is_given(rect_house):
    from housewire_data.condition.check import measure_house

    own = house_condition(rect_house)
    roof_only = Condition(roof=own.roof)
    measured: dict = {}
    assert check_condition(rect_house, roof_only, measured)["roof"] is True
    assert measured == {"roof": own.roof}  # only what the condition constrains
    other = "gable" if own.roof != "gable" else "hip"
    given = {"roof": other}  # a measurement already made is used, not redone
    assert check_condition(rect_house, roof_only, given) == {"rooms": None, "roof": False, "footprint": None,
                                                            "all": False}
    assert measure_house(rect_house) == {"rooms": room_counts(rect_house.room_type), "roof": own.roof,
                                         "footprint": own.footprint}

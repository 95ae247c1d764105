"""The condition language: a table of phrasings, and its errors."""

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from housewire_data.condition import (
    FOOTPRINT_BUCKETS,
    ROOF_STYLES,
    ROOM_CLASSES,
    Condition,
    ConditionError,
    parse_condition,
)
from housewire_data.condition.parse import MAX_COUNT, condition_text
from housewire_data.format.errors import HousewireError

PHRASINGS = [
    ("three bedrooms, two bathrooms and a gable roof", {"bedroom": 3, "bathroom": 2}, "gable", None),
    ("3 bedrooms, 2 baths, gable roof", {"bedroom": 3, "bathroom": 2}, "gable", None),
    ("Three Bedrooms; Two Bathrooms & a GABLE roof.", {"bedroom": 3, "bathroom": 2}, "gable", None),
    ("a small three-bedroom house with a hipped roof", {"bedroom": 3}, "hip", "small"),
    ("a large house with a mansard roof", {}, "mansard", "large"),
    ("medium footprint", {}, None, "medium"),
    ("a big mansard-roofed home", {}, "mansard", "large"),
    ("one kitchen", {"kitchen": 1}, None, None),
    ("a kitchen", {"kitchen": 1}, None, None),
    ("kitchen", {"kitchen": 1}, None, None),
    ("an entrance and a balcony", {"entrance": 1, "balcony": 1}, None, None),
    ("no balcony", {"balcony": 0}, None, None),
    ("without a balcony", {"balcony": 0}, None, None),
    ("zero storage rooms", {"storage": 0}, None, None),
    ("two balconies", {"balcony": 2}, None, None),
    ("a living room, a dining room and a study", {"living room": 1, "dining room": 1, "study room": 1}, None, None),
    ("a master bedroom, a second bedroom and two children's rooms",
     {"master room": 1, "second room": 1, "child room": 2}, None, None),
    ("a master bedroom and two children\u2019s rooms", {"master room": 1, "child room": 2}, None, None),
    ("a 3-bedroom house", {"bedroom": 3}, None, None),
    ("a master room, a guest room, a child room", {"master room": 1, "guest room": 1, "child room": 1}, None, None),
    ("2 studies and a storeroom", {"study room": 2, "storage": 1}, None, None),
    ("twelve bedrooms", {"bedroom": 12}, None, None),
    ("12 bedrooms", {"bedroom": 12}, None, None),
    ("eleven bathrooms", {"bathroom": 11}, None, None),
    ("a wall-in", {"wall-in": 1}, None, None),
    ("four bed rooms", {"bedroom": 4}, None, None),
    ("two bedrooms and a master room", {"bedroom": 2, "master room": 1}, None, None),
    ("gable", {}, "gable", None),
    ("gabled roof, small", {}, "gable", "small"),
    ("a hip roof and a hip roof", {}, "hip", None),
]


@pytest.mark.parametrize("text, rooms, roof, footprint", PHRASINGS, ids=[p[0] for p in PHRASINGS])
def test_phrasings(text, rooms, roof, footprint):
    c = parse_condition(text)
    assert c == Condition(rooms=rooms, roof=roof, footprint=footprint)
    assert dict(c.rooms) == rooms and c.roof == roof and c.footprint == footprint


def test_the_issue_example_as_json():
    c = parse_condition("three bedrooms, two bathrooms and a gable roof")
    assert c.to_dict() == {"rooms": {"bathroom": 2, "bedroom": 3}, "roof": "gable", "footprint": None}


ERRORS = [
    ("three bedrooms and a garage", "unknown word 'garage'"),
    ("3 rooms", "unknown word 'rooms'"),
    ("a flat roof", "unknown word 'flat'"),
    ("thirteen bedrooms", "unknown word 'thirteen'"),
    ("13 bedrooms", "count '13' is above 12"),
    ("bedrooms", "'bedrooms' needs a count"),
    ("two bedrooms and three bedrooms", "'bedroom' given twice"),
    ("a master bedroom and a master room", "'master room' given twice"),
    ("a gable roof and a hip roof", "two roof styles ('gable', 'hip')"),
    ("small and large", "two sizes ('small', 'large')"),
    ("two three bedrooms", "two counts in a row ('two', 'three')"),
    ("three gable roofs", "count 'three' is not followed by a room"),
    ("three and a kitchen", "count 'three' is not followed by a room"),
    ("two bathrooms and 3", "count '3' at the end"),
    ("", "empty condition"),
    ("  ,;  ", "empty condition"),
]


@pytest.mark.parametrize("text, message", ERRORS, ids=[e[0] or "empty" for e in ERRORS])
def test_errors(text, message):
    with pytest.raises(ConditionError) as e:
        parse_condition(text)
    msg = str(e.value)
    assert message in msg, msg
    assert "\n" not in msg
    assert isinstance(e.value, ValueError) and isinstance(e.value, HousewireError)


def test_unknown_word_lists_the_vocabulary():
    with pytest.raises(ConditionError) as e:
        parse_condition("two bedrooms and a pool")
    msg = str(e.value)
    assert msg.startswith("unknown word 'pool' in 'two bedrooms and a pool'; known words: ")
    for word in ("bedroom", "bathroom", "bath", "kitchen", "living room", "dining room", "balcony", "storage",
                 "study", "entrance", "master room", "guest room", "hip", "gable", "mansard", "small", "medium",
                 "large", "twelve"):
        assert word in msg, word


def test_parsing_is_deterministic_and_round_trips():
    text = "a large house, three bedrooms, two baths, a kitchen and a mansard roof"
    first = parse_condition(text)
    assert all(parse_condition(text) == first for _ in range(3))
    assert Condition.from_dict(first.to_dict()) == first
    assert list(first.to_dict()["rooms"]) == ["kitchen", "bathroom", "bedroom"]  # ROOM_CLASSES order


ROOMS = st.dictionaries(st.sampled_from(ROOM_CLASSES), st.integers(0, MAX_COUNT), max_size=len(ROOM_CLASSES))
CONDITIONS = st.builds(Condition, rooms=ROOMS, roof=st.none() | st.sampled_from(ROOF_STYLES),
                       footprint=st.none() | st.sampled_from(FOOTPRINT_BUCKETS))


@settings(max_examples=200, deadline=None)
@given(CONDITIONS)
def test_condition_text_parses_back_to_the_same_condition(c):
    assert parse_condition(condition_text(c)) == c


def test_condition_text_reads_well():
    assert condition_text(parse_condition("3 bedrooms, 2 baths, gable")) == (
        "a house with two bathrooms, three bedrooms and a gable roof")
    assert condition_text(Condition({"entrance": 1, "balcony": 2, "storage": 0}, footprint="small")) == (
        "a small house with two balconies, an entrance and no storage rooms")
    assert condition_text(Condition()) == "a house"
    with pytest.raises(ConditionError, match="above 12"):
        condition_text(Condition({"bedroom": 13}))

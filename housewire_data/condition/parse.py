"""The condition language: "three bedrooms, two bathrooms and a gable roof"
to a :class:`Condition` (docs/conditions.md).

Deterministic and small: the text is lower-cased and split into words at
spaces, punctuation and hyphens (``wall-in`` and ``mid-size`` stay whole);
a count (digits or a word up to twelve, ``a``/``an`` for one, ``no`` for
zero) applies to the room phrase after it; a roof word sets the roof; a
size word sets the footprint; filler words (``and``, ``with``, ``house``,
``roof`` ...) carry nothing. Anything else is an error naming the word.
"""

from __future__ import annotations

import re

from .condition import Condition, ConditionError
from .vocabulary import (
    FILLER_WORDS,
    FOOTPRINT_WORDS,
    NUMBER_WORDS,
    ROOF_WORDS,
    ROOM_CLASSES,
    ROOM_SINGULARS,
    ROOM_WORDS,
)

__all__ = ["MAX_COUNT", "condition_text", "parse_condition", "vocabulary"]

#: The largest count the language accepts, in digits or words.
MAX_COUNT = 12

_KEEP_HYPHEN = ("wall-in", "mid-size")
_MAX_PHRASE = max(len(p.split(" ")) for p in ROOM_WORDS)
_SOFT = ("a", "an")  # articles: a count of one, or nothing before a roof or a size


def vocabulary() -> str:
    """Every word the parser knows, as one line (the tail of its error messages)."""
    rooms = ", ".join(sorted(ROOM_SINGULARS))
    return (f"rooms: {rooms} (and their plurals); counts: 0-{MAX_COUNT} or "
            f"{', '.join(NUMBER_WORDS)}, without; roofs: {', '.join(ROOF_WORDS)}; "
            f"sizes: {', '.join(FOOTPRINT_WORDS)}; fillers: {', '.join(sorted(FILLER_WORDS))}")


def _words(text: str) -> list[str]:
    text = text.lower().replace("\u2019", "'")  # a typographic apostrophe: children’s room
    for keep in _KEEP_HYPHEN:
        text = text.replace(keep, keep.replace("-", "\0"))
    text = text.replace("-", " ").replace("\0", "-")
    return re.findall(r"[a-z0-9'\-]+|[^\sa-z0-9'\-,.;:&+!?()]+", text)


def parse_condition(text: str) -> Condition:
    """Parse a condition written in words.

    Parameters
    ----------
    text : str
        E.g. ``"three bedrooms, two bathrooms and a gable roof"``.

    Returns
    -------
    Condition

    Raises
    ------
    ConditionError
        An unknown word (the message names it and lists the vocabulary), a
        count above twelve or with nothing to count, a plural without a count,
        a class, roof or size given twice, or an empty text.

    Examples
    --------
    >>> parse_condition("3 bedrooms, a bathroom and a gable roof").to_dict()
    {'rooms': {'bathroom': 1, 'bedroom': 3}, 'roof': 'gable', 'footprint': None}
    """
    words = _words(text)
    if not words:
        raise ConditionError(f"empty condition {text!r}; known words: {vocabulary()}")
    rooms: dict[str, int] = {}
    roof = footprint = None
    count: int | None = None  # the pending count
    count_word = ""
    i = 0

    def take_count(n: int, word: str) -> None:
        nonlocal count, count_word
        if count is not None and count_word not in _SOFT:
            raise ConditionError(f"two counts in a row ({count_word!r}, {word!r}) in {text!r}")
        count, count_word = n, word

    def drop_count(before: str) -> None:
        nonlocal count, count_word
        if count is not None and count_word not in _SOFT:
            raise ConditionError(f"count {count_word!r} is not followed by a room (it precedes {before!r}) in {text!r}")
        count, count_word = None, ""

    while i < len(words):
        w = words[i]
        phrase = None
        for k in range(min(_MAX_PHRASE, len(words) - i), 0, -1):
            cand = " ".join(words[i : i + k])
            if cand in ROOM_WORDS:
                phrase = cand
                break
        if phrase is not None:
            name = ROOM_WORDS[phrase]
            if count is None:
                if phrase not in ROOM_SINGULARS:
                    raise ConditionError(f"{phrase!r} needs a count (e.g. 'two {phrase}') in {text!r}")
                n = 1
            else:
                n = count
            if name in rooms:
                raise ConditionError(f"{name!r} given twice in {text!r}")
            rooms[name] = n
            count, count_word = None, ""
            i += len(phrase.split(" "))
            continue
        if w.isdigit():
            n = int(w)
            if n > MAX_COUNT:
                raise ConditionError(f"count {w!r} is above {MAX_COUNT} in {text!r}")
            take_count(n, w)
        elif w == "without":
            take_count(0, w)
        elif w in NUMBER_WORDS:
            if w in _SOFT and count is not None:
                pass  # "without a balcony", "no a": the count stands
            else:
                take_count(NUMBER_WORDS[w], w)
        elif w in ROOF_WORDS:
            drop_count(w)
            if roof is not None and roof != ROOF_WORDS[w]:
                raise ConditionError(f"two roof styles ({roof!r}, {ROOF_WORDS[w]!r}) in {text!r}")
            roof = ROOF_WORDS[w]
        elif w in FOOTPRINT_WORDS:
            drop_count(w)
            if footprint is not None and footprint != FOOTPRINT_WORDS[w]:
                raise ConditionError(f"two sizes ({footprint!r}, {FOOTPRINT_WORDS[w]!r}) in {text!r}")
            footprint = FOOTPRINT_WORDS[w]
        elif w in FILLER_WORDS:
            drop_count(w)
        else:
            raise ConditionError(f"unknown word {w!r} in {text!r}; known words: {vocabulary()}")
        i += 1
    if count is not None and count_word not in _SOFT:
        raise ConditionError(f"count {count_word!r} at the end of {text!r} counts nothing")
    return Condition(rooms=rooms, roof=roof, footprint=footprint)


_PLURALS = {"balcony": "balconies", "storage": "storage rooms"}
_COUNT_NAMES = ("no", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten", "eleven", "twelve")


def condition_text(condition: Condition) -> str:
    """A condition in the language, canonical: what :func:`parse_condition`
    reads back to the same condition (for captions and logs).

    Examples
    --------
    >>> condition_text(parse_condition("3 bedrooms, 2 baths, gable"))
    'a house with two bathrooms, three bedrooms and a gable roof'
    """
    parts = []
    for name in ROOM_CLASSES:
        if name not in condition.rooms:
            continue
        n = condition.rooms[name]
        if n > MAX_COUNT:
            raise ConditionError(f"count {n} for {name!r} is above {MAX_COUNT}: the language cannot say it")
        noun = name if n == 1 else _PLURALS.get(name, name + "s")
        count = ("an" if name[0] in "aeiou" else "a") if n == 1 else _COUNT_NAMES[n]
        parts.append(f"{count} {noun}")
    if condition.roof is not None:
        parts.append(f"a {condition.roof} roof")
    size = f"a {condition.footprint} house" if condition.footprint is not None else "a house"
    if not parts:
        return size
    body = parts[0] if len(parts) == 1 else ", ".join(parts[:-1]) + " and " + parts[-1]
    return f"{size} with {body}"

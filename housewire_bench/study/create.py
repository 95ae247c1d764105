"""``hwire study create``: a study folder from the houses of two or more methods.

Every method's houses are read through
:func:`housewire_data.format.open.open_houses` (a samples folder, a
published-layout folder, a dataset, ``PATH:split`` for one split), the pairs
drawn by :func:`.design.design_pairs`, and each house shown gets a picture
``houses/STEM.png`` and an interactive page ``houses/STEM.html``, drawn by
functions the caller passes in (the bench does not import the data package's
views: the CLI passes :func:`housewire_data.views.render.render_houses` and
:func:`housewire_data.views.viewer.write_house_page`). The database is written
last, so a folder with ``study.sqlite`` is a complete study.
"""

from __future__ import annotations

import dataclasses
import hashlib
import hmac
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from housewire_data.format.errors import UsageError
from housewire_data.format.house import House
from housewire_data.format.open import open_houses

from ..progress import tqdm_progress
from .database import HOUSES_DIR, STUDY_DB, HouseRow, MethodRow, write_design
from .design import design_pairs

__all__ = ["MethodSpec", "create_study", "parse_method"]


@dataclass(frozen=True)
class MethodSpec:
    """A method of a study: its name, the path of its houses, and for a dataset one split (``None``: all)."""

    name: str
    path: str
    split: str | None = None


def parse_method(text: str) -> MethodSpec:
    """``NAME=PATH`` or ``NAME=PATH:split`` (the split only where ``PATH:split`` is not itself a path)."""
    name, eq, spec = text.partition("=")
    name = name.strip()
    if not eq or not name or not spec:
        raise UsageError(f"--method {text!r}: expected NAME=PATH or NAME=PATH:split")
    path, split = spec, None
    if not os.path.exists(spec) and ":" in spec:
        path, _, split = spec.rpartition(":")
        if not split:
            raise UsageError(f"--method {text!r}: empty split after ':'")
    return MethodSpec(name, path, split)


def _name_key(seed: int, houses: Sequence[House]) -> bytes:
    """The key of the pictures' names: the seed and the geometry of every house shown.

    Whoever holds the inputs and the seed can rebuild the study byte for byte;
    a participant, who sees only pictures, cannot compute a name from a
    method and an index (the seed alone, 0 by default, would not hide it).
    """
    h = hashlib.sha256(f"housewire-study-names:{seed}".encode())
    for house in houses:
        h.update(np.ascontiguousarray(house.vertices, dtype=np.float64).tobytes())
        h.update(np.ascontiguousarray(house.lines, dtype=np.int64).tobytes())
    return h.digest()


def _stem(key: bytes, method: str, index: int) -> str:
    # opaque file names: a participant cannot tell the method from a picture's address
    return hmac.new(key, f"{method}:{index}".encode(), hashlib.sha256).hexdigest()[:16]


def create_study(out: str | os.PathLike, methods: Sequence[MethodSpec], groups: int = 4, seed: int = 0,
                 render_png: Callable[[House, Path], object] | None = None,
                 write_page: Callable[[House, Path, str], object] | None = None,
                 room_types: bool = False, progress: bool = False) -> dict:
    """Create the study folder ``out``.

    Parameters
    ----------
    out : path
        The study folder; refused if it already holds a ``study.sqlite`` (its
        recorded choices are never overwritten).
    methods : sequence of MethodSpec
        At least two, with distinct names.
    groups : int
        Pairs of houses per pairing of methods.
    seed : int
        The same seed and inputs give the same pairs, files and database bytes.
    render_png : callable ``(house, path)``, optional
        Writes the picture of a house; ``None`` writes none (a study of pages only).
    write_page : callable ``(house, path, title)``, optional
        Writes the interactive page of a house.
    room_types : bool
        Draw rooms in the colours of their RPLAN types. Off by default: a
        model that does not label room types would be told apart by its
        colours alone, so every room is drawn alike.

    Returns
    -------
    dict
        ``methods`` (name to houses available), ``pairs``, ``houses`` (shown), ``database`` (its path).
    """
    out = Path(out)
    if len(methods) < 2:
        raise UsageError(f"a study needs at least two --method NAME=PATH, got {len(methods)}")
    names = [m.name for m in methods]
    if len(set(names)) != len(names):
        raise UsageError(f"--method names must differ, got {names}")
    if groups < 1:
        raise UsageError(f"--groups must be at least 1, got {groups}")
    if (out / STUDY_DB).exists():
        raise UsageError(f"{out / STUDY_DB}: a study is already there; choose another folder")
    sets = []
    for m in methods:
        houses = open_houses(m.path, split=m.split)
        if len(houses) == 0:
            raise UsageError(f"{m.path}: holds no houses" + (f" in split {m.split!r}" if m.split else "")
                             + f" (method {m.name})")
        sets.append(houses)
    pairs = design_pairs([len(s) for s in sets], groups=groups, seed=seed)
    shown = sorted({(p.method_a, p.index_a) for p in pairs} | {(p.method_b, p.index_b) for p in pairs})
    key = _name_key(seed, [sets[k][i] for k, i in shown])
    rows = [HouseRow(k, i, int(sets[k][i].source), _stem(key, names[k], i)) for k, i in shown]
    folder = out / HOUSES_DIR
    folder.mkdir(parents=True, exist_ok=True)
    report = tqdm_progress() if progress else None
    for done, row in enumerate(rows):
        if report is not None:
            report("houses", done, len(rows), unit="house")
        house = sets[row.method][row.index]
        if not room_types:
            house = dataclasses.replace(house, room_type=np.full_like(house.room_type, -1))
        if render_png is not None:
            render_png(house, folder / f"{row.stem}.png")
        if write_page is not None:
            write_page(house, folder / f"{row.stem}.html", "a house of the study")
    if report is not None:
        report("houses", len(rows), len(rows), unit="house")
    method_rows = [MethodRow(m.name, str(m.path), m.split, len(s)) for m, s in zip(methods, sets)]
    db = write_design(out / STUDY_DB, method_rows, rows, pairs, seed=seed, groups=groups)
    return {"methods": {m.name: len(s) for m, s in zip(methods, sets)}, "pairs": len(pairs), "houses": len(rows),
            "database": str(db)}

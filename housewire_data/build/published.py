"""The published layout (one ``NNNNN.npz`` per house) to and from format v1."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from housewire_data.format.components import house_from_published_order
from housewire_data.format.dataset import DroppedInput, read_dataset, write_dataset
from housewire_data.format.errors import FormatError, ReadError
from housewire_data.format.house import HouseSet
from housewire_data.format.published import (
    official_files,
    read_official_file,
    write_official_file,
)
from housewire_data.format.validate import check_geometry, check_published_order

from .split import split_by_order, train_test

__all__ = [
    "PUBLISHED_MODEL_MAX_SEGMENTS",
    "PUBLISHED_MODEL_MAX_TOKENS",
    "OfficialExport",
    "export_official",
    "import_official",
    "official_name",
    "source_from_name",
]

#: The published model's limit: its config's ``max_seq_len`` is 520 tokens, 4 a segment, and its
#: transformer asserts that a sequence fits, so a house of more than 130 segments stops it.
PUBLISHED_MODEL_MAX_TOKENS = 520
PUBLISHED_MODEL_MAX_SEGMENTS = PUBLISHED_MODEL_MAX_TOKENS // 4


def source_from_name(path: Path) -> int:
    """The plan id a published file's name carries (``00004.npz`` is plan 4), -1 if none."""
    stem = Path(path).stem
    return int(stem) if stem.isdigit() else -1


def official_name(source: int, index: int) -> str:
    """The published file name of a house: its source id padded to five digits."""
    return f"{source:05d}.npz" if source >= 0 else f"house-{index:05d}.npz"


def import_official(directory: str | Path, out: str | Path, split: str = "by-order") -> tuple[int, list[DroppedInput]]:
    """Read a published-layout folder into a format v1 dataset.

    Semantics come from the component order (exterior, rooms, roof); room
    types are unknown (-1). A file that fails validation is recorded in the
    manifest's ``dropped`` list and skipped.

    Parameters
    ----------
    split : str
        ``"by-order"``: the authors' rule, the first 90 % by id train, the
        rest test; any other name puts every house in that split.

    Returns
    -------
    (int, list of DroppedInput)
        Houses written, and the inputs dropped.
    """
    if not Path(directory).is_dir():
        raise ReadError(f"{directory}: no such folder")
    files = official_files(directory)
    if not files:
        raise FormatError(f"{directory}: no .npz files to import")
    houses, dropped = [], []
    for f in files:
        try:
            v, ls = read_official_file(f)
        except (FormatError, OSError) as e:
            dropped.append(DroppedInput(str(f), str(e).split(": ", 1)[-1]))
            continue
        problems = check_geometry(v, ls) or check_published_order(len(v), ls)
        if problems:
            dropped.append(DroppedInput(str(f), "; ".join(problems)))
            continue
        houses.append(house_from_published_order(v, ls, source_from_name(f)))
    packed = HouseSet.from_houses(houses)
    if split == "by-order":
        splits = train_test(packed, split_by_order(np.array([h.source if h.source >= 0 else i for i, h in enumerate(houses)])))
    else:
        splits = {split: packed}
    write_dataset(out, splits, parameters={"imported_from": str(directory), "split": split}, dropped=dropped)
    return len(houses), dropped


@dataclass
class OfficialExport:
    """What :func:`export_official` wrote.

    Attributes
    ----------
    written : int
        Files written.
    skipped : list of DroppedInput
        The houses left out by ``max_segments`` (``input``: the file name they would have had), with why.
    over_model_limit : int
        Of the files written, how many have more than :data:`PUBLISHED_MODEL_MAX_SEGMENTS` segments
        (more than the published model's 520 tokens).
    """

    written: int = 0
    skipped: list[DroppedInput] = field(default_factory=list)
    over_model_limit: int = 0


def export_official(dataset: str | Path, out: str | Path, split: str = "all",
                    max_segments: int | None = None) -> OfficialExport:
    """Write a dataset (or one split) in the published layout, segment order preserved.

    Files are named by source id (``00004.npz`` for plan 4); a source that
    occurs more than once (augmented copies) gets ``-1``, ``-2``, ... suffixes
    after its first file.

    Parameters
    ----------
    max_segments : int, optional
        Leave out the houses of more than this many segments (130: what the
        published model takes); their names keep their places, so a house's
        file name does not depend on the filter.

    Returns
    -------
    OfficialExport
    """
    houses = read_dataset(dataset, split=split)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    report = OfficialExport()
    seen: dict[str, int] = {}
    for i, h in enumerate(houses):
        name = official_name(h.source, i)
        k = seen.get(name, 0)
        seen[name] = k + 1
        if k:
            name = name.replace(".npz", f"-{k}.npz")
        n = len(h.lines)
        if max_segments is not None and n > max_segments:
            report.skipped.append(DroppedInput(name, f"{n} segments (keeping houses of at most {max_segments})"))
            continue
        write_official_file(out / name, h.vertices, h.lines)
        report.written += 1
        report.over_model_limit += n > PUBLISHED_MODEL_MAX_SEGMENTS
    return report

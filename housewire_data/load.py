"""Open any housewire input as a :class:`HouseSet`: a dataset, a shard, a
house file, or published-layout files."""

from __future__ import annotations

from pathlib import Path

from .components import house_from_published_order
from .errors import FormatError, ReadError
from .format import HouseSet, is_samples_folder, is_shard_file, official_files, read_dataset, read_official_file, read_shard
from .official import source_from_name

__all__ = ["load_houses"]


def load_houses(path: str | Path, split: str | None = None) -> HouseSet:
    """All houses at ``path``.

    Parameters
    ----------
    path : path
        A dataset directory (``manifest.json``), a shard or house file, a
        published-layout file, or a folder of published-layout files.
    split : str, optional
        For a dataset directory: one split, or ``None``/``"all"``.
    """
    path = Path(path)
    if not path.exists():
        raise ReadError(f"{path}: no such file or directory")
    if path.is_dir():
        if is_samples_folder(path):
            return read_dataset(path / "v1", split=split)
        if (path / "manifest.json").exists():
            return read_dataset(path, split=split)
        files = official_files(path)
        if not files:
            raise FormatError(f"{path}: neither a dataset (no manifest.json) nor a folder of .npz files")
    else:
        files = [path]
    sets = []
    for f in files:
        if is_shard_file(f):
            sets.append(read_shard(f))
        else:
            v, ls = read_official_file(f)
            sets.append(HouseSet.from_houses([house_from_published_order(v, ls, source_from_name(f))]))
    return HouseSet.concat(sets)

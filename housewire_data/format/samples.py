"""Samples folders: what ``hwire sample`` writes, and the one reader and writer
of their ``manifest.json``.

A samples folder holds the houses in the published layout (``00000.npz`` ...),
the same houses as a format v1 dataset in ``v1/`` (split ``samples``, with
semantics), and ``manifest.json`` (:class:`SamplesManifest`): the checkpoint
and its config, the sampling settings, the training dataset (the bench's
default reference), the files written, every sequence that decoded to no
valid house, with its reason, and (format 1.1) each house's condition.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from .errors import FormatError, ReadError
from .files import atomic_write_bytes
from .version import FORMAT_VERSION, check_version

__all__ = ["SAMPLES_FORMAT", "SAMPLES_SPLIT", "SamplesManifest", "is_samples_folder", "read_samples_manifest",
           "write_samples_manifest"]

# the "format" of the manifest.json that ``hwire sample`` writes beside its houses
SAMPLES_FORMAT = "housewire-samples"
#: The split name of the format v1 copy in ``v1/``.
SAMPLES_SPLIT = "samples"

# the keys a manifest is written with, in this order (what is not a field goes to ``extra``)
_KEYS = ("format", "format_version", "model", "checkpoint", "step", "config", "dataset", "split", "seed", "temperature",
         "top_k", "batch", "prefix", "keep", "requested", "written", "files", "v1", "invalid")


@dataclass
class SamplesManifest:
    """``manifest.json`` of a samples folder.

    ``files[i]`` is the published-layout file of house ``i`` of ``v1/``;
    ``invalid`` lists the sequences that were not written (``index``,
    ``batch``, ``row``, ``segments``, ``reason``). ``model`` names the model
    that sampled them (``3dwire``, ``meshgpt``, ``polygen``; a manifest
    without the key is ``3dwire``'s). ``conditions[i]`` (format 1.1) is the
    condition house ``i`` was sampled under, as
    ``housewire_data.condition.Condition.to_dict()`` (an entry ``None``: that
    house was drawn without one); ``None`` (the key absent) for unconditional
    samples. Keys this reader does not know are
    kept in ``extra`` and written back.
    """

    checkpoint: str
    step: int
    config: dict[str, Any]
    dataset: str | None
    split: str
    seed: int
    temperature: float
    top_k: int | None
    batch: int
    requested: int
    files: list[str] = field(default_factory=list)
    invalid: list[dict[str, Any]] = field(default_factory=list)
    prefix: str | None = None
    keep: str | None = None
    v1: str = "v1"
    format_version: str = FORMAT_VERSION
    model: str = "3dwire"
    conditions: list[dict[str, Any] | None] | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def written(self) -> int:
        return len(self.files)

    def to_dict(self) -> dict[str, Any]:
        d = {k: getattr(self, k) for k in _KEYS if k not in ("format", "written")}
        d.update(format=SAMPLES_FORMAT, written=self.written)
        out = {k: d[k] for k in _KEYS}
        if self.conditions is not None:
            out["conditions"] = [None if c is None else dict(c) for c in self.conditions]
        return {**out, **self.extra}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], where: str = "manifest") -> "SamplesManifest":
        if d.get("format") != SAMPLES_FORMAT:
            raise FormatError(f"{where}: 'format' is {d.get('format')!r}, expected {SAMPLES_FORMAT!r}")
        check_version(d.get("format_version"), where)
        try:
            m = cls(
                checkpoint=str(d["checkpoint"]), step=int(d["step"]), config=dict(d["config"]),
                dataset=None if d.get("dataset") is None else str(d["dataset"]), split=str(d.get("split", "train")),
                seed=int(d["seed"]), temperature=float(d["temperature"]),
                top_k=None if d.get("top_k") is None else int(d["top_k"]), batch=int(d["batch"]),
                requested=int(d["requested"]), files=[str(f) for f in d["files"]],
                invalid=[dict(x) for x in d.get("invalid", [])],
                prefix=None if d.get("prefix") is None else str(d["prefix"]),
                keep=None if d.get("keep") is None else str(d["keep"]), v1=str(d.get("v1", "v1")),
                format_version=str(d["format_version"]), model=str(d.get("model", "3dwire")),
                conditions=None if d.get("conditions") is None else [None if c is None else dict(c)
                                                                     for c in d["conditions"]],
                extra={k: v for k, v in d.items() if k not in _KEYS and k != "conditions"},
            )
        except (KeyError, TypeError, ValueError) as e:
            raise FormatError(f"{where}: malformed samples manifest ({type(e).__name__}: {e})") from None
        if "written" in d and int(d["written"]) != m.written:
            raise FormatError(f"{where}: says {d['written']} houses written but lists {m.written} files")
        if m.conditions is not None and len(m.conditions) != m.written:
            raise FormatError(f"{where}: lists {len(m.conditions)} conditions for {m.written} houses written")
        return m


def is_samples_folder(path: str | os.PathLike) -> bool:
    """Whether ``path`` is a folder ``hwire sample`` wrote (its ``manifest.json``
    says format :data:`SAMPLES_FORMAT`)."""
    try:
        return json.loads((Path(path) / "manifest.json").read_text()).get("format") == SAMPLES_FORMAT
    except (OSError, ValueError, AttributeError):
        return False


def read_samples_manifest(folder: str | os.PathLike) -> SamplesManifest:
    path = Path(folder) / "manifest.json"
    try:
        d = json.loads(path.read_text())
    except FileNotFoundError:
        raise ReadError(f"{folder}: no manifest.json; not a samples folder") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise ReadError(f"{path}: unreadable manifest ({e})") from None
    if not isinstance(d, dict):
        raise FormatError(f"{path}: the manifest is not a JSON object")
    return SamplesManifest.from_dict(d, where=str(path))


def write_samples_manifest(folder: str | os.PathLike, manifest: SamplesManifest) -> None:
    """Write ``folder/manifest.json`` atomically (the last file a sampling run writes)."""
    atomic_write_bytes(Path(folder) / "manifest.json", (json.dumps(manifest.to_dict(), indent=2) + "\n").encode())

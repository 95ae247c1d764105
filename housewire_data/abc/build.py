"""One ABC model to one CAD wireframe, and a whole chunk to a dataset through
the resumable pool of :mod:`housewire_data.build.pool`.

A model is kept when it is planar (every surface a plane, every sharp curve a
line); otherwise it is recorded in the manifest with the first reason that
applies, checked in this order:

1. ``unreadable or inconsistent file``: a missing, unreadable or malformed
   feature file or mesh, a vertex or face index outside the mesh, a folder
   name that is not an id;
2. ``curved surface``: a surface that is not a ``Plane``;
3. ``non-line curve``: a sharp curve that is not a ``Line``;
4. ``no segments``: nothing left after merging (no sharp curves);
5. ``too many segments``: ``max_segments`` or more after merging.
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from housewire_data.build.pool import DatasetOptions, InputSource, build_dataset
from housewire_data.format.dataset import Manifest
from housewire_data.format.errors import HousewireError
from housewire_data.format.house import House

from .features import LOADERS, check_face_indices, read_features
from .layout import features_path, mesh_path, model_id, model_inputs
from .obj import open_obj
from .wireframe import (
    N_BINS,
    cad_house,
    curve_ends,
    merge_quantized,
    normalize,
    planar_rejection,
)

__all__ = ["ABC", "AbcParams", "build_abc_dataset", "build_model"]

UNREADABLE = "unreadable or inconsistent file"


@dataclass(frozen=True)
class AbcParams:
    """Everything that decides an ABC dataset (recorded in the manifest, and in a resumed build's
    fingerprint). How the feature files are read is not among it: every loader reads the same values
    (:func:`build_model`'s ``loader``)."""

    seed: int = 0  # the train/test split
    max_segments: int = 400  # keep models with fewer segments after merging
    bins: int = N_BINS  # quantization bins per axis; vertices sharing a bin merge
    order: str = "zyx"  # the paper's order for ABC (the only one: CAD models have no semantic groups)

    def __post_init__(self) -> None:
        if self.order != "zyx":
            raise ValueError(f"ABC wireframes are stored in the zyx order, not {self.order!r}")

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> AbcParams:
        return cls(**{k: v for k, v in d.items() if k in {f.name for f in dataclasses.fields(cls)}})


def _model(path: Path, params: AbcParams, loader: str) -> tuple[House | None, str | None]:
    try:
        source = model_id(path)
        if path.suffix != ".obj":
            missing = mesh_path(path) if path.suffix == ".yml" else path / "*_trimesh_*.obj"
            return None, f"{UNREADABLE}: no mesh {missing.parent.name}/{missing.name}"
        feat = features_path(path)
        if not feat.exists():
            return None, f"{UNREADABLE}: no feature file {feat.parent.name}/{feat.name}"
        features = read_features(feat, loader)
    except HousewireError as e:
        return None, f"{UNREADABLE}: {e}"
    why = planar_rejection(features)
    if why is not None:
        return None, why
    try:
        mesh = open_obj(path)
        check_face_indices(features["surfaces"], mesh.n_faces)
        ends = curve_ends(features["curves"], mesh.n_vertices)
        points = mesh.positions(ends.reshape(-1)) if len(ends) else None
    except HousewireError as e:
        where = "" if str(e).startswith(str(path)) else f"{feat}: "
        return None, f"{UNREADABLE}: {where}{e}"
    if not len(ends):
        return None, "no segments: the model has no sharp curves"
    # each curve's two ends as points of their own: the merge joins the curves that meet
    try:
        points, lines = merge_quantized(normalize(points),
                                        np.arange(2 * len(ends)).reshape(-1, 2), params.bins)
    except HousewireError as e:
        return None, f"no segments: {e}"
    if not len(lines):
        return None, f"no segments: every sharp curve is shorter than a bin of {params.bins}"
    if len(lines) >= params.max_segments:
        return None, f"too many segments: {len(lines)} (keeping models with fewer than {params.max_segments})"
    return cad_house(points, lines, source), None


def build_model(path: Path, params: AbcParams = AbcParams(),
                loader: str = "fast") -> tuple[House | None, str | None, list[str]]:
    """One ABC model: ``(house or None, reason rejected or None, notes)``. Never raises on bad input.

    Parameters
    ----------
    path : path
        The model's mesh ``obj/<id>/<id>_<hash>_trimesh_<v>.obj`` (its feature
        file is found beside it under ``feat/``), or, for a model without a
        mesh, its feature file or its folder (rejected with that reason).
    params : AbcParams
    loader : {"fast", "c", "python"}
        How the feature file is read (:func:`.features.read_features`): the
        same values, at different speeds.
    """
    if loader not in LOADERS:
        raise ValueError(f"unknown YAML loader {loader!r} (known: {', '.join(LOADERS)})")
    path = Path(path)
    try:
        house, reason = _model(path, params, loader)
    except Exception as e:  # a malformed file must not stop a batch
        return None, f"{UNREADABLE}: unexpected {type(e).__name__}: {e}", []
    return house, reason, []


def _companions(path: Path) -> list[Path]:
    return [features_path(path)] if path.suffix == ".obj" else []


#: ABC chunks (``obj/`` and ``feat/``) for :func:`housewire_data.build.pool.build_dataset`; a
#: resumed build notices changed meshes and feature files.
ABC = InputSource("abc", "model", model_inputs, build_model, AbcParams, _companions)


def build_abc_dataset(
    abc_dir: str | Path,
    out: str | Path = "dataset",
    params: AbcParams = AbcParams(),
    options: DatasetOptions = DatasetOptions(),
    workers: int | None = None,
    progress: bool = True,
    scheduler: str | None = None,
    connect_timeout: float = 30.0,
    loader: str = "fast",
) -> Manifest:
    """Build the planar CAD wireframes of an ABC chunk into a dataset (resumable,
    parallel, every rejected model listed with its reason in the manifest).

    Parameters
    ----------
    abc_dir : path
        The chunk: ``obj/`` and ``feat/``, one folder per model
        (:mod:`housewire_data.abc.layout`).
    out : path
        The dataset directory to write.
    params : AbcParams
    options : DatasetOptions
        Chunks, split and shard sizes, as for RPLAN builds.
    workers : int, optional
        Processes (default: all cores); 1 runs in this process.
    scheduler : str, optional
        A Dask scheduler (``tcp://HOST:PORT`` or ``local``), as for RPLAN builds
        (:func:`housewire_data.build.pool.build_dataset`).
    connect_timeout : float
        Seconds to wait for ``scheduler``.
    loader : {"fast", "c", "python"}
        How the feature files are read (:func:`build_model`): the same
        dataset, byte for byte, at different speeds; not recorded, so a build
        may be resumed with another.

    Returns
    -------
    Manifest
    """
    if loader not in LOADERS:
        raise ValueError(f"unknown YAML loader {loader!r} (known: {', '.join(LOADERS)})")
    source = ABC if loader == "fast" else dataclasses.replace(ABC, build_one=functools.partial(build_model, loader=loader))
    return build_dataset(abc_dir, out, params, options, workers=workers, progress=progress, source=source,
                         scheduler=scheduler, connect_timeout=connect_timeout)

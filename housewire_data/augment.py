"""Augmentation of houses, for training and ``hwire augment``.

Rotations by 0/90/180/270 degrees about z, a mirror across the YOZ plane
(x -> -x), per-axis scale in [0.9, 1.1], shift in [-0.1, 0.1], clamped to
[-1, 1]. Semantics are kept and the stored order is re-applied afterwards (a
rotation changes which room comes first and which vertex is smallest). A
copy keeps its house's roof style; its footprint is measured again on its
exterior walls (a scale changes the area and the aspect ratio).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from housewire_data.condition.footprint import wireframe_footprint
from housewire_data.format.dataset import Manifest
from housewire_data.format.house import House, HouseSet
from housewire_data.format.order import apply_order

__all__ = ["AugmentParams", "random_transform", "transform_house", "augment_house", "augment_set", "augment_dataset"]


@dataclass(frozen=True)
class AugmentParams:
    rotate: bool = True  # multiples of 90 degrees about z
    mirror: bool = True  # x -> -x with probability 1/2
    scale: tuple[float, float] = (0.9, 1.1)  # per axis
    shift: tuple[float, float] = (-0.1, 0.1)  # per axis
    clamp: float = 1.0


def random_transform(rng: np.random.Generator, params: AugmentParams = AugmentParams()) -> tuple[np.ndarray, np.ndarray]:
    """A random linear map and shift.

    Returns
    -------
    matrix : (3, 3) float64
        Applied as ``v @ matrix.T``.
    shift : (3,) float64
    """
    k = int(rng.integers(4)) if params.rotate else 0
    c, s = [(1, 0), (0, 1), (-1, 0), (0, -1)][k]  # exact quarter turns
    rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]], dtype=np.float64)
    mirror = np.diag([-1.0 if params.mirror and rng.random() < 0.5 else 1.0, 1.0, 1.0])
    scale = np.diag(rng.uniform(*params.scale, size=3))
    shift = rng.uniform(*params.shift, size=3)
    return scale @ mirror @ rot, shift


def transform_house(house: House, matrix: np.ndarray, shift: np.ndarray, clamp: float = 1.0, order: str = "semantic") -> House:
    """Apply ``v @ matrix.T + shift``, clamp, and re-order."""
    v = np.clip(house.vertices @ np.asarray(matrix).T + shift, -clamp, clamp)
    area, aspect = wireframe_footprint(v, house.lines, house.semantic) or (None, None)
    moved = House.make(v, house.lines, house.semantic, house.component, house.room_type, house.source,
                       roof_style=house.roof_style, footprint_area=area, footprint_aspect=aspect)
    return apply_order(moved, order)


def augment_house(house: House, rng: np.random.Generator, params: AugmentParams = AugmentParams(), order: str = "semantic") -> House:
    """One random augmentation of a house (see the module docstring)."""
    m, t = random_transform(rng, params)
    return transform_house(house, m, t, params.clamp, order)


def augment_set(houses: HouseSet, copies: int, seed: int = 0, params: AugmentParams = AugmentParams(),
                keep_original: bool = True) -> HouseSet:
    """``copies`` augmented copies of every house (house i, copy j drawn from
    ``default_rng([seed, i, j])``), each following its original."""
    out = []
    for i, h in enumerate(houses):
        if keep_original:
            out.append(h)
        for j in range(copies):
            out.append(augment_house(h, np.random.default_rng([seed, i, j]), params, houses.segment_order))
    return HouseSet.from_houses(out, houses.segment_order)


def augment_dataset(dataset: str | Path, out: str | Path, copies: int, seed: int = 0, split: str = "train",
                    params: AugmentParams = AugmentParams()) -> Manifest:
    """Write ``dataset`` to ``out`` with ``copies`` augmented copies of each
    house of ``split`` (``"all"``: every split; the others are copied as they
    are); the manifest records how, beside the source's parameters."""
    from housewire_data.format.dataset import read_dataset, read_manifest, write_dataset

    m = read_manifest(dataset)
    splits = {}
    for name in m.splits:
        houses = read_dataset(dataset, split=name)
        splits[name] = augment_set(houses, copies, seed=seed, params=params) if split in ("all", name) else houses
    parameters = {**m.parameters, "augment": {"copies": copies, "seed": seed, "split": split, "from": str(dataset)}}
    return write_dataset(out, splits, parameters=parameters, dropped=m.dropped, warnings=m.warnings)


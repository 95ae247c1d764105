"""Houses in memory: one :class:`House`, many as a :class:`HouseSet` of flat
arrays with offsets, and the semantic codes of their segments."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Iterable, Iterator, Sequence

import numpy as np

from .errors import FormatError

__all__ = [
    "SEMANTIC_EXTERIOR",
    "SEMANTIC_ROOM",
    "SEMANTIC_ROOF",
    "SEMANTIC_NAMES",
    "SEGMENT_ORDERS",
    "ROOF_STYLES",
    "House",
    "HouseSet",
]

SEMANTIC_EXTERIOR = 0
SEMANTIC_ROOM = 1
SEMANTIC_ROOF = 2
SEMANTIC_NAMES = {SEMANTIC_EXTERIOR: "exterior wall", SEMANTIC_ROOM: "room wall", SEMANTIC_ROOF: "roof"}

SEGMENT_ORDERS = ("semantic", "zyx")

#: Roof styles a house may record (format v1.1); a shard stores the index, -1 unknown.
ROOF_STYLES = ("hip", "gable", "mansard")


def _roof_code(style: str | None) -> int:
    if style is None:
        return -1
    if style not in ROOF_STYLES:
        raise FormatError(f"unknown roof style {style!r} (known: {', '.join(ROOF_STYLES)})")
    return ROOF_STYLES.index(style)


def _optional_float(x) -> float | None:
    return None if x is None or not np.isfinite(x) else float(x)


@dataclass(frozen=True, eq=False)
class House:
    """One house wireframe with its semantics.

    Parameters
    ----------
    vertices : (V, 3) float64
        Normalized coordinates ``(x, y, z)`` in [-1, 1].
    lines : (L, 2) int32
        Segments as vertex-index pairs.
    semantic : (L,) uint8
        Per segment: 0 exterior wall, 1 room wall, 2 roof.
    component : (L,) int32
        Per segment, the index of its connected component in semantic order.
    room_type : (C,) int16
        Per component, the RPLAN room category, -1 for the exterior, the roof
        and unknown rooms.
    source : int
        The RPLAN plan id, -1 where there is none.
    roof_style : str, optional
        One of :data:`ROOF_STYLES`, as built; ``None`` unknown (format v1.1).
    footprint_area : float, optional
        Area of the exterior outline in square RPLAN pixels; ``None`` unknown.
    footprint_aspect : float, optional
        Long side over short side of the exterior outline's bounding box
        (>= 1); ``None`` unknown.
    """

    vertices: np.ndarray
    lines: np.ndarray
    semantic: np.ndarray
    component: np.ndarray
    room_type: np.ndarray
    source: int = -1
    roof_style: str | None = None
    footprint_area: float | None = None
    footprint_aspect: float | None = None

    @property
    def n_components(self) -> int:
        return int(self.room_type.shape[0])

    def labels(self) -> dict:
        """The per-house labels of format v1.1 (``roof_style``, ``footprint_area``,
        ``footprint_aspect``), to pass on to a house derived from this one."""
        return {"roof_style": self.roof_style, "footprint_area": self.footprint_area,
                "footprint_aspect": self.footprint_aspect}

    def equals(self, other: "House") -> bool:
        """Exact equality of every array, dtype included, of ``source`` and of the labels."""
        return self.source == other.source and self.labels() == other.labels() and all(
            a.dtype == b.dtype and a.shape == b.shape and np.array_equal(a, b)
            for a, b in zip(self._arrays(), other._arrays())
        )

    def _arrays(self) -> tuple[np.ndarray, ...]:
        return (self.vertices, self.lines, self.semantic, self.component, self.room_type)

    @classmethod
    def make(cls, vertices, lines, semantic, component, room_type, source: int = -1, roof_style: str | None = None,
             footprint_area: float | None = None, footprint_aspect: float | None = None) -> "House":
        """Build a house, casting every array to its format dtype."""
        _roof_code(roof_style)
        return cls(
            vertices=np.ascontiguousarray(vertices, dtype=np.float64).reshape(-1, 3),
            lines=np.ascontiguousarray(lines, dtype=np.int32).reshape(-1, 2),
            semantic=np.ascontiguousarray(semantic, dtype=np.uint8).reshape(-1),
            component=np.ascontiguousarray(component, dtype=np.int32).reshape(-1),
            room_type=np.ascontiguousarray(room_type, dtype=np.int16).reshape(-1),
            source=int(source),
            roof_style=roof_style,
            footprint_area=_optional_float(footprint_area),
            footprint_aspect=_optional_float(footprint_aspect),
        )


@dataclass(frozen=True, eq=False)
class HouseSet:
    """Many houses as flat arrays with offsets (house ``i`` owns rows
    ``offsets[i]:offsets[i + 1]`` of each flat array).

    Indexing returns a :class:`House` whose arrays are views, so a set of
    80,000 houses costs one array per field, not 80,000 objects.

    Parameters
    ----------
    vertices : (sum V, 3) float64
    lines : (sum L, 2) int32, indices local to each house
    semantic : (sum L,) uint8
    component : (sum L,) int32
    room_type : (sum C,) int16
    source : (N,) int64
    vertex_offsets, line_offsets, component_offsets : (N + 1,) int64
    roof_style : (N,) int8
        Index into :data:`ROOF_STYLES`, -1 unknown (default: all unknown).
    footprint_area, footprint_aspect : (N,) float64
        NaN unknown (default: all unknown).
    """

    vertices: np.ndarray
    lines: np.ndarray
    semantic: np.ndarray
    component: np.ndarray
    room_type: np.ndarray
    source: np.ndarray
    vertex_offsets: np.ndarray
    line_offsets: np.ndarray
    component_offsets: np.ndarray
    #: "semantic" (components contiguous, the published order) or "zyx" (the ablation)
    segment_order: str = "semantic"
    roof_style: np.ndarray | None = None
    footprint_area: np.ndarray | None = None
    footprint_aspect: np.ndarray | None = None

    def __post_init__(self) -> None:
        n = self.source.shape[0]
        # sets read from format 1.0 have no labels: unknown for every house
        if self.roof_style is None:
            object.__setattr__(self, "roof_style", np.full(n, -1, dtype=np.int8))
        for name in ("footprint_area", "footprint_aspect"):
            if getattr(self, name) is None:
                object.__setattr__(self, name, np.full(n, np.nan))

    def __len__(self) -> int:
        return int(self.source.shape[0])

    def __getitem__(self, i: int) -> House:
        n = len(self)
        if i < 0:
            i += n
        if not 0 <= i < n:
            raise IndexError(f"house index {i} out of range for {n} houses")
        v0, v1 = self.vertex_offsets[i], self.vertex_offsets[i + 1]
        l0, l1 = self.line_offsets[i], self.line_offsets[i + 1]
        c0, c1 = self.component_offsets[i], self.component_offsets[i + 1]
        return House(
            vertices=self.vertices[v0:v1],
            lines=self.lines[l0:l1],
            semantic=self.semantic[l0:l1],
            component=self.component[l0:l1],
            room_type=self.room_type[c0:c1],
            source=int(self.source[i]),
            roof_style=ROOF_STYLES[r] if (r := int(self.roof_style[i])) >= 0 else None,
            footprint_area=_optional_float(self.footprint_area[i]),
            footprint_aspect=_optional_float(self.footprint_aspect[i]),
        )

    def __iter__(self) -> Iterator[House]:
        for i in range(len(self)):
            yield self[i]

    def arrays(self) -> dict[str, np.ndarray]:
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name != "segment_order"}

    @classmethod
    def from_houses(cls, houses: Iterable[House], segment_order: str = "semantic") -> "HouseSet":
        """Pack houses into one set (copies their arrays)."""
        houses = list(houses)

        def offsets(sizes: list[int]) -> np.ndarray:
            out = np.zeros(len(sizes) + 1, dtype=np.int64)
            np.cumsum(sizes, out=out[1:])
            return out

        def cat(name: str, dtype, width: int | None) -> np.ndarray:
            parts = [getattr(h, name) for h in houses]
            if not parts:
                return np.zeros((0, width) if width else (0,), dtype=dtype)
            return np.ascontiguousarray(np.concatenate(parts), dtype=dtype)

        return cls(
            vertices=cat("vertices", np.float64, 3),
            lines=cat("lines", np.int32, 2),
            semantic=cat("semantic", np.uint8, None),
            component=cat("component", np.int32, None),
            room_type=cat("room_type", np.int16, None),
            source=np.array([h.source for h in houses], dtype=np.int64),
            vertex_offsets=offsets([h.vertices.shape[0] for h in houses]),
            line_offsets=offsets([h.lines.shape[0] for h in houses]),
            component_offsets=offsets([h.room_type.shape[0] for h in houses]),
            segment_order=segment_order,
            roof_style=np.array([_roof_code(h.roof_style) for h in houses], dtype=np.int8),
            footprint_area=np.array([np.nan if h.footprint_area is None else h.footprint_area for h in houses],
                                    dtype=np.float64),
            footprint_aspect=np.array([np.nan if h.footprint_aspect is None else h.footprint_aspect for h in houses],
                                      dtype=np.float64),
        )

    @classmethod
    def concat(cls, sets: Sequence["HouseSet"]) -> "HouseSet":
        """Join sets end to end without materializing houses."""
        if len(sets) == 1:
            return sets[0]
        if not sets:
            return cls.from_houses([])
        orders = {s.segment_order for s in sets}
        if len(orders) > 1:
            raise FormatError(f"cannot join houses stored in different segment orders {sorted(orders)}")

        def offsets(name: str) -> np.ndarray:
            parts, base = [np.zeros(1, dtype=np.int64)], 0
            for s in sets:
                off = getattr(s, name)
                parts.append(off[1:] + base)
                base += int(off[-1])
            return np.concatenate(parts)

        return cls(
            vertices=np.concatenate([s.vertices for s in sets]),
            lines=np.concatenate([s.lines for s in sets]),
            semantic=np.concatenate([s.semantic for s in sets]),
            component=np.concatenate([s.component for s in sets]),
            room_type=np.concatenate([s.room_type for s in sets]),
            source=np.concatenate([s.source for s in sets]),
            vertex_offsets=offsets("vertex_offsets"),
            line_offsets=offsets("line_offsets"),
            component_offsets=offsets("component_offsets"),
            segment_order=sets[0].segment_order,
            roof_style=np.concatenate([s.roof_style for s in sets]),
            footprint_area=np.concatenate([s.footprint_area for s in sets]),
            footprint_aspect=np.concatenate([s.footprint_aspect for s in sets]),
        )

    def select(self, indices: Sequence[int]) -> "HouseSet":
        return HouseSet.from_houses((self[int(i)] for i in indices), self.segment_order)

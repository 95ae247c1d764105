"""ring_pixels: the scanline fill of rectilinear rings gives exactly shapely's point-in-polygon pixels
(inside or on the ring) on random rectilinear polygons, in either orientation."""

from __future__ import annotations

import numpy as np
import shapely

from housewire_data.build.image import _shapely_pixels, ring_pixels


def _random_rectilinear_rings(rng, n):
    """Simple rectilinear rings (K, 2) int: outlines of unions of random axis-aligned boxes, some of them
    thin (a side one pixel from another)."""
    out = []
    while len(out) < n:
        boxes = []
        for _ in range(rng.integers(1, 7)):
            x0, y0 = rng.integers(0, 200, 2)
            w, h = rng.integers(1, 50, 2)
            boxes.append(shapely.box(x0, y0, x0 + w, y0 + h))
        u = shapely.union_all(boxes)
        if u.geom_type != "Polygon" or len(u.interiors):
            continue
        ring = np.asarray(shapely.simplify(u, 0).exterior.coords[:-1]).astype(np.int64)
        out.append(ring)
    return out


def test_rectilinear_fill_equals_shapely():
    rings = _random_rectilinear_rings(np.random.default_rng(0), 120)
    assert max(len(r) for r in rings) >= 12  # notched outlines, not only boxes
    for ring in rings:
        want = _shapely_pixels(ring, 256)
        assert (ring_pixels(ring) == want).all(), ring.tolist()
        assert (ring_pixels(ring[::-1]) == want).all()
    # a ring that is not rectilinear goes to shapely
    tri = np.array([[10, 10], [40, 10], [10, 30]])
    assert (ring_pixels(tri) == _shapely_pixels(tri, 256)).all() and ring_pixels(tri).sum() > 0

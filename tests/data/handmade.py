"""Hand-made RPLAN plans for exact tests: rectangles in, a plan array out."""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from housewire_data.plan_codes import EXTERIOR_WALL, EXTERNAL_AREA, INTERIOR_WALL
from housewire_data.rplan import Plan


def make_plan(inside_rects, rooms, plan_id=0):
    """``inside_rects``: (r0, r1, c0, c1) inclusive pixel ranges whose union is the
    inside; ``rooms``: (r0, r1, c0, c1, category) or (mask, category)."""
    inside = np.zeros((256, 256), bool)
    for r0, r1, c0, c1 in inside_rects:
        inside[r0 : r1 + 1, c0 : c1 + 1] = True
    ring = ndimage.binary_dilation(inside, np.ones((3, 3), bool), iterations=3) & ~inside
    boundary = np.where(ring, 127, 0).astype(np.uint8)
    category = np.full((256, 256), EXTERNAL_AREA, np.uint8)
    category[inside] = INTERIOR_WALL
    category[ring] = EXTERIOR_WALL
    instance = np.zeros((256, 256), np.uint8)
    for k, room in enumerate(rooms, 1):
        if len(room) == 2:
            mask, cat = room
        else:
            r0, r1, c0, c1, cat = room
            mask = np.zeros_like(inside)
            mask[r0 : r1 + 1, c0 : c1 + 1] = True
        instance[mask] = k
        category[mask] = cat
    return Plan(boundary, category, instance, np.where(inside, 255, 0).astype(np.uint8), plan_id)

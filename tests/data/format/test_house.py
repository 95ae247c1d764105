"""Houses in memory: dtypes, joining sets."""

import numpy as np

from housewire_data.format.house import HouseSet
from tests.helpers import box_house


def test_house_make_casts_dtypes():
    h = box_house()
    assert h.vertices.dtype == np.float64 and h.lines.dtype == np.int32
    assert h.semantic.dtype == np.uint8 and h.component.dtype == np.int32 and h.room_type.dtype == np.int16


def test_concat_matches_from_houses():
    hs = [box_house(i, 0.01 * i) for i in range(5)]
    joined = HouseSet.concat([HouseSet.from_houses(hs[:2]), HouseSet.from_houses(hs[2:])])
    whole = HouseSet.from_houses(hs)
    for k, v in whole.arrays().items():
        assert np.array_equal(v, joined.arrays()[k], equal_nan=v.dtype.kind == "f"), k

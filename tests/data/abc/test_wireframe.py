"""The pure core of the ABC build: planar filter, curve ends, normalization, the 128-bin merge."""

import numpy as np
import pytest

from housewire_data.abc.wireframe import (
    cad_house,
    curve_ends,
    merge_quantized,
    normalize,
    planar_rejection,
)
from housewire_data.format.errors import FormatError
from housewire_data.format.house import SEMANTIC_CAD
from housewire_data.format.validate import check_geometry, check_semantics


def test_planar_rejection_reasons():
    plane, line = {"type": "Plane"}, {"type": "Line", "sharp": True}
    assert planar_rejection({"surfaces": [plane, plane], "curves": [line]}) is None
    assert planar_rejection({"surfaces": [plane, {"type": "Cylinder"}, {"type": "Cone"}], "curves": [line]}) == \
        "curved surface: 2 of 3 surfaces are Cone, Cylinder"
    # a non-sharp curve may be anything; a sharp one must be a line
    assert planar_rejection({"surfaces": [plane], "curves": [line, {"type": "Circle", "sharp": False}]}) is None
    assert planar_rejection({"surfaces": [plane], "curves": [line, {"type": "BSpline", "sharp": True}]}) == \
        "non-line curve: 1 sharp curves are BSpline"


def test_curve_ends_follow_parameters_and_skip_soft_curves():
    curves = [{"sharp": True, "vert_indices": [4, 9, 2], "vert_parameters": [1.0, 0.5, 0.0]},
              {"sharp": True, "vert_indices": [1, 3, 5]},
              {"sharp": False, "vert_indices": [0, 1]}]
    assert curve_ends(curves, 10).tolist() == [[2, 4], [1, 5]]


@pytest.mark.parametrize("curve, message", [
    ({"sharp": True, "vert_indices": [3]}, "curve 0 has 1 vertex indices, expected 2 or more"),
    ({"sharp": True, "vert_indices": [0, 10]}, "curve 0: vertex index 10 outside [0, 10) of the mesh"),
    ({"sharp": True, "vert_indices": [-1, 2]}, "curve 0: vertex index -1 outside [0, 10) of the mesh"),
    ({"sharp": True, "vert_indices": [0, 1], "vert_parameters": [0.0]}, "curve 0: 1 vert_parameters for 2 vert_indices"),
])
def test_curve_ends_refuse_inconsistent_curves(curve, message):
    with pytest.raises(FormatError, match=None) as e:
        curve_ends([curve], 10)
    assert str(e.value) == message


def test_normalize_by_largest_half_extent():
    p = np.array([[10.0, 20.0, 30.0], [14.0, 22.0, 31.0]])
    assert normalize(p).tolist() == [[-1.0, -0.5, -0.25], [1.0, 0.5, 0.25]]
    with pytest.raises(FormatError, match="zero extent"):
        normalize(np.ones((3, 3)))


def test_merge_drops_degenerate_and_repeated_segments():
    # 0 and 2 share a bin, as do 1 and 3: segment 1 repeats segment 0 (reversed), segment 2 collapses
    p = np.array([[-1.0, -1.0, -1.0], [1.0, 1.0, 1.0], [-0.999, -1.0, -1.0], [0.999, 1.0, 1.0], [1.0, -1.0, -1.0]])
    v, lines = merge_quantized(p, np.array([[0, 1], [3, 2], [0, 2], [4, 0]]))
    c = 1 - 1 / 128
    assert v.tolist() == [[-c, -c, -c], [c, -c, -c], [c, c, c]]
    assert lines.tolist() == [[0, 1], [0, 2]]


def test_cad_house_is_zyx_ordered_and_valid():
    v = np.array([[0.5, 0.5, 0.5], [-0.5, -0.5, -0.5], [0.5, -0.5, -0.5], [-0.9, 0.9, 0.9], [0.9, 0.9, 0.9]])
    h = cad_house(v, np.array([[0, 2], [1, 2], [3, 4]]), source=42)
    assert h.vertices.tolist() == [v[1].tolist(), v[2].tolist(), v[0].tolist(), v[3].tolist(), v[4].tolist()]
    assert h.lines.tolist() == [[0, 1], [1, 2], [3, 4]]
    assert h.semantic.tolist() == [SEMANTIC_CAD] * 3
    assert h.component.tolist() == [0, 0, 1] and h.room_type.tolist() == [-1, -1] and h.source == 42
    assert check_geometry(h.vertices, h.lines) == []
    assert check_semantics(len(h.vertices), h.lines, h.semantic, h.component, h.room_type, contiguous=False) == []


def test_validator_rules_for_cad_edges():
    v = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 1, 1]])
    lines = np.array([[0, 1], [2, 3]])
    mixed = check_semantics(4, lines, np.array([0, 3], np.uint8), np.array([0, 1]), np.array([-1, -1], np.int16))
    assert mixed == ["CAD edges (code 3) share a wireframe with house codes 0-2 (a CAD model has only CAD edges)"]
    typed = check_semantics(4, lines, np.array([3, 3], np.uint8), np.array([0, 1]), np.array([-1, 4], np.int16))
    assert typed == ["room_type must be -1 for CAD components"]
    assert check_semantics(4, lines, np.array([3, 3], np.uint8), np.array([0, 1]), np.array([-1, -1], np.int16)) == []
    assert check_geometry(v, lines) == []

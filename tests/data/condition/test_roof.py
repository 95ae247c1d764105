"""The roof-style classifier against the builder: right on every house built
with each style from the session's 150 synthetic plans (built once here)."""

import numpy as np
import pytest
from shapely.geometry import Polygon

from housewire_data.build.house import BuildParams, build_house
from housewire_data.condition import (
    ROOF_STYLES,
    ROOF_UNKNOWN,
    check_condition,
    classify_roof,
    house_condition,
)
from housewire_data.condition.footprint import wireframe_footprint
from housewire_data.condition.roof import roof_style_of
from housewire_data.format.house import SEMANTIC_EXTERIOR, SEMANTIC_ROOF
from housewire_data.plans.rplan import read_plan


@pytest.fixture(scope="module")
def built(plans_dir):
    plans = [read_plan(p) for p in sorted(plans_dir.glob("*.png"))]
    assert len(plans) == 150
    return {style: [build_house(p, BuildParams(roof=style))[0] for p in plans] for style in ROOF_STYLES}


@pytest.mark.parametrize("style", ROOF_STYLES)
def test_classifier_is_right_on_every_house_of_each_style(built, style):
    houses = built[style]
    assert len(houses) == 150
    wrong = [(h.source, got) for h in houses if (got := classify_roof(h)) != style]
    assert wrong == []


@pytest.mark.parametrize("style", ROOF_STYLES)
def test_builder_records_style_and_footprint_and_they_check(built, style):
    for h in built[style]:
        assert h.roof_style == style
        area, aspect = wireframe_footprint(h.vertices, h.lines, h.semantic)
        assert area == pytest.approx(h.footprint_area, rel=1e-9) and aspect == pytest.approx(h.footprint_aspect)
        assert h.footprint_aspect >= 1
        own = house_condition(h)
        assert own.roof == style and own.footprint is not None
        assert check_condition(h, own) == {"rooms": True, "roof": True, "footprint": True, "all": True}


def test_classifier_reads_geometry_not_the_stored_label(built):
    h = built["gable"][0]
    relabelled = type(h).make(h.vertices, h.lines, h.semantic, h.component, h.room_type, h.source, roof_style="hip")
    assert classify_roof(relabelled) == "gable"
    assert check_condition(relabelled, house_condition(relabelled))["roof"] is False


def test_classifier_survives_scaling_and_the_footprint_follows(built):
    # a uniform scale keeps every style's shape (the slope ratios) and scales the area by s²
    for style in ROOF_STYLES:
        for h in built[style][:20]:
            v = h.vertices * 0.8
            roof = h.lines[h.semantic == SEMANTIC_ROOF]
            assert roof_style_of(v, roof) == style
            area, _ = wireframe_footprint(v, h.lines, h.semantic)
            assert area == pytest.approx(0.64 * h.footprint_area, rel=1e-9)


def test_unknown_without_a_roof_of_height(built):
    h = built["hip"][0]
    assert roof_style_of(h.vertices, np.zeros((0, 2), int)) == ROOF_UNKNOWN
    walls = h.lines[h.semantic == SEMANTIC_EXTERIOR]
    flat = h.vertices.copy()
    flat[:, 2] = 0.0
    assert roof_style_of(flat, walls) == ROOF_UNKNOWN


def test_recorded_area_is_the_exterior_outline_area(rect_house):
    ext = rect_house.lines[rect_house.semantic == SEMANTIC_EXTERIOR]
    floor = np.unique(ext)
    floor = floor[rect_house.vertices[floor, 2] == rect_house.vertices[floor, 2].min()]
    xy = rect_house.vertices[floor, :2] * 128
    assert rect_house.footprint_area == pytest.approx(Polygon(xy).convex_hull.area)  # a rectangle


def test_classifier_is_unchanged_by_quarter_turns_and_mirrors(built):
    turn = np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]])
    mirror = np.diag([-1.0, 1, 1])
    for style in ROOF_STYLES:
        for h in built[style][:15]:
            roof = h.lines[h.semantic == SEMANTIC_ROOF]
            for m in (turn, mirror, turn @ mirror):
                assert roof_style_of(h.vertices @ m.T, roof) == style

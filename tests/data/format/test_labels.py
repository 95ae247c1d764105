"""Format 1.1: the per-house labels (roof style, footprint) in shards, the
conditions of a samples manifest, and 1.0 files that still read and validate."""

import hashlib
import io
import json
import zipfile

import numpy as np
import pytest

from housewire_data.format.dataset import (
    Manifest,
    ShardInfo,
    read_dataset,
    write_dataset,
    write_manifest,
)
from housewire_data.format.errors import FormatError
from housewire_data.format.files import encode_npz
from housewire_data.format.house import ROOF_STYLES, House, HouseSet
from housewire_data.format.open import open_houses
from housewire_data.format.samples import SamplesManifest
from housewire_data.format.shard import read_shard, write_shard
from housewire_data.format.version import FORMAT_VERSION
from housewire_data.validate import validate_path
from tests.helpers import box_house, ridge_house

# the members of a format 1.0 shard, as docs/format.md 1.0 listed them
V10_KEYS = ("vertices", "lines", "semantic", "component", "room_type", "source", "vertex_offsets", "line_offsets",
            "component_offsets")


def rewrite_member(path, key, array=None):
    """Replace one array of an .npz (or drop it, ``array=None``), to craft what our writer never writes."""
    with zipfile.ZipFile(path) as zf:
        members = {n: zf.read(n) for n in zf.namelist() if n != f"{key}.npy"}
    if array is not None:
        buf = io.BytesIO()
        np.lib.format.write_array(buf, array)
        members[f"{key}.npy"] = buf.getvalue()
    with zipfile.ZipFile(path, "w") as zf:
        for n, data in members.items():
            zf.writestr(n, data)


def labelled(h: House, roof, area, aspect) -> House:
    return House.make(h.vertices, h.lines, h.semantic, h.component, h.room_type, h.source, roof_style=roof,
                      footprint_area=area, footprint_aspect=aspect)


def houses():
    return [labelled(box_house(1), "gable", 16384.0, 1.0), labelled(ridge_house(2), None, None, None),
            labelled(box_house(3, 0.1), "mansard", 20000.5, 1.25)]


def write_v10_dataset(path, hs: HouseSet):
    """A dataset as a format 1.0 writer wrote it (no label arrays, version 1.0)."""
    path.mkdir()
    arrays = {"format_name": np.array("housewire"), "format_version": np.array("1.0"),
              "segment_order": np.array(hs.segment_order), **{k: getattr(hs, k) for k in V10_KEYS}}
    data = encode_npz(arrays, True)
    (path / "train-00000.npz").write_bytes(data)
    m = Manifest(shards=[ShardInfo("train-00000.npz", "train", len(hs), hashlib.sha256(data).hexdigest())],
                 splits={"train": [int(s) for s in hs.source]}, format_version="1.0")
    write_manifest(path, m)


def test_version_is_1_1():
    assert FORMAT_VERSION == "1.1" and ROOF_STYLES == ("hip", "gable", "mansard")


def test_labels_round_trip_through_a_shard(tmp_path):
    hs = houses()
    write_shard(tmp_path / "s.npz", hs)
    back = read_shard(tmp_path / "s.npz")
    assert back.roof_style.tolist() == [1, -1, 2] and back.roof_style.dtype == np.int8
    assert np.array_equal(back.footprint_area, [16384.0, np.nan, 20000.5], equal_nan=True)
    assert np.array_equal(back.footprint_aspect, [1.0, np.nan, 1.25], equal_nan=True)
    for a, b in zip(hs, back):
        assert a.equals(b)
    assert back[1].roof_style is None and back[1].footprint_area is None and back[2].roof_style == "mansard"
    assert not hs[0].equals(labelled(hs[0], "hip", 16384.0, 1.0))  # the labels are part of equality
    joined = HouseSet.concat([HouseSet.from_houses(hs[:1]), HouseSet.from_houses(hs[1:])])
    assert [h.labels() for h in joined] == [h.labels() for h in hs]
    assert validate_path(tmp_path / "s.npz") == []


def test_a_v10_dataset_still_reads_and_validates(tmp_path):
    hs = HouseSet.from_houses([box_house(1), ridge_house(2), box_house(3, 0.1)])
    old = tmp_path / "old"
    write_v10_dataset(old, hs)
    assert json.loads((old / "manifest.json").read_text())["format_version"] == "1.0"
    assert validate_path(old) == []
    back = read_dataset(old, verify=True)
    assert len(back) == 3 and back.roof_style.tolist() == [-1, -1, -1]
    assert np.isnan(back.footprint_area).all() and np.isnan(back.footprint_aspect).all()
    for a, b in zip(hs, back):
        assert a.equals(b) and b.labels() == {"roof_style": None, "footprint_area": None, "footprint_aspect": None}
    assert [h.source for h in open_houses(old)] == [1, 2, 3]
    # written again, it is a 1.1 dataset with every label unknown
    new = tmp_path / "new"
    write_dataset(new, {"train": back})
    assert json.loads((new / "manifest.json").read_text())["format_version"] == "1.1"
    with np.load(new / "train-00000.npz") as z:
        assert str(z["format_version"]) == "1.1" and z["roof_style"].tolist() == [-1, -1, -1]
    assert validate_path(new) == []


def test_a_v11_shard_must_hold_the_labels(tmp_path):
    p = tmp_path / "s.npz"
    write_shard(p, houses())
    rewrite_member(p, "roof_style")
    assert [str(x) for x in validate_path(p)] == [f"{p}: missing array 'roof_style'"]
    with pytest.raises(FormatError, match="missing array 'roof_style'"):
        read_shard(p)


@pytest.mark.parametrize("key, array, needle", [
    ("roof_style", np.array([1, 3, -1], np.int8), "'roof_style' has 1 codes outside -1..2 (first: house 1)"),
    ("roof_style", np.array([1, 2, -1], np.int16), "'roof_style' has dtype int16, expected int8"),
    ("roof_style", np.array([1, 2], np.int8), "'roof_style' has shape (2,), expected (3,)"),
    ("footprint_area", np.array([1.0, -2.0, np.nan]), "'footprint_area' has 1 values neither NaN nor finite > 0"),
    ("footprint_area", np.array([np.inf, 2.0, 0.0]), "'footprint_area' has 2 values neither NaN nor finite > 0"),
    ("footprint_aspect", np.array([1.0, 0.5, np.nan]), "'footprint_aspect' has 1 values neither NaN nor finite >= 1"),
])
def test_bad_labels_are_problems(tmp_path, key, array, needle):
    p = tmp_path / "s.npz"
    write_shard(p, houses())
    rewrite_member(p, key, array)
    ms = [str(x) for x in validate_path(p)]
    assert len(ms) == 1 and needle in ms[0], ms


def manifest(**kw):
    return SamplesManifest(checkpoint="c.pt", step=3, config={}, dataset=None, split="train", seed=0,
                           temperature=1.0, top_k=None, batch=2, requested=2, files=["00000.npz", "00001.npz"], **kw)


def test_samples_manifest_conditions_round_trip():
    conds = [{"rooms": {"bedroom": 3, "bathroom": 2}, "roof": "gable", "footprint": None},
             {"rooms": {}, "roof": None, "footprint": "small"}]
    m = manifest(conditions=conds)
    d = json.loads(json.dumps(m.to_dict()))
    assert d["conditions"] == conds
    back = SamplesManifest.from_dict(d)
    assert back == m and back.extra == {}
    with_free = manifest(conditions=[conds[0], None])
    assert SamplesManifest.from_dict(json.loads(json.dumps(with_free.to_dict()))).conditions == [conds[0], None]
    plain = manifest()
    assert "conditions" not in plain.to_dict() and SamplesManifest.from_dict(plain.to_dict()).conditions is None


def test_samples_manifest_needs_one_condition_per_house():
    d = manifest(conditions=[{"rooms": {}, "roof": "hip", "footprint": None}]).to_dict()
    with pytest.raises(FormatError, match="lists 1 conditions for 2 houses written"):
        SamplesManifest.from_dict(d)

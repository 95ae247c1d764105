import json

import numpy as np
import pytest

from housewire_data.errors import FormatError, ReadError, VersionError
from housewire_data.format import (
    DroppedInput,
    House,
    HouseSet,
    Manifest,
    ShardInfo,
    encode_shard,
    read_dataset,
    read_manifest,
    read_shard,
    write_dataset,
    write_shard,
)


def box_house(source=7, offset=0.0):
    """A unit cube prism (exterior) plus a one-segment 'roof'."""
    v = np.array(
        [[-0.5, -0.5, -0.1], [0.5, -0.5, -0.1], [0.5, 0.5, -0.1], [-0.5, 0.5, -0.1],
         [-0.5, -0.5, 0.1], [0.5, -0.5, 0.1], [0.5, 0.5, 0.1], [-0.5, 0.5, 0.1],
         [0.0, -0.3, 0.4], [0.0, 0.3, 0.4]]
    ) + offset
    l = [[0, 1], [1, 2], [2, 3], [0, 3], [4, 5], [5, 6], [6, 7], [4, 7], [0, 4], [1, 5], [2, 6], [3, 7], [8, 9]]
    return House.make(v, l, [0] * 12 + [2], [0] * 12 + [1], [-1, -1], source)


def test_house_make_casts_dtypes():
    h = box_house()
    assert h.vertices.dtype == np.float64 and h.lines.dtype == np.int32
    assert h.semantic.dtype == np.uint8 and h.component.dtype == np.int32 and h.room_type.dtype == np.int16


def test_shard_round_trip_equal_arrays(tmp_path):
    houses = [box_house(1), box_house(2, 0.1), box_house(-1, -0.2)]
    write_shard(tmp_path / "s.npz", houses)
    back = read_shard(tmp_path / "s.npz")
    assert len(back) == 3
    for a, b in zip(houses, back):
        assert a.equals(b)
    assert back[-1].source == -1


def test_same_input_same_bytes(tmp_path):
    houses = [box_house(1), box_house(2, 0.1)]
    a = encode_shard(houses)
    b = encode_shard(HouseSet.from_houses(houses))
    assert a == b
    write_shard(tmp_path / "x.npz", houses)
    assert (tmp_path / "x.npz").read_bytes() == a


def test_concat_matches_from_houses():
    hs = [box_house(i, 0.01 * i) for i in range(5)]
    joined = HouseSet.concat([HouseSet.from_houses(hs[:2]), HouseSet.from_houses(hs[2:])])
    whole = HouseSet.from_houses(hs)
    for k, v in whole.arrays().items():
        assert np.array_equal(v, joined.arrays()[k]), k


def test_manifest_round_trip():
    m = Manifest(
        parameters={"seed": 3, "roof": "hip"},
        shards=[ShardInfo("train-00000.npz", "train", 2, "ab" * 32)],
        splits={"train": [1, 2], "test": []},
        dropped=[DroppedInput("plans/9.png", "no rooms")],
    )
    d = m.to_dict()
    assert d["counts"] == {"train": 2, "test": 0}
    back = Manifest.from_dict(json.loads(json.dumps(d)))
    assert back.to_dict() == d


def test_dataset_round_trip_and_splits(tmp_path):
    train = HouseSet.from_houses([box_house(i) for i in range(5)])
    test = HouseSet.from_houses([box_house(10)])
    m = write_dataset(tmp_path / "ds", {"train": train, "test": test}, parameters={"seed": 0}, shard_size=2)
    assert [s.file for s in m.shards] == ["train-00000.npz", "train-00001.npz", "train-00002.npz", "test-00000.npz"]
    assert read_manifest(tmp_path / "ds").splits == {"train": [0, 1, 2, 3, 4], "test": [10]}
    back = read_dataset(tmp_path / "ds", split="train", verify=True)
    assert [h.source for h in back] == [0, 1, 2, 3, 4]
    assert len(read_dataset(tmp_path / "ds")) == 6
    with pytest.raises(FormatError, match="no split 'val'"):
        read_dataset(tmp_path / "ds", split="val")


def test_reader_refuses_unknown_major_version(tmp_path):
    m = Manifest()
    d = m.to_dict()
    d["format_version"] = "2.0"
    (tmp_path / "manifest.json").write_text(json.dumps(d))
    with pytest.raises(VersionError, match="2.0"):
        read_manifest(tmp_path)


def test_minor_version_is_accepted(tmp_path):
    d = Manifest().to_dict()
    d["format_version"] = "1.7"
    (tmp_path / "manifest.json").write_text(json.dumps(d))
    assert read_manifest(tmp_path).format_version == "1.7"


def test_truncated_shard_is_a_read_error(tmp_path):
    data = encode_shard([box_house()])
    (tmp_path / "t.npz").write_bytes(data[: len(data) // 2])
    with pytest.raises(ReadError, match="t.npz"):
        read_shard(tmp_path / "t.npz")


def test_atomic_write_keeps_old_file_on_failure(tmp_path, monkeypatch):
    target = tmp_path / "s.npz"
    write_shard(target, [box_house(1)])
    before = target.read_bytes()

    import housewire_data.format as fmt

    def boom(*a, **k):
        raise RuntimeError("disk on fire")

    monkeypatch.setattr(fmt.os, "replace", boom)
    with pytest.raises(RuntimeError):
        write_shard(target, [box_house(2)])
    assert target.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["s.npz"]

"""``hwire build-dataset --roof mixed`` and ``hwire bench --conditions`` as a user runs them."""

import json

import pytest
from click.testing import CliRunner
from hwire.main import main

from housewire_data.build.house import BuildParams, build_house, plan_roof_style
from housewire_data.condition import (
    ROOF_STYLES,
    Condition,
    classify_roof,
    house_condition,
)
from housewire_data.format.dataset import read_dataset, read_manifest, write_dataset
from housewire_data.format.house import HouseSet
from housewire_data.format.published import write_official_file
from housewire_data.format.samples import (
    SAMPLES_SPLIT,
    SamplesManifest,
    write_samples_manifest,
)
from housewire_data.format.shard import encode_shard
from housewire_data.plans.rplan import read_plan


@pytest.fixture(scope="module")
def mixed(plans_dir, tmp_path_factory):
    out = tmp_path_factory.mktemp("mixed") / "ds"
    r = CliRunner().invoke(main, ["build-dataset", str(plans_dir), "-o", str(out), "--roof", "mixed", "--workers", "1",
                                  "--chunk-size", "200"])
    assert r.exit_code == 0, r.output
    return out


def write_samples(folder, houses, conditions):
    """A samples folder as ``hwire sample`` writes one, with recorded conditions."""
    folder.mkdir()
    files = [f"{i:05d}.npz" for i in range(len(houses))]
    for f, h in zip(files, houses):
        write_official_file(folder / f, h.vertices, h.lines)
    write_dataset(folder / "v1", {SAMPLES_SPLIT: HouseSet.from_houses(houses)})
    write_samples_manifest(folder, SamplesManifest(
        checkpoint="none.pt", step=0, config={}, dataset=None, split="train", seed=0, temperature=1.0, top_k=None,
        batch=len(houses), requested=len(houses), files=files,
        conditions=None if conditions is None else [c and c.to_dict() for c in conditions]))
    return folder


def test_mixed_draws_and_records_a_style_per_plan(mixed):
    houses = read_dataset(mixed)
    assert len(houses) == 150 and read_manifest(mixed).parameters["roof"] == "mixed"
    params = BuildParams(roof="mixed")
    styles = [h.roof_style for h in houses]
    assert styles == [plan_roof_style(params, h.source) for h in houses]
    assert all(styles.count(s) >= 30 for s in ROOF_STYLES), {s: styles.count(s) for s in ROOF_STYLES}
    assert [classify_roof(h) for h in houses] == styles


def test_mixed_same_seed_same_bytes_and_the_seed_matters(plans_dir):
    plans = [read_plan(p) for p in sorted(plans_dir.glob("*.png"))[:12]]
    one = [build_house(p, BuildParams(roof="mixed", seed=4))[0] for p in plans]
    again = [build_house(p, BuildParams(roof="mixed", seed=4))[0] for p in plans]
    assert encode_shard(one) == encode_shard(again)
    other = [plan_roof_style(BuildParams(roof="mixed", seed=5), p.plan_id) for p in plans]
    assert other != [h.roof_style for h in one]


def test_bench_conditions_gives_100_percent_on_a_built_mixed_dataset(mixed, tmp_path):
    out = tmp_path / "c.json"
    r = CliRunner().invoke(main, ["bench", str(mixed), "--conditions", "--json", str(out)])
    assert r.exit_code == 0, r.output
    assert "conditions of 150 houses" in r.output and "all 100.00 %" in r.output
    doc = json.loads(out.read_text())
    assert doc["conditions"] == {"rooms": 100.0, "roof": 100.0, "footprint": 100.0, "all": 100.0}
    assert doc["config"] == {"samples": str(mixed), "source": "stored", "n_samples": 150}
    checks = doc["condition_checks"]["houses"]
    assert len(checks) == 150 and all(c["all"] and "measured" not in c for c in checks)
    # a shard of one split: its houses' stored conditions too
    test_shard = next(mixed.glob("test-*.npz"))
    r = CliRunner().invoke(main, ["bench", str(test_shard), "--conditions"])
    assert r.exit_code == 0 and "all 100.00 %" in r.output, r.output


def test_bench_conditions_on_samples_reads_the_manifest(mixed, tmp_path):
    houses = list(read_dataset(mixed, "train"))[:8]
    conds = [house_condition(h) for h in houses]
    own = conds[0]
    other_roof = next(s for s in ROOF_STYLES if s != own.roof)
    conds[0] = Condition(own.rooms, roof=other_roof, footprint=own.footprint)  # the roof misses
    c1 = conds[1]
    conds[1] = Condition({**c1.rooms, "bedroom": c1.rooms["bedroom"] + 1}, c1.roof, c1.footprint)  # a room misses
    conds[2] = Condition({"kitchen": dict(conds[2].rooms)["kitchen"]})  # rooms only: roof and footprint free
    samples = write_samples(tmp_path / "samples", houses + houses[:1], conds + [None])
    out = tmp_path / "c.json"
    r = CliRunner().invoke(main, ["bench", str(samples), "--conditions", "--json", str(out)])
    assert r.exit_code == 0, r.output
    doc = json.loads(out.read_text())
    # the ninth house was drawn without a condition: it counts in "all" only
    assert doc["conditions"] == {"rooms": 87.5, "roof": 100 * 6 / 7, "footprint": 100.0, "all": 100 * 7 / 9}
    checks = doc["condition_checks"]["houses"]
    assert doc["condition_checks"]["source"] == "manifest"
    assert [c["name"] for c in checks] == [str(samples / f"{i:05d}.npz") for i in range(9)]
    assert checks[8]["condition"] == Condition().to_dict() and checks[8]["all"] is True
    assert checks[0]["roof"] is False and checks[0]["measured"]["roof"] == own.roof
    assert checks[1]["rooms"] is False and checks[1]["measured"]["rooms"]["bedroom"] == c1.rooms["bedroom"]
    assert checks[2] == {"name": checks[2]["name"], "condition": conds[2].to_dict(), "rooms": True, "roof": None,
                         "footprint": None, "all": True}
    assert "2 houses miss their condition; first: " in r.output


def test_bench_conditions_errors_are_one_line(mixed, tmp_path):
    houses = list(read_dataset(mixed, "test"))[:2]
    published = tmp_path / "published"
    published.mkdir()
    write_official_file(published / "00001.npz", houses[0].vertices, houses[0].lines)
    cases = [
        (["bench", str(write_samples(tmp_path / "plain", houses, None)), "--conditions"], "records no conditions"),
        (["bench", str(published), "--conditions"], "published-layout files store no conditions"),
        (["bench", str(mixed), "--conditions", "--markdown", str(tmp_path / "m.md")], "name them with --metrics"),
    ]
    for args, needle in cases:
        r = CliRunner().invoke(main, args)
        assert r.exit_code == 1, r.output
        lines = r.output.strip().splitlines()
        assert len(lines) == 1 and needle in lines[0] and "Traceback" not in r.output, r.output


def test_validate_checks_the_recorded_conditions(mixed, tmp_path):
    houses = list(read_dataset(mixed, "test"))[:2]
    samples = write_samples(tmp_path / "s", houses, [house_condition(h) for h in houses])
    r = CliRunner().invoke(main, ["validate", str(samples)])
    assert r.exit_code == 0, r.output
    doc = json.loads((samples / "manifest.json").read_text())
    doc["conditions"][1] = {"rooms": {"garage": 1}, "roof": None, "footprint": None}
    (samples / "manifest.json").write_text(json.dumps(doc))
    r = CliRunner().invoke(main, ["validate", str(samples)])
    assert r.exit_code == 1
    assert f"{samples / 'manifest.json'}: conditions[1]: unknown room class 'garage'" in r.output, r.output


def test_info_counts_roof_styles_and_footprints(mixed):
    from collections import Counter

    from housewire_data.condition import footprint_bucket

    houses = read_dataset(mixed)
    roofs = Counter(h.roof_style for h in houses)
    feet = Counter(footprint_bucket(h.footprint_area, h.footprint_aspect) for h in houses)
    r = CliRunner().invoke(main, ["info", str(mixed)])
    assert r.exit_code == 0, r.output
    assert f"roof styles: hip {roofs['hip']}, gable {roofs['gable']}, mansard {roofs['mansard']}" in r.output
    assert f"footprints: small {feet['small']}, medium {feet['medium']}, large {feet['large']}" in r.output
    assert sum(roofs.values()) == sum(feet.values()) == 150

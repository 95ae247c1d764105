"""``hwire build-dataset --scheduler``: chunks of plans as tasks of a real Dask cluster."""

from __future__ import annotations

from pathlib import Path

from click.testing import CliRunner
from hwire.main import main

from housewire_data.build.pool import DatasetOptions, build_dataset
from housewire_data.plans.synth import synth_plans
from tests.cluster_helpers import dask_processes


def _files(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def test_a_build_on_a_dask_cluster_equals_the_local_build_byte_for_byte(tmp_path, monkeypatch):
    synth_plans(40, tmp_path / "plans", seed=21, defects=True, progress=False)
    monkeypatch.chdir(tmp_path)  # relative paths, as a user types them; the workers run in /
    build_dataset(Path("plans"), Path("local"), options=DatasetOptions(chunk_size=8), workers=1, progress=False)
    with dask_processes(2) as (address, _):
        r = CliRunner().invoke(main, ["build-dataset", "plans", "-o", "dist", "--chunk-size", "8",
                                      "--scheduler", address], catch_exceptions=False)
    assert r.exit_code == 0, r.output
    local, dist = _files(tmp_path / "local"), _files(tmp_path / "dist")
    assert "manifest.json" in dist and not any(name.startswith(".partial") for name in dist)
    assert dist == local
    assert b'"dropped": [' in local["manifest.json"] and b"plans/" in local["manifest.json"]

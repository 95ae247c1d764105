"""Shared fixtures: the published samples (skipped with a reason where absent)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
OFFICIAL = Path(os.environ.get("HOUSEWIRE_OFFICIAL_NPZ", ROOT.parent / "shared" / "reference" / "official_npz"))


@pytest.fixture(scope="session")
def official_dir() -> Path:
    if not OFFICIAL.is_dir() or not any(OFFICIAL.glob("*.npz")):
        pytest.skip(f"published samples not found at {OFFICIAL} (set HOUSEWIRE_OFFICIAL_NPZ)")
    return OFFICIAL


@pytest.fixture(scope="session")
def official_files(official_dir: Path) -> list[Path]:
    return sorted(official_dir.glob("*.npz"))


@pytest.fixture(scope="session")
def plans_dir(tmp_path_factory) -> Path:
    """150 synthetic plans, written once per test session."""
    from housewire_data.synth import synth_plans

    out = tmp_path_factory.mktemp("plans")
    synth_plans(150, out, seed=3, progress=False)
    return out

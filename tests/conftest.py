"""Shared fixtures: the published samples (skipped with a reason where absent), synthetic plans, a
small dataset of 16 train and 4 test houses, and a hand-made house."""

from __future__ import annotations

import os
from pathlib import Path

# One BLAS/OpenMP thread per process, set before numpy or torch load: the suite runs process pools, Dask
# workers and torchrun pairs on a 2-core machine, where each process's own threads only oversubscribe it.
for _var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import pytest  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
N_TRAIN = 16
OFFICIAL = Path(os.environ.get("HOUSEWIRE_OFFICIAL_NPZ", ROOT.parent / "shared" / "reference" / "official_npz"))
#: Real RPLAN plans, each the source of the published house of the same number in OFFICIAL.
REAL_PLANS = Path(os.environ.get("HOUSEWIRE_RPLAN_REFERENCE", ROOT.parent / "shared" / "reference" / "rplan"))


@pytest.fixture(scope="session")
def official_dir() -> Path:
    if not OFFICIAL.is_dir() or not any(OFFICIAL.glob("*.npz")):
        pytest.skip(f"published samples not found at {OFFICIAL} (set HOUSEWIRE_OFFICIAL_NPZ)")
    return OFFICIAL


@pytest.fixture(scope="session")
def real_plans_dir() -> Path:
    if not REAL_PLANS.is_dir() or not any(REAL_PLANS.glob("*.png")):
        pytest.skip(f"real RPLAN plans not found at {REAL_PLANS} (set HOUSEWIRE_RPLAN_REFERENCE)")
    return REAL_PLANS


@pytest.fixture(scope="session")
def official_files(official_dir: Path) -> list[Path]:
    return sorted(official_dir.glob("*.npz"))


@pytest.fixture(scope="session")
def plans_dir(tmp_path_factory) -> Path:
    """150 synthetic plans, written once per test session."""
    from housewire_data.plans.synth import synth_plans

    out = tmp_path_factory.mktemp("plans")
    synth_plans(150, out, seed=3, progress=False)
    return out


@pytest.fixture(scope="session")
def tiny_dataset(tmp_path_factory) -> Path:
    """A dataset of 16 train and 4 test houses built from synthetic plans."""
    from housewire_data.build.pool import build_dataset
    from housewire_data.format.dataset import read_dataset, write_dataset
    from housewire_data.plans.synth import synth_plans

    root = tmp_path_factory.mktemp("tinyds")
    synth_plans(24, root / "plans", seed=11, progress=False)
    build_dataset(root / "plans", root / "built", workers=1, progress=False)
    hs = read_dataset(root / "built")
    assert len(hs) >= N_TRAIN + 4
    out = root / "dataset"
    write_dataset(out, {"train": hs.select(range(N_TRAIN)), "test": hs.select(range(N_TRAIN, N_TRAIN + 4))})
    return out


@pytest.fixture(scope="session")
def rect_house():
    """A rectangular house of two rooms built from a hand-made plan, walls 30 px high."""
    from housewire_data.build.house import BuildParams, build_house
    from tests.helpers import make_plan

    return build_house(make_plan([(100, 139, 90, 169)], [(100, 139, 90, 129, 0), (100, 139, 133, 169, 3)]),
                       BuildParams(wall_height=30.0))[0]


@pytest.fixture(scope="session")
def dataset(plans_dir, tmp_path_factory):
    """A dataset built from the session's 150 synthetic plans (``plans_dir``), for the bench."""
    from housewire_data.build.house import BuildParams
    from housewire_data.build.pool import DatasetOptions, build_dataset

    out = tmp_path_factory.mktemp("bench") / "ds"
    build_dataset(plans_dir, out, BuildParams(), DatasetOptions(chunk_size=200), workers=1, progress=False)
    return out


# ---------------------------------------------------------------- pytest-xdist: `make test` runs on two workers

#: Groups of test files that share a session fixture too slow to make twice: each group runs on one worker.
#: A file whose tests use one of these fixtures joins its group (the first that matches); every other file is a
#: group of its own, so a module fixture is made once. (The memorizing autoencoder both groups read is made once
#: for both: tests/model/conftest.py.)
SHARED_FIXTURE_GROUPS = ("conditional_run", "trained_run")

#: The groups handed out first, in this order, each to the next free worker: the two training groups on two
#: workers, and the slowest files before the second one, so that its worker reaches it when the first has
#: trained the autoencoder both read (about 90 s). A scheduling hint: a wrong order costs time, never a result.
START_FIRST = ("trained_run", "tests/test_demo.py", "tests/benchmarks/test_learning_curve.py", "conditional_run")


@pytest.hookimpl(tryfirst=True)  # before pytest-xdist reads the groups
def pytest_collection_modifyitems(config, items):
    group_of_file: dict[str, str] = {}
    for item in items:
        path = item.nodeid.split("::", 1)[0]
        group_of_file.setdefault(path, path)
        shared = next((f for f in SHARED_FIXTURE_GROUPS if f in item.fixturenames), None)
        if shared is not None and group_of_file[path] not in SHARED_FIXTURE_GROUPS[:SHARED_FIXTURE_GROUPS.index(shared)]:
            group_of_file[path] = shared
    for item in items:
        item.add_marker(pytest.mark.xdist_group(group_of_file[item.nodeid.split("::", 1)[0]]))
    rank = {g: i for i, g in enumerate(START_FIRST)}
    items.sort(key=lambda it: rank.get(group_of_file[it.nodeid.split("::", 1)[0]], len(rank)))  # stable

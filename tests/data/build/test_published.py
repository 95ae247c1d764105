"""The six published samples: import, validate, structure, export back exactly."""

import numpy as np
import pytest

from housewire_data.build.published import export_official, import_official
from housewire_data.format.dataset import read_dataset, read_manifest
from housewire_data.format.house import SEMANTIC_EXTERIOR, SEMANTIC_ROOF, SEMANTIC_ROOM
from housewire_data.validate import validate_path


def test_published_samples_validate(official_dir):
    assert [str(p) for p in validate_path(official_dir)] == []


@pytest.fixture(scope="module")
def imported(official_dir, tmp_path_factory):
    out = tmp_path_factory.mktemp("imp") / "ds"
    n, dropped = import_official(official_dir, out)
    assert n == len(list(official_dir.glob("*.npz"))) and dropped == []
    return out


def test_imported_dataset_validates(imported):
    assert [str(p) for p in validate_path(imported)] == []


def test_split_by_order_is_first_90_percent(imported, official_files):
    ids = sorted(int(p.stem) for p in official_files)
    m = read_manifest(imported)
    n_train = int(np.floor(0.9 * len(ids)))
    assert m.splits == {"train": ids[:n_train], "test": ids[n_train:]}


def test_inferred_structure(imported):
    for h in read_dataset(imported):
        comp = h.component
        n = h.n_components
        assert 8 <= n <= 10
        per = [int(h.semantic[comp == c][0]) for c in range(n)]
        assert per[0] == SEMANTIC_EXTERIOR and per[-1] == SEMANTIC_ROOF
        assert all(p == SEMANTIC_ROOM for p in per[1:-1])
        assert np.all(h.room_type == -1)
        # the exterior is the largest prism: its footprint contains every room's
        ext = h.vertices[np.unique(h.lines[comp == 0])]
        for c in range(1, n - 1):
            room = h.vertices[np.unique(h.lines[comp == c])]
            assert np.all(room[:, :2].min(0) > ext[:, :2].min(0)) and np.all(room[:, :2].max(0) < ext[:, :2].max(0))
        deg = np.bincount(h.lines.ravel(), minlength=len(h.vertices))
        walls = np.unique(h.lines[h.semantic != SEMANTIC_ROOF])
        assert np.all(deg[walls] == 3)


def test_export_round_trips_exactly(imported, official_files, tmp_path):
    r = export_official(imported, tmp_path / "out")
    assert (r.written, r.skipped) == (len(official_files), [])
    for src in official_files:
        with np.load(src) as a, np.load(tmp_path / "out" / src.name) as b:
            assert sorted(b.files) == ["lines", "vertices"]
            for k in ("vertices", "lines"):
                assert a[k].dtype == b[k].dtype and np.array_equal(a[k], b[k]), (src.name, k)

import numpy as np
from click.testing import CliRunner

from hwire.main import main
from housewire_data.augment import augment_house, random_transform, transform_house
from housewire_data.build import BuildParams
from housewire_data.dataset_build import DatasetOptions, build_dataset
from housewire_data.format import read_manifest
from housewire_data.order import semantic_order
from housewire_data.validate import check_geometry, check_semantics, validate_path


def segs(h):
    return {frozenset(map(tuple, np.round(h.vertices[l], 12))) for l in h.lines}


def test_quarter_turn_and_mirror_are_exact(official_dir):
    from housewire_data.load import load_houses

    h = load_houses(official_dir)[0]
    rot = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1]], float)
    out = transform_house(h, rot, np.zeros(3))
    expect = {frozenset((-y, x, z) for x, y, z in s) for s in segs(h)}
    assert segs(out) == expect
    # labels move with their segments; the order is the semantic order again
    assert out.equals(semantic_order(out))
    assert sorted(np.bincount(out.component).tolist()) == sorted(np.bincount(h.component).tolist())
    mir = transform_house(h, np.diag([-1.0, 1, 1]), np.zeros(3))
    assert segs(mir) == {frozenset((-x, y, z) for x, y, z in s) for s in segs(h)}


def test_random_augmentations_keep_semantics_and_validate(official_dir):
    from housewire_data.load import load_houses

    for h in load_houses(official_dir):
        for j in range(5):
            a = augment_house(h, np.random.default_rng([0, j]))
            assert check_geometry(a.vertices, a.lines) == []
            assert check_semantics(len(a.vertices), a.lines, a.semantic, a.component, a.room_type) == []
            assert np.abs(a.vertices).max() <= 1.0
            assert a.semantic.tolist().count(2) == h.semantic.tolist().count(2)
            assert a.n_components == h.n_components


def test_transform_ranges_and_seed():
    for s in range(50):
        m, t = random_transform(np.random.default_rng(s))
        sc = np.abs(m).sum(axis=1)  # a signed permutation times a diagonal scale
        assert np.all((0.9 <= sc) & (sc <= 1.1)) and np.all(np.abs(t) <= 0.1)
    a = random_transform(np.random.default_rng(3))
    b = random_transform(np.random.default_rng(3))
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])


def test_augment_command(plans_dir, tmp_path):
    build_dataset(plans_dir, tmp_path / "ds", BuildParams(), DatasetOptions(chunk_size=200), workers=1, progress=False)
    r = CliRunner().invoke(main, ["augment", str(tmp_path / "ds"), "-o", str(tmp_path / "aug"), "--copies", "2"])
    assert r.exit_code == 0, r.output
    m0, m1 = read_manifest(tmp_path / "ds"), read_manifest(tmp_path / "aug")
    assert m1.counts["train"] == 3 * m0.counts["train"] and m1.counts["test"] == m0.counts["test"]
    assert [str(p) for p in validate_path(tmp_path / "aug")] == []
    r2 = CliRunner().invoke(main, ["augment", str(tmp_path / "ds"), "-o", str(tmp_path / "aug2"), "--copies", "2"])
    assert r2.exit_code == 0
    assert (tmp_path / "aug" / "train-00000.npz").read_bytes() == (tmp_path / "aug2" / "train-00000.npz").read_bytes()

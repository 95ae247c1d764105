import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

from hwire.main import main
from housewire_data.format import write_shard

from ..data.test_format import box_house


def all_commands(group, prefix=()):
    import click

    for name, cmd in group.commands.items():
        yield prefix + (name,)
        if isinstance(cmd, click.Group):
            yield from all_commands(cmd, prefix + (name,))


@pytest.mark.parametrize("cmd", [()] + list(all_commands(main)), ids=lambda c: " ".join(c) or "hwire")
def test_help_works_on_every_command(cmd):
    r = CliRunner().invoke(main, list(cmd) + ["--help"])
    assert r.exit_code == 0, r.output
    assert "Usage:" in r.output


def test_render_writes_png_of_requested_size(tmp_path):
    write_shard(tmp_path / "h.npz", [box_house(1), box_house(2, 0.1)])
    r = CliRunner().invoke(main, ["render", str(tmp_path / "h.npz"), "--size", "320", "240", "-o", str(tmp_path / "a.png")])
    assert r.exit_code == 0, r.output
    with Image.open(tmp_path / "a.png") as im:
        assert im.size == (320, 240) and im.format == "PNG"
        assert np.asarray(im.convert("L")).min() < 128  # something was drawn
    r = CliRunner().invoke(main, ["render", str(tmp_path / "h.npz"), "--grid", "2", "-o", str(tmp_path / "g.png")])
    assert r.exit_code == 0, r.output
    with Image.open(tmp_path / "g.png") as im:
        assert im.size == (800, 800)


def test_validate_exit_codes(tmp_path):
    write_shard(tmp_path / "ok.npz", [box_house()])
    r = CliRunner().invoke(main, ["validate", str(tmp_path / "ok.npz")])
    assert r.exit_code == 0 and "valid" in r.output
    (tmp_path / "bad.npz").write_bytes(b"not a zip")
    r = CliRunner().invoke(main, ["validate", str(tmp_path / "bad.npz")])
    assert r.exit_code == 1
    assert "bad.npz: unreadable or truncated" in r.output


def test_user_error_is_one_line_not_traceback(tmp_path):
    r = CliRunner().invoke(main, ["info", str(tmp_path / "missing")])
    assert r.exit_code == 1
    assert r.output.strip().count("\n") == 0
    assert "hwire: error:" in r.output and "missing: no such file" in r.output
    assert "Traceback" not in r.output


def test_import_export_cli(official_dir, tmp_path):
    r = CliRunner().invoke(main, ["import-official", str(official_dir), "-o", str(tmp_path / "ds")])
    assert r.exit_code == 0, r.output
    r = CliRunner().invoke(main, ["info", str(tmp_path / "ds")])
    assert r.exit_code == 0 and "houses: train" in r.output
    r = CliRunner().invoke(main, ["export", str(tmp_path / "ds"), "--layout", "official", "--split", "test", "-o", str(tmp_path / "o")])
    assert r.exit_code == 0, r.output
    assert len(list((tmp_path / "o").glob("*.npz"))) == 1

"""Small studies, and the real server: ``hwire study serve`` started on
127.0.0.1 on a free port in a subprocess, and stopped (or killed) by the test."""

from __future__ import annotations

import contextlib
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest


def small_sources(root: Path) -> list[str]:
    """Three methods' houses as ``NAME=PATH`` options: two datasets of hand-made
    houses (one read by split) and a published-layout folder."""
    from housewire_data.build.published import export_official
    from housewire_data.format.dataset import write_dataset
    from housewire_data.format.house import HouseSet
    from tests.helpers import box_house, ridge_house

    write_dataset(root / "a", {"train": HouseSet.from_houses([box_house(1), ridge_house(2), box_house(3, 0.1)]),
                               "test": HouseSet.from_houses([ridge_house(4, 0.2)])})
    write_dataset(root / "b", {"train": HouseSet.from_houses([ridge_house(5, -0.1), box_house(6, 0.3)])})
    export_official(root / "b", root / "c")
    return [f"A={root / 'a'}:train", f"B={root / 'b'}", f"C={root / 'c'}"]


def make_study(root: Path, groups: int = 2, render: bool = False, seed: int = 0) -> Path:
    """A study of the three small methods (``3 * groups`` pairs) at ``root / 'study'``."""
    from housewire_bench.study.create import create_study, parse_method

    kwargs = {}
    if render:
        from housewire_data.views.render import render_houses
        from housewire_data.views.viewer import write_house_page

        kwargs = {"render_png": lambda h, p: render_houses([h], p, size=(200, 200)), "write_page": write_house_page}
    root.mkdir(parents=True, exist_ok=True)
    create_study(root / "study", [parse_method(m) for m in small_sources(root)], groups=groups, seed=seed, **kwargs)
    return root / "study"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Server:
    """``hwire study serve STUDY`` in a subprocess; ``url`` once it answers."""

    def __init__(self, study: Path, token: str | None = None):
        self.study, self.token, self.port = study, token, free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        cmd = [sys.executable, "-m", "hwire", "study", "serve", str(study), "--port", str(self.port)]
        if token:
            cmd += ["--token", token]
        self.proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                     env={**os.environ, "OMP_NUM_THREADS": "1"})
        self._wait()

    def _wait(self, timeout: float = 60.0) -> None:
        import httpx

        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if self.proc.poll() is not None:
                raise RuntimeError(f"the server exited with {self.proc.returncode}: {self.proc.stdout.read().decode()}")
            try:
                httpx.get(self.url + "/", params={"token": self.token} if self.token else None, timeout=2.0)
                return
            except httpx.TransportError:
                time.sleep(0.1)
        self.stop()
        raise RuntimeError("the server did not answer in time")

    def kill(self) -> None:
        """SIGKILL: no shutdown of any kind."""
        self.proc.kill()
        self.proc.wait(timeout=30)

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                self.kill()
        self.proc.stdout.close()


@contextlib.contextmanager
def serving(study: Path, token: str | None = None):
    server = Server(study, token)
    try:
        yield server
    finally:
        server.stop()


@pytest.fixture(scope="session")
def _rendered_study(tmp_path_factory) -> Path:
    return make_study(tmp_path_factory.mktemp("study"), render=True)


@pytest.fixture
def study(_rendered_study, tmp_path) -> Path:
    """A fresh copy of a study of 3 methods, 2 groups: 6 pairs of 7 houses, with pictures and pages."""
    import shutil

    return Path(shutil.copytree(_rendered_study, tmp_path / "study"))

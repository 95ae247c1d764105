"""The README's picture of a study's page (docs/img/study.png): serve STUDY on
a free port on 127.0.0.1 and let Debian's headless chromium take a
screenshot of the first pair. It serves a copy of STUDY, so the study's own
database gets no participant from it.

    python scripts/study_screenshot.py STUDY docs/img/study.png [--participant demo]
"""

from __future__ import annotations

import argparse
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request

__all__ = ["main"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("study")
    ap.add_argument("out")
    ap.add_argument("--participant", default="readme")
    ap.add_argument("--size", default="1000,600")
    args = ap.parse_args()
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    if browser is None:
        sys.exit("Debian's chromium is not installed (apt-get install chromium)")
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    work = tempfile.mkdtemp(prefix="study-shot-")
    copy = shutil.copytree(args.study, f"{work}/study")
    server = subprocess.Popen([sys.executable, "-m", "hwire", "study", "serve", copy, "--port", str(port)])
    try:
        url = f"http://127.0.0.1:{port}/"
        for _ in range(300):
            try:
                urllib.request.urlopen(url, timeout=2).read()
                break
            except OSError:
                time.sleep(0.1)
        with tempfile.TemporaryDirectory() as profile:
            subprocess.run([browser, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
                            f"--user-data-dir={profile}", f"--window-size={args.size}", "--hide-scrollbars",
                            "--virtual-time-budget=8000", f"--screenshot={args.out}",
                            f"{url}?p={args.participant}"], check=True, capture_output=True, timeout=120)
    finally:
        server.terminate()
        server.wait(timeout=30)
        shutil.rmtree(work, ignore_errors=True)
    print(args.out)


if __name__ == "__main__":
    main()

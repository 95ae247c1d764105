"""The real server over loopback: every bad request class, the token, 20
participants at once, and SIGKILL mid-study."""

import sqlite3
import threading
import time
from pathlib import Path

import httpx
import numpy as np
import pytest

from housewire_bench.study.database import StudyDatabase
from housewire_bench.study.design import participant_order
from tests.study.conftest import Server, make_study, serving


def _db_choices(study):
    con = sqlite3.connect(study / "study.sqlite")
    try:
        return con.execute("SELECT participant, pair, side FROM choices ORDER BY rowid").fetchall()
    finally:
        con.close()


@pytest.fixture(scope="module")
def gated(_rendered_study, tmp_path_factory):
    """One server with the token ``s3cret`` for the bad requests and the token tests (one start, not two)."""
    import shutil

    study = Path(shutil.copytree(_rendered_study, tmp_path_factory.mktemp("gated") / "study"))
    with serving(study, token="s3cret") as s:
        yield study, s


def test_every_bad_request_class(gated):
    study, s = gated
    with httpx.Client(base_url=s.url, timeout=30, headers={"X-Study-Token": "s3cret"}) as c:
        assert c.get("/").status_code == 200 and "api/next" in c.get("/").text
        for bad in [None, "", "x" * 65, "a b", "é", "a/b", "a.b"]:
            r = c.get("/api/next", params=None if bad is None else {"participant": bad})
            assert r.status_code == 400 and "participant" in r.json()["error"], bad
        first = c.get("/api/next", params={"participant": "alice"}).json()  # registers alice
        assert set(first) == {"pair", "left", "right", "done", "total"}
        assert first["done"] == 0 and first["total"] == 6
        for side in ("left", "right"):
            assert c.get(first[side]).headers["content-type"] == "image/png"
            assert "const HOUSE" in c.get(first[side].removesuffix(".png") + ".html").text
        ok = {"participant": "alice", "pair": first["pair"], "choice": "right"}
        malformed = [b"", b"{not json", b"\xff\xfe", b"[1, 2]", b'"left"', b"null", b"x" * 70_000]
        for body in malformed:
            assert c.post("/api/choice", content=body).status_code == 400, body
        for key, value in [("participant", None), ("participant", "a b"), ("participant", 5), ("pair", None),
                           ("pair", "1"), ("pair", True), ("pair", 1.0), ("choice", "middle"), ("choice", None)]:
            r = c.post("/api/choice", json={**ok, key: value})
            assert r.status_code == 400, (key, value)
        assert c.post("/api/choice", json={**ok, "participant": "bob"}).status_code == 404  # never registered
        for pair in (0, -1, 7, 2 ** 70):
            assert c.post("/api/choice", json={**ok, "pair": pair}).status_code == 404, pair
        assert c.post("/api/choice", json=ok).status_code == 200
        assert c.post("/api/choice", json=ok).status_code == 409
        assert c.post("/api/choice", json={**ok, "choice": "left"}).status_code == 409
        for path in ("/houses/0123456789abcdef.png", "/houses/..%2Fstudy.sqlite", "/houses/study.sqlite", "/nope"):
            assert c.get(path).status_code == 404, path
        assert c.get("/api/choice").status_code == 405 and c.post("/api/next").status_code == 405
        after = c.get("/api/next", params={"participant": "alice"}).json()
        assert after["done"] == 1 and after["pair"] != first["pair"]
    assert [c for c in _db_choices(study) if c[0] == "alice"] == [("alice", first["pair"], "right")]  # it stands


def test_the_token(gated):
    study, s = gated
    with httpx.Client(base_url=s.url, timeout=30) as c:
        for path in ("/", "/api/next?participant=a", "/houses/0123456789abcdef.png"):
            assert c.get(path).status_code == 403, path
            assert c.get(path, headers={"X-Study-Token": "wrong"}).status_code == 403, path
        assert c.post("/api/choice", json={"participant": "a", "pair": 1, "choice": "left"}).status_code == 403
        assert c.get("/", params={"token": "s3cre"}).status_code == 403
        assert c.get("/api/next", params={"participant": "a"}, headers={"X-Study-Token": "s3cret"}).is_success
        assert c.get("/api/next", params={"participant": "b"},
                     headers={"Authorization": "Bearer s3cret"}).is_success
        r = c.get("/", params={"token": "s3cret"})  # the link sent to participants sets the cookie
        assert r.status_code == 200 and "hwire_study_token" in r.cookies
        nxt = c.get("/api/next", params={"participant": "a"}).json()  # the cookie carries it now
        assert c.get(nxt["left"]).status_code == 200
        assert c.post("/api/choice", json={"participant": "a", "pair": nxt["pair"], "choice": "left"}).is_success
    assert [c for c in _db_choices(study) if c[0] == "a"] == [("a", nxt["pair"], "left")]


def _participant(url, pid, seed, results, errors, start):
    """Judge every pair (left or right at random), and repeat one choice (which must be refused)."""
    rng = np.random.default_rng(seed)
    sent, seen = [], []
    try:
        with httpx.Client(base_url=url, timeout=60, headers={"X-Study-Token": "s3cret"}) as c:
            start.wait()
            while True:
                nxt = c.get("/api/next", params={"participant": pid}).json()
                if nxt.get("finished"):
                    break
                assert nxt["done"] == len(sent)
                seen.append((nxt["pair"], nxt["left"], nxt["right"]))
                side = "left" if rng.random() < 0.5 else "right"
                r = c.post("/api/choice", json={"participant": pid, "pair": nxt["pair"], "choice": side})
                assert r.status_code == 200, r.text
                sent.append((pid, nxt["pair"], side))
                if len(sent) == 3:
                    again = c.post("/api/choice", json={"participant": pid, "pair": nxt["pair"], "choice": "left"})
                    assert again.status_code == 409
        results[pid] = (sent, seen)
    except (AssertionError, httpx.HTTPError, ValueError) as e:  # reported by the test thread
        errors.append(f"{pid}: {e!r}")


def test_20_participants_at_once_lose_and_duplicate_nothing(gated):
    study, s = gated  # 6 pairs: 120 choices
    results, errors = {}, []
    start = threading.Barrier(20)
    threads = [threading.Thread(target=_participant, args=(s.url, f"p{k:02d}", k, results, errors, start))
               for k in range(20)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=240)
    assert errors == [] and len(results) == 20
    stored = [c for c in _db_choices(study) if c[0] in results]
    assert len(stored) == 20 * 6 and len({(p, q) for p, q, _ in stored}) == 20 * 6
    assert sorted(stored) == sorted(c for sent, _ in results.values() for c in sent)
    with StudyDatabase(study) as db:
        pairs = sorted(db._pairs)
        for pid, (_, seen) in results.items():
            order, _ = participant_order(6, pid, db.seed)
            assert [p for p, _, _ in seen] == [pairs[k] for k in order]  # each in their own shuffled order
            for pair, left, right in seen:
                shown = db.shown(pid, pair)
                assert (left, right) == tuple(f"/houses/{db.stem(h)}.png" for h in shown)
    con = sqlite3.connect(study / "study.sqlite")
    assert con.execute("PRAGMA journal_mode").fetchone() == ("wal",)
    con.close()


def test_sigkill_mid_study_loses_nothing_and_a_restart_carries_on(tmp_path):
    study = make_study(tmp_path, groups=2)  # 6 pairs
    acked, stop = [], threading.Event()
    server = Server(study)
    try:
        def click_on(pid):
            with httpx.Client(base_url=server.url, timeout=10) as c:
                while not stop.is_set():
                    try:
                        nxt = c.get("/api/next", params={"participant": pid}).json()
                        if nxt.get("finished"):
                            return
                        r = c.post("/api/choice", json={"participant": pid, "pair": nxt["pair"], "choice": "left"})
                    except httpx.TransportError:
                        return  # the server is gone
                    if r.status_code == 200:
                        acked.append((pid, nxt["pair"], "left"))

        threads = [threading.Thread(target=click_on, args=(f"k{k}",)) for k in range(4)]
        for t in threads:
            t.start()
        deadline = time.monotonic() + 60
        while len(acked) < 10 and time.monotonic() < deadline and any(t.is_alive() for t in threads):
            time.sleep(0.01)
        assert len(acked) >= 10, acked
        server.kill()  # mid-study: choices are still coming in
        stop.set()
        for t in threads:
            t.join(timeout=30)
    finally:
        server.stop()
    recorded = _db_choices(study)
    assert set(acked) <= set(recorded) and len(recorded) - len(acked) <= 4  # at most one in flight each
    assert len(recorded) < 4 * 6  # it was killed mid-study
    con = sqlite3.connect(study / "study.sqlite")
    assert con.execute("PRAGMA integrity_check").fetchall() == [("ok",)]
    con.close()
    with serving(study) as s, httpx.Client(base_url=s.url, timeout=30) as c:
        for pid in ("k0", "k1", "k2", "k3"):
            mine = [q for p, q, _ in recorded if p == pid]
            nxt = c.get("/api/next", params={"participant": pid}).json()
            assert nxt["done"] == len(mine) and nxt["pair"] not in mine
            if mine:
                again = c.post("/api/choice", json={"participant": pid, "pair": mine[0], "choice": "right"})
                assert again.status_code == 409
            while not nxt.get("finished"):
                assert c.post("/api/choice", json={"participant": pid, "pair": nxt["pair"],
                                                   "choice": "right"}).status_code == 200
                nxt = c.get("/api/next", params={"participant": pid}).json()
    final = _db_choices(study)
    assert final[: len(recorded)] == recorded and len(final) == 4 * 6


@pytest.mark.parametrize("flag", ["--host", "--port", "--token"])
def test_serve_help_names_its_options(flag):
    from click.testing import CliRunner
    from hwire.main import main

    assert flag in CliRunner().invoke(main, ["study", "serve", "--help"]).output

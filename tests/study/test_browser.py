"""A participant clicks through a whole study in a real headless chromium
(Debian's, as the viewer's test uses it), and the database holds exactly
those choices."""

import re
import sqlite3

import numpy as np
import pytest

from tests.study.cdp import Browser, chromium_path
from tests.study.conftest import serving


@pytest.fixture
def browser(tmp_path):
    if chromium_path() is None:
        pytest.skip("Debian's chromium is not installed (apt-get install chromium)")
    b = Browser(str(tmp_path / "profile"))
    yield b
    b.close()


def test_a_participant_clicks_through_a_whole_study(study, browser):
    rng = np.random.default_rng(0)
    clicked = []
    with serving(study, token="tok") as s:
        browser.call("Page.navigate", url=f"{s.url}/?p=chrome-1&token=tok")
        state = browser.wait_for(
            "document.body && document.body.dataset.state === 'pair' && document.body.dataset.pair")
        assert browser.js("[document.getElementById('left-img').naturalWidth,"
                          " document.getElementById('right-img').naturalWidth]") == [200, 200]  # both pictures
        # a click on a picture opens its 3D view first, and records nothing
        browser.click("#left-img")
        drawn = browser.wait_for("(() => { const f = document.getElementById('view-frame');"
                                 " const c = f.contentDocument && f.contentDocument.querySelector('canvas');"
                                 " return !document.getElementById('viewer').hidden && c && Number(c.dataset.drawn); })()")
        assert drawn > 0
        browser.click("#close-view")
        assert browser.js("document.getElementById('viewer').hidden") is True
        assert sqlite3.connect(study / "study.sqlite").execute("SELECT count(*) FROM choices").fetchone() == (0,)
        for k in range(6):
            assert browser.js("document.getElementById('progress').textContent") == f"(pair {k + 1} of 6)"
            pair = int(state)
            side = "left" if rng.random() < 0.5 else "right"
            browser.click(f"#choose-{side}")
            clicked.append(("chrome-1", pair, side))
            state = browser.wait_for(
                "document.body.dataset.state === 'finished' ? 'finished' :"
                f" (document.body.dataset.state === 'pair' && document.body.dataset.pair !== '{pair}'"
                " && document.body.dataset.pair)")
        assert state == "finished"
        assert browser.js("document.getElementById('thanks').hidden") is False
        # back at / the cookie keeps the participant: finished
        browser.call("Page.navigate", url=f"{s.url}/")
        assert browser.wait_for("document.body && document.body.dataset.state") == "finished"
        # a fresh visitor without ?p= (no cookie) gets a random id, kept in a cookie across a reload
        browser.js("document.cookie = 'hwire_participant=; max-age=0; path=/'")
        browser.call("Page.reload")
        browser.wait_for("document.body && document.body.dataset.state === 'pair'")
        pid = browser.js("document.body.dataset.participant")
        assert re.fullmatch(r"[0-9a-f]{24}", pid)
        browser.call("Page.reload")
        browser.wait_for("document.body && document.body.dataset.state === 'pair'")
        assert browser.js("document.body.dataset.participant") == pid
    assert browser.errors() == []
    con = sqlite3.connect(study / "study.sqlite")
    assert con.execute("SELECT participant, pair, side FROM choices ORDER BY rowid").fetchall() == clicked
    assert sorted(p for (p,) in con.execute("SELECT id FROM participants")) == sorted(["chrome-1", pid])
    con.close()

"""Screenshots of the symbol pages for docs/ (skipped unless BUYOFU_DOCS_SCREENSHOTS is
set), made the way the issue's "done means" walks through them: the nine shared DFKI
takes uploaded with their marker map and segmented with speedvalley2026, suggestions on
the right arm with the number of symbols chosen by the method, the galleries, five
clusters confirmed, one renamed in Japanese, two merged, one split; the library playing
a symbol's members. Every page at 1440×900 and 1280×720, in English and Japanese."""

from __future__ import annotations

import os
import time

import pytest

from tests.web.conftest import SHARED_DFKI
from tests.web.test_e2e import sign_in
from tests.web.test_e2e_symbols import api, csrf, frames_move

pytestmark = pytest.mark.django_db(transaction=True)
SIZES = [(1440, 900), (1280, 720)]


def wait_newest_run(page, server: str, cid: str, method: str, timeout: float = 600) -> None:
    deadline = time.monotonic() + timeout
    while True:
        runs = page.request.get(f"{server}/api/captures/{cid}/runs/").json()["results"]
        done = [r for r in runs if r["method"] == method and r["status"] == "succeeded"]
        if done:
            return
        assert not [r for r in runs if r["status"] == "failed"], runs
        assert time.monotonic() < deadline, f"no {method} run of {cid}"
        time.sleep(1)


def all_sizes(page, ctx, shot, server: str, name: str, path: str, ready: str, after=None):
    for lang in ("en", "ja"):
        ctx.add_cookies([{"name": "django_language", "value": lang, "url": server}])
        for w, h in SIZES:
            page.set_viewport_size({"width": w, "height": h})
            page.goto(f"{server}{path}")
            page.wait_for_selector(f"html[lang={lang}]", state="attached")
            page.wait_for_selector(ready, state="attached", timeout=120_000)
            if after:
                after(page)
                page.evaluate("window.scrollTo(0, 0)")
            page.wait_for_timeout(1500)
            shot(page, f"ui_symbols_{name}_{w}_{lang}")
    ctx.add_cookies([{"name": "django_language", "value": "en", "url": server}])


@pytest.mark.skipif(
    not os.environ.get("BUYOFU_DOCS_SCREENSHOTS"), reason="set BUYOFU_DOCS_SCREENSHOTS=1"
)
def test_symbol_pages_screenshots_on_the_dfki_takes(browser, server, make_user, shot):
    takes = [SHARED_DFKI / f"subject1_run{i}.c3d" for i in range(1, 10)]
    markers = SHARED_DFKI / "markers.json"
    for p in [*takes, markers]:
        if not p.exists():
            pytest.skip(f"shared data not found at {p}")
    make_user("curator", "curator-pass-1")
    ctx = browser.new_context(viewport={"width": 1440, "height": 900})
    page = ctx.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    sign_in(page, server, "curator", "curator-pass-1", "/symbols/suggest/")
    headers = {"X-CSRFToken": csrf(ctx), "Referer": f"{server}/upload/"}
    ids = []
    for i, path in enumerate(takes, start=1):
        r = page.request.post(
            f"{server}/api/captures/",
            headers=headers,
            multipart={
                "file": {
                    "name": path.name,
                    "mimeType": "application/octet-stream",
                    "buffer": path.read_bytes(),
                },
                "markers": {
                    "name": "markers.json",
                    "mimeType": "application/json",
                    "buffer": markers.read_bytes(),
                },
                "title": f"DFKI subject 1 run {i}",
                "performer_romanized": "DFKI subject 1",
                "visibility": "internal",
            },
        )
        assert r.status == 201, r.text()
        ids.append(r.json()["capture"]["id"])
    for cid in ids:
        wait_newest_run(page, server, cid, "yukawa2004")
        r = page.request.post(
            f"{server}/api/captures/{cid}/runs/",
            headers=headers,
            data={"method": "speedvalley2026"},
        )
        assert r.status in (201, 202), r.text()
    for cid in ids:
        wait_newest_run(page, server, cid, "speedvalley2026")

    # suggestions on the right arm, the number of symbols chosen by the method
    page.reload()
    page.wait_for_selector("body[data-loaded=true]", state="attached")
    page.click("#s-all")
    page.select_option("#s-part", "RAM")
    page.click("#s-start")
    page.wait_for_selector("body[data-suggestion=succeeded]", state="attached", timeout=600_000)
    sid = page.url.split("suggestion=")[1]
    sug = api(page, server, f"/api/suggestions/{sid}/")[1]
    clusters = sorted(sug["result"]["clusters"], key=lambda c: -len(c["members"]))
    assert len(clusters) >= 2
    gallery = f"/symbols/suggest/?suggestion={sid}"
    all_sizes(page, ctx, shot, server, "gallery", gallery, "body[data-gallery]")

    # confirm five (or all there are), rename one in Japanese, merge two, split one
    page.goto(f"{server}{gallery}")
    page.wait_for_selector("body[data-gallery]", state="attached")
    chosen = clusters[:5]
    for c in chosen:
        page.click(f'.cluster[data-key="c{c["index"]}"] button[data-action=confirm]')
        page.wait_for_selector(f'.cluster[data-key="c{c["index"]}"].is-symbol', state="attached")
    sym = {
        c["index"]: page.get_attribute(f'.cluster[data-key="c{c["index"]}"]', "data-symbol")
        for c in chosen
    }
    keep = sym[chosen[0]["index"]]
    card = f'.cluster[data-symbol="{keep}"]'
    page.fill(f"{card} .rename-form input[lang=ja]", "手を伸ばす")
    page.fill(f"{card} .rename-form input[lang=en]", "Reach out")
    page.click(f"{card} button[data-action=rename]")
    page.wait_for_function(
        "(s) => document.querySelector(s + ' h3').textContent.includes('Reach out')", arg=card
    )
    if len(chosen) >= 3:
        a, b = sym[chosen[1]["index"]], sym[chosen[2]["index"]]
        page.select_option(f'.cluster[data-symbol="{a}"] select[id^=mg-]', f"c{chosen[2]['index']}")
        page.click(f'.cluster[data-symbol="{a}"] button[data-action=merge]')
        page.wait_for_selector(f'.cluster[data-symbol="{b}"]', state="detached")
    boxes = page.locator(f"{card} .member input[type=checkbox]")
    boxes.nth(0).check()
    page.click(f"{card} button[data-action=split]")
    page.wait_for_function(
        "(n) => document.querySelectorAll('.cluster.is-symbol').length === n",
        arg=len(chosen) - (1 if len(chosen) >= 3 else 0) + 1,
    )
    all_sizes(page, ctx, shot, server, "gallery_confirmed", gallery, "body[data-gallery]")
    all_sizes(page, ctx, shot, server, "symbol", f"/symbols/{keep}/", "#symbol[data-ready=true]")
    frames_move(page, "#y-player")

    def play_members(p) -> None:
        p.click(f'.symbol-card[data-symbol="{keep}"] button[data-action=play-members]')
        p.wait_for_selector("#l-clip[data-ready=true]", state="attached", timeout=60_000)
        first = p.locator("#l-rows tr button[data-action=similar]").first
        first.click()
        p.wait_for_selector("#l-similar[data-loaded]", state="attached", timeout=60_000)

    all_sizes(
        page,
        ctx,
        shot,
        server,
        "library",
        f"/primitives/?part=RAM&q={keep[:0]}",
        f'.symbol-card[data-symbol="{keep}"]',
        after=play_members,
    )
    assert not errors, errors

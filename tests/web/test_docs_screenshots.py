"""The documentation's screenshots, re-run on demand (not part of `make test`):

    BUYOFU_DOCS_SCREENSHOTS=1 .venv/bin/pytest tests/web/test_docs_screenshots.py

It starts the app as the other e2e tests do (a live server and a real worker on the test
database), signs in, uploads three takes through the upload form and waits for their
runs: (a) the shared CMU BVH 86_01, (b) a synthetic take written as a six-DOF sensor CSV
with two short gaps of missing right-hand samples planted on boundaries (bridged, so
the boundaries there are drawn hatched), (c) the shared DFKI C3D subject1_run1 with its
marker map. Then it saves, at 1440×900 and 1280×720, in English and Japanese, under
docs/img/ (var/test/artifacts/ without the variable at 1): the first screen of each
capture page (checked: the player and the five lanes in it), the lanes of (b), one full
page of (a), (a) zoomed in with a loop range and the right arm's trail, the upload,
library and sign-in pages and the
sign-in page once throttled (429). BVH cannot carry missing samples; the sensor CSV can
(an empty cell is a missing sample).
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest

from buyofu.readers.sensor_csv import read_sensor_csv
from buyofu.segment import segment
from buyofu.synthetic import generate, to_motion
from tests.web.conftest import REPO, SHARED_DFKI
from tests.web.test_e2e import assert_format_fields_laid_out, sign_in, wait_ready
from tests.web.test_e2e_layout import assert_first_screen

pytestmark = [
    pytest.mark.django_db(transaction=True),
    pytest.mark.skipif(
        not os.environ.get("BUYOFU_DOCS_SCREENSHOTS"),
        reason="the docs screenshots: set BUYOFU_DOCS_SCREENSHOTS=1 (0 keeps them in var/)",
    ),
]

SIZES = ((1440, 900), (1280, 720))
LANGS = ("en", "ja")
CMU = REPO.parent / "shared" / "data" / "cmu" / "86_01.bvh"

# The synthetic skeleton's joints as six-DOF sensor roles (positions only).
SENSORS = {
    "head": "head",
    "chest": "thorax",
    "root": "root",
    "right_shoulder": "rhumerus",
    "right_elbow": "rradius",
    "right_hand": "rhand",
    "left_shoulder": "lhumerus",
    "left_elbow": "lradius",
    "left_hand": "lhand",
    "right_hip": "rfemur",
    "right_knee": "rtibia",
    "right_foot": "rfoot",
    "left_hip": "lfemur",
    "left_knee": "ltibia",
    "left_foot": "lfoot",
}


def sensor_csv(motion, gaps: list[tuple[int, int]]) -> str:
    """``motion`` as a sensor CSV (cm, Y up); the right hand's cells empty in each gap."""
    table = np.hstack([motion.positions[:, motion.index(j)] * 100 for j in SENSORS.values()])
    header = ["frame"] + [f"{s}.{a}" for s in SENSORS for a in "xyz"]
    hand = list(SENSORS).index("right_hand")
    lines = [f"# fps: {motion.fps:g}", "# units: cm", "# up: Y", ",".join(header)]
    for f, row in enumerate(table):
        cells = [f"{v:.2f}" for v in row]
        if any(a <= f < b for a, b in gaps):
            cells[3 * hand : 3 * hand + 3] = ["", "", ""]
        lines.append(f"{f}," + ",".join(cells))
    return "\n".join(lines) + "\n"


def gappy_take(tmp_path: Path) -> tuple[Path, list[int]]:
    """A 20 s synthetic take as a sensor CSV with two 0.1 s gaps in the right hand, each
    centred on a RAM boundary of the take without gaps; and the RAM boundaries that the
    core flags as filled (checked here, before the upload)."""
    motion = to_motion(generate(seconds=20, fps=60, seed=1))
    full = tmp_path / "full.csv"
    full.write_text(sensor_csv(motion, []))
    bounds = segment(read_sensor_csv(full), parts=["RAM"]).parts["RAM"].boundaries
    half = 3  # 6 frames at 60 fps: 0.1 s, under the default max_gap_s of 0.2 s
    gaps = [(b - half, b + half) for b in (bounds[4], bounds[len(bounds) // 2])]
    path = tmp_path / "synthetic_gaps.csv"
    path.write_text(sensor_csv(motion, gaps))
    ram = segment(read_sensor_csv(path), parts=["RAM"]).parts["RAM"]
    assert len(ram.pieces) == 1 and ram.filled_boundaries, "the gaps are bridged and flagged"
    return path, ram.filled_boundaries


def upload(page, server: str, path: Path, title: str, markers: Path | None = None) -> str:
    page.goto(f"{server}/upload/")
    page.set_input_files("#file", str(path))
    if markers is not None:
        page.set_input_files("#markers", str(markers))
    page.fill("#m-title", title)
    page.select_option("#m-visibility", "public")
    page.click("#send")
    page.wait_for_selector("#upload-form[data-done]", state="attached", timeout=600_000)
    assert page.get_attribute("#upload-form", "data-done") == "succeeded"
    return page.get_attribute("#capture-link", "href")


def set_lang(ctx, server: str, lang: str) -> None:
    ctx.add_cookies([{"name": "django_language", "value": lang, "url": server}])


def shots(page, shot, name: str, lang: str, ready=None, full_page: bool = False) -> None:
    """``name`` at both sizes: reloaded at each size (the lanes lay out on load)."""
    for w, h in SIZES:
        page.set_viewport_size({"width": w, "height": h})
        page.evaluate("window.scrollTo(0, 0)")  # a reload would restore the scroll
        page.reload()
        page.wait_for_selector(f"html[lang={lang}]", state="attached")
        if ready:
            ready(page)
        page.wait_for_timeout(600)
        suffix = "_full" if full_page else ""
        shot(page, f"{name}{suffix}_{w}_{lang}", full_page=full_page)


def capture_ready(page) -> None:
    wait_ready(page, timeout=60_000)
    page.wait_for_selector(".lane .block", state="attached")
    # the player and the five lanes with their cursor in the first screen, at each size
    size = page.viewport_size
    assert_first_screen(page, f"{page.url} {size['width']}x{size['height']}")


def zoomed_shots(page, shot, lang: str) -> None:
    """The BVH take zoomed in on the time axis (+ three times about the cursor), a loop
    range dragged on the ruler, the right arm selected with its trail, mid-primitive."""
    for w, h in SIZES:
        page.set_viewport_size({"width": w, "height": h})
        page.evaluate("window.scrollTo(0, 0)")
        page.reload()
        capture_ready(page)
        page.click("#lane-label-RAM")
        page.click("#cam-trail")
        page.evaluate(
            "() => { const h = window.buyofu.hub, c = h.state.capture;"
            " h.set('frame', Math.round(c.n_frames * 0.42)); document.activeElement.blur(); }"
        )
        for _ in range(3):
            page.keyboard.press("+")
        page.keyboard.press("]")  # the next RAM boundary
        page.evaluate(
            "() => { const h = window.buyofu.hub; h.set('frame', h.state.frame + Math.round(h.state.capture.fps * 0.6)); }"
        )
        box = page.locator("#ruler-track").bounding_box()
        page.mouse.move(box["x"] + box["width"] * 0.35, box["y"] + 4)
        page.mouse.down()
        page.mouse.move(box["x"] + box["width"] * 0.62, box["y"] + 4, steps=4)
        page.mouse.up()
        page.mouse.move(box["x"] + box["width"] * 0.5, box["y"] - 300)
        page.wait_for_timeout(600)
        shot(page, f"ui_capture_bvh_zoom_{w}_{lang}", full_page=False)


def test_docs_screenshots(browser, server, make_user, shot, tmp_path):
    for p in (CMU, SHARED_DFKI / "subject1_run1.c3d", SHARED_DFKI / "markers.json"):
        if not p.exists():
            pytest.skip(f"shared data not found at {p}")
    markers = SHARED_DFKI / "markers.json"
    csv, filled = gappy_take(tmp_path)
    make_user("curator", "curator-pass-1")
    ctx = browser.new_context(viewport={"width": 1440, "height": 900})
    page = ctx.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    sign_in(page, server, "curator", "curator-pass-1", "/upload/")

    # a named marker map, so the upload page's select offers one
    token = next(c["value"] for c in ctx.cookies() if c["name"] == "csrftoken")
    r = page.request.post(
        f"{server}/api/marker-maps/",
        headers={"X-CSRFToken": token, "Referer": f"{server}/upload/"},
        data={"name": "DFKI lab map", "points": json.loads(markers.read_text())["points"]},
    )
    assert r.status == 201, r.text()

    takes = {
        "bvh": upload(page, server, CMU, "CMU 86_01"),
        "gaps": upload(page, server, csv, "Synthetic take with two short gaps"),
        "c3d": upload(
            page,
            server,
            SHARED_DFKI / "subject1_run1.c3d",
            "DFKI subject 1 run 1",
            markers=markers,
        ),
    }

    for lang in LANGS:
        set_lang(ctx, server, lang)
        for name, href in takes.items():
            page.goto(f"{server}{href}")
            shots(page, shot, f"ui_capture_{name}", lang, capture_ready)
            if name == "gaps":
                # the lanes at the top of the screen: the hatched ticks and their legend
                for w, h in SIZES:
                    page.set_viewport_size({"width": w, "height": h})
                    page.evaluate("window.scrollTo(0, 0)")
                    page.reload()
                    capture_ready(page)
                    page.eval_on_selector("#lanes-h", "e => e.scrollIntoView({block: 'start'})")
                    page.wait_for_timeout(600)
                    shot(page, f"ui_capture_gaps_lanes_{w}_{lang}", full_page=False)
                # the run's notes, opened: the bridged gaps named with their point
                page.click("#run-notes-summary")
                notes = page.locator("#run-notes li").all_inner_texts()
                bridged = (
                    "gap(s) in its position" if lang == "en" else "の欠測 2 か所を補間しました"
                )
                assert any(n.startswith("RAM") and bridged in n for n in notes), notes
                for w, h in SIZES:
                    page.set_viewport_size({"width": w, "height": h})
                    page.eval_on_selector("#lanes-h", "e => e.scrollIntoView({block: 'start'})")
                    page.wait_for_timeout(300)
                    shot(page, f"ui_capture_gaps_notes_{w}_{lang}", full_page=False)
                ticks = page.locator('.lane[data-part="RAM"] .tick.filled')
                frames = ticks.evaluate_all("els => els.map(e => Number(e.dataset.frame))")
                assert sorted(frames) == sorted(filled)
                assert page.locator("#legend .swatch.filled").count() == 1
            if name == "bvh":
                shots(page, shot, "ui_capture_bvh", lang, capture_ready, full_page=True)
                zoomed_shots(page, shot, lang)
        page.goto(f"{server}/upload/")
        page.wait_for_selector('#marker-map option:has-text("DFKI lab map")', state="attached")
        shots(page, shot, "ui_upload", lang, assert_format_fields_laid_out)
        page.goto(f"{server}/")
        shots(page, shot, "ui_library", lang, lambda p: p.wait_for_selector("#cards .card"))

    # signed out: the sign-in page, then throttled (failed attempts per username)
    anon = browser.new_context(viewport={"width": 1440, "height": 900})
    out = anon.new_page()
    out.on("pageerror", lambda e: errors.append(str(e)))
    for lang in LANGS:
        set_lang(anon, server, lang)
        out.goto(f"{server}/accounts/login/")
        shots(out, shot, "ui_login", lang)
    status = 200
    for _ in range(30):
        out.fill("#id_username", "someone")
        out.fill("#id_password", "wrong")
        with out.expect_navigation():
            out.click("form.stack button[type=submit]")
        status = out.evaluate("() => performance.getEntriesByType('navigation')[0].responseStatus")
        if status == 429:
            break
    assert status == 429
    for lang in LANGS:
        set_lang(anon, server, lang)
        out.fill("#id_username", "someone")
        out.fill("#id_password", "wrong")
        with out.expect_navigation():
            out.click("form.stack button[type=submit]")
        out.wait_for_selector(f"html[lang={lang}]", state="attached")
        for w, h in SIZES:
            out.set_viewport_size({"width": w, "height": h})
            out.wait_for_timeout(300)
            shot(out, f"ui_login_throttled_{w}_{lang}", full_page=False)
    anon.close()
    assert errors == []
    ctx.close()

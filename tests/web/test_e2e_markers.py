"""End to end in headless Chromium: a marker take whose arm markers carry no side is
uploaded without a map, mapped in the browser (clicks in the marker cloud and the role
lists), saved for the capture and as a named map, re-run; a later upload chooses the
saved map. Screenshots of the mapping panel at 1440×900 and 1280×720, English and
Japanese."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.web.conftest import SHARED_DFKI
from tests.web.test_e2e import sign_in, wait_ready

pytestmark = pytest.mark.django_db(transaction=True)

# The DFKI take's own map (../shared/data/dfki/markers.json), entered by hand.
WANTED = {
    "root": ["Back top", "Back right", "Back left"],
    "right_hand": ["Hand top", "Hand right", "Hand left"],
    "right_elbow": ["Elbow"],
    "right_shoulder": ["Shoulder"],
}


def dfki(name: str) -> Path:
    path = SHARED_DFKI / name
    if not path.exists():
        pytest.skip(f"shared DFKI data not found at {path}")
    return path


def upload(page, server: str, path: Path, named_map: str | None = None) -> str:
    page.goto(f"{server}/upload/")
    page.set_input_files("#file", str(path))
    page.fill("#m-title", f"E2E markers {path.stem}")
    if named_map:
        page.wait_for_selector(f'#marker-map option:has-text("{named_map}")', state="attached")
        page.select_option(
            "#marker-map", label=page.inner_text(f'#marker-map option:has-text("{named_map}")')
        )
    page.click("#send")
    page.wait_for_selector("#upload-form[data-done]", state="attached", timeout=90_000)
    assert page.get_attribute("#upload-form", "data-done") == "succeeded"
    return page.get_attribute("#capture-link", "href")


def click_marker(page, label: str) -> None:
    """Click a marker in the cloud where the viewer draws it."""
    canvas = page.locator("#marker-viewport canvas")
    canvas.scroll_into_view_if_needed()
    box = canvas.bounding_box()
    at = page.evaluate("(l) => window.buyofu.markerPanel.screenOf(l)", label)
    assert at is not None, label
    page.mouse.move(box["x"] + at["x"], box["y"] + at["y"])
    assert page.inner_text("#marker-tip").startswith(label)  # the name on hover
    page.mouse.down()
    page.mouse.up()


def panel_shots(page, shot, suffix: str) -> None:
    """The mapping panel at 1440×900 and 1280×720, scrolled to its top."""
    for w, h in ((1440, 900), (1280, 720)):
        page.set_viewport_size({"width": w, "height": h})
        page.eval_on_selector("#markers-panel", "e => e.scrollIntoView({block: 'start'})")
        page.wait_for_timeout(300)
        shot(page, f"ui_markers_{w}{suffix}", full_page=False)


def test_map_a_marker_take_in_the_browser_rerun_and_reuse_the_map(browser, server, make_user, shot):
    take1 = dfki("subject1_run1.c3d")
    take2 = dfki("subject1_run2.c3d")
    make_user("curator", "curator-pass-1")
    ctx = browser.new_context(viewport={"width": 1440, "height": 900})
    page = ctx.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    sign_in(page, server, "curator", "curator-pass-1", "/upload/")

    # Without a map the arm markers carry no side: the right arm is unavailable, and why
    href = upload(page, server, take1)
    page.goto(f"{server}{href}")
    wait_ready(page)
    page.wait_for_selector("#markers-panel:not([hidden])")
    page.wait_for_function("window.buyofu.hub.state.markers !== null")
    assert page.locator('.lane[data-part="RAM"].unavailable').count() == 1
    assert "--markers" in page.inner_text('.lane[data-part="RAM"]')
    assert page.evaluate("window.buyofu.hub.state.markers.nMarkers") == 13
    # the inferred assignment is shown (open), with the markers left unused and why
    assert page.get_attribute("#marker-read", "open") is not None
    assert "Back top → " in page.inner_text("#marker-inferred")
    assert "Hand top" in page.inner_text("#marker-inferred")
    # five parts not available: the run's notes, opened at 1280×720, make the first
    # screen taller; the player's controls stay above the lanes' heading (they spilled
    # over it), the 3-D view keeps its least height
    page.set_viewport_size({"width": 1280, "height": 720})
    page.click("#run-notes-summary")
    page.wait_for_timeout(200)
    at = page.evaluate(
        """() => {
      const box = (s) => document.querySelector(s).getBoundingClientRect();
      const rows = [...document.querySelectorAll('.player .controls')].map((c) => c.getBoundingClientRect().bottom);
      return {controls: Math.max(...rows), heading: box('#lanes-h').top, view: box('.player-view').height};
    }"""
    )
    assert at["controls"] <= at["heading"] and at["view"] >= 150, at
    page.click("#run-notes-summary")
    page.set_viewport_size({"width": 1440, "height": 900})

    # Map: the hand by clicks in the cloud, the rest from the role lists
    page.check("#mr-right_hand")
    for label in WANTED["right_hand"]:
        click_marker(page, label)
    for role in ("root", "right_elbow", "right_shoulder"):
        for label in WANTED[role]:
            page.select_option(f'.marker-role[data-role="{role}"] select.add-marker', label)
    assignment = page.evaluate("window.buyofu.hub.state.markerMap")
    for role, labels in WANTED.items():
        assert sorted(assignment[role]) == sorted(labels), role
    assert assignment["chest"] == []  # the back markers moved from the chest to the root
    assert "RAM" in page.inner_text("#marker-coverage")
    panel_shots(page, shot, "")

    # Save for this capture (and as a named map): a run starts; the page reloads with it
    page.set_viewport_size({"width": 1440, "height": 900})
    page.fill("#marker-name", "DFKI lab map")
    page.check("#marker-also-named")
    with page.expect_navigation(timeout=120_000):
        page.click("#marker-apply")
    wait_ready(page, timeout=60_000)
    assert page.locator('.lane[data-part="RAM"].unavailable').count() == 0
    assert page.locator('.lane[data-part="RAM"] .block').count() > 3
    capture_id = page.get_attribute("#capture", "data-capture-id")
    cap = page.request.get(f"{server}/api/captures/{capture_id}/").json()
    assert cap["ingest"]["extra"]["marker_map"]["name"] == "DFKI lab map"
    assert len(page.request.get(f"{server}/api/captures/{capture_id}/runs/").json()["results"]) == 2
    maps = page.request.get(f"{server}/api/marker-maps/").json()["results"]
    assert [m["name"] for m in maps] == ["DFKI lab map"]
    assert maps[0]["points"] == WANTED

    # A later upload chooses the saved map: the right arm is there at once
    href2 = upload(page, server, take2, named_map="DFKI lab map")
    cid2 = href2.strip("/").split("/")[-1]
    cap2 = page.request.get(f"{server}/api/captures/{cid2}/").json()
    assert cap2["ingest"]["extra"]["marker_map"]["name"] == "DFKI lab map"
    run2 = cap2["latest_run"]["id"]
    assert page.request.get(f"{server}/api/runs/{run2}/").json()["result"]["parts"]["RAM"][
        "available"
    ]

    # Japanese: the panel in both sizes
    page.select_option("#lang-select", "ja")
    page.click("form.lang button[type=submit]")
    page.wait_for_selector("html[lang=ja]")
    page.goto(f"{server}/captures/{cid2}/")
    wait_ready(page)
    page.wait_for_function("window.buyofu.hub.state.markers !== null")
    assert page.inner_text("#markers-h") == "マーカーマップ"
    assert "右手" in page.inner_text("#marker-roles")
    panel_shots(page, shot, "_ja")
    assert errors == []
    ctx.close()


def test_a_well_named_marker_set_is_segmented_on_all_parts_with_its_assignment_shown(
    browser, server, make_user, shot, tmp_path
):
    from tests.core.test_marker_inference import DANCE_27, marker_take

    path, _ = marker_take(tmp_path, DANCE_27)
    take = path.rename(tmp_path / "dance_27_markers.c3d")
    make_user("dancer27", "dancer27-pass-1")
    ctx = browser.new_context(viewport={"width": 1440, "height": 900})
    page = ctx.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    sign_in(page, server, "dancer27", "dancer27-pass-1", "/upload/")
    href = upload(page, server, take)
    page.goto(f"{server}{href}")
    wait_ready(page)
    page.wait_for_function("window.buyofu.hub.state.markers !== null")
    for part in ("HD", "BD", "RAM", "LAM", "LG"):
        assert page.locator(f'.lane[data-part="{part}"].unavailable').count() == 0, part
        assert page.locator(f'.lane[data-part="{part}"] .block').count() > 1, part
    text = page.inner_text("#marker-inferred")
    assert "Head-B → head" in text and "Ulna-R → right hand" in text
    assert "Fan-Tip: unused" in text
    assert page.inner_text("#marker-coverage") == "All five parts have markers."
    page.eval_on_selector("#markers-panel", "e => e.scrollIntoView({block: 'start'})")
    page.wait_for_timeout(300)
    shot(page, "ui_markers_inferred", full_page=False)
    # in Japanese the rules and the reasons too (they stayed in English)
    page.goto(server + "/")
    page.select_option("#lang-select", "ja")
    page.click("form.lang button[type=submit]")
    page.wait_for_selector("html[lang=ja]")
    page.goto(f"{server}{href}")
    wait_ready(page)
    page.wait_for_function("window.buyofu.hub.state.markers !== null")
    lines = page.locator("#marker-inferred li").all_text_contents()
    fan = next(x for x in lines if x.startswith("Fan-Tip"))
    assert "どの身体部位の名前でもありません" in fan, fan
    ulna = next(x for x in lines if x.startswith("Ulna-R"))
    assert "身体の語 'ulna'" in ulna and "手首を手とします" in ulna, ulna
    assert errors == []
    ctx.close()

"""In Chromium: several files in one upload, the library's sort order, pose strips and
current-run counts; the capture page's metadata panel (shown, edited, the capture
deleted) and the shown run's downloads."""

from __future__ import annotations

import csv
import io

import pytest

from buyofu.synthetic import bvh_text, generate
from tests.web.test_e2e import sign_in, wait_ready

pytestmark = pytest.mark.django_db(transaction=True)


def titles(page) -> list[str]:
    return page.locator("#cards .card h2 a").all_inner_texts()


def test_several_files_one_upload_then_sort_the_library_and_edit_and_delete_a_capture(
    browser, server, make_user, tmp_path
):
    make_user("curator2", "curator2-pass-1")
    files = []
    for seed, seconds in ((4, 6), (5, 9)):
        p = tmp_path / f"take_{seed}.bvh"
        p.write_bytes(bvh_text(generate(seconds=seconds, fps=30, seed=seed)))
        files.append(p)
    ctx = browser.new_context(viewport={"width": 1440, "height": 900})
    page = ctx.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    sign_in(page, server, "curator2", "curator2-pass-1", "/upload/")

    # two takes in one go, with the same metadata
    page.set_input_files("#file", [str(p) for p in files])
    assert "2" in page.inner_text("#chosen")
    page.fill("#m-title", "Alpha")  # given to the first file; the second keeps its name
    page.fill("#m-performer", "Performer One")
    page.fill("#m-licence", "CC BY-SA 4.0")
    page.fill("#m-citation", "Test archive, take series A")
    page.select_option("#m-visibility", "public")
    page.select_option("#units", "cm")  # the upload's overrides reach the reader
    page.click("#send")
    page.wait_for_selector("#upload-form[data-done]", state="attached", timeout=180_000)
    assert page.get_attribute("#upload-form", "data-done") == "succeeded"
    assert page.locator("#batch li[data-status=succeeded]").count() == 2
    # the answer's summary: what was read, then each assumption the reader made
    summary = page.inner_text("#upload-summary")
    assert "frames at 30 fps" in summary and "numbers in" in summary and "Y up" in summary
    notes = page.locator("#upload-notes li.assumption").all_inner_texts()
    assert any("which axis is up" in n for n in notes), notes
    assert not any("BVH has no unit" in n for n in notes), notes  # the unit was given
    assert "numbers in cm" in summary

    # the library: each card with a pose strip and its current run's primitive count
    page.goto(f"{server}/")
    page.wait_for_selector("#cards .card dd.primitives[data-count]", state="attached")
    page.wait_for_function(
        "document.querySelectorAll('#cards .pose-strip[data-poses=\"5\"] line').length > 10"
    )
    counts = page.locator("#cards dd.primitives").evaluate_all(
        "els => els.map(e => Number(e.dataset.count))"
    )
    api_counts = []
    for cid in page.locator("#cards .card").evaluate_all("els => els.map(e => e.dataset.capture)"):
        body = page.request.get(f"{server}/api/primitives/?current=true&capture={cid}&page_size=1")
        api_counts.append(body.json()["count"])
    assert counts == api_counts and all(n > 0 for n in counts)

    # sorted by length both ways (6 s and 9 s), and by title (the first file's only)
    page.select_option("#f-ordering", "duration_s")
    page.wait_for_url("**/?ordering=duration_s")
    page.wait_for_function("document.querySelector('#cards .card h2 a').textContent === 'Alpha'")
    assert titles(page) == ["Alpha", "take_5.bvh"]
    page.select_option("#f-ordering", "-duration_s")
    page.wait_for_url("**/?ordering=-duration_s")
    page.wait_for_function(
        "document.querySelector('#cards .card h2 a').textContent === 'take_5.bvh'"
    )
    assert titles(page) == ["take_5.bvh", "Alpha"]
    page.select_option("#f-ordering", "-title")
    page.wait_for_url("**/?ordering=-title")
    page.reload()  # the order is in the URL
    page.wait_for_selector("#cards .card")
    assert page.input_value("#f-ordering") == "-title" and titles(page) == ["Alpha", "take_5.bvh"]
    # a shortest duration over the longest is said, not sent; nothing matching: no pager
    page.fill("#f-min", "50")
    page.fill("#f-max", "10")
    page.click("#filters button[type=submit]")
    assert page.inner_text("#library-status").startswith("The shortest duration is longer")
    assert titles(page) == ["Alpha", "take_5.bvh"]  # the list as it was
    page.fill("#f-min", "50")
    page.fill("#f-max", "")
    page.click("#filters button[type=submit]")
    page.wait_for_function(
        "document.getElementById('library-status').textContent.startsWith('No captures')"
    )
    assert page.locator("#pager").is_hidden()
    page.fill("#f-min", "")
    page.click("#filters button[type=submit]")
    page.wait_for_selector("#cards .card")
    assert page.locator("#pager").is_visible()

    # the capture page: its metadata, shown and edited by its owner
    page.click("#cards .card h2 a >> text=take_5.bvh")
    wait_ready(page)
    page.click("#meta-panel > summary")
    listing = page.inner_text("#meta-list")
    assert "Performer One" in listing and "CC BY-SA 4.0" in listing
    assert "Test archive, take series A" in listing
    page.click("#meta-edit-start")
    page.fill("#meta-title", "Renamed take")
    page.fill("#meta-licence", "CC0 1.0")
    page.click("#meta-save")
    page.wait_for_function("document.getElementById('meta-status').textContent.length > 0")
    assert page.inner_text("#c-title") == "Renamed take"
    assert "CC0 1.0" in page.inner_text("#meta-list")
    cid = page.get_attribute("#capture", "data-capture-id")
    cap = page.request.get(f"{server}/api/captures/{cid}/").json()
    assert cap["title"] == "Renamed take" and cap["licence"] == "CC0 1.0"

    # the shown run's downloads
    page.click("#downloads-panel > summary")
    href = page.get_attribute('#downloads a[data-download="boundaries.csv"]', "href")
    rows = list(csv.DictReader(io.StringIO(page.request.get(f"{server}{href}").text())))
    run = page.evaluate("() => window.buyofu.hub.state.run")
    ram = run["result"]["parts"]["RAM"]["boundaries"]
    assert [int(r["frame"]) for r in rows if r["part"] == "RAM"] == ram
    href = page.get_attribute('#downloads a[data-download="primitives.json"]', "href")
    doc = page.request.get(f"{server}{href}").json()
    assert doc["run"] == run["id"] and doc["primitives"]

    # deleting asks first, then goes back to the library
    page.once("dialog", lambda d: d.dismiss())
    page.click("#meta-edit-start")
    page.click("#meta-delete")
    assert page.request.get(f"{server}/api/captures/{cid}/").status == 200
    page.once("dialog", lambda d: d.accept())
    page.click("#meta-delete")
    page.wait_for_url(f"{server}/")
    assert page.request.get(f"{server}/api/captures/{cid}/").status == 404
    page.wait_for_selector("#cards .card")
    assert titles(page) == ["Alpha"]
    assert errors == []
    ctx.close()


def test_someone_elses_capture_shows_its_metadata_without_the_edit_button(
    browser, server, make_user, tmp_path
):
    make_user("owner3", "owner3-pass-1")
    take = tmp_path / "public.bvh"
    take.write_bytes(bvh_text(generate(seconds=5, fps=30, seed=6)))
    ctx = browser.new_context(viewport={"width": 1280, "height": 720})
    page = ctx.new_page()
    sign_in(page, server, "owner3", "owner3-pass-1", "/upload/")
    page.set_input_files("#file", str(take))
    page.fill("#m-licence", "CC BY 4.0")
    page.select_option("#m-visibility", "public")
    page.click("#send")
    page.wait_for_selector("#upload-form[data-done]", state="attached", timeout=120_000)
    href = page.get_attribute("#capture-link", "href")
    ctx.close()
    anon = browser.new_context(viewport={"width": 1280, "height": 720})
    page = anon.new_page()
    page.goto(f"{server}{href}")
    wait_ready(page)
    page.click("#meta-panel > summary")
    assert "CC BY 4.0" in page.inner_text("#meta-list")
    assert page.locator("#meta-edit-start").is_hidden()
    assert page.locator("#meta-edit").is_hidden()
    anon.close()

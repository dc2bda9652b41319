"""End to end in headless Chromium: corrections are never lost (←/→ a frame a press with
the focus kept, too-short primitives refused, leaving asks, an unsaved correction kept in
the browser's storage and restored with a notice) and runs can be told apart (named by
their owner, their changed parameters shown, compared side by side and in seconds).
Screenshots of the runs panel, the comparison and the restore notice at 1440×900 and
1280×720 in English and Japanese (docs/img/ui_capture_runs_*)."""

from __future__ import annotations

import math

import pytest

from buyofu.synthetic import bvh_text, generate
from tests.web.test_e2e import sign_in, wait_ready

pytestmark = pytest.mark.django_db(transaction=True)

SIZES = ((1440, 900), (1280, 720))
EDIT = "() => window.buyofu.hub.state.edit && window.buyofu.hub.state.edit.boundaries.RAM"


def upload_take(page, server: str, tmp_path, title: str) -> str:
    take = tmp_path / "edit_take.bvh"
    take.write_bytes(bvh_text(generate(seconds=20, fps=60, seed=1)))
    page.goto(f"{server}/upload/")
    page.set_input_files("#file", str(take))
    page.fill("#m-title", title)
    page.select_option("#m-visibility", "internal")
    page.click("#send")
    page.wait_for_selector("#upload-form[data-done]", state="attached", timeout=90_000)
    assert page.get_attribute("#upload-form", "data-done") == "succeeded"
    return page.get_attribute("#capture-link", "href")


def reopen_in_japanese(page, server: str, href: str) -> None:
    """Choose Japanese in the language menu (as a visitor does), then open ``href`` again."""
    page.goto(server + "/")
    page.select_option("#lang-select", "ja")
    page.click("form.lang button[type=submit]")
    page.wait_for_selector("html[lang=ja]")
    page.goto(server + href)
    wait_ready(page)


def set_frame(page, frame: int) -> None:
    page.evaluate(
        "(f) => { const s = document.getElementById('scrub'); s.value = String(f);"
        " s.dispatchEvent(new Event('input')); }",
        frame,
    )


def test_corrections_move_by_keys_refuse_short_primitives_ask_and_survive(
    browser, server, make_user, tmp_path
):
    make_user("editor", "editor-pass-1")
    ctx = browser.new_context(viewport={"width": 1440, "height": 900})
    page = ctx.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    sign_in(page, server, "editor", "editor-pass-1", "/upload/")
    href = upload_take(page, server, tmp_path, "E2E corrections")
    page.goto(server + href)
    wait_ready(page)
    run = page.evaluate("window.buyofu.hub.state.run")
    fps = page.evaluate("window.buyofu.hub.state.capture.fps")
    least = math.ceil(run["min_primitive_s"] * fps - 1e-6)
    assert least == 20  # yukawa2004's default thr_d_s, 1/3 s, at 60 fps
    original = run["result"]["parts"]["RAM"]["boundaries"]
    page.check("#edit-mode")

    # ←/→ on a focused tick: n presses move it n frames, and the focus stays on it
    k = max(range(1, len(original) - 1), key=lambda k: original[k + 1] - original[k])
    f = original[k]
    assert original[k + 1] - f >= least + 8 and f - original[k - 1] >= least
    page.focus(f'.lane[data-part="RAM"] button.tick[data-frame="{f}"]')
    for _ in range(7):
        page.keyboard.press("ArrowRight")
    for _ in range(2):
        page.keyboard.press("ArrowLeft")
    moved = page.evaluate(EDIT)
    assert f + 5 in moved and f not in moved and len(moved) == len(original)
    focused = page.evaluate("document.activeElement.dataset.frame || null")
    assert focused == str(f + 5)
    assert page.evaluate("window.buyofu.hub.state.frame") == 0  # the player did not step

    # a drag that would leave a primitive shorter than the minimum is refused, and the
    # tick is drawn back where it was
    g = moved[k + 1]
    tick = page.locator(f'.lane[data-part="RAM"] button.tick[data-frame="{g}"]')
    box = tick.bounding_box()
    track = page.locator('.lane[data-part="RAM"] .lane-track').bounding_box()
    px = track["width"] / page.evaluate("window.buyofu.hub.state.capture.n_frames")
    target = moved[k + 2] - least // 2  # half the minimum before the next boundary
    page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    page.mouse.down()
    page.mouse.move(track["x"] + target * px, box["y"] + 5, steps=4)
    during = page.locator(f'.lane[data-part="RAM"] button.tick[data-frame="{g}"]').bounding_box()
    assert during["x"] > box["x"] + 5 * px  # the tick follows the pointer while dragged
    page.mouse.up()
    assert page.evaluate(EDIT) == moved
    assert "Refused" in page.inner_text("#edit-status")
    back = page.locator(f'.lane[data-part="RAM"] button.tick[data-frame="{g}"]').bounding_box()
    assert abs(back["x"] - box["x"]) <= 1

    # "Add at cursor" at frame 0 (clamped to 1) would make a one-frame primitive: refused
    page.select_option("#edit-part", "RAM")
    set_frame(page, 0)
    page.click("#edit-add")
    assert page.evaluate(EDIT) == moved
    status = page.inner_text("#edit-status")
    assert "Refused" in status and f"{least / fps:.2f} s" in status, status
    # so is one 5 frames after a boundary; one in the middle of a long primitive is not
    set_frame(page, original[0] + 5)
    page.click("#edit-add")
    assert page.evaluate(EDIT) == moved
    i = next(i for i in range(len(moved) - 1) if moved[i + 1] - moved[i] >= 2 * least + 2)
    mid = (moved[i] + moved[i + 1]) // 2
    set_frame(page, mid)
    page.click("#edit-add")
    edited = page.evaluate(EDIT)
    assert mid in edited and len(edited) == len(original) + 1
    assert "Refused" not in page.inner_text("#edit-status")

    # Leaving by one of the page's links asks; "stay" keeps the page and the edits
    dialogs: list[tuple[str, str]] = []
    answer = {"accept": False}

    def on_dialog(d):
        dialogs.append((d.type, d.message))
        if answer["accept"]:
            d.accept()
        else:
            d.dismiss()

    page.on("dialog", on_dialog)
    page.click("header nav a[href='/']")
    assert dialogs and dialogs[-1][0] == "confirm" and "unsaved" in dialogs[-1][1]
    assert page.url == server + href and page.evaluate(EDIT) == edited
    # the correction is in the browser's storage already; leaving for real keeps it there
    answer["accept"] = True
    page.click("header nav a[href='/']")
    page.wait_for_url(f"{server}/")
    kept = page.evaluate(
        "(k) => localStorage.getItem(k)", f"buyofu.draft.editor.{href.split('/')[2]}"
    )
    assert kept and str(mid) in kept

    # On return it is restored, with a notice, in correction mode
    page.goto(server + href)
    wait_ready(page)
    page.wait_for_selector("#edit-draft:not([hidden])")
    assert "Restored your unsaved correction" in page.inner_text("#edit-draft")
    assert page.is_checked("#edit-mode")
    assert page.evaluate(EDIT) == edited
    # one undo goes back to the run's own boundaries
    page.click("#edit-undo")
    assert page.evaluate(EDIT) == original
    page.click("#edit-redo")
    assert page.evaluate(EDIT) == edited

    # Closing the tab with unsaved edits asks too (the browser's beforeunload dialog)
    before = len(dialogs)
    answer["accept"] = False
    page.close(run_before_unload=True)
    page.wait_for_timeout(500)
    assert any(t == "beforeunload" for t, _ in dialogs[before:]), dialogs
    assert not page.is_closed()  # dismissed: the page stays
    answer["accept"] = True
    page.close(run_before_unload=True)

    # Discarding the kept correction removes it for good
    page = ctx.new_page()
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(server + href)
    wait_ready(page)
    page.wait_for_selector("#edit-draft-discard")
    page.click("#edit-draft-discard")
    assert not page.is_checked("#edit-mode")
    assert "discarded" in page.inner_text("#edit-draft")
    page.reload()
    wait_ready(page)
    page.wait_for_timeout(300)
    assert page.is_hidden("#edit-draft") and not page.is_checked("#edit-mode")
    # and with nothing unsaved, the links leave without asking
    n = len(dialogs)
    page.on("dialog", lambda d: d.accept())
    page.click("header nav a[href='/']")
    page.wait_for_url(f"{server}/")
    assert len(dialogs) == n
    assert errors == []
    ctx.close()


def shot_at(page, shot, selector: str, name: str) -> None:
    """A screenshot of the window with ``selector`` scrolled to its top."""
    page.eval_on_selector(selector, "e => e.scrollIntoView({block: 'start'})")
    page.wait_for_timeout(300)
    shot(page, name, full_page=False)


def runs_shots(page, shot, suffix: str) -> None:
    for w, h in SIZES:
        page.set_viewport_size({"width": w, "height": h})
        shot_at(page, shot, "#runs-h", f"ui_capture_runs_{w}_{suffix}")
        shot_at(page, shot, "#compare-table", f"ui_capture_runs_compare_{w}_{suffix}")
        shot_at(page, shot, "#lanes-h", f"ui_capture_runs_notice_{w}_{suffix}")


def test_runs_are_named_shown_with_their_parameters_and_compared_in_seconds(
    browser, server, make_user, shot, tmp_path
):
    make_user("namer", "namer-pass-1")
    make_user("visitor", "visitor-pass-1")
    ctx = browser.new_context(viewport={"width": 1440, "height": 900})
    page = ctx.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    sign_in(page, server, "namer", "namer-pass-1", "/upload/")
    href = upload_take(page, server, tmp_path, "E2E runs")
    page.goto(server + href)
    wait_ready(page)
    first = page.evaluate("window.buyofu.hub.state.run.id")
    row = f'#run-rows tr[data-run="{first}"]'
    assert "default parameters" in page.inner_text(row)

    # A second run with thr_d 2/3 s (entered in seconds; its 30 fps frames shown beside)
    page.fill("#r-thr-d", "0.667")
    page.dispatch_event("#r-thr-d", "input")
    assert "20.0 frames" in page.inner_text("#r-thr-d-frames")
    page.click("#run-start")
    page.wait_for_function(
        "(id) => { const r = window.buyofu.hub.state.run; return r && r.id !== id; }",
        arg=first,
        timeout=90_000,
    )
    second = page.evaluate("window.buyofu.hub.state.run.id")
    assert "thr_d_s = 0.667 s" in page.inner_text(f'#run-rows tr[data-run="{second}"]')

    # The owner names the first run; the name shows in the list, the menus and the API
    page.click(f"{row} .run-rename")
    page.fill(f"{row} .run-label-input", "paper defaults")
    page.press(f"{row} .run-label-input", "Enter")
    page.wait_for_function(
        "(sel) => document.querySelector(sel + ' .run-title')?.textContent === 'paper defaults'",
        arg=row,
    )
    assert page.request.get(f"{server}/api/runs/{first}/").json()["label"] == "paper defaults"
    assert "paper defaults" in page.inner_text("#cmp-a")

    # Side by side: the one parameter that differs, the counts per part
    page.select_option("#cmp-a", first)
    page.select_option("#cmp-b", second)
    page.wait_for_selector('#compare-table tr[data-key="thr_d_s"]')
    cells = page.locator('#compare-table tr[data-key="thr_d_s"] td').all_inner_texts()
    assert cells == ["0.333 s", "0.667 s"]
    assert page.get_attribute('#compare-table tr[data-key="thr_d_s"]', "class") == "differs"
    runs = {r: page.request.get(f"{server}/api/runs/{r}/").json() for r in (first, second)}
    ram = page.locator('#compare-table tr[data-key="RAM"] td').all_inner_texts()
    assert ram == [
        str(len(runs[r]["result"]["parts"]["RAM"]["primitives"])) for r in (first, second)
    ]

    # The comparison in seconds: counts per part, the list on demand, glyph marks
    page.wait_for_selector('#compare-out tr[data-part="RAM"]')
    diff = page.evaluate("window.buyofu.hub.state.compare.diff.RAM")
    counts = page.locator('#compare-out tr[data-part="RAM"] td[data-kind]').all_inner_texts()
    assert counts == [str(len(diff[k])) for k in ("added", "removed", "shifted", "same")]
    listing = page.locator('#compare-out details[data-part="RAM"]')
    assert not listing.evaluate("e => e.open")
    listing.locator("summary").click()
    items = listing.locator("li").all_inner_texts()
    assert len(items) == len(diff["added"]) + len(diff["removed"]) + len(diff["shifted"])
    assert items and all(" s" in x for x in items) and all("(f " not in x for x in items)
    page.check("#cmp-frames")
    page.wait_for_function(
        "() => document.querySelector('#compare-out details[data-part=RAM] li')?.textContent.includes('(f ')"
    )
    assert page.locator('#compare-out details[data-part="RAM"]').evaluate("e => e.open")
    marks = page.locator('.lane[data-part="RAM"] .cmp')
    assert marks.count() == len(items)
    glyphs = set(marks.all_inner_texts())
    assert glyphs <= {"▲", "▽", "◆"} and glyphs
    assert "frame" not in (
        marks.first.get_attribute("title") or ""
    ) and " s" in marks.first.get_attribute("title")

    # The score headings carry their meaning (tooltip and legend)
    page.check("#edit-mode")
    bounds = page.evaluate(EDIT)
    page.focus(f'.lane[data-part="RAM"] button.tick[data-frame="{bounds[1]}"]')
    page.keyboard.press("Delete")
    page.click("#edit-save")
    page.wait_for_selector('#score-out th[data-key="f1"] abbr')
    assert "harmonic mean" in page.get_attribute('#score-out th[data-key="f1"] abbr', "title")
    assert "nearest detection" in page.text_content("#score-out .score-legend dl")

    # Someone else sees the runs but cannot rename them
    other = browser.new_context(viewport={"width": 1440, "height": 900})
    op = other.new_page()
    sign_in(op, server, "visitor", "visitor-pass-1", "/upload/")
    op.goto(server + href)
    wait_ready(op)
    assert op.locator(".run-rename").count() == 0
    assert "paper defaults" in op.inner_text(f'#run-rows tr[data-run="{first}"]')
    other.close()

    # A kept correction for the notice in the screenshots
    page.evaluate("localStorage.clear()")
    page.check("#edit-mode")
    bounds = page.evaluate(EDIT)
    page.focus(f'.lane[data-part="RAM"] button.tick[data-frame="{bounds[2]}"]')
    page.keyboard.press("ArrowRight")
    page.on("dialog", lambda d: d.accept())
    page.reload()
    wait_ready(page)
    page.wait_for_selector("#edit-draft:not([hidden])")
    page.select_option("#cmp-a", first)
    page.select_option("#cmp-b", second)
    page.wait_for_selector('#compare-out details[data-part="RAM"]')
    page.locator('#compare-out details[data-part="RAM"] summary').click()
    page.locator("#score-out .score-legend summary").click()
    runs_shots(page, shot, "en")
    reopen_in_japanese(page, server, href)
    page.wait_for_selector("#edit-draft:not([hidden])")
    assert "復元しました" in page.inner_text("#edit-draft")
    page.wait_for_selector('#score-out th[data-key="f1"] abbr')
    assert "調和平均" in page.get_attribute('#score-out th[data-key="f1"] abbr', "title")
    page.select_option("#cmp-a", first)
    page.select_option("#cmp-b", second)
    page.wait_for_selector('#compare-out details[data-part="RAM"]')
    page.locator('#compare-out details[data-part="RAM"] summary').click()
    page.locator("#score-out .score-legend summary").click()
    assert "既定のパラメータ" in page.inner_text("#run-rows")
    runs_shots(page, shot, "ja")
    assert errors == []
    ctx.close()


def notes_shots(page, shot, lang: str) -> None:
    for w, h in SIZES:
        page.set_viewport_size({"width": w, "height": h})
        shot_at(page, shot, "#lanes-h", f"ui_capture_run_notes_{w}_{lang}")


def test_a_runs_notes_are_listed_under_the_lanes_in_both_languages(
    browser, server, make_user, shot, tmp_path
):
    """A part's notes (gaps bridged or not, pieces, the body frame, a take too short) were
    in the run's JSON and the CLI only; the capture page lists them under the lanes."""
    make_user("noter", "noter-pass-1")
    ctx = browser.new_context(viewport={"width": 1440, "height": 900})
    page = ctx.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    sign_in(page, server, "noter", "noter-pass-1", "/upload/")
    take = tmp_path / "short_take.bvh"
    take.write_bytes(bvh_text(generate(seconds=0.2, fps=60, seed=3)))
    page.set_input_files("#file", str(take))
    page.fill("#m-title", "E2E short take")
    page.select_option("#m-visibility", "internal")
    page.click("#send")
    page.wait_for_selector("#upload-form[data-done]", state="attached", timeout=90_000)
    assert page.get_attribute("#upload-form", "data-done") == "succeeded"
    href = page.get_attribute("#capture-link", "href")
    page.goto(server + href)
    wait_ready(page)
    page.wait_for_selector("#run-notes-panel:not([hidden])")
    page.click("#run-notes-summary")  # folded: the lanes stay where they were
    run_id = page.evaluate("window.buyofu.hub.state.run.id")
    parts = page.request.get(f"{server}/api/runs/{run_id}/").json()["result"]["parts"]
    said = {n for pr in parts.values() for n in pr.get("notes", [])}
    assert any("under 0.5 s: too short" in n for n in said), said
    shown = page.locator("#run-notes li").all_inner_texts()
    # one line per text, with the parts that share it (the same note five times before)
    assert len(shown) == len(said), (shown, said)
    short = next(x for x in shown if "under 0.5 s: too short" in x)
    sharing = [
        p
        for p in ("HD", "BD", "RAM", "LAM", "LG")
        if any("too short" in n for n in parts[p]["notes"])
    ]
    names = {"HD": "head", "BD": "torso", "RAM": "right arm", "LAM": "left arm", "LG": "legs"}
    who = ", ".join(f"{p} {names[p]}" for p in sharing)  # each part by its name
    assert short.startswith(f"{who}: the take is 0.20 s long"), short
    assert f"({len(said)})" in page.inner_text("#run-notes-summary")
    notes_shots(page, shot, "en")
    reopen_in_japanese(page, server, href)
    page.wait_for_selector("#run-notes-panel:not([hidden])")
    page.click("#run-notes-summary")
    shown = page.locator("#run-notes li").all_inner_texts()
    assert all("0.5 秒未満です" in s for s in shown), shown
    assert "この実行の注記" in page.inner_text("#run-notes-summary")
    notes_shots(page, shot, "ja")
    assert not errors, errors

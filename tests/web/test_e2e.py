"""End to end in headless Chromium: sign in, upload, watch the run, play, read the lanes,
correct boundaries and score against the correction; private captures need a login."""

from __future__ import annotations

import math

import pytest

from buyofu.synthetic import bvh_text, generate

pytestmark = pytest.mark.django_db(transaction=True)

# Dark pixels of the viewport (bones #1b3a5c, joints #b3261e; the floor grid is lighter),
# on a 320 x 240 copy of the WebGL canvas (drawn with preserveDrawingBuffer).
CANVAS_INK = """() => {
  const src = document.querySelector('#viewport canvas');
  const w = 320, h = 240;
  const c = document.createElement('canvas'); c.width = w; c.height = h;
  const g = c.getContext('2d'); g.drawImage(src, 0, 0, w, h);
  const d = g.getImageData(0, 0, w, h).data;
  let ink = 0; const mask = [];
  for (let i = 0; i < d.length; i += 4) {
    const on = d[i] + d[i + 1] + d[i + 2] < 380 ? 1 : 0;
    mask.push(on); ink += on;
  }
  return {ink, mask};
}"""

STATE = "(key) => window.buyofu.hub.state[key]"


def sign_in(page, base: str, username: str, password: str, next_path: str) -> None:
    page.goto(f"{base}{next_path}")
    if "/accounts/login/" not in page.url:
        return
    page.fill("#id_username", username)
    page.fill("#id_password", password)
    page.click("form.stack button[type=submit]")
    page.wait_for_url(f"{base}{next_path}")


def wait_ready(page, timeout=30_000) -> None:
    page.wait_for_selector("#capture[data-ready=true]", state="attached", timeout=timeout)


def canvas_ink(page) -> dict:
    page.wait_for_timeout(100)
    return page.evaluate(CANVAS_INK)


FORMAT_FIELDS = """() => {
  const box = (id) => document.getElementById(id).getBoundingClientRect();
  const sel = document.getElementById('marker-map');
  const g = document.createElement('canvas').getContext('2d');
  g.font = getComputedStyle(sel).font;
  return {
    asf: box('asf').bottom, fps: box('fps').bottom,
    markers: box('markers').bottom, map: box('marker-map').bottom,
    optionText: g.measureText(sel.options[0].textContent).width, select: sel.clientWidth,
  };
}"""


def assert_format_fields_laid_out(page) -> None:
    """The upload form's per-format fields: the .amc pair (skeleton, frame rate) on one
    row, the .c3d pair (map file, or a named map) on the next, their inputs level, and the
    named-map select wide enough for its first option (it was cut off at four a row)."""
    at = page.evaluate(FORMAT_FIELDS)
    assert abs(at["asf"] - at["fps"]) <= 1, at
    assert abs(at["markers"] - at["map"]) <= 1, at
    assert at["markers"] > at["asf"] + 10, at  # the .c3d pair is on its own row
    assert at["optionText"] + 30 <= at["select"], at  # the text and the arrow fit


def test_upload_play_read_lanes_correct_and_score(browser, server, make_user, shot, tmp_path):
    make_user("dancer", "dancer-pass-1")
    take = tmp_path / "e2e_take.bvh"
    take.write_bytes(bvh_text(generate(seconds=20, fps=60, seed=1)))
    ctx = browser.new_context(viewport={"width": 1400, "height": 1000})
    page = ctx.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))

    # Upload needs a login; the login page returns to ?next=
    sign_in(page, server, "dancer", "dancer-pass-1", "/upload/")
    assert page.url == f"{server}/upload/"
    assert_format_fields_laid_out(page)
    page.set_input_files("#file", str(take))
    page.fill("#m-title", "E2E synthetic take")
    page.fill("#m-romanized", "Test Performer")
    page.fill("#m-genre", "1.6")
    page.select_option("#m-visibility", "public")
    page.click("#send")
    page.wait_for_selector("#upload-form[data-done]", state="attached", timeout=90_000)
    assert page.get_attribute("#upload-form", "data-done") == "succeeded"
    assert page.evaluate("document.getElementById('upload-progress').value") == 1
    assert page.evaluate("document.getElementById('run-progress').value") == 1
    shot(page, "ui_upload", full_page=True)

    # The capture page: the skeleton is drawn and moves when played
    page.click("#capture-link")
    wait_ready(page)
    capture_id = page.get_attribute("#capture", "data-capture-id")
    fps = page.evaluate("window.buyofu.hub.state.motion.fps")
    assert fps == 60
    still = canvas_ink(page)
    assert still["ink"] > 100, "the canvas shows a skeleton"
    page.click("#play")
    page.wait_for_function("window.buyofu.hub.state.frame >= 30", timeout=15_000)
    # the real frame rate: about fps frames per second of the page's clock
    rate = page.evaluate(
        """async () => {
      const hub = window.buyofu.hub, f0 = hub.state.frame, t0 = performance.now();
      await new Promise((r) => setTimeout(r, 1000));
      return (hub.state.frame - f0) / ((performance.now() - t0) / 1000);
    }"""
    )
    assert 0.3 * fps < rate < 1.3 * fps, rate

    # what the reader found, and which joints feed each part (the report was only in the
    # API before)
    page.click("#report-panel > summary")
    found = dict(
        zip(
            page.locator("#report-list dt").all_inner_texts(),
            page.locator("#report-list dd").all_inner_texts(),
            strict=True,
        )
    )
    assert (
        found["Format"] == "BVH"
        and found["Units"].startswith("cm")
        and found["Frames"].endswith("at 60 fps")
    ), found
    assert found["Up axis"] == "Y (the format's convention)", found
    feeds = page.locator("#report-parts dd").all_inner_texts()
    cap = page.request.get(f"{server}/api/captures/{capture_id}/").json()
    assert cap["part_map"]["roles"]["right_hand"] in feeds, (feeds, cap["part_map"])
    notes = page.locator("#report-notes li").all_inner_texts()
    assert any("BVH has no unit" in n for n in notes), notes
    assert page.get_attribute("#report-json", "href") == f"/api/captures/{capture_id}/report/"
    page.keyboard.press("k")  # pause (the play button keeps focus: K is not a button key)
    page.wait_for_function("window.buyofu.hub.state.playing === false")
    f1 = page.evaluate(STATE, "frame")
    moved = canvas_ink(page)
    assert moved["ink"] > 100
    changed = sum(a != b for a, b in zip(still["mask"], moved["mask"], strict=True))
    assert changed > 20, "the skeleton moved between the two frames"
    page.keyboard.press("ArrowRight")
    assert page.evaluate(STATE, "frame") == f1 + 1

    # The RAM lane has one block per primitive of the run
    run_id = page.evaluate("window.buyofu.hub.state.run.id")
    run = page.request.get(f"{server}/api/runs/{run_id}/").json()
    n_ram = len(run["result"]["parts"]["RAM"]["primitives"])
    assert n_ram > 3
    ram_blocks = page.locator('.lane[data-part="RAM"] .block')
    assert ram_blocks.count() == n_ram
    assert page.locator('.lane[data-part="RAM"] .tick').count() == n_ram - 1

    # Hover shows start, end, duration; a click plays that primitive (the cursor moves)
    block = ram_blocks.nth(2)
    start = int(block.get_attribute("data-start"))
    end = int(block.get_attribute("data-end"))
    block.hover()
    assert f"{start / fps:.2f}" in page.inner_text("#lane-info")
    where = "e => e.getBoundingClientRect().left"  # where the cursor is drawn
    cursor_before = page.eval_on_selector('.lane[data-part="RAM"] .cursor', where)
    block.click()
    page.wait_for_timeout(200)
    page.keyboard.press("k")
    frame = page.evaluate(STATE, "frame")
    assert start <= frame < end
    assert page.evaluate(STATE, "selection") == {"start": start, "end": end}
    cursor_after = page.eval_on_selector('.lane[data-part="RAM"] .cursor', where)
    assert cursor_after != cursor_before
    box = block.bounding_box()
    assert box["x"] - 2 <= cursor_after <= box["x"] + box["width"] + 2  # inside the block

    # Correct: delete one boundary, add one at the cursor, undo/redo, drag one; save
    page.check("#edit-mode")
    ticks = page.locator('.lane[data-part="RAM"] button.tick')
    original = [int(t) for t in ticks.evaluate_all("els => els.map(e => e.dataset.frame)")]
    assert len(original) == n_ram - 1
    ticks.nth(0).dispatch_event("pointerdown", {"clientX": 0})
    page.evaluate("window.dispatchEvent(new PointerEvent('pointerup'))")
    page.click("#edit-delete")
    assert ticks.count() == len(original) - 1
    # "Add at cursor" in the middle of a primitive long enough for two of the method's
    # shortest (a shorter half is refused: tests/web/test_e2e_edit.py)
    least = math.ceil(run["min_primitive_s"] * fps - 1e-6)
    i = next(
        i for i in range(2, len(original) - 1) if original[i + 1] - original[i] >= 2 * least + 2
    )
    gap = (original[i] + original[i + 1]) // 2
    page.evaluate(
        "(f) => { const s = document.getElementById('scrub'); s.value = String(f);"
        " s.dispatchEvent(new Event('input')); }",
        gap,
    )
    page.click("#edit-add")
    assert ticks.count() == len(original)
    page.click("#edit-undo")
    assert ticks.count() == len(original) - 1
    page.click("#edit-redo")
    assert ticks.count() == len(original)
    # drag the tick before the longest primitive left (25 px keep well clear of its end)
    k = max(
        (k for k in range(1, len(original) - 1) if k not in (i, i + 1)),
        key=lambda k: original[k + 1] - original[k],
    )
    tick = page.locator(f'.lane[data-part="RAM"] button.tick[data-frame="{original[k]}"]')
    tick.scroll_into_view_if_needed()  # mouse events only land inside the viewport
    box = tick.bounding_box()
    page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    page.mouse.down()
    page.mouse.move(box["x"] + box["width"] / 2 + 25, box["y"] + 5, steps=4)
    page.mouse.up()
    edited = page.evaluate("window.buyofu.hub.state.edit.boundaries.RAM")
    assert original[0] not in edited and gap in edited and original[k] not in edited
    assert len(edited) == len(original)
    page.click("#edit-save")
    page.wait_for_selector('#score-out tr[data-part="RAM"]', timeout=20_000)
    runs = page.request.get(f"{server}/api/captures/{capture_id}/runs/").json()["results"]
    manual = [r for r in runs if r["kind"] == "manual"]
    assert len(manual) == 1
    saved = page.request.get(f"{server}/api/runs/{manual[0]['id']}/").json()
    assert saved["result"]["parts"]["RAM"]["boundaries"] == sorted(edited)
    score = page.request.get(
        f"{server}/api/runs/{run_id}/score/?against={manual[0]['id']}&tolerance=0.333"
    ).json()
    row = page.inner_text('#score-out tr[data-part="RAM"]')
    assert f"{score['parts']['RAM']['f1']:.2f}" in row
    assert score["parts"]["RAM"]["f1"] < 1.0  # the correction differs from the run

    # Compare the run (A) with the correction (B): the differences are drawn on the lanes
    page.select_option("#cmp-a", run_id)
    page.select_option("#cmp-b", manual[0]["id"])
    page.wait_for_function(
        "(ids) => { const c = window.buyofu.hub.state.compare;"
        " return c && c.a.id === ids[0] && c.b.id === ids[1]; }",
        arg=[run_id, manual[0]["id"]],
    )
    diff = page.evaluate("window.buyofu.hub.state.compare.diff.RAM")
    n_changes = len(diff["added"]) + len(diff["removed"]) + len(diff["shifted"])
    assert n_changes >= 2  # one deleted, one added, one dragged
    assert page.locator('.lane[data-part="RAM"] .cmp').count() == n_changes
    assert page.locator('.lane[data-part="RAM"] .cmp.removed').count() == len(diff["removed"])
    # over the lanes of a third run the marks mean nothing there: none are drawn (before,
    # the two newest runs were compared over whatever run the lanes showed)
    page.evaluate(
        "() => { const h = window.buyofu.hub, c = h.state.compare; window.cmpBefore = c;"
        " h.set('compare', {...c, a: {...c.a, id: 'run-a'}, b: {...c.b, id: 'run-b'}}); }"
    )
    assert page.locator(".lane .cmp").count() == 0
    page.evaluate("() => window.buyofu.hub.set('compare', window.cmpBefore)")
    assert page.locator('.lane[data-part="RAM"] .cmp').count() == n_changes
    shot(page, "ui_capture", full_page=True)

    # The library finds it; then the language switch (a cookie; URLs unchanged)
    page.goto(f"{server}/")
    page.fill("#f-search", "E2E")
    page.click("#filters button[type=submit]")
    page.wait_for_function("document.querySelectorAll('#cards .card').length === 1")
    card = page.inner_text("#cards .card")
    assert "E2E synthetic take" in card and "Test Performer" in card and "20.0 s" in card
    shot(page, "ui_library", full_page=True)
    page.select_option("#lang-select", "ja")
    page.click("form.lang button[type=submit]")
    page.wait_for_selector("html[lang=ja]")
    assert "ライブラリ" in page.inner_text("h1")
    page.goto(f"{server}/captures/{capture_id}/")
    wait_ready(page)
    assert page.inner_text("#lanes-h").startswith("部位ごとの基本動作")
    assert page.inner_text('.lane[data-part="RAM"] .lane-label') == "RAM 右腕"
    page.wait_for_selector('#score-out tr[data-part="RAM"]', timeout=20_000)
    page.set_viewport_size({"width": 1400, "height": 1400})
    page.wait_for_timeout(300)
    shot(page, "ui_capture_ja", full_page=False)
    assert errors == []
    ctx.close()


def test_a_private_capture_needs_its_owners_login(browser, server, make_user):
    make_user("owner2", "owner2-pass-1")
    ctx = browser.new_context()
    page = ctx.new_page()
    sign_in(page, server, "owner2", "owner2-pass-1", "/upload/")
    token = next(c["value"] for c in ctx.cookies() if c["name"] == "csrftoken")
    r = page.request.post(
        f"{server}/api/captures/",
        headers={"X-CSRFToken": token, "Referer": f"{server}/upload/"},
        multipart={
            "file": {
                "name": "private_take.bvh",
                "mimeType": "text/plain",
                "buffer": bvh_text(generate(seconds=2, fps=30, seed=3)),
            },
            "title": "Private take",
            "visibility": "private",
        },
    )
    assert r.status == 201, r.text()
    capture_id = r.json()["capture"]["id"]

    # a refusal shows the server's own message text
    page.goto(f"{server}/upload/")
    bad = {"name": "broken.bvh", "mimeType": "text/plain", "buffer": b"HIERARCHY\nnot a bvh\n"}
    page.set_input_files("#file", files=[bad])
    page.click("#send")
    page.wait_for_function("document.getElementById('upload-error').textContent.length > 0")
    message = page.inner_text("#upload-error")
    assert "broken.bvh" in message

    anon = browser.new_context()
    other = anon.new_page()
    other.goto(f"{server}/captures/{capture_id}/")
    other.wait_for_selector("#c-error:not([hidden])")
    assert "private" in other.inner_text("#c-error")
    # and nothing else: the empty player, the run form and the lanes were shown below it
    assert not other.is_visible("#workspace") and not other.is_visible("section.plots")
    other.click("#c-error a")
    other.fill("#id_username", "owner2")
    other.fill("#id_password", "owner2-pass-1")
    other.click("form.stack button[type=submit]")
    other.wait_for_url(f"{server}/captures/{capture_id}/")
    other.wait_for_function("document.getElementById('c-title').textContent === 'Private take'")
    anon.close()
    ctx.close()

"""End to end in headless Chromium: the notation (舞踊譜) editor. Drag symbols from the
library onto their lanes, stretch one, undo and redo, refuse a symbol on the wrong lane,
generate and play the motion under the lanes, download the BVH; screenshots at 1440x900
and 1280x720 in English and Japanese (docs/img/ui_notation*.png)."""

from __future__ import annotations

import time

import pytest

from archive.execution import claim_run, execute_run
from archive.models import Primitive
from notations.models import Notation
from symbols.models import Symbol, SymbolMember
from tests.service.test_api import make_capture
from tests.service.test_notations import c3d_capture
from tests.web.test_e2e import CANVAS_INK, sign_in

pytestmark = pytest.mark.django_db(transaction=True)

LANES = "() => window.buyofu.hub.state.lanes.items.map((i) => [i.part, i.start, i.length, i.symbol && i.symbol.code])"


def symbol(owner, prims, code, title_en="", title_ja=""):
    sym = Symbol.objects.create(
        owner=owner,
        part=prims[0].part,
        code=code,
        exemplar=prims[0],
        title_en=title_en,
        title_ja=title_ja,
    )
    for p in prims:
        SymbolMember.objects.create(symbol=sym, primitive=p, added_by=owner)
    return sym


@pytest.fixture
def composed(django_user_model):
    user = django_user_model.objects.create_user("composer", password="composer-pass-1")
    capture, run = make_capture(user, "internal", seed=31, title="Demo take")
    # the e2e worker is running: it takes the run (else run it here)
    deadline = time.monotonic() + 60
    while run.status != "succeeded" and time.monotonic() < deadline:
        if run.status == "queued" and claim_run(str(run.id), "e2e-test"):
            execute_run(str(run.id), "e2e-test")
        time.sleep(0.2)
        run.refresh_from_db()
    assert run.status == "succeeded"
    prims = {
        p: list(Primitive.objects.filter(run=run, part=p).order_by("index"))
        for p in ("LG", "RAM", "LAM", "HD")
    }
    symbol(user, prims["LG"][:2], "1.6-demo-LG-step", "step forward", "前へ踏み出す")
    symbol(user, prims["LG"][2:3], "1.6-demo-LG-turn", "turn", "回る")
    symbol(user, prims["RAM"][:1], "1.6-demo-RAM-raise", "raise the right arm", "右腕を上げる")
    symbol(user, prims["LAM"][:1], "1.6-demo-LAM-sweep", "sweep", "払う")
    symbol(user, prims["HD"][:1], "1.6-demo-HD-nod", "nod", "うなずく")
    c3d = c3d_capture(user)
    symbol(
        user,
        list(Primitive.objects.filter(capture=c3d))[:2],
        "dfki-RAM-reach",
        "reach (markers only)",
        "手を伸ばす（マーカーのみ）",
    )
    n = Notation.objects.create(owner=user, title="Kata 型 (e2e)", visibility="internal")
    return user, n


def drop(page, code: str, part: str, x: int) -> None:
    page.drag_and_drop(
        f'.n-chip[data-code="{code}"]',
        f'.n-track[data-part="{part}"]',
        target_position={"x": x, "y": 12},
    )


def test_compose_stretch_undo_play_and_export(browser, server, composed, shot):
    user, notation = composed
    # tall enough that the library and the lanes are both in view: a drag that scrolls
    # the page on its way picks up whatever chip is then under the pointer
    ctx = browser.new_context(viewport={"width": 1440, "height": 1500})
    page = ctx.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    sign_in(page, server, "composer", "composer-pass-1", "/upload/")  # a page that asks
    page.goto(f"{server}/notations/{notation.id}/")
    try:
        page.wait_for_selector("#notation[data-ready=true]", state="attached", timeout=30_000)
    except Exception:
        raise AssertionError(
            (errors, page.inner_text("#n-error"), page.inner_text("#gen-status"))
        ) from None
    assert page.locator(".n-chip").count() == 6
    # a chip shows the symbol's title, its code under it (a long code left it no width)
    title = page.locator('.n-chip[data-code="1.6-demo-LG-step"] .title')
    assert title.inner_text() == "step forward" and title.bounding_box()["width"] > 40
    refused = page.locator('.n-chip[data-code="dfki-RAM-reach"]')
    assert "refused" in refused.get_attribute("class") and "C3D" in refused.inner_text()

    # Export BVH with nothing placed: said on the page, and no file (before: the browser
    # saved download.json, the server's refusal)
    downloads: list = []
    page.on("download", downloads.append)
    page.click("#n-bvh")
    page.wait_for_function("document.getElementById('gen-status').textContent.length > 0")
    assert "Place a symbol" in page.inner_text("#gen-status")
    page.wait_for_timeout(500)
    assert downloads == []

    # drag two legs symbols and one of each arm onto their lanes (4 px per frame)
    page.evaluate(
        """() => { window.__ev = []; for (const t of ['dragstart','dragover','drop','dragend']) document.addEventListener(t, (e) => window.__ev.push(t + ':' + [...(e.dataTransfer ? e.dataTransfer.types : [])].join(',')), true); }"""
    )
    drop(page, "1.6-demo-LG-step", "LG", 8)
    try:
        page.wait_for_function("window.buyofu.hub.state.lanes.items.length === 1", timeout=3000)
    except Exception:
        raise AssertionError(
            (errors, page.evaluate("window.__ev.slice(0, 8)"), page.inner_text("#n-item-info"))
        ) from None
    first = page.evaluate(LANES)[0]
    assert first[0] == "LG" and first[1] == 0 and first[3] == "1.6-demo-LG-step"  # snapped to 0
    block = page.locator('.n-track[data-part="LG"] .n-item').first
    assert block.inner_text() == "step forward"  # the title on the lane, the code in its tooltip
    assert "(1.6-demo-LG-step)" in block.get_attribute("title")
    drop(page, "1.6-demo-LG-turn", "LG", 4 * (first[1] + first[2]) + 2)  # right after it
    drop(page, "1.6-demo-RAM-raise", "RAM", 40)
    drop(page, "1.6-demo-LAM-sweep", "LAM", 120)
    drop(page, "1.6-demo-HD-nod", "HD", 0)
    # the wrong lane and a C3D symbol are refused, saying why
    drop(page, "1.6-demo-HD-nod", "RAM", 600)
    assert "drop it on that lane" in page.inner_text("#n-item-info")
    drop(page, "dfki-RAM-reach", "RAM", 700)
    assert "joint rotations" in page.inner_text("#n-item-info")
    items = page.evaluate(LANES)
    assert [i[0] for i in items] == ["LG", "LG", "RAM", "LAM", "HD"], items
    assert items[1][1] == first[1] + first[2]  # it touches the first: a join

    # stretch the right arm by 100 px (25 frames) at its grip, then undo and redo
    ram = page.locator('.n-track[data-part="RAM"] .n-item').first
    grip = ram.locator(".grip").bounding_box()
    before = page.evaluate(LANES)[2][2]
    page.mouse.move(grip["x"] + 4, grip["y"] + 10)
    page.mouse.down()
    page.mouse.move(grip["x"] + 54, grip["y"] + 10, steps=5)
    page.mouse.move(grip["x"] + 104, grip["y"] + 10, steps=5)
    page.mouse.up()
    stretched = page.evaluate(LANES)[2][2]
    assert stretched == before + 25, (before, stretched)
    page.click("#n-undo")
    assert page.evaluate(LANES)[2][2] == before
    page.click("#n-redo")
    assert page.evaluate(LANES)[2][2] == stretched
    page.keyboard.press("Control+z")
    assert page.evaluate(LANES)[2][2] == before
    page.keyboard.press("Control+y")
    # move the left arm 10 frames later by dragging the block
    lam = page.locator('.n-track[data-part="LAM"] .n-item').first.bounding_box()
    lam_start = page.evaluate(LANES)[3][1]
    page.mouse.move(lam["x"] + 10, lam["y"] + 10)
    page.mouse.down()
    page.mouse.move(lam["x"] + 50, lam["y"] + 10, steps=5)
    page.mouse.up()
    assert page.evaluate(LANES)[3][1] == lam_start + 10
    # delete the head item (select, Delete), then undo the deletion
    page.locator('.n-track[data-part="HD"] .n-item').first.click()
    hd = next(i for i in page.evaluate(LANES) if i[0] == "HD")
    said = page.inner_text("#n-item-info")  # first and last frame, and the length
    assert f"frames {hd[1]} to {hd[1] + hd[2] - 1}, {hd[2]} frames" in said, (said, hd)
    page.keyboard.press("Delete")
    assert len(page.evaluate(LANES)) == 4
    assert page.inner_text("#n-item-info") == ""  # the deleted item is no longer described
    page.keyboard.press("Control+z")
    assert len(page.evaluate(LANES)) == 5
    assert page.inner_text("#n-status")  # unsaved changes

    # generate (saves first) and play: the skeleton moves, the playhead runs over the lanes
    page.click("#n-generate")
    page.wait_for_selector("#notation[data-generated]", state="attached", timeout=30_000)
    motion_frames = page.evaluate("window.buyofu.hub.state.motion.nFrames")
    said = page.inner_text("#gen-status")  # numbered as the player numbers them
    assert said.startswith(f"Generated: {motion_frames} frames (0 to {motion_frames - 1}), "), said
    end = max(i[1] + i[2] for i in page.evaluate(LANES))
    assert motion_frames == end
    page.wait_for_function("window.buyofu.hub.state.frame >= 20", timeout=15_000)
    ink = page.evaluate(CANVAS_INK)["ink"]
    assert ink > 100, "the canvas shows the generated skeleton"
    head = page.locator(".n-playhead").bounding_box()
    track = page.locator('.n-track[data-part="LG"]').bounding_box()
    assert head["x"] > track["x"]  # the playhead moved into the lanes
    stored = Notation.objects.get(pk=notation.pk)
    assert stored.items.count() == 5
    # the visibility changed is an unsaved change; leaving asks first; saved, the line
    # under the title says it (it kept the old one)
    page.select_option("#n-visibility", "public")
    assert page.inner_text("#n-status") == "Unsaved changes"
    asked: list[str] = []

    def stay(dialog) -> None:
        asked.append(dialog.type)
        dialog.dismiss()

    page.once("dialog", stay)
    page.click("header a.brand")
    page.wait_for_timeout(500)
    assert asked == ["beforeunload"] and "/notations/" in page.url, (asked, page.url)
    page.click("#n-save")
    page.wait_for_function("document.getElementById('n-status').textContent === 'Saved.'")
    assert "public" in page.inner_text("#n-meta")
    assert Notation.objects.get(pk=notation.pk).visibility == "public"
    assert sorted(stored.items.values_list("part", flat=True)) == ["HD", "LAM", "LG", "LG", "RAM"]
    assert stored.items.get(part="RAM").length == stretched

    # the BVH download
    href = page.get_attribute("#n-bvh", "href")
    r = page.request.get(server + href)
    assert r.status == 200 and r.body().startswith(b"HIERARCHY")
    assert "attachment" in r.headers["content-disposition"]
    with page.expect_download() as got:  # the button itself
        page.click("#n-bvh")
    saved = got.value
    assert saved.suggested_filename.endswith(".bvh"), saved.suggested_filename
    with open(saved.path(), "rb") as f:
        assert f.read(9) == b"HIERARCHY"

    page.keyboard.press("k")
    page.evaluate("window.buyofu.hub.set('frame', 40)")
    page.wait_for_timeout(200)
    page.set_viewport_size({"width": 1440, "height": 900})
    page.wait_for_timeout(300)
    shot(page, "ui_notation")
    page.set_viewport_size({"width": 1280, "height": 720})
    page.wait_for_timeout(300)
    shot(page, "ui_notation_1280")
    # the time slider is one control high, the player's controls right above it (it was
    # stretched to 8rem in the player's flex column: a blank band above and below it)
    gap = page.evaluate(
        """() => {
      const s = document.getElementById('scrub').getBoundingClientRect();
      const c = document.querySelector('.player .controls').getBoundingClientRect();
      return {height: s.height, gap: s.top - c.bottom};
    }"""
    )
    assert gap["height"] < 40 and gap["gap"] < 20, gap
    assert not errors, errors

    # Japanese: every string of the page in Japanese
    ja = browser.new_context(viewport={"width": 1440, "height": 900})
    ja.add_cookies(ctx.cookies() + [{"name": "django_language", "value": "ja", "url": server}])
    pj = ja.new_page()
    pj.goto(f"{server}/notations/{notation.id}/")
    pj.wait_for_selector("#notation[data-ready=true]", state="attached", timeout=30_000)
    assert pj.inner_text("#palette-h") == "舞踊符ライブラリ"
    assert "生成して再生" in pj.inner_text("#n-generate")
    assert "右腕" in pj.inner_text("#n-lanes")
    pj.evaluate("window.buyofu.hub.set('frame', 40)")
    pj.wait_for_timeout(300)
    shot(pj, "ui_notation_ja")
    pj.set_viewport_size({"width": 1280, "height": 720})
    pj.wait_for_timeout(300)
    shot(pj, "ui_notation_1280_ja")
    ja.close()
    ctx.close()


def test_the_library_lists_notations_and_others_cannot_edit(
    browser, server, composed, django_user_model
):
    _, notation = composed
    django_user_model.objects.create_user("viewer", password="viewer-pass-1")
    ctx = browser.new_context(viewport={"width": 1280, "height": 720})
    page = ctx.new_page()
    sign_in(page, server, "viewer", "viewer-pass-1", "/upload/")
    page.goto(f"{server}/upload/")
    page.click("header nav a:has-text('Notations')")  # every page's header leads there
    page.wait_for_url(f"{server}/#notations")
    page.wait_for_selector(f'#notation-list li[data-notation="{notation.id}"]', timeout=15_000)
    listed = page.inner_text(f'#notation-list li[data-notation="{notation.id}"] .meta')
    assert listed.endswith(f"{notation.updated_at:%Y-%m-%d %H:%M} UTC"), listed  # drafts apart
    page.click(f'#notation-list li[data-notation="{notation.id}"] a')
    page.wait_for_selector("#notation[data-ready=true]", state="attached", timeout=30_000)
    assert page.is_disabled("#n-title") and page.is_disabled("#n-save")
    assert page.get_attribute('.n-chip[data-code="1.6-demo-LG-step"]', "draggable") == "false"
    assert "read only" in page.inner_text("#n-meta")
    ctx.close()


def test_a_draft_of_unknown_items_says_why_nothing_plays(browser, server, composed):
    from notations.models import NotationItem

    user, _ = composed
    draft = Notation.objects.create(owner=user, title="Draft of unknowns", visibility="private")
    for k, part in enumerate(("RAM", "LG", "HD")):
        NotationItem.objects.create(
            notation=draft, part=part, start=10 * k, length=20, unknown=True
        )
    ctx = browser.new_context(viewport={"width": 1280, "height": 720})
    page = ctx.new_page()
    sign_in(page, server, "composer", "composer-pass-1", "/upload/")
    page.goto(f"{server}/notations/{draft.id}/")
    page.wait_for_selector("#notation[data-ready=true]", state="attached", timeout=30_000)
    page.click("#n-generate")
    page.wait_for_function("document.getElementById('gen-status').textContent.length > 12")
    said = page.inner_text("#gen-status")  # it said "Place a symbol on a lane" over 3 blocks
    assert said.startswith("Nothing to play: the 3 items are unknown"), said
    page.click("#n-bvh")
    assert page.inner_text("#gen-status").startswith("Nothing to play: the 3 items are unknown")
    ctx.close()

"""The capture page's layout and its one time axis, in headless Chromium (issue 13,
"Layout and time"): at 1440×900 and 1280×720 the player and all five lanes with their
cursor are in the first screen without scrolling, for a BVH and a C3D take; every
boundary's tick is over its curve line (≤ 1 px) at three zoom levels; the ruler zooms,
pans and drags a loop range; [ and ] jump between the selected part's boundaries; a
dragged tick snaps to the cursor and a focused one moves a frame a press; Space plays and
pauses when nothing is focused; the figure is framed."""

from __future__ import annotations

import pytest

from buyofu.synthetic import bvh_text, generate
from tests.web.test_e2e import sign_in, wait_ready

pytestmark = pytest.mark.django_db(transaction=True)

SIZES = ((1440, 900), (1280, 720))
PARTS = ("HD", "BD", "RAM", "LAM", "LG")
STATE = "(key) => window.buyofu.hub.state[key]"

FIRST_SCREEN = """() => {
  const W = innerWidth, H = innerHeight;
  const r = (el) => { const b = el.getBoundingClientRect(); return {top: b.top, bottom: b.bottom, left: b.left, right: b.right, width: b.width, height: b.height}; };
  const lanes = [...document.querySelectorAll('#lanes .lane')].map((l) => {
    const label = l.querySelector('.lane-label');
    const first = label.firstElementChild;
    const cursor = l.querySelector('.cursor');
    const cb = cursor.getBoundingClientRect();
    return {part: l.dataset.part, box: r(l), code: first.textContent, codeIsFirst: label.firstChild === first,
            codeClass: first.className, cursorShown: getComputedStyle(cursor).display !== 'none' && cb.height > 0,
            cursorBox: r(cursor)};
  });
  const start = document.getElementById('run-start');
  return {W, H, scrollY, scrollH: document.documentElement.scrollHeight,
          viewport: r(document.getElementById('viewport')), ruler: r(document.getElementById('ruler')), lanes,
          side: r(document.querySelector('.side')), start: start && start.offsetParent ? r(start) : null};
}"""

# For every boundary of each part in the view: its tick's x on the lane, and every
# boundary line Plotly drew in the part's curve plot (the "boundaries" traces' paths,
# each segment's x through the path's screen matrix), in client pixels.
ALIGNMENT = """() => {
  const hub = window.buyofu.hub, cap = hub.state.capture, v = hub.state.view;
  const out = {view: v, parts: {}};
  for (const fig of document.querySelectorAll('#plots .plot')) {
    const part = fig.dataset.part;
    const area = fig.querySelector('.nsewdrag').getBoundingClientRect();
    const ticks = [];
    for (const tk of document.querySelectorAll(`.lane[data-part="${part}"] .tick`)) {
      const t = Number(tk.dataset.frame) / cap.fps;
      if (t < v[0] || t > v[1]) continue;
      const b = tk.getBoundingClientRect();
      ticks.push({frame: Number(tk.dataset.frame), x: b.left + b.width / 2});
    }
    const lines = [];
    for (const g of fig.querySelectorAll('g.trace')) {
      const cd = g.__data__, tr = cd && cd[0] && cd[0].trace;
      if (!tr || tr.name !== 'boundaries') continue;
      for (const path of g.querySelectorAll('path.js-line')) {
        const m = path.getScreenCTM(), d = path.getAttribute('d') || '';
        for (const seg of d.matchAll(/M([-0-9.e]+),([-0-9.e]+)/g)) {
          const x = m.a * Number(seg[1]) + m.c * Number(seg[2]) + m.e;
          if (x >= area.left - 0.5 && x <= area.right + 0.5) lines.push(x);
        }
      }
    }
    out.parts[part] = {ticks, lines, area: [area.left, area.right]};
  }
  return out;
}"""


def upload_api(page, server: str, name: str, data: bytes, title: str) -> str:
    token = next(c["value"] for c in page.context.cookies() if c["name"] == "csrftoken")
    r = page.request.post(
        f"{server}/api/captures/",
        headers={"X-CSRFToken": token, "Referer": f"{server}/upload/"},
        multipart={
            "file": {"name": name, "mimeType": "application/octet-stream", "buffer": data},
            "title": title,
            "visibility": "public",
        },
    )
    assert r.status == 201, r.text()
    return r.json()["capture"]["id"]


def open_capture(page, server: str, capture_id: str) -> None:
    page.goto(f"{server}/captures/{capture_id}/")
    wait_ready(page, timeout=120_000)
    page.wait_for_selector(".lane .block", state="attached")
    page.wait_for_timeout(300)


def assert_first_screen(page, where: str) -> None:
    at = page.evaluate(FIRST_SCREEN)
    W, H = at["W"], at["H"]
    assert at["scrollY"] == 0, where
    vp = at["viewport"]
    assert vp["top"] >= 0 and vp["bottom"] <= H, (where, vp)
    assert vp["width"] * vp["height"] >= 0.25 * W * H, (where, vp, W, H)
    assert [lane["part"] for lane in at["lanes"]] == list(PARTS), where
    assert at["ruler"]["top"] >= vp["bottom"] and at["ruler"]["bottom"] <= H, (where, at["ruler"])
    for lane in at["lanes"]:
        b = lane["box"]
        assert b["top"] >= 0 and b["bottom"] <= H, (where, lane)
        assert lane["code"] == lane["part"] and lane["codeIsFirst"], (where, lane)
        assert "part-code" in lane["codeClass"], (where, lane)
        assert lane["cursorShown"], (where, lane)
        c = lane["cursorBox"]
        assert c["top"] >= 0 and c["bottom"] <= H, (where, lane)
    # "Start a run" is in sight in the side column (it scrolls): the form's button
    # stays at the column's bottom while the form runs past it
    start, side = at["start"], at["side"]
    assert start is not None, where
    assert start["top"] >= side["top"] and start["bottom"] <= min(side["bottom"], H), (
        where,
        start,
        side,
    )


def assert_aligned(page, where: str) -> int:
    """Every tick in the view has a drawn line within 1 px, and every drawn line a tick."""
    page.wait_for_timeout(400)  # the plots relayout once per animation frame
    at = page.evaluate(ALIGNMENT)
    n = 0
    assert set(at["parts"]) == set(PARTS), (where, list(at["parts"]))
    for part, got in at["parts"].items():
        lines = sorted(got["lines"])
        ticks = got["ticks"]
        for tk in ticks:
            near = min((abs(x - tk["x"]) for x in lines), default=None)
            assert near is not None and near <= 1.0, (where, at["view"], part, tk, near)
        for x in lines:
            near = min(abs(x - tk["x"]) for tk in ticks)
            assert near <= 1.0, (where, at["view"], part, x, near)
        assert len(lines) == len(ticks), (where, part, len(lines), len(ticks))
        n += len(ticks)
    assert n > 0, (where, at["view"])
    return n


def test_layout_one_time_axis_ruler_keys_and_figure(browser, server, make_user, shot, tmp_path):
    from tests.core.test_marker_inference import DANCE_27, marker_take

    make_user("layout", "layout-pass-1")
    ctx = browser.new_context(viewport={"width": 1440, "height": 900})
    page = ctx.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    sign_in(page, server, "layout", "layout-pass-1", "/upload/")
    bvh = upload_api(
        page, server, "layout.bvh", bvh_text(generate(seconds=20, fps=60, seed=1)), "Layout BVH"
    )
    c3d_path, _ = marker_take(tmp_path, DANCE_27)
    c3d = upload_api(page, server, "layout_27.c3d", c3d_path.read_bytes(), "Layout C3D")

    # The first screen: the player and the five lanes, with their cursor, BVH and C3D
    for name, cid in (("bvh", bvh), ("c3d", c3d)):
        for w, h in SIZES:
            page.set_viewport_size({"width": w, "height": h})
            open_capture(page, server, cid)
            assert_first_screen(page, f"{name} {w}x{h}")
            shot(page, f"layout_{name}_{w}", full_page=False)
        if name == "c3d":
            # the marker map is there, below the curves: it does not push the lanes down
            page.wait_for_selector("#markers-panel:not([hidden])", state="attached")
            lanes_bottom = page.eval_on_selector("#lanes", "e => e.getBoundingClientRect().bottom")
            panel_top = page.eval_on_selector(
                "#markers-panel", "e => e.getBoundingClientRect().top"
            )
            assert panel_top > lanes_bottom

    page.set_viewport_size({"width": 1440, "height": 900})
    open_capture(page, server, bvh)
    page.wait_for_selector("#plots .plot .scatterlayer path.js-line", state="attached")
    # the rotation has its scale on the right, as the text says (no tick label before)
    y2 = page.eval_on_selector_all(
        "#plots .plot .y2tick text", "els => els.map(e => e.textContent)"
    )
    assert len(y2) >= 2, y2
    # ... outside the plot area (inside, its labels lay over the curves), and titled
    outside = page.evaluate(
        """() => [...document.querySelectorAll('#plots .plot')].map((fig) => {
          const area = fig.querySelector('.nsewdrag').getBoundingClientRect();
          const labels = [...fig.querySelectorAll('.y2tick text')].map((e) => e.getBoundingClientRect());
          const title = fig.querySelector('.g-y2title text');
          return {inside: labels.filter((b) => b.right > area.left && b.left < area.right).length,
                  title: title ? title.textContent : null};
        })"""
    )
    assert outside and all(p["inside"] == 0 and p["title"] == "Qw" for p in outside), outside
    fps = page.evaluate("window.buyofu.hub.state.capture.fps")
    duration = page.evaluate(
        "(() => { const c = window.buyofu.hub.state.capture; return c.n_frames / c.fps; })()"
    )

    # The figure is framed: the pose fills a good part of the view's height, inside it
    box = page.evaluate("window.buyofu.viewer.screenBox()")
    assert (
        box["y0"] >= 0
        and box["y1"] <= box["height"]
        and box["x0"] >= 0
        and box["x1"] <= box["width"]
    ), box
    assert box["y1"] - box["y0"] >= 0.5 * box["height"], box
    page.click('[data-camera="side"]')
    side = page.evaluate("window.buyofu.viewer.screenBox()")
    assert side["y1"] - side["y0"] >= 0.5 * side["height"], side

    # Every tick over its curve line, at three zoom levels
    n_all = assert_aligned(page, "whole take")
    page.evaluate("document.activeElement.blur()")
    page.evaluate(
        "window.buyofu.hub.set('frame', Math.round(window.buyofu.hub.state.capture.n_frames / 2))"
    )
    for _ in range(3):
        page.keyboard.press("+")
    v = page.evaluate(STATE, "view")
    assert abs((v[1] - v[0]) - duration / 1.5**3) < 1e-6, v
    n_mid = assert_aligned(page, "zoomed 3.4x")
    for _ in range(3):
        page.keyboard.press("+")
    page.keyboard.press("Shift+ArrowRight")  # pan a quarter of the view later
    v2 = page.evaluate(STATE, "view")
    assert abs((v2[1] - v2[0]) - duration / 1.5**6) < 1e-6, v2
    assert v2[0] > v[0]
    n_close = assert_aligned(page, "zoomed 11x and panned")
    assert n_all > n_mid > n_close > 0
    shot(page, "layout_zoomed_1440", full_page=False)
    page.keyboard.press("0")
    assert page.evaluate(STATE, "view") == [0, duration]

    # The ruler: the wheel zooms about the pointer, a drag pans, the upper band loops
    ruler = page.locator("#ruler-track").bounding_box()
    y_scale = ruler["y"] + ruler["height"] - 6
    page.mouse.move(ruler["x"] + ruler["width"] * 0.25, y_scale)
    page.mouse.wheel(0, -300)
    page.wait_for_timeout(100)
    v = page.evaluate(STATE, "view")
    assert v[1] - v[0] < duration * 0.6, v
    assert v[0] < duration * 0.25 < v[1]
    page.mouse.move(ruler["x"] + ruler["width"] * 0.6, y_scale)
    page.mouse.down()
    page.mouse.move(ruler["x"] + ruler["width"] * 0.4, y_scale, steps=5)
    page.mouse.up()
    panned = page.evaluate(STATE, "view")
    assert panned[0] > v[0] and abs((panned[1] - panned[0]) - (v[1] - v[0])) < 1e-6, (v, panned)
    page.keyboard.press("0")
    y_band = ruler["y"] + 4
    page.mouse.move(ruler["x"] + ruler["width"] * 0.2, y_band)
    page.mouse.down()
    page.mouse.move(ruler["x"] + ruler["width"] * 0.5, y_band, steps=5)
    page.mouse.up()
    sel = page.evaluate(STATE, "selection")
    assert page.evaluate(STATE, "loop") is True
    track_w = page.eval_on_selector("#ruler-track", "e => e.clientWidth")
    want = (0.3 * ruler["width"] / track_w) * duration * fps
    assert abs((sel["end"] - sel["start"]) - want) <= 0.02 * want + 2, (sel, want)
    assert page.locator('.lane[data-part="RAM"] .loop-shade:not([hidden])').count() == 1
    page.click("#loop-clear")

    # [ and ] jump to the selected part's boundaries; its lane is marked
    run_id = page.evaluate("window.buyofu.hub.state.run.id")
    run = page.request.get(f"{server}/api/runs/{run_id}/").json()
    ram = run["result"]["parts"]["RAM"]["boundaries"]
    page.click("#lane-label-RAM")
    assert page.evaluate(STATE, "part") == "RAM"
    assert page.locator('.lane[data-part="RAM"].current').count() == 1
    page.evaluate("window.buyofu.hub.set('frame', 0)")
    page.evaluate("document.activeElement.blur()")
    page.keyboard.press("]")
    assert page.evaluate(STATE, "frame") == ram[0]
    page.keyboard.press("]")
    assert page.evaluate(STATE, "frame") == ram[1]
    page.keyboard.press("[")
    assert page.evaluate(STATE, "frame") == ram[0]

    # Space plays and pauses when nothing is focused
    page.evaluate("document.activeElement.blur()")
    page.keyboard.press(" ")
    page.wait_for_function("window.buyofu.hub.state.playing === true")
    page.wait_for_timeout(300)
    page.keyboard.press(" ")
    page.wait_for_function("window.buyofu.hub.state.playing === false")

    # A dragged tick snaps to the cursor; Shift drags it freely
    page.check("#edit-mode")
    # the tick before the widest RAM primitive; the cursor 40 % into that primitive
    i = max(range(1, len(ram) - 1), key=lambda k: ram[k + 1] - ram[k])
    tick_frame = ram[i]
    cursor_frame = tick_frame + round(0.4 * (ram[i + 1] - ram[i]))
    page.evaluate("(f) => window.buyofu.hub.set('frame', f)", cursor_frame)
    track = page.locator('.lane[data-part="RAM"] .lane-track')
    tb = track.bounding_box()
    tw = page.eval_on_selector('.lane[data-part="RAM"] .lane-track', "e => e.clientWidth")
    x_of = lambda f: tb["x"] + 1 + (f / fps) / duration * tw  # noqa: E731
    tick = page.locator(f'.lane[data-part="RAM"] button.tick[data-frame="{tick_frame}"]')
    tbox = tick.bounding_box()
    page.mouse.move(tbox["x"] + tbox["width"] / 2, tbox["y"] + tbox["height"] / 2)
    page.mouse.down()
    page.mouse.move(x_of(cursor_frame) + 3, tbox["y"] + tbox["height"] / 2, steps=6)
    page.mouse.up()
    edited = page.evaluate("window.buyofu.hub.state.edit.boundaries.RAM")
    others = {
        b
        for p in PARTS
        if p != "RAM" and run["result"]["parts"][p]["available"]
        for b in run["result"]["parts"][p]["boundaries"]
    }
    tol = 6 / tw * duration * fps
    landed = [b for b in edited if b not in ram]
    assert len(landed) == 1 and tick_frame not in edited, (landed, tick_frame)
    assert landed[0] in others | {cursor_frame}, (landed, cursor_frame)
    assert abs(landed[0] - (cursor_frame + 3 / tw * duration * fps)) <= tol + 1
    # ←/→ on a focused tick: one frame a press, the tick keeps the focus (5 presses, 5 frames)
    start = landed[0]
    page.focus(f'.lane[data-part="RAM"] button.tick[data-frame="{start}"]')
    for _ in range(5):
        page.keyboard.press("ArrowRight")
    edited = page.evaluate("window.buyofu.hub.state.edit.boundaries.RAM")
    assert start + 5 in edited and start not in edited, (start, edited)
    assert page.evaluate("document.activeElement.dataset.frame") == str(start + 5)
    page.once("dialog", lambda d: d.accept())  # turning correction off discards the edits: yes
    page.uncheck("#edit-mode")

    # Follow and trail are toggles of the view
    page.click("#cam-follow")
    assert page.evaluate("window.buyofu.viewer.isFollowing()") is True
    page.click("#cam-trail")
    assert page.evaluate("window.buyofu.viewer.hasTrail()") is True
    shot(page, "layout_trail_1440", full_page=False)
    assert errors == []
    ctx.close()

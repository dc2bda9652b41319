"""End to end in headless Chromium, a real server and a real Celery worker: the symbol
pages. Three takes are uploaded; a curator asks for suggested symbols on the right arm,
watches the clustering and the galleries (clips playing side by side), confirms two
clusters, renames one in Japanese, merges two symbols, splits one; edits a draft (split,
named), reloads and sees the edits (and in a second browser), confirms from there; opens the
primitive library, finds the symbol by its Japanese title and plays its members one
after another, plays a primitive alone and its similar primitives; the symbol page shows
the history. (The documentation's screenshots come from the shared DFKI takes:
test_docs_screenshots_symbols.py.)"""

from __future__ import annotations

import time

import pytest

from buyofu.synthetic import bvh_text, generate
from tests.web.test_e2e import sign_in

pytestmark = pytest.mark.django_db(transaction=True)

# Dark pixels of a clip's 2-D canvas (bones and joints; the floor grid is lighter)
CLIP_INK = """(sel) => {
  const c = document.querySelector(sel + ' canvas');
  if (!c || !c.width) return -1;
  const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
  let ink = 0;
  for (let i = 0; i < d.length; i += 4) if (d[i] + d[i + 1] + d[i + 2] < 420) ink += 1;
  return ink;
}"""


def csrf(ctx) -> str:
    return next(c["value"] for c in ctx.cookies() if c["name"] == "csrftoken")


def upload_take(page, ctx, server: str, seed: int, title: str) -> str:
    r = page.request.post(
        f"{server}/api/captures/",
        headers={"X-CSRFToken": csrf(ctx), "Referer": f"{server}/upload/"},
        multipart={
            "file": {
                "name": f"take_{seed}.bvh",
                "mimeType": "text/plain",
                "buffer": bvh_text(generate(seconds=16, fps=60, seed=seed)),
            },
            "title": title,
            "performer_romanized": f"Performer {seed}",
            "genre": "1.6",
            "visibility": "internal",
        },
    )
    assert r.status == 201, r.text()
    return r.json()["capture"]["id"]


def wait_runs(page, server: str, ids: list[str], timeout: float = 240) -> None:
    deadline = time.monotonic() + timeout
    for cid in ids:
        while True:
            runs = page.request.get(f"{server}/api/captures/{cid}/runs/").json()["results"]
            if runs and runs[0]["status"] == "succeeded":
                break
            assert not runs or runs[0]["status"] in ("queued", "running"), runs[0]
            assert time.monotonic() < deadline, f"the run of {cid} did not finish"
            time.sleep(0.5)


def api(page, server: str, path: str):
    r = page.request.get(f"{server}{path}")
    return r.status, (r.json() if r.status != 204 else None)


def frames_move(page, sel: str) -> tuple[int, int]:
    """The frame a clip shows, and a later one (within 10 s, once it changed)."""
    page.wait_for_selector(f"{sel}[data-ready=true][data-frame]", state="attached", timeout=60_000)
    page.locator(sel).scroll_into_view_if_needed()  # clips off screen do not play
    a = int(page.get_attribute(sel, "data-frame"))
    try:
        page.wait_for_function(
            "([s, a]) => Number(document.querySelector(s).dataset.frame) !== a",
            arg=[sel, a],
            timeout=10_000,
        )
    except Exception:  # noqa: BLE001 - the caller's assertion says what did not happen
        pass
    b = int(page.get_attribute(sel, "data-frame"))
    return a, b


def wait_saved(page, revision: int, timeout: float = 20_000) -> None:
    """Until the gallery's working copy was saved past ``revision`` (body[data-saved])."""
    page.wait_for_function(
        "(r) => Number(document.body.dataset.saved) > r", arg=revision, timeout=timeout
    )


def test_suggest_confirm_rename_merge_split_then_play_in_the_library(
    browser, server, make_user, shot
):
    make_user("curator", "curator-pass-1")
    ctx = browser.new_context(viewport={"width": 1440, "height": 900})
    page = ctx.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    sign_in(page, server, "curator", "curator-pass-1", "/symbols/suggest/")
    ids = [upload_take(page, ctx, server, seed, f"Take {seed}") for seed in (11, 12, 13)]
    wait_runs(page, server, ids)

    # Ask for suggestions on the right arm over the three takes, three symbols
    page.reload()
    page.wait_for_selector("body[data-loaded=true]", state="attached")
    page.select_option("#s-part", "RAM")
    for cid in ids:
        page.check(f"#cap-{cid}")
    assert "3" in page.inner_text("#s-count")
    page.fill("#s-n", "3")
    page.click("#s-start")
    page.wait_for_selector("body[data-suggestion=succeeded]", state="attached", timeout=180_000)
    sid = page.url.split("suggestion=")[1]
    status, sug = api(page, server, f"/api/suggestions/{sid}/")
    assert status == 200 and sug["status"] == "succeeded" and sug["part"] == "RAM"
    clusters = sug["result"]["clusters"]
    assert len(clusters) == 3 == int(page.get_attribute("body", "data-gallery"))
    assert page.evaluate("document.getElementById('s-progress').value") == 1

    # Each cluster is a gallery of its primitives, playing side by side
    for c in clusters:
        card = f'.cluster[data-key="c{c["index"]}"]'
        shown = page.locator(f"{card} .member").count()
        assert shown == min(len(c["members"]), 12)
        first = c["members"][0]
        tile = f'{card} .member[data-primitive="{first["id"]}"] .clip-small'
        a, b = frames_move(page, tile)
        assert first["start_frame"] <= a < first["end_frame"], (a, first)
        assert first["start_frame"] <= b < first["end_frame"], (b, first)
        assert a != b, "the clip plays"
        assert page.evaluate(CLIP_INK, tile) > 30, "the clip shows a skeleton"
    shot(page, "e2e_symbols_gallery")

    # the method in words; its name and version in the line's tooltip
    summary = page.locator("#g-summary")
    assert "closer than a set distance" in summary.inner_text(), summary.inner_text()
    assert summary.get_attribute("title").startswith("threshold ")

    # A code that is not one is refused under its field, without the working copy's path
    # (it was said at the top of the gallery, out of sight, as "working.clusters.2.code: …")
    last = f'.cluster[data-key="c{clusters[-1]["index"]}"] .confirm-form input.mono'
    page.fill(last, "bad code!!")
    page.locator(last).press("Tab")
    page.wait_for_selector(f"{last}[aria-invalid=true]", state="attached", timeout=15_000)
    said = page.locator(f"{last} + .field-error").inner_text()
    assert said.startswith("expected genre-who-when-what-show-times") and "working." not in said
    assert page.inner_text("#g-status") == "Not saved: the reason is under the field."
    page.fill(last, "")
    page.locator(last).press("Tab")
    page.wait_for_function(
        "document.getElementById('g-status').textContent.startsWith('The names are saved')"
    )

    # Confirm the two largest clusters (nothing was a symbol before)
    assert api(page, server, "/api/symbols/?part=RAM")[1]["count"] == 0
    big = sorted(clusters, key=lambda c: -len(c["members"]))
    first, second = big[0], big[1]
    for c in (first, second):
        page.click(f'.cluster[data-key="c{c["index"]}"] button[data-action=confirm]')
        page.wait_for_selector(
            f'.cluster[data-key="c{c["index"]}"].is-symbol', state="attached", timeout=20_000
        )
    symbols = api(page, server, "/api/symbols/?part=RAM")[1]["results"]
    assert len(symbols) == 2
    by_cluster = {}
    for c in (first, second):
        sym_id = page.get_attribute(f'.cluster[data-key="c{c["index"]}"]', "data-symbol")
        by_cluster[c["index"]] = sym_id
        members = api(page, server, f"/api/symbols/{sym_id}/members/?page_size=200")[1]
        members = members["results"] if isinstance(members, dict) else members
        assert sorted(m["id"] for m in members) == sorted(m["id"] for m in c["members"])
    keep, gone = by_cluster[first["index"]], by_cluster[second["index"]]

    # Rename the first in Japanese
    card = f'.cluster[data-symbol="{keep}"]'
    page.fill(f"{card} .rename-form input[lang=ja]", "招き手")
    page.fill(f"{card} .rename-form input[lang=en]", "Beckoning hand")
    page.click(f"{card} button[data-action=rename]")
    page.wait_for_function(
        "(s) => document.querySelector(s + ' h3').textContent.includes('Beckoning hand')",
        arg=card,
        timeout=20_000,
    )
    sym = api(page, server, f"/api/symbols/{keep}/")[1]
    assert sym["title_ja"] == "招き手" and sym["title_en"] == "Beckoning hand"

    # Merge the second symbol into the first
    n_total = len(first["members"]) + len(second["members"])
    page.select_option(f"{card} .cluster-actions select[id^=mg-]", f"c{second['index']}")
    page.click(f"{card} button[data-action=merge]")
    page.wait_for_selector(f'.cluster[data-symbol="{gone}"]', state="detached", timeout=20_000)
    assert api(page, server, f"/api/symbols/{gone}/")[0] == 404
    assert api(page, server, f"/api/symbols/{keep}/")[1]["n_members"] == n_total

    # Split two ticked members off into a new symbol
    page.click(f"{card} button:has-text('{len(first['members']) + len(second['members'])}')")
    tiles = page.locator(f"{card} .member input[type=checkbox]")
    assert tiles.count() == n_total
    split_ids = [tiles.nth(i).get_attribute("value") for i in (0, 1)]
    for i in (0, 1):
        tiles.nth(i).check()
    page.click(f"{card} button[data-action=split]")
    page.wait_for_function(
        "(n) => document.querySelectorAll('.cluster.is-symbol').length === n", arg=2, timeout=20_000
    )
    symbols = api(page, server, "/api/symbols/?part=RAM")[1]["results"]
    assert len(symbols) == 2
    new = next(s for s in symbols if s["id"] != keep)
    assert new["n_members"] == 2
    assert api(page, server, f"/api/symbols/{keep}/")[1]["n_members"] == n_total - 2
    new_members = api(page, server, f"/api/symbols/{new['id']}/members/?page_size=200")[1]
    new_members = new_members["results"] if isinstance(new_members, dict) else new_members
    assert sorted(m["id"] for m in new_members) == sorted(split_ids)

    # The library: find the symbol by its Japanese title, play its members one after another
    page.goto(f"{server}/primitives/")
    page.wait_for_selector("body[data-loaded=true]", state="attached")
    page.fill("#q", "招き")
    page.click("#sym-search button[type=submit]")
    # (before the search answers, the page shows every symbol: two)
    page.wait_for_function(
        "(id) => { const c = document.querySelectorAll('.symbol-card');"
        " return c.length === 1 && c[0].dataset.symbol === id; }",
        arg=keep,
        timeout=20_000,
    )
    page.click(f'.symbol-card[data-symbol="{keep}"] button[data-action=play-members]')
    page.wait_for_selector(
        f'#l-clip[data-symbol="{keep}"][data-ready=true]', state="attached", timeout=60_000
    )
    assert int(page.get_attribute("#l-clip", "data-members")) == n_total - 2
    seen = set()
    deadline = time.monotonic() + 40
    while not {0, 1, 2} <= seen and time.monotonic() < deadline:  # the sequence loops
        seen.add(int(page.get_attribute("#l-clip", "data-index")))
        page.wait_for_timeout(100)
    assert {0, 1, 2} <= seen, f"members played one after another: {seen}"
    assert page.evaluate(CLIP_INK, "#l-clip") > 30

    # Filter by symbol: its members; play one alone (looped) and list its similar ones
    page.select_option("#l-symbol", keep)
    page.click("#lib-filters button[type=submit]")
    page.wait_for_function(
        "(n) => document.getElementById('l-status').textContent === `Primitives: ${n}`",
        arg=n_total - 2,
        timeout=20_000,
    )
    assert page.locator("#l-rows tr").count() == min(n_total - 2, 20)
    listed = page.locator("#l-rows tr").evaluate_all("rs => rs.map(r => r.dataset.primitive)")
    keep_members = api(page, server, f"/api/symbols/{keep}/members/?page_size=200")[1]
    keep_members = keep_members["results"] if isinstance(keep_members, dict) else keep_members
    assert set(listed) <= {m["id"] for m in keep_members}
    row = page.locator("#l-rows tr").first
    pid = row.get_attribute("data-primitive")
    row.locator("button[data-action=play]").click()
    page.wait_for_selector(f'#l-clip[data-primitive="{pid}"]', state="attached")
    a, b = frames_move(page, "#l-clip")
    assert a != b
    # paused, the line says so (it said "Playing (looped)" while paused)
    assert page.inner_text("#l-now").startswith("Playing (looped): ")
    page.click("#l-toggle")
    assert page.inner_text("#l-toggle") == "Play"
    assert page.inner_text("#l-now").startswith("Paused: ")
    page.click("#l-toggle")
    assert page.inner_text("#l-now").startswith("Playing (looped): ")
    row.locator("button[data-action=similar]").click()
    page.wait_for_selector("#l-similar[data-loaded]", state="attached", timeout=20_000)
    similar = api(page, server, f"/api/primitives/{pid}/similar/?k=20")[1]
    assert int(page.get_attribute("#l-similar", "data-loaded")) == len(similar) > 0
    first_similar = similar[0]["primitive"]["id"]
    page.click(f'#l-similar li[data-primitive="{first_similar}"] button')
    page.wait_for_selector(f'#l-clip[data-primitive="{first_similar}"]', state="attached")
    shot(page, "e2e_symbols_library")

    # The symbol page: titles, members one after another, the history of every step
    page.goto(f"{server}/symbols/{keep}/")
    page.wait_for_selector("#symbol[data-ready=true]", state="attached", timeout=30_000)
    assert "招き手" in page.inner_text("#y-about")
    # headed by its title; the long code on the line under it (it led the heading)
    sym = api(page, server, f"/api/symbols/{keep}/")[1]
    assert page.inner_text("h1") in (sym["title_en"], sym["title_ja"]) and sym["code"] not in (
        page.inner_text("h1")
    )
    assert page.inner_text("#y-code") == f"{sym['code']} ·"
    kinds = page.locator("#y-history tr").evaluate_all("rs => rs.map(r => r.dataset.kind)")
    for kind in ("confirmed", "renamed", "merged", "split"):
        assert kind in kinds, kinds
    renamed = page.locator('#y-history tr[data-kind="renamed"]').first.inner_text()
    assert "Title (Japanese): — → 招き手" in renamed and "title_ja" not in renamed, renamed
    assert page.locator("#y-members tr").count() == n_total - 2
    frames_move(page, "#y-player")
    shot(page, "e2e_symbols_symbol")

    # Back to the gallery: the third cluster, still a draft: move one member into the
    # renamed symbol, split one off, confirm both halves (the second as a symbol by hand)
    page.goto(f"{server}/symbols/suggest/?suggestion={sid}")
    page.wait_for_selector("body[data-gallery]", state="attached", timeout=60_000)
    assert page.locator(f'.cluster[data-symbol="{gone}"]').count() == 0  # merged away
    third = next(c for c in clusters if c["index"] not in (first["index"], second["index"]))
    m3 = [m["id"] for m in third["members"]]
    assert len(m3) >= 3, third
    card3 = f'.cluster[data-key="c{third["index"]}"]'
    before = api(page, server, f"/api/symbols/{keep}/")[1]["n_members"]
    page.check(f'{card3} .member[data-primitive="{m3[0]}"] input')
    page.select_option(f"{card3} select[id^=mv-]", f"c{first['index']}")
    page.click(f"{card3} button[data-action=move]")
    page.wait_for_selector(f'{card3} .member[data-primitive="{m3[0]}"]', state="detached")
    assert api(page, server, f"/api/symbols/{keep}/")[1]["n_members"] == before + 1
    page.check(f'{card3} .member[data-primitive="{m3[1]}"] input')
    revision = int(page.get_attribute("body", "data-saved"))
    page.click(f"{card3} button[data-action=split]")
    half = f'.cluster[data-key="c{third["index"]}.1"]'
    page.wait_for_selector(half, state="attached")
    assert page.locator(f"{half} .member").count() == 1
    wait_saved(page, revision)
    # name the split-off half before confirming it (kept with the cluster as typed)
    revision = int(page.get_attribute("body", "data-saved"))
    page.fill(f"{half} .confirm-form input[lang=ja]", "払い手")
    page.press(f"{half} .confirm-form input[lang=ja]", "Tab")  # a change: saved
    wait_saved(page, revision)
    shot(page, "e2e_symbols_gallery_edited")

    # The edits are the suggestion's: a reload, and another browser of the same curator,
    # show them as they were left; the method's own clusters are still in the result
    def edits_shown(p) -> None:
        p.wait_for_selector(f"{half} .member", state="attached", timeout=60_000)
        assert p.locator(f"{half} .member").count() == 1
        assert p.locator(f'{half} .member[data-primitive="{m3[1]}"]').count() == 1
        shown3 = p.locator(f"{card3} .member").evaluate_all(
            "ms => ms.map(m => m.dataset.primitive)"
        )
        assert sorted(shown3) == sorted(m3[2:])
        assert p.input_value(f"{half} .confirm-form input[lang=ja]") == "払い手"
        assert not p.locator("#g-reset").is_hidden()

    page.reload()
    page.wait_for_selector("body[data-gallery]", state="attached", timeout=60_000)
    edits_shown(page)
    ctx2 = browser.new_context(viewport={"width": 1280, "height": 720})
    page2 = ctx2.new_page()
    page2.on("pageerror", lambda e: errors.append(str(e)))
    sign_in(page2, server, "curator", "curator-pass-1", f"/symbols/suggest/?suggestion={sid}")
    page2.wait_for_selector("body[data-gallery]", state="attached", timeout=60_000)
    edits_shown(page2)
    ctx2.close()
    body = api(page, server, f"/api/suggestions/{sid}/")[1]
    assert [m["id"] for m in body["result"]["clusters"][third["index"]]["members"]] == m3
    drafts = {c["key"]: c for c in body["working"]["clusters"]}
    assert drafts[f"c{third['index']}.1"]["title_ja"] == "払い手"

    # Confirm both halves from the edited state, after the reload
    for c in (card3, half):
        page.click(f"{c} button[data-action=confirm]")
        page.wait_for_selector(f"{c}.is-symbol", state="attached", timeout=20_000)
    for c, expect in ((card3, m3[2:]), (half, [m3[1]])):
        got = api(
            page,
            server,
            f"/api/symbols/{page.get_attribute(c, 'data-symbol')}/members/?page_size=200",
        )[1]
        got = got["results"] if isinstance(got, dict) else got
        assert sorted(m["id"] for m in got) == sorted(expect)
    named = api(page, server, f"/api/symbols/{page.get_attribute(half, 'data-symbol')}/")[1]
    assert named["title_ja"] == "払い手"
    page.reload()  # confirmed symbols stay cards of the gallery
    page.wait_for_selector(f"{half}.is-symbol", state="attached", timeout=60_000)

    # The capture page's similar panel: a block clicked in the lanes lists its similar ones
    page.goto(f"{server}/captures/{ids[0]}/")
    page.wait_for_selector("#capture[data-ready=true]", state="attached", timeout=60_000)
    block = page.locator('.lane[data-part="RAM"] .block').nth(1)
    block.click()
    page.keyboard.press("k")
    panel = "#similar-panel .similar"
    page.wait_for_selector(f"{panel}[data-loaded]", state="attached", timeout=20_000)
    shown_for = page.get_attribute(panel, "data-primitive")
    start, end = int(block.get_attribute("data-start")), int(block.get_attribute("data-end"))
    run_id = page.evaluate("window.buyofu.hub.state.run.id")
    prims = api(page, server, f"/api/primitives/?run={run_id}&part=RAM&page_size=200")[1]
    match = [p for p in prims["results"] if (p["start_frame"], p["end_frame"]) == (start, end)]
    assert [p["id"] for p in match] == [shown_for]
    expect = api(page, server, f"/api/primitives/{shown_for}/similar/?k=20")[1]
    assert int(page.get_attribute(panel, "data-loaded")) == len(expect) > 0
    page.click(f"{panel} li >> nth=0 >> button")
    page.wait_for_selector(f"{panel} .similar-clip[data-ready=true]", state="attached")
    assert not errors, errors

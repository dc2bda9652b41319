"""Every page in Japanese, walked in Chromium: no untranslated string on any of them.

The walk signs in, uploads a BVH take and a C3D take (with its marker map) through the
upload form and waits for their runs, then visits with the `django_language` cookie at
`ja`: the library, the upload page, both capture pages (every <details> opened), the
pages the header links to, the suggestion gallery with a suggestion open (before and
after an edit), the sign-in page (signed out), a 404 page and the API docs page. On each it collects the
visible text nodes, the options of visible selects, the `title`, `aria-label`,
`placeholder` and `alt` attributes of visible elements and the document's title, and
flags every Latin-script word (two or more letters in a row) that is not on the
allow-list below or part of the page's own data. The failure names the page, the element
and the word. The console must stay free of errors on every page (the favicon included).

With BUYOFU_DOCS_SCREENSHOTS=1 it also saves, in both languages at 1440×900 and
1280×720, the library, upload and 404 pages and the capture page's metadata panel under
docs/img/ (var/test/artifacts/ otherwise).

The allow-list (documented in docs/frontend.md, "Languages"): words a Japanese page keeps
in Latin script on purpose. A page a later branch adds and links from the header is
walked too; a word it must keep in Latin script goes on the list with its reason.
"""

from __future__ import annotations

import json
import re
from urllib.parse import unquote, urlparse

import pytest

from buyofu.synthetic import bvh_text, generate
from tests.web.conftest import ARTIFACTS, SHARED_DFKI
from tests.web.test_e2e import sign_in, wait_ready
from tests.web.test_e2e_symbols import csrf

pytestmark = pytest.mark.django_db(transaction=True)

# fmt: off
ALLOWED = {
    # the five Buyo-fu part codes, kept untranslated by design
    "HD", "BD", "RAM", "LAM", "LG",
    # units and their symbols
    "fps", "Hz", "ms", "mm", "cm", "in", "ft", "KiB", "MiB", "GiB", "px",
    # file formats and standards named as such
    "BVH", "C3D", "AMC", "ASF", "CSV", "JSON", "OpenAPI", "UTC", "API", "ID", "REST",
    "WebGL", "Plotly", "ELAN", "EAF", "MPEG", "MPEG-7", "XML", "ZIP", "SHA", "zip", "eaf",
    # the segmentation methods and their parameter names (the API's words)
    "yukawa2004", "speedvalley2026", "thr_d", "thr_v", "thr_r", "thr_d_s", "move_prom",
    "rest_level", "min_rest_s",
    # the score table's symbols (P, R are single letters): F1, C_n, E_n, N_d, N_c
    "F1", "C_n", "E_n", "N_d", "N_c",
    # the paper's rotation feature (Qw, the quaternion's w), named so on the curves' axis
    "Qw",
    # a language menu names each language in its own language
    "English",
    # key names as printed on the keys (a Japanese keyboard prints them so too)
    "Ctrl", "Shift", "Alt", "Esc", "Enter", "Home", "End", "Space",
    # rotation orders, as the file's channels give them (the reader's report)
    "XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX",
    # C3D parameters named as the file names them (POINT:Y_SCREEN, POINT:RATE ...)
    "POINT", "Y_SCREEN", "X_SCREEN", "RATE", "LABELS", "UNITS", "SCALE",
}
# fmt: on
FILE_NAME = re.compile(r"^([\w\-]+)?\.(bvh|c3d|amc|asf|csv|json|png|svg|zip|eaf|xml)$", re.I)
HEX_ID = re.compile(r"^[0-9a-f]{6,8}([0-9a-f-]{28})?$")  # an id, whole or its first 6-8
TOKEN = re.compile(r"[A-Za-z0-9_./\-']+")
LATIN_WORD = re.compile(r"[A-Za-z]{2,}")
# Swagger UI's own interface and the schema it shows are the API's reference, in English
# (said on the page in Japanese); the walk checks the page around it.
SKIP = ["#swagger-ui"]

COLLECT = """(skip) => {
  const out = [];
  const skipped = (el) => skip.some((s) => el.closest(s));
  const shown = (el) => el.checkVisibility({ checkOpacity: true, checkVisibilityCSS: true });
  const where = (el) => {
    const id = el.id ? `#${el.id}` : "";
    const cls = typeof el.className === "string" && el.className ? `.${el.className.trim().split(/\\s+/).join(".")}` : "";
    const up = el.parentElement && !el.id ? `${where(el.parentElement)} > ` : "";
    return `${up}${el.tagName.toLowerCase()}${id}${cls}`.slice(-160);
  };
  const walker = document.createTreeWalker(document.body, NodeFilter.SHOW_TEXT);
  while (walker.nextNode()) {
    const node = walker.currentNode;
    const el = node.parentElement;
    const text = node.textContent.trim();
    if (!el || !text || ["SCRIPT", "STYLE", "NOSCRIPT", "TEMPLATE"].includes(el.tagName)) continue;
    if (skipped(el)) continue;
    if (el.tagName === "OPTION") {
      const sel = el.closest("select");
      if (!sel || !shown(sel)) continue;
    } else if (!shown(el)) continue;
    out.push({ where: where(el), text });
  }
  for (const el of document.querySelectorAll("[title], [aria-label], [placeholder], [alt]")) {
    if (skipped(el) || !shown(el)) continue;
    for (const a of ["title", "aria-label", "placeholder", "alt"]) {
      if (el.hasAttribute(a) && el.getAttribute(a).trim()) out.push({ where: `${where(el)} @${a}`, text: el.getAttribute(a) });
    }
  }
  out.push({ where: "document.title", text: document.title });
  return out;
}"""


def untranslated(items: list[dict], data_words: set[str]) -> list[tuple[str, str, str]]:
    """(element, word, text) for each Latin-script word not allowed."""
    bad = []
    for item in items:
        for token in TOKEN.findall(item["text"]):
            word = token.strip(".,:;'-/")
            if not LATIN_WORD.search(word):
                continue
            if (
                FILE_NAME.match(token.rstrip(".,:;"))  # a file name or extension: .amc
                or word in ALLOWED
                or word in data_words
                or FILE_NAME.match(word)
                or HEX_ID.match(word)
                or token.startswith("/")  # a path on this site: /api/schema/, /captures/
            ):
                continue
            bad.append((item["where"], word, item["text"][:120]))
    return bad


def check_page(page, name: str, data_words: set[str], problems: dict) -> None:
    items = page.evaluate(COLLECT, SKIP)
    assert items, f"{name}: no text collected"
    bad = untranslated(items, data_words)
    if bad:
        problems[name] = bad


def upload(page, server: str, path, title: str, markers=None) -> str:
    page.goto(f"{server}/upload/")
    page.set_input_files("#file", str(path))
    if markers is not None:
        page.set_input_files("#markers", str(markers))
    page.fill("#m-title", title)
    page.fill("#m-performer", "花柳 舞")
    page.fill("#m-genre", "1.6.40")
    page.fill("#m-licence", "CC BY 4.0")
    page.fill("#m-citation", "舞踊符アーカイブ 試験収録")
    page.click("#send")
    page.wait_for_selector("#upload-form[data-done]", state="attached", timeout=600_000)
    assert page.get_attribute("#upload-form", "data-done") == "succeeded"
    return page.get_attribute("#capture-link", "href")


def capture_words(page, server: str, href: str) -> set[str]:
    """The capture's own names: its joints or markers, which the page shows as they are."""
    cid = href.strip("/").split("/")[-1]
    cap = page.request.get(f"{server}/api/captures/{cid}/").json()
    words = set(cap["skeleton"]["names"])
    if cap["format"] == "c3d":
        r = page.request.get(f"{server}/api/captures/{cid}/markers/")
        words |= set(json.loads(unquote(r.headers.get("x-buyofu-labels", "[]"))))
        report = page.request.get(f"{server}/api/captures/{cid}/report/").json()
        words.add(report["extra"]["marker_map"]["name"])  # the map's name: markers.json's
    words |= {w for n in list(words) for w in TOKEN.findall(n)}
    return words | {cap["original_name"], "CC", "BY"}  # the licence the test typed


def open_details(page) -> None:
    page.evaluate("() => document.querySelectorAll('details').forEach((d) => { d.open = true; })")
    page.wait_for_timeout(200)


def test_every_page_in_japanese_has_no_untranslated_string(
    browser, server, make_user, shot, tmp_path
):
    c3d, markers = SHARED_DFKI / "subject1_run1.c3d", SHARED_DFKI / "markers.json"
    for p in (c3d, markers):
        if not p.exists():
            pytest.skip(f"shared data not found at {p}")
    take = tmp_path / "ja_walk.bvh"
    take.write_bytes(bvh_text(generate(seconds=20, fps=60, seed=3)))
    make_user("walker", "walker-pass-1")
    ctx = browser.new_context(viewport={"width": 1440, "height": 900})
    page = ctx.new_page()
    console: list[str] = []
    page.on(
        "console", lambda m: console.append(f"{page.url}: {m.text}") if m.type == "error" else None
    )
    page.on("pageerror", lambda e: console.append(f"{page.url}: {e}"))
    sign_in(page, server, "walker", "walker-pass-1", "/upload/")
    takes = {
        "BVH capture": upload(page, server, take, "試験の舞 その一"),
        "C3D capture": upload(page, server, c3d, "試験の動作 その二", markers=markers),
    }
    ctx.add_cookies([{"name": "django_language", "value": "ja", "url": server}])
    user_words = {"walker"}
    problems: dict[str, list] = {}
    # a notation, so the library's list of them is walked too (its visibility word was
    # left in English)
    r = page.request.post(
        f"{server}/api/notations/",
        headers={"X-CSRFToken": csrf(ctx), "Referer": f"{server}/"},
        data={"title": "試験の譜", "visibility": "internal", "items": []},
    )
    assert r.status == 201, r.text()

    page.goto(f"{server}/")
    page.wait_for_selector("#cards .card .pose-strip[data-poses]", state="attached")
    page.wait_for_selector("#cards .card dd.primitives[data-count]", state="attached")
    page.wait_for_selector("#notation-list li[data-notation]", state="attached")
    check_page(page, "library", user_words, problems)

    page.goto(f"{server}/upload/")
    page.wait_for_selector("html[lang=ja]", state="attached")
    check_page(page, "upload", user_words, problems)

    for name, href in takes.items():
        page.goto(f"{server}{href}")
        wait_ready(page, timeout=60_000)
        page.wait_for_selector(".lane .block", state="attached")
        page.wait_for_timeout(1500)  # the plots draw after the lanes
        open_details(page)
        check_page(page, name, user_words | capture_words(page, server, href), problems)
        ARTIFACTS.mkdir(parents=True, exist_ok=True)  # to look at, not for the docs
        page.screenshot(
            path=str(ARTIFACTS / f"ja_walk_{name.split()[0].lower()}.png"), full_page=True
        )

    page.goto(f"{server}/captures/not-a-uuid/")
    page.wait_for_selector(".error-page[data-status='404']")
    check_page(page, "404", user_words, problems)

    # every other page the header links to (pages other branches add are walked too)
    walked = {"/", "/upload/", "/api/docs/"}
    links = page.eval_on_selector_all(
        "header.top nav a[href]", "els => els.map(e => e.getAttribute('href'))"
    )
    for href in links:
        path = urlparse(href).path
        if not path.startswith("/") or path in walked:
            continue
        walked.add(path)
        page.goto(f"{server}{path}")
        page.wait_for_load_state("networkidle")
        check_page(page, f"page {path}", user_words, problems)

    # the suggestion gallery with a suggestion open, as the method left it and after an
    # edit (the line saying whose clusters these are, the reset button)
    cids = [urlparse(h).path.strip("/").split("/")[1] for h in takes.values()]
    r = page.request.post(
        f"{server}/api/suggestions/",
        headers={"X-CSRFToken": csrf(ctx), "Referer": f"{server}/symbols/suggest/"},
        data={"part": "RAM", "captures": cids, "n_symbols": 2},
    )
    assert r.status == 202, r.text()
    sid = r.json()["id"]
    page.goto(f"{server}/symbols/suggest/?suggestion={sid}")
    page.wait_for_selector("body[data-gallery]", state="attached", timeout=120_000)
    sug = page.request.get(f"{server}/api/suggestions/{sid}/").json()
    # the clustering method's name and version, as the API names them (threshold 3:partial)
    gallery_words = user_words | set(LATIN_WORD.findall(f"{sug['method']} {sug['method_version']}"))
    check_page(page, "gallery", gallery_words, problems)
    card = page.locator(".cluster:not(.is-noise)").filter(has=page.locator(".member >> nth=1"))
    card.first.locator(".member input").first.check()
    card.first.locator("button[data-action=split]").click()
    page.wait_for_function("() => Number(document.body.dataset.saved) > 0", timeout=20_000)
    check_page(page, "gallery edited", gallery_words, problems)

    page.goto(f"{server}/api/docs/")
    page.wait_for_selector("#swagger-ui .opblock", timeout=30_000)
    check_page(page, "API docs", user_words, problems)

    anon = browser.new_context(viewport={"width": 1440, "height": 900})
    anon.add_cookies([{"name": "django_language", "value": "ja", "url": server}])
    out = anon.new_page()
    out.on(
        "console", lambda m: console.append(f"{out.url}: {m.text}") if m.type == "error" else None
    )
    out.goto(f"{server}/accounts/login/")
    check_page(out, "sign-in", set(), problems)
    anon.close()

    report = "\n".join(
        f"  {name}: {word!r} in {where}: {text!r}"
        for name, bad in problems.items()
        for where, word, text in bad
    )
    assert not problems, (
        f"untranslated strings on Japanese pages (page: word in element: text):\n{report}"
    )
    # the 404 page's own status is the one error a browser logs there
    console = [c for c in console if not ("not-a-uuid" in c and "404" in c)]
    assert console == [], console

    # the docs' screenshots of the pages this branch changed (kept in var/ unless asked)
    for lang in ("en", "ja"):
        ctx.add_cookies([{"name": "django_language", "value": lang, "url": server}])
        for w, h in ((1440, 900), (1280, 720)):
            page.set_viewport_size({"width": w, "height": h})
            page.goto(f"{server}/")
            page.wait_for_selector("#cards .card .pose-strip[data-poses]", state="attached")
            page.wait_for_timeout(500)
            shot(page, f"ui_library_{w}_{lang}")
            page.goto(f"{server}/upload/")
            page.wait_for_timeout(300)
            shot(page, f"ui_upload_{w}_{lang}")
            page.goto(f"{server}/captures/not-a-uuid/")
            shot(page, f"ui_404_{w}_{lang}")
            page.goto(f"{server}{takes['BVH capture']}")
            wait_ready(page, timeout=60_000)
            page.click("#meta-panel > summary")
            page.click("#downloads-panel > summary")
            page.eval_on_selector("#meta-panel", "e => e.scrollIntoView({block: 'start'})")
            page.wait_for_timeout(500)
            shot(page, f"ui_capture_meta_{w}_{lang}")
    ctx.close()


def test_the_api_docs_render_with_the_network_to_outside_addresses_blocked(browser, server):
    ctx = browser.new_context(viewport={"width": 1280, "height": 720})
    outside: list[str] = []

    def only_local(route) -> None:
        host = urlparse(route.request.url).hostname
        if host in ("127.0.0.1", "localhost"):
            route.continue_()
        else:
            outside.append(route.request.url)
            route.abort()

    ctx.route("**/*", only_local)
    page = ctx.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(f"{server}/api/docs/")
    page.wait_for_selector("#swagger-ui .opblock", timeout=30_000)
    operations = page.locator("#swagger-ui .opblock").count()
    assert operations >= 20, operations  # every endpoint is listed, from /api/schema/
    assert page.locator("#swagger-ui .title").first.inner_text().startswith("Buyo-fu Archive API")
    # Swagger UI's own sections (section.block) lay out as Swagger means them: the lanes'
    # ".block" rule made them absolute, the schemas floated over the operations and a
    # panel the size of the window hid the site's header
    positions = page.evaluate(
        "() => [...document.querySelectorAll('#swagger-ui section.block')]"
        ".map((e) => getComputedStyle(e).position)"
    )
    assert positions and "absolute" not in positions, positions
    wide = page.evaluate("() => document.querySelector('#swagger-ui .opblock').offsetWidth")
    assert wide > 900, wide  # the operations take the page's width (about 490 px before)
    scripts = page.evaluate("() => [...document.scripts].map((s) => s.src).filter(Boolean)")
    assert scripts and all(urlparse(s).hostname == "127.0.0.1" for s in scripts), scripts
    assert outside == [] and errors == [], (outside, errors)
    ctx.close()

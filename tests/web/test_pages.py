"""The pages Django serves (no browser): shells with the catalogue, login, languages."""

from __future__ import annotations

import json
import re
from gettext import GNUTranslations
from pathlib import Path

import pytest
from django.test import Client
from django.utils import translation

from web.messages import MESSAGES

LOCALE = Path(__file__).resolve().parents[2] / "backend" / "web" / "locale" / "ja" / "LC_MESSAGES"


def catalogue_of(html: str) -> dict[str, str]:
    m = re.search(
        r'<script id="buyofu-messages" type="application/json">(.*?)</script>', html, re.S
    )
    assert m, "the page embeds the scripts' catalogue"
    return json.loads(m.group(1))


@pytest.mark.django_db
def test_the_library_is_the_root_page_with_the_import_map():
    r = Client().get("/")
    assert r.status_code == 200
    html = r.content.decode()
    assert '"three": "/static/web/vendor/three/three.module.js"' in html
    assert "web/js/pages/library.js" in html
    assert set(catalogue_of(html)) == set(MESSAGES)


@pytest.mark.django_db
def test_upload_needs_a_login_and_comes_back_after_it(django_user_model):
    django_user_model.objects.create_user("uploader", password="pw-uploader")
    c = Client()
    r = c.get("/upload/")
    assert r.status_code == 302 and r["Location"] == "/accounts/login/?next=/upload/"
    page = c.get(r["Location"])
    assert page.status_code == 200 and b'name="next" value="/upload/"' in page.content
    r = c.post(
        "/accounts/login/", {"username": "uploader", "password": "pw-uploader", "next": "/upload/"}
    )
    assert r.status_code == 302 and r["Location"] == "/upload/"
    assert c.get("/upload/").status_code == 200


@pytest.mark.django_db
def test_a_capture_page_is_a_shell_whatever_the_capture():
    # permissions are the API's: a private or missing capture shows its 404 in the script
    r = Client().get("/captures/00000000-0000-0000-0000-000000000000/")
    assert r.status_code == 200
    assert b'data-capture-id="00000000-0000-0000-0000-000000000000"' in r.content
    assert Client().get("/captures/not-a-uuid/").status_code == 404


@pytest.mark.django_db
def test_japanese_comes_from_the_language_cookie_for_templates_and_scripts():
    c = Client()
    r = c.post("/i18n/setlang/", {"language": "ja", "next": "/"})
    assert r.status_code == 302 and r.cookies["django_language"].value == "ja"
    html = c.get("/").content.decode()
    assert '<html lang="ja">' in html
    assert "ライブラリ" in html and "舞踊符アーカイブ" in html
    cat = catalogue_of(html)
    assert cat["term.symbol"] == "舞踊符"
    assert cat["term.primitive"] == "基本動作"
    assert cat["term.boundary"] == "分割点"
    assert [cat[f"part.{p}"] for p in ("HD", "BD", "RAM", "LAM", "LG")] == [
        "頭部",
        "胴部",
        "右腕",
        "左腕",
        "脚部",
    ]
    en = catalogue_of(Client().get("/").content.decode())
    assert en["term.symbol"] == "Buyo-fu symbol" and en["part.RAM"] == "right arm"


def po_entries(path: Path) -> dict[str, str]:
    """msgid → msgstr of a .po file (enough of the format for ours: no plurals, no contexts)."""
    out: dict[str, str] = {}
    key = None
    cur: dict[str, list[str]] = {}
    for line in path.read_text(encoding="utf-8").splitlines() + [""]:
        if line.startswith(("msgid ", "msgstr ")):
            key, rest = line.split(" ", 1)
            cur[key] = [rest]
        elif line.startswith('"') and key:
            cur[key].append(line)
        elif not line.strip():
            if "msgid" in cur and "msgstr" in cur:
                mid = "".join(json.loads(s) for s in cur["msgid"])
                if mid:
                    out[mid] = "".join(json.loads(s) for s in cur["msgstr"])
            cur, key = {}, None
    return out


def test_the_compiled_catalogue_matches_the_po_file_and_is_complete():
    assert "#, fuzzy" not in (LOCALE / "django.po").read_text(encoding="utf-8")
    po = po_entries(LOCALE / "django.po")
    with open(LOCALE / "django.mo", "rb") as f:
        mo = GNUTranslations(f)
    assert all(po.values()), [k for k, v in po.items() if not v]
    stale = {k: v for k, v in po.items() if mo.gettext(k) != v}
    assert not stale, f"django.mo is stale; run compilemessages in backend/web: {list(stale)[:5]}"
    with translation.override("en"):
        english = [str(v) for v in MESSAGES.values()]
    assert not [m for m in english if m not in po], "run makemessages: new script messages"


@pytest.mark.django_db
def test_a_notation_page_is_a_shell_whatever_the_notation():
    r = Client().get("/notations/00000000-0000-0000-0000-000000000000/")
    assert r.status_code == 200
    assert b'data-notation-id="00000000-0000-0000-0000-000000000000"' in r.content
    assert b"web/js/pages/notation.js" in r.content and b"web/css/notation.css" in r.content
    assert Client().get("/notations/not-a-uuid/").status_code == 404


# --- cap-small: error pages, the favicon, the language menu ---------------------------


@pytest.mark.django_db
@pytest.mark.parametrize(
    ("lang", "heading"), [("en", "Page not found"), ("ja", "ページが見つかりません")]
)
def test_a_missing_page_is_styled_in_the_visitors_language_and_the_api_keeps_json(lang, heading):
    c = Client()
    c.cookies["django_language"] = lang
    r = c.get("/captures/not-a-uuid/")
    html = r.content.decode()
    assert r.status_code == 404 and f'<html lang="{lang}">' in html
    assert heading in html and 'data-status="404"' in html and "web/css/app.css" in html
    api = c.get("/api/no-such-thing/")
    assert api.status_code == 404 and api["Content-Type"] == "application/json"
    assert api.json()["detail"].startswith("no such endpoint or record")


@pytest.mark.parametrize(("lang", "heading"), [("en", "Server error"), ("ja", "サーバーエラー")])
def test_a_server_error_page_is_styled_in_the_visitors_language_and_the_api_keeps_json(
    rf, lang, heading
):
    from archive.errors import server_error

    with translation.override(lang):
        page = server_error(rf.get("/captures/"))
        api = server_error(rf.get("/api/captures/"))
    html = page.content.decode()
    assert page.status_code == 500 and heading in html and 'data-status="500"' in html
    assert api.status_code == 500 and json.loads(api.content)["detail"].startswith("internal error")


@pytest.mark.django_db
def test_every_page_names_the_favicon_and_favicon_ico_leads_to_it():
    html = Client().get("/").content.decode()
    assert '<link rel="icon" href="/static/web/favicon.svg" type="image/svg+xml">' in html
    r = Client().get("/favicon.ico")
    assert r.status_code == 302 and r["Location"] == "/static/web/favicon.svg"
    icon = Client().get(r["Location"])
    assert icon.status_code == 200
    icon.close()


@pytest.mark.django_db
def test_the_language_menu_names_each_language_in_its_own_language():
    c = Client()
    c.cookies["django_language"] = "ja"
    html = c.get("/").content.decode()
    assert '<option value="en" lang="en">English</option>' in html
    assert '<option value="ja" lang="ja" selected>日本語</option>' in html
    assert "英語" not in html


@pytest.mark.django_db
def test_the_api_docs_page_loads_swagger_ui_from_our_static_files():
    html = Client().get("/api/docs/").content.decode()
    sources = re.findall(r'<(?:script|link)[^>]+(?:src|href)="([^"]+)"', html)
    assert any("drf_spectacular_sidecar/swagger-ui-dist/swagger-ui-bundle.js" in s for s in sources)
    assert all(s.startswith(("/", "#")) for s in sources), sources  # nothing from elsewhere
    assert '"validatorUrl": null' in html  # no badge fetched from validator.swagger.io


def test_each_server_text_pattern_matches_what_the_server_says_and_fills_its_template():
    from web.messages import SERVER_TEXTS

    said = [  # texts the core and the API send, as they send them
        "no joint or marker is mapped to head",
        "no joint or marker is mapped to right_foot or left_foot: marker map 'x' has no"
        " right_foot or left_foot point (or none of its markers is in the file); name it",
        "the waist root has no valid sample",
        "rhand (right_hand) has no valid sample",
        "the run has no boundaries for this part",
        "take.bvh: the same bytes were uploaded before as capture 0b7e",
        "13_29.amc: an AMC motion file needs its ASF skeleton (field 'asf')",
        "86.asf: an ASF file is a skeleton only; upload the AMC motion file, with this ASF in"
        " the field 'asf'",
        "big.bvh: 20 bytes is over the limit of 10 bytes",
        "take.txt: unsupported file type '.txt'; expected one of .amc, .bvh, .c3d, .csv",
    ]
    patterns = [(re.compile(p), str(t)) for p, t in SERVER_TEXTS]
    for text in said:
        hit = next(((rx, t) for rx, t in patterns if rx.match(text)), None)
        assert hit, f"no server text pattern for {text!r}"
    for rx, template in patterns:
        used = {int(n) for n in re.findall(r"\{(\d)\}", template)}
        assert used <= set(range(1, rx.groups + 1)), (rx.pattern, template)
    with translation.override("ja"):
        ja = [str(t) for _, t in SERVER_TEXTS]
    assert all(re.search(r"[\u3040-\u30ff\u4e00-\u9fff]", t) for t in ja), "every one in Japanese"

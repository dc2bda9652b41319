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

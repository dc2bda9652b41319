"""The symbol pages Django serves (no browser): the primitive library, the suggestion
gallery (login), a symbol's page (a shell whatever the symbol), in both languages."""

from __future__ import annotations

import pytest
from django.test import Client

from tests.web.test_pages import catalogue_of
from web.messages import MESSAGES


@pytest.mark.django_db
def test_the_primitive_library_is_in_the_main_nav_beside_the_captures_library():
    html = Client().get("/").content.decode()
    assert 'href="/primitives/"' in html and 'href="/symbols/suggest/"' in html
    r = Client().get("/primitives/")
    assert r.status_code == 200
    page = r.content.decode()
    assert "web/js/pages/primitives.js" in page and "web/css/symbols.css" in page
    assert 'href="/primitives/" aria-current="page"' in page
    assert set(catalogue_of(page)) == set(MESSAGES)
    for field in (
        "part",
        "symbol",
        "genre",
        "performer",
        "capture",
        "min_duration",
        "max_duration",
    ):
        assert f'name="{field}"' in page, field


@pytest.mark.django_db
def test_the_gallery_needs_a_login_and_comes_back_after_it(django_user_model):
    django_user_model.objects.create_user("curator", password="pw-curator")
    c = Client()
    r = c.get("/symbols/suggest/")
    assert r.status_code == 302 and r["Location"] == "/accounts/login/?next=/symbols/suggest/"
    c.login(username="curator", password="pw-curator")
    r = c.get("/symbols/suggest/")
    assert r.status_code == 200 and b"web/js/pages/suggestions.js" in r.content


@pytest.mark.django_db
def test_a_symbol_page_is_a_shell_whatever_the_symbol():
    # the API decides who sees a symbol: a private or missing one is its 404 in the script
    r = Client().get("/symbols/00000000-0000-0000-0000-000000000000/")
    assert r.status_code == 200
    assert b'data-symbol-id="00000000-0000-0000-0000-000000000000"' in r.content
    assert Client().get("/symbols/not-a-uuid/").status_code == 404


@pytest.mark.django_db
def test_the_symbol_pages_speak_japanese():
    c = Client()
    c.post("/i18n/setlang/", {"language": "ja", "next": "/"})
    lib = c.get("/primitives/").content.decode()
    assert "基本動作ライブラリ" in lib and "舞踊符を提案" in lib
    cat = catalogue_of(lib)
    assert cat["gallery.confirm"] == "舞踊符として確定"
    assert cat["similar.heading"] == "類似する基本動作"
    sym = c.get("/symbols/00000000-0000-0000-0000-000000000000/").content.decode()
    assert "履歴" in sym and "タイトル（日本語）" in sym

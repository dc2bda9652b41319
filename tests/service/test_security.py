"""Security review: every URL pattern of the site, walked from the resolver, and a private
capture (its runs, primitives, curves, scores, files and motion) invisible through each
to another user and to anonymous visitors.

"Invisible" is checked strictly: for someone who may not see it, a private record's URL
answers exactly what the URL of a record that does not exist answers (same status, same
body), so nothing tells them it is there; for another user that is a 404, never a 403.

A new URL pattern fails ``test_every_url_pattern_is_classified`` until it is added to
``ROUTES`` below with what it shows: future symbols, notations and exports endpoints
must say here whose records they serve, and the tests then check them.
"""

from __future__ import annotations

import json
import re
import uuid
from collections.abc import Iterator
from typing import Any

import pytest
from django.core.cache import cache
from django.urls import URLPattern, URLResolver, get_resolver
from rest_framework.throttling import SimpleRateThrottle

from archive.models import Capture, Primitive, SegmentationRun
from archive.runs import create_manual_run
from tests.service.conftest import client_for
from tests.service.test_api import make_capture, run_now

pytestmark = pytest.mark.django_db

# What each pattern serves (format-suffix variants, `.json`, are listed with their base):
#   capture   a capture's own URL ({pk} = the capture)
#   run       a run's own URL ({pk} = the run)
#   list      a list of records (filters must not reveal private ones)
#   capture set  records of the captures named in `?capture=` (one it may not see is left
#             out, as one that does not exist)
#   map       a named marker map's own URL ({pk} = the map)
#   map list  the list of named marker maps
#   symbol    a Buyo-fu symbol's own URL ({pk} = the symbol)
#   symbol list  the list of symbols
#   suggestion   a suggestion's own URL ({pk} = the suggestion; its owner's only)
#   suggestion list  the reader's own suggestions
#   primitive a primitive's own URL ({pk} = the primitive; seen as its capture is)
#   job       an archive export's or import's own URL ({pk} = the job; its requester's only)
#   job list  the requester's own exports or imports (POST starts one)
#   notation  a notation's own URL ({pk} = the notation, 舞踊譜)
#   notation list  the list of notations, and drafting one from a capture
#   page      an HTML page of the site (a shell: the scripts fetch the API)
#   none      serves no archive record (schema, docs, sign-in, static files, languages)
# Patterns under admin/ are Django's admin (staff only) and are checked by one rule.
ROUTES: dict[str, str] = {
    "api/": "none",
    "api/{format}": "none",
    "api/schema/": "none",
    "api/docs/": "none",
    "api/auth/token/": "none",
    "api/captures/": "list",
    "api/captures.{format}": "list",
    "api/captures/pose-strips/": "capture set",
    "api/captures/pose-strips.{format}": "capture set",
    "api/captures/{pk}/": "capture",
    "api/captures/{pk}.{format}": "capture",
    "api/captures/{pk}/file/": "capture",
    "api/captures/{pk}/file.{format}": "capture",
    "api/captures/{pk}/motion/": "capture",
    "api/captures/{pk}/motion.{format}": "capture",
    "api/captures/{pk}/runs/": "capture",
    "api/captures/{pk}/runs.{format}": "capture",
    "api/captures/{pk}/report/": "capture",
    "api/captures/{pk}/poses/": "capture",
    "api/captures/{pk}/poses.{format}": "capture",
    "api/captures/{pk}/report.{format}": "capture",
    "api/captures/{pk}/markers/": "capture",
    "api/captures/{pk}/marker-map/": "capture",
    "api/runs/{pk}/": "run",
    "api/runs/{pk}.{format}": "run",
    "api/runs/{pk}/cancel/": "run",
    "api/runs/{pk}/cancel.{format}": "run",
    "api/runs/{pk}/curves/": "run",
    "api/runs/{pk}/curves.{format}": "run",
    "api/runs/{pk}/boundaries/": "run",
    "api/runs/{pk}/boundaries.{format}": "run",
    "api/runs/{pk}/primitives/": "run",
    "api/runs/{pk}/primitives.{format}": "run",
    "api/runs/{pk}/score/": "run",
    "api/runs/{pk}/score.{format}": "run",
    "api/primitives/": "list",
    "api/primitives.{format}": "list",
    "api/marker-maps/": "map list",
    "api/marker-maps.{format}": "map list",
    "api/marker-maps/{pk}/": "map",
    "api/marker-maps/{pk}.{format}": "map",
    "api/marker-maps/{pk}/download/": "map",
    "api/marker-maps/{pk}/download.{format}": "map",
    "api/primitives/{pk}/similar/": "primitive",
    "api/symbols/": "symbol list",
    "api/symbols/{pk}/": "symbol",
    "api/symbols/{pk}/members/": "symbol",
    "api/symbols/{pk}/split/": "symbol",
    "api/symbols/{pk}/merge/": "symbol",
    "api/symbols/{pk}/history/": "symbol",
    "api/suggestions/": "suggestion list",
    "api/suggestions/{pk}/": "suggestion",
    "api/suggestions/{pk}/cancel/": "suggestion",
    "api/suggestions/{pk}/confirm/": "suggestion",
    "api/archive-schema/": "none",
    "api/exports/": "job list",
    "api/exports.{format}": "job list",
    "api/exports/{pk}/": "job",
    "api/exports/{pk}.{format}": "job",
    "api/exports/{pk}/cancel/": "job",
    "api/exports/{pk}/cancel.{format}": "job",
    "api/exports/{pk}/download/": "job",
    "api/exports/{pk}/download.{format}": "job",
    "api/imports/": "job list",
    "api/imports.{format}": "job list",
    "api/imports/{pk}/": "job",
    "api/imports/{pk}.{format}": "job",
    "api/imports/{pk}/cancel/": "job",
    "api/imports/{pk}/cancel.{format}": "job",
    "api/notations/": "notation list",
    "api/notations.{format}": "notation list",
    "api/notations/transcribe/": "notation list",
    "api/notations/palette/": "notation list",
    "api/notations/palette.{format}": "notation list",
    "api/notations/transcribe.{format}": "notation list",
    "api/notations/{pk}/": "notation",
    "api/notations/{pk}.{format}": "notation",
    "api/notations/{pk}/motion/": "notation",
    "api/notations/{pk}/motion.{format}": "notation",
    "api/notations/{pk}/bvh/": "notation",
    "api/notations/{pk}/bvh.{format}": "notation",
    "notations/{notation_id}/": "page",
    "": "page",
    "upload/": "page",
    "archives/": "page",
    "captures/{capture_id}/": "page",
    "primitives/": "page",
    "symbols/suggest/": "page",
    "symbols/{symbol_id}/": "page",
    "i18n/setlang/": "none",
    "static/{path}": "none",
    "favicon.ico": "none",
    "accounts/login/": "none",
    "accounts/logout/": "none",
    "accounts/password_change/": "none",
    "accounts/password_change/done/": "none",
    "accounts/password_reset/": "none",
    "accounts/password_reset/done/": "none",
    "accounts/reset/{uidb64}/{token}/": "none",
    "accounts/reset/done/": "none",
}
SECRET_TITLE = "Secret kata 秘伝"
SECRET_PERFORMER = "Hidden Performer"


def _walk(resolver: URLResolver, prefix: str = "") -> Iterator[tuple[str, URLPattern]]:
    for p in resolver.url_patterns:
        if isinstance(p, URLResolver):
            yield from _walk(p, prefix + str(p.pattern))
        else:
            yield prefix + str(p.pattern), p


def normalize(route: str) -> str:
    """A resolver route as a readable template: regex groups and converters → {name}."""
    route = route.replace("^", "").replace("$", "")
    route = re.sub(r"\\\.\(\?P<format>[^)]*\)/\?", ".{format}", route)
    route = re.sub(r"\(\?P<(\w+)>(?:[^()]|\([^()]*\))*\)", r"{\1}", route)
    route = re.sub(r"<(?:\w+:)?(\w+)>", r"{\1}", route)
    return route


def patterns() -> dict[str, list[URLPattern]]:
    out: dict[str, list[URLPattern]] = {}
    for route, p in _walk(get_resolver()):
        out.setdefault(normalize(route), []).append(p)
    return out


def methods_of(p: URLPattern) -> list[str]:
    actions = getattr(p.callback, "actions", None)
    cls = getattr(p.callback, "cls", None) or getattr(p.callback, "view_class", None)
    if actions:  # a view set's route: the methods it maps and allows
        allowed = set(getattr(cls, "http_method_names", actions))
        return sorted(m for m in actions if m in allowed and m not in ("head", "options"))
    if cls is not None:
        return sorted(m for m in ("get", "post", "patch", "put", "delete") if hasattr(cls, m))
    return ["get"]


def url_for(template: str, **values: str) -> str:
    values = {
        "format": "json",
        "path": "web/no-such-file.js",
        "uidb64": "MQ",
        "token": "x-y",
        "notation_id": "00000000-0000-0000-0000-000000000000",
    } | values
    return "/" + re.sub(r"\{(\w+)\}", lambda m: values[m[1]], template)


def answer(r: Any) -> tuple[int, Any]:
    """What a response tells: its status and its body (JSON parsed; files read out)."""
    if getattr(r, "streaming", False):
        return r.status_code, b"".join(r.streaming_content)
    if r.get("Content-Type", "").startswith("application/json"):
        return r.status_code, r.json()
    return r.status_code, r.content


@pytest.fixture(autouse=True)
def _no_throttling(monkeypatch):
    """This review sends hundreds of requests a minute; the limits are tested elsewhere."""
    monkeypatch.setattr(
        SimpleRateThrottle, "THROTTLE_RATES", {"anon": "100000/minute", "user": "100000/minute"}
    )
    cache.clear()


@pytest.fixture
def world(owner, other):
    """A private capture with everything under it, and a public one beside it."""
    secret, auto = make_capture(
        owner, "private", seed=11, title=SECRET_TITLE, performer_name=SECRET_PERFORMER
    )
    auto = run_now(auto)
    assert auto.status == "succeeded" and auto.curves
    manual = create_manual_run(secret, owner, {"RAM": {"boundaries": [10, 50]}})
    public, public_run = make_capture(owner, "public", seed=12, title="Open kata")
    public_run = run_now(public_run)
    primitives = {
        str(p) for p in Primitive.objects.filter(capture=secret).values_list("id", flat=True)
    }
    assert primitives
    return {
        "secret": secret,
        "auto": auto,
        "manual": manual,
        "public": public,
        "public_run": public_run,
        "primitives": primitives,
    }


def _send(client, method: str, url: str):
    if method in ("post", "patch", "put"):
        return getattr(client, method)(url, {}, format="json")
    return getattr(client, method)(url)


def unclassified() -> tuple[list[str], list[str]]:
    """URL patterns ROUTES does not name, and names in ROUTES that are no pattern."""
    found = {route for route in patterns() if not route.startswith("admin/")}
    return sorted(found - set(ROUTES)), sorted(set(ROUTES) - found)


def test_every_url_pattern_is_classified():
    new, gone = unclassified()
    assert not new, (
        "new URL patterns: say in ROUTES (tests/service/test_security.py) what they serve,"
        f" so this review covers them: {new}"
    )
    assert not gone, f"ROUTES lists patterns that no longer exist: {gone}"


def test_a_new_endpoint_is_caught_until_it_is_classified(settings):
    settings.ROOT_URLCONF = "tests.service.urls_with_a_new_endpoint"
    assert unclassified() == (["api/unclassified-things/{pk}/"], [])


@pytest.mark.parametrize("kind", ["capture", "run", "primitive"])
def test_a_private_record_answers_others_as_if_it_did_not_exist(world, owner, other, kind):
    mine, theirs, anon = client_for(owner), client_for(other), client_for()
    ids = {
        "capture": [str(world["secret"].id)],
        "run": [str(world["auto"].id), str(world["manual"].id)],
        "primitive": sorted(world["primitives"])[:2],
    }[kind]
    checked = 0
    for template, kind_of in ROUTES.items():
        if kind_of != kind:
            continue
        (pattern,) = patterns()[template]
        query = f"?against={world['manual'].id}" if "/score" in template else ""
        for record in ids:
            url = url_for(template, pk=record) + query
            missing = url_for(template, pk=str(uuid.uuid4())) + query
            for method in methods_of(pattern):
                for who, client in (("other", theirs), ("anonymous", anon)):
                    seen = answer(_send(client, method, url))
                    blank = answer(_send(client, method, missing))
                    assert seen == blank, (who, method.upper(), url, seen, blank)
                    want = {404} if who == "other" else {401, 404}
                    assert seen[0] in want, (who, method.upper(), url, seen)
                    checked += 1
            if "get" in methods_of(pattern) and record != str(world["manual"].id):
                status, body = answer(mine.get(url))
                if template == "api/captures/{pk}/markers/":  # the secret take is a BVH
                    assert status == 409 and "only a C3D capture" in body["detail"], body
                else:
                    assert status == 200, ("owner", url, status)  # it does exist
    assert checked >= (4 if kind == "primitive" else 20)
    # nothing another user sent changed or deleted anything
    secret = Capture.objects.get(pk=world["secret"].pk)
    assert secret.title == SECRET_TITLE and secret.runs.count() == 2
    assert SegmentationRun.objects.get(pk=world["auto"].pk).status == "succeeded"


def test_a_public_run_cannot_be_scored_against_a_private_manual_run(world, other):
    url = f"/api/runs/{world['public_run'].id}/score/"
    for client in (client_for(other), client_for()):
        seen = answer(client.get(f"{url}?against={world['manual'].id}"))
        blank = answer(client.get(f"{url}?against={uuid.uuid4()}"))
        assert seen[0] == blank[0] == 404
        assert str(world["manual"].id) in seen[1]["detail"]  # only the id the client sent


LIST_QUERIES = {
    "api/captures/": [
        "",
        "?owner=owner",
        "?visibility=private",
        "?search=Secret",
        "?performer=Hidden",
        "?ordering=-created_at&page_size=200",
    ],
    "api/primitives/": ["", "?capture={secret}", "?run={auto}", "?part=RAM&page_size=200"],
}


def test_lists_never_show_a_private_record_to_others(world, owner, other):
    secrets = {str(world["secret"].id), str(world["auto"].id), str(world["manual"].id)}
    secrets |= world["primitives"]
    for template, kind in ROUTES.items():
        if kind != "list":
            continue
        base = template.replace(".{format}", "/")
        for query in LIST_QUERIES[base]:
            q = query.format(secret=world["secret"].id, auto=world["auto"].id)
            url = url_for(template) + q
            for client in (client_for(other), client_for()):
                r = client.get(url)
                assert r.status_code == 200, (url, r.status_code)
                text = r.content.decode()
                assert not [s for s in secrets if s in text], url
                assert SECRET_TITLE not in text and SECRET_PERFORMER not in text, url
        # the owner's own list has them: the checks above are not vacuous
        query = "?owner=owner" if "captures" in base else f"?capture={world['secret'].id}"
        mine = client_for(owner).get(url_for(template) + query + "&page_size=200").json()
        listed = {item["id"] for item in mine["results"]}
        assert listed & secrets, template


def test_a_capture_set_leaves_out_a_private_capture_as_if_it_did_not_exist(world, owner, other):
    secret, missing = str(world["secret"].id), str(uuid.uuid4())
    checked = 0
    for template, kind in ROUTES.items():
        if kind != "capture set":
            continue
        url = url_for(template)
        for client in (client_for(other), client_for()):
            seen = client.get(f"{url}?capture={secret}")
            blank = client.get(f"{url}?capture={missing}")
            assert seen.status_code == blank.status_code == 200, url
            assert seen.json() == blank.json() == {"results": {}}, url
            text = seen.content.decode()
            assert SECRET_TITLE not in text and SECRET_PERFORMER not in text, url
            checked += 1
        mine = client_for(owner).get(f"{url}?capture={secret}").json()
        assert list(mine["results"]) == [secret], url  # it is there for its owner
    assert checked >= 2


def test_pages_and_the_other_routes_show_no_private_record(world, other):
    secret_id = str(world["secret"].id)
    for template, kind in ROUTES.items():
        if kind not in ("page", "none"):
            continue
        url = url_for(template, capture_id=secret_id, symbol_id=secret_id)
        for client in (client_for(other), client_for()):
            r = client.get(url)
            assert r.status_code < 500, (url, r.status_code)
            _, body = answer(r)
            text = body if isinstance(body, bytes) else json.dumps(body).encode()
            assert SECRET_TITLE.encode() not in text and SECRET_PERFORMER.encode() not in text, url
            assert b"take11.bvh" not in text, url
            assert str(world["auto"].id).encode() not in text, url


def test_every_admin_pattern_is_for_staff_only(world, other):
    secret_id = str(world["secret"].id)
    admin = [t for t in patterns() if t.startswith("admin/")]
    assert len(admin) > 20
    for template in admin:
        url = url_for(
            template,
            object_id=secret_id,
            content_type_id="1",
            id="1",
            app_label="archive",
            url="archive/capture/",
        )
        for client in (client_for(other), client_for()):
            r = client.get(url)
            if template == "admin/login/":
                assert r.status_code in (200, 302), (url, r.status_code)  # the form itself
            else:
                assert r.status_code in (302, 404, 405), (url, r.status_code)
            if r.status_code == 302:  # to the admin's login (logout: to the index, which does)
                assert r["Location"].startswith("/admin/"), (url, r["Location"])
            assert SECRET_TITLE.encode() not in r.content, url


def test_a_private_marker_map_answers_others_as_if_it_did_not_exist(owner, other):
    from archive.marker_maps import save_named_map

    secret = save_named_map(
        owner,
        {"name": "secret-map", "description": SECRET_TITLE, "points": {"head": ["HEAD"]}},
        visibility="private",
    )
    mine, theirs, anon = client_for(owner), client_for(other), client_for()
    checked = 0
    for template, kind in ROUTES.items():
        if kind != "map":
            continue
        (pattern,) = patterns()[template]
        url, missing = url_for(template, pk=str(secret.id)), url_for(template, pk=str(uuid.uuid4()))
        for method in methods_of(pattern):
            for who, client in (("other", theirs), ("anonymous", anon)):
                seen = answer(_send(client, method, url))
                blank = answer(_send(client, method, missing))
                assert seen == blank, (who, method.upper(), url, seen, blank)
                want = {404} if who == "other" else {401, 404}
                assert seen[0] in want, (who, method.upper(), url, seen)
                checked += 1
        assert mine.get(url).status_code == 200, url  # it does exist
    assert checked >= 10
    for template, kind in ROUTES.items():
        if kind != "map list":
            continue
        for query in ("", "?search=secret", "?ordering=name"):
            for client in (theirs, anon):
                r = client.get(url_for(template) + query)
                assert r.status_code == 200, (template, query, r.status_code)
                text = r.content.decode()
                assert str(secret.id) not in text and SECRET_TITLE not in text, (template, query)
        assert str(secret.id) in mine.get(url_for(template)).content.decode(), template
    secret.refresh_from_db()
    assert secret.description == SECRET_TITLE and secret.visibility == "private"


def test_an_archive_job_answers_others_as_if_it_did_not_exist(world, owner, other, tmp_path):
    """Exports and imports are their requester's: to anyone else every method of every
    job URL answers exactly as for a job that does not exist, and lists leave them out."""
    from exchange.export import build_archive, start_export
    from exchange.models import Export, Import

    export = start_export(owner, [str(world["secret"].id)])
    path = tmp_path / "a.zip"
    build_archive(owner, [world["secret"].id], path)
    Export.objects.filter(pk=export.pk).update(status="succeeded", archive="exports/none.zip")
    job = Import.objects.create(owner=owner, kind="archive", original_name="a.zip")
    ids = {"exports": str(export.id), "imports": str(job.id)}
    checked = 0
    for template, kind in ROUTES.items():
        if kind != "job":
            continue
        base = template.split("/")[1]
        for p in patterns()[template]:
            for method in methods_of(p):
                real = url_for(template, pk=ids[base])
                missing = url_for(template, pk=str(uuid.uuid4()))
                for client in (client_for(other), client_for()):
                    got = answer(_send(client, method, real))
                    none = answer(_send(client, method, missing))
                    assert got == none, (method, real, got, none)
                    assert got[0] in (401, 404, 405), (method, real, got)
                    checked += 1
    assert checked >= 16
    # and the owner does see them (the checks above are not vacuous)
    assert client_for(owner).get(f"/api/exports/{export.id}/").status_code == 200
    assert client_for(owner).get(f"/api/imports/{job.id}/").status_code == 200
    for template, kind in ROUTES.items():
        if kind != "job list" or "{format}" in template:
            continue
        body = client_for(other).get(url_for(template)).json()
        assert body["results"] == [], template
        mine = client_for(owner).get(url_for(template)).json()
        assert {r["id"] for r in mine["results"]} & set(ids.values()), template


def test_an_export_of_a_capture_one_cannot_read_answers_as_a_missing_one(world, other):
    secret = client_for(other).post(
        "/api/exports/", {"captures": [str(world["secret"].id)]}, format="json"
    )
    missing = client_for(other).post(
        "/api/exports/", {"captures": [str(uuid.uuid4())]}, format="json"
    )
    assert secret.status_code == missing.status_code == 400
    assert secret.json()["field"] == missing.json()["field"] == "captures[0]"
    assert secret.json()["detail"].startswith("captures[0]: no capture with id")
    assert SECRET_TITLE not in secret.content.decode()


def test_a_private_notation_answers_others_as_if_it_did_not_exist(world, owner, other):
    from notations.models import Notation, NotationItem
    from symbols.models import Symbol, SymbolMember

    prim = Primitive.objects.filter(capture=world["public"], part="LG").first()
    sym = Symbol.objects.create(owner=owner, part="LG", code="LG-x", exemplar=prim)
    SymbolMember.objects.create(symbol=sym, primitive=prim)
    secret = Notation.objects.create(owner=owner, title=SECRET_TITLE, visibility="private")
    NotationItem.objects.create(notation=secret, part="LG", start=0, length=30, symbol=sym)
    mine, theirs, anon = client_for(owner), client_for(other), client_for()
    checked = 0
    for template, kind in ROUTES.items():
        if kind != "notation":
            continue
        (pattern,) = patterns()[template]
        url, missing = url_for(template, pk=str(secret.id)), url_for(template, pk=str(uuid.uuid4()))
        for method in methods_of(pattern):
            for who, client in (("other", theirs), ("anonymous", anon)):
                seen = answer(_send(client, method, url))
                blank = answer(_send(client, method, missing))
                assert seen == blank, (who, method.upper(), url, seen, blank)
                want = {404} if who == "other" else {401, 404}
                assert seen[0] in want, (who, method.upper(), url, seen)
                checked += 1
        assert mine.get(url).status_code == 200, url  # it does exist
    assert checked >= 10
    assert Notation.objects.get(pk=secret.pk).title == SECRET_TITLE
    for template, kind in ROUTES.items():
        if kind != "notation list" or "transcribe" in template or "palette" in template:
            continue
        for query in ("", "?search=Secret", "?mine=true", "?ordering=title"):
            for client in (theirs, anon):
                text = client.get(url_for(template) + query).content.decode()
                assert str(secret.id) not in text and SECRET_TITLE not in text, query
        assert str(secret.id) in mine.get(url_for(template)).content.decode()
    # drafting from a private capture: the same answer as from a missing one
    for client in (theirs,):
        seen = answer(
            client.post(
                "/api/notations/transcribe/", {"capture": str(world["secret"].id)}, format="json"
            )
        )
        blank = answer(
            client.post("/api/notations/transcribe/", {"capture": str(uuid.uuid4())}, format="json")
        )
        assert seen == blank and seen[0] == 400


def _symbol_world(world, owner):
    """A private symbol of the owner's (a secret primitive its exemplar), and a
    suggestion of the owner's over the secret capture, finished by the worker's code."""
    from archive import jobs
    from symbols.models import Suggestion
    from symbols.services import create_symbol
    from symbols.suggestions import execute_suggestion, start_suggestion

    members = sorted(
        str(p)
        for p in Primitive.objects.filter(capture=world["secret"], part="RAM").values_list(
            "id", flat=True
        )
    )
    symbol = create_symbol(owner, "RAM", members[:2], visibility="private", title_en=SECRET_TITLE)
    suggestion = start_suggestion(owner, "RAM", [str(world["secret"].id), str(world["public"].id)])
    assert jobs.claim(Suggestion, suggestion.id, "test-worker")
    assert execute_suggestion(str(suggestion.id), "test-worker") == "succeeded"
    return symbol, suggestion


@pytest.mark.parametrize("kind", ["symbol", "suggestion"])
def test_a_private_symbol_or_a_suggestion_answers_others_as_if_it_did_not_exist(
    world, owner, other, kind
):
    symbol, suggestion = _symbol_world(world, owner)
    record = str({"symbol": symbol.id, "suggestion": suggestion.id}[kind])
    mine, theirs, anon = client_for(owner), client_for(other), client_for()
    checked = 0
    for template, kind_of in ROUTES.items():
        if kind_of != kind:
            continue
        (pattern,) = patterns()[template]
        url, missing = url_for(template, pk=record), url_for(template, pk=str(uuid.uuid4()))
        for method in methods_of(pattern):
            for who, client in (("other", theirs), ("anonymous", anon)):
                seen = answer(_send(client, method, url))
                blank = answer(_send(client, method, missing))
                assert seen == blank, (who, method.upper(), url, seen, blank)
                want = {404} if who == "other" else {401, 404}
                assert seen[0] in want, (who, method.upper(), url, seen)
                checked += 1
            if "get" in methods_of(pattern):
                assert mine.get(url).status_code == 200, url  # it does exist
    assert checked >= (12 if kind == "symbol" else 6)
    symbol.refresh_from_db()
    assert symbol.title_en == SECRET_TITLE and symbol.members.count() == 2
    suggestion.refresh_from_db()
    assert suggestion.status == "succeeded"


def test_symbol_and_suggestion_lists_never_show_a_private_record_to_others(world, owner, other):
    symbol, suggestion = _symbol_world(world, owner)
    secrets = {str(symbol.id), str(suggestion.id)} | world["primitives"]
    queries = {
        "symbol list": ["", "?q=Secret", "?part=RAM", f"?capture={world['secret'].id}"],
        "suggestion list": [""],
    }
    for template, kind in ROUTES.items():
        if kind not in queries:
            continue
        for query in queries[kind]:
            for client in (client_for(other), client_for()):
                r = client.get(url_for(template) + query)
                assert r.status_code in (200, 401), (template, query, r.status_code)
                text = r.content.decode()
                assert not [s for s in secrets if s in text], (template, query)
                assert SECRET_TITLE not in text, (template, query)
        text = client_for(owner).get(url_for(template)).content.decode()
        assert str(symbol.id) in text or str(suggestion.id) in text, template  # not vacuous

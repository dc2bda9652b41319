"""The symbols app on the real database: symbols and their history, the permissions that
follow the captures, suggestions run in-process with the worker's code, similar
primitives through the index. (The real worker: test_symbols_worker.py.)"""

from __future__ import annotations

import copy
import uuid

import numpy as np
import pytest

from archive.models import Primitive
from archive.runs import create_manual_run
from buyofu.symbols import similar_distance
from symbols.models import Shape, SimilarIndex, Suggestion, Symbol, SymbolEvent
from symbols.shapes import load_shapes
from symbols.similar import index_run
from symbols.suggestions import execute_suggestion
from tests.service.conftest import client_for
from tests.service.test_api import make_capture, run_now

pytestmark = pytest.mark.django_db

PART = "RAM"


def described(user, visibility, seed, **meta):
    """A capture whose current run succeeded and was described and indexed, as the
    worker does after a run."""
    capture, run = make_capture(user, visibility, seed=seed, **meta)
    run = run_now(run)
    assert run.status == "succeeded"
    index_run(str(run.id))
    return capture, run


@pytest.fixture
def takes(owner):
    out = [
        described(owner, "public", seed, title=f"Kata {seed}", performer_romanized="Yamada Taro")
        for seed in (21, 22, 23)
    ]
    return out


def prims(capture, part=PART):
    return [
        str(p)
        for p in Primitive.objects.filter(capture=capture, part=part)
        .order_by("index")
        .values_list("pk", flat=True)
    ]


def kinds(symbol_id):
    return [e.kind for e in SymbolEvent.objects.filter(symbol_uuid=symbol_id).order_by("at", "id")]


def start_and_run(client, captures, **extra):
    r = client.post(
        "/api/suggestions/",
        {"part": PART, "captures": [str(c.id) for c in captures], **extra},
        format="json",
    )
    assert r.status_code == 202, r.json()
    sid = r.json()["id"]
    from archive import jobs

    assert jobs.claim(Suggestion, sid, "test-worker")
    assert execute_suggestion(sid, "test-worker") == "succeeded", Suggestion.objects.get(
        pk=sid
    ).error
    return client.get(f"/api/suggestions/{sid}/").json()


# --- symbols and their history -----------------------------------------------------


def test_a_symbol_made_by_hand_gets_a_derived_code_and_a_created_event(owner, takes):
    (capture, _run), *_ = takes
    members = prims(capture)[:3]
    r = client_for(owner).post(
        "/api/symbols/",
        {"part": PART, "members": members, "title_ja": "突き", "title_en": "Thrust"},
        format="json",
    )
    assert r.status_code == 201, r.json()
    body = r.json()
    stem = f"0-Yamada_Taro-00000000-Kata_{capture.title.split()[-1]}-{str(capture.id)[:8]}"
    assert body["code"] == f"{stem}-0001", body["code"]
    assert body["n_members"] == 3 and body["exemplar"]["id"] == members[0]
    assert body["owner"] == "owner" and body["code_edited"] is False
    assert kinds(body["id"]) == ["created", "member_added"]
    # the next symbol from the same take counts on
    r2 = client_for(owner).post(
        "/api/symbols/", {"part": PART, "members": prims(capture)[3:4]}, format="json"
    )
    assert r2.json()["code"] == f"{stem}-0002"
    # and primitives now name their symbol
    listed = client_for(owner).get(f"/api/primitives/?capture={capture.id}&part={PART}").json()
    by_id = {p["id"]: p for p in listed["results"]}
    assert by_id[members[0]]["symbol"] == {"id": body["id"], "code": body["code"]}
    assert by_id[members[0]]["capture_title"] == capture.title


def test_the_history_records_every_operation(owner, takes):
    c = client_for(owner)
    (a, _), (b, _), _ = takes
    pa, pb = prims(a), prims(b)
    assert len(pa) >= 4 and len(pb) >= 2
    s1 = c.post("/api/symbols/", {"part": PART, "members": pa[:4]}, format="json").json()
    s2 = c.post("/api/symbols/", {"part": PART, "members": pb[:2]}, format="json").json()
    # renamed (code and title), edited (description)
    r = c.patch(
        f"/api/symbols/{s1['id']}/",
        {"code": "1.6.40-yamada-20250101-kata-show1-0001", "title_ja": "払い"},
        format="json",
    )
    assert r.status_code == 200 and r.json()["code_edited"] is True
    r = c.patch(f"/api/symbols/{s1['id']}/", {"description_en": "a sweep"}, format="json")
    assert r.status_code == 200
    # members added (one moved from s2) and removed
    r = c.post(
        f"/api/symbols/{s1['id']}/members/", {"add": [pb[0]], "remove": [pa[3]]}, format="json"
    )
    assert r.status_code == 200 and r.json()["n_members"] == 4, r.json()
    # split, then merge back
    r = c.post(
        f"/api/symbols/{s1['id']}/split/",
        {"members": [pa[2], pb[0]], "title_en": "half"},
        format="json",
    )
    assert r.status_code == 201, r.json()
    s3 = r.json()
    r = c.post(f"/api/symbols/{s1['id']}/merge/", {"other": s3["id"]}, format="json")
    assert r.status_code == 200 and r.json()["n_members"] == 4
    assert c.get(f"/api/symbols/{s3['id']}/").status_code == 404  # merged away
    assert c.delete(f"/api/symbols/{s2['id']}/").status_code == 204

    h1 = c.get(f"/api/symbols/{s1['id']}/history/").json()
    assert [e["kind"] for e in h1] == [
        "created",
        "member_added",
        "renamed",
        "edited",
        "member_removed",
        "member_added",
        "split",
        "merged",
    ]
    assert all(e["actor"] == "owner" and e["at"] for e in h1)
    renamed = h1[2]["data"]["changes"]
    assert renamed["code"][1] == "1.6.40-yamada-20250101-kata-show1-0001"
    assert renamed["title_ja"] == ["", "払い"]
    assert h1[5]["data"]["moved_from"] == {s2["id"]: [pb[0]]}
    assert set(h1[6]["data"]["primitives"]) == {pa[2], pb[0]} and h1[6]["data"]["into"] == s3["id"]
    assert h1[7]["data"]["other"] == s3["id"]
    # the symbols merged away or deleted keep their history
    assert kinds(s3["id"]) == ["split", "merged"]
    # s2 lost its exemplar to s1: the next member took its place (edited)
    assert kinds(s2["id"]) == ["created", "member_added", "member_removed", "edited", "deleted"]
    assert Symbol.objects.filter(pk=s2["id"]).count() == 0


def test_a_primitive_belongs_to_at_most_one_symbol(owner, takes):
    c = client_for(owner)
    p = prims(takes[0][0])
    s1 = c.post("/api/symbols/", {"part": PART, "members": p[:2]}, format="json").json()
    s2 = c.post("/api/symbols/", {"part": PART, "members": [p[1], p[2]]}, format="json").json()
    assert c.get(f"/api/symbols/{s1['id']}/").json()["n_members"] == 1  # p[1] moved
    assert s2["n_members"] == 2
    members = c.get(f"/api/symbols/{s1['id']}/members/").json()["results"]
    assert [m["id"] for m in members] == [p[0]]


def test_primitives_filter_by_symbol_genre_and_performer(owner, other, takes):
    (a, _), (b, _), _ = takes
    b.genre, b.performer_name = "1.6.40", "山田"
    b.save()
    c = client_for(owner)
    s = c.post(
        "/api/symbols/",
        {"part": PART, "members": prims(a)[:2] + prims(b)[:1], "visibility": "private"},
        format="json",
    ).json()
    listed = c.get(f"/api/primitives/?symbol={s['id']}").json()["results"]
    assert {p["id"] for p in listed} == set(prims(a)[:2] + prims(b)[:1])
    # a private symbol filters to nothing for another user, as a missing one does
    assert client_for(other).get(f"/api/primitives/?symbol={s['id']}").json()["count"] == 0
    assert c.get(f"/api/primitives/?symbol={uuid.uuid4()}").json()["count"] == 0
    genre = c.get("/api/primitives/?genre=1.6&page_size=200").json()["results"]
    assert genre and {p["capture"] for p in genre} == {str(b.id)}
    who = c.get("/api/primitives/?performer=山田&page_size=200").json()["results"]
    assert {p["capture"] for p in who} == {str(b.id)}


def test_bad_symbol_input_names_the_field(owner, other, takes):
    c = client_for(owner)
    p = prims(takes[0][0])
    lg = prims(takes[0][0], "LG")
    cases = [
        ({"part": "XX", "members": p[:1]}, "part"),
        ({"part": PART, "members": []}, "members"),
        ({"part": PART, "members": [str(uuid.uuid4())]}, "members.0"),
        ({"part": PART, "members": [p[0], p[0]]}, "members.1"),
        ({"part": PART, "members": lg[:1]}, "members.0"),
        ({"part": PART, "members": p[:2], "exemplar": p[3]}, "exemplar"),
        ({"part": PART, "members": p[:1], "code": "no dashes"}, "code"),
        ({"part": PART, "members": ["nope"]}, "members.0"),
    ]
    for body, field in cases:
        r = c.post("/api/symbols/", body, format="json")
        assert r.status_code == 400, (body, r.json())
        assert r.json()["field"] == field, (body, r.json())
    assert Symbol.objects.count() == 0  # nothing half-written
    s = c.post("/api/symbols/", {"part": PART, "members": p[:2]}, format="json").json()
    r = c.post(f"/api/symbols/{s['id']}/split/", {"members": p[:2]}, format="json")
    assert r.status_code == 409  # a split leaves at least one member
    r = c.post(f"/api/symbols/{s['id']}/merge/", {"other": s["id"]}, format="json")
    assert r.status_code == 400 and r.json()["field"] == "other"
    # another user may read an internal symbol, not change it
    assert client_for(other).get(f"/api/symbols/{s['id']}/").status_code == 200
    r = client_for(other).patch(f"/api/symbols/{s['id']}/", {"title_en": "x"}, format="json")
    assert r.status_code == 404
    assert client_for().get(f"/api/symbols/{s['id']}/").status_code == 404  # internal


def test_japanese_messages_for_bad_input(owner, takes):
    c = client_for(owner)
    r = c.post(
        "/api/symbols/", {"part": "XX", "members": []}, format="json", HTTP_ACCEPT_LANGUAGE="ja"
    )
    assert r.status_code == 400
    assert "部位" in r.json()["detail"], r.json()


# --- permissions follow the captures -----------------------------------------------


@pytest.fixture
def mixed(owner, other):
    """The owner's private take and a public one of theirs; the other user's public take."""
    secret, secret_run = described(owner, "private", 31, title="Secret 秘伝")
    public, _ = described(owner, "public", 32)
    theirs, _ = described(other, "public", 33)
    return {"secret": secret, "secret_run": secret_run, "public": public, "theirs": theirs}


def test_a_symbol_lists_only_the_members_its_reader_may_see(owner, other, mixed):
    secret, public = prims(mixed["secret"]), prims(mixed["public"])
    c = client_for(owner)
    s = c.post(
        "/api/symbols/",
        {"part": PART, "members": [secret[0], public[0], public[1]], "visibility": "public"},
        format="json",
    ).json()
    assert s["n_members"] == 3 and s["exemplar"]["id"] == secret[0]
    for client in (client_for(other), client_for()):
        body = client.get(f"/api/symbols/{s['id']}/").json()
        assert body["n_members"] == 2 and body["exemplar"] is None
        members = client.get(f"/api/symbols/{s['id']}/members/").json()["results"]
        assert {m["id"] for m in members} == {public[0], public[1]}
        listed = client.get("/api/symbols/").json()["results"]
        assert [x["n_members"] for x in listed if x["id"] == s["id"]] == [2]
        text = client.get(f"/api/symbols/?capture={mixed['secret'].id}").content.decode()
        assert s["id"] not in text  # a private capture does not even filter
    # another user cannot add a private primitive: the same answer as a missing one
    mine = (
        client_for(other)
        .post("/api/symbols/", {"part": PART, "members": prims(mixed["theirs"])[:1]}, format="json")
        .json()
    )
    url = f"/api/symbols/{mine['id']}/members/"
    seen = client_for(other).post(url, {"add": [secret[1]]}, format="json")
    blank = client_for(other).post(url, {"add": [str(uuid.uuid4())]}, format="json")
    assert seen.status_code == blank.status_code == 400
    assert seen.json()["field"] == blank.json()["field"] == "add.0"
    # nor take the owner's public primitive out of the owner's symbol
    r = client_for(other).post(url, {"add": [public[0]]}, format="json")
    assert r.status_code == 409


def test_a_private_capture_never_appears_in_another_users_suggestions(owner, other, mixed):
    ids = [str(mixed["public"].id), str(mixed["theirs"].id)]
    for capture in (mixed["secret"].id, uuid.uuid4()):
        r = client_for(other).post(
            "/api/suggestions/", {"part": PART, "captures": [*ids, str(capture)]}, format="json"
        )
        assert r.status_code == 400 and r.json()["field"] == "captures.2", r.json()
        assert str(capture) in r.json()["detail"]
    # the owner's suggestion over all three: the other user cannot read it at all
    body = start_and_run(client_for(owner), [mixed["secret"], mixed["public"], mixed["theirs"]])
    assert body["status"] == "succeeded"
    assert client_for(other).get(f"/api/suggestions/{body['id']}/").status_code == 404
    assert body["id"] not in client_for(other).get("/api/suggestions/").content.decode()
    # the other user's own suggestion never shows the secret primitives
    theirs = start_and_run(client_for(other), [mixed["public"], mixed["theirs"]])
    text = str(theirs)
    assert not [p for p in prims(mixed["secret"]) if p in text]
    # the owner's result lists the secret ones (the check above is not vacuous) ...
    listed = [m["id"] for c in body["result"]["clusters"] for m in c["members"]]
    listed += [m["id"] for m in body["result"]["unassigned"]]
    assert set(prims(mixed["secret"])) <= set(listed)
    assert set(prims(mixed["theirs"])) <= set(listed)


def test_similar_lists_never_show_a_private_capture_to_others(owner, other, mixed):
    public = prims(mixed["public"])
    secret = set(prims(mixed["secret"]))
    url = f"/api/primitives/{public[0]}/similar/?k=100"
    mine = client_for(owner).get(url).json()
    assert {x["primitive"]["id"] for x in mine} & secret  # the owner sees them
    for client in (client_for(other), client_for()):
        r = client.get(url)
        assert r.status_code == 200
        found = {x["primitive"]["id"] for x in r.json()}
        assert found and not found & secret
    secret_url = f"/api/primitives/{next(iter(secret))}/similar/"
    for client in (client_for(other), client_for()):
        seen = client.get(secret_url)
        blank = client.get(f"/api/primitives/{uuid.uuid4()}/similar/")
        assert seen.status_code == blank.status_code == 404


def test_a_reader_who_sees_few_gets_the_exact_nearest_among_them(owner, other, mixed, monkeypatch):
    """However few candidates the index is asked for (at archive scale the nearest may all
    be private), the answer is the exact nearest among what the reader sees."""
    from symbols import similar

    monkeypatch.setattr(similar, "MIN_CANDIDATES", 2)
    query = prims(mixed["public"])[0]
    visible = prims(mixed["public"])[1:] + prims(mixed["theirs"])
    shapes = load_shapes([query, *visible])
    exact = sorted(
        (similar_distance(shapes[uuid.UUID(query)], shapes[uuid.UUID(p)]), p) for p in visible
    )[:5]
    got = client_for(other).get(f"/api/primitives/{query}/similar/?k=5").json()
    assert [x["primitive"]["id"] for x in got] == [p for _, p in exact]


# --- suggestions (the worker's code, in this process) -------------------------------


def test_a_suggestion_stores_its_clusters_parameters_and_method_version(owner, takes):
    body = start_and_run(client_for(owner), [c for c, _ in takes])
    assert body["status"] == "succeeded" and body["progress"] == 1.0
    res = body["result"]
    assert res["n_symbols"] == len(res["clusters"]) >= 1
    n = sum(len(c["members"]) for c in res["clusters"]) + len(res["unassigned"])
    assert n == res["n_primitives"] == sum(len(prims(c)) for c, _ in takes)
    assert body["method"] and body["method_version"]
    assert body["params"]["runs"] == {str(c.id): str(r.id) for c, r in takes}
    for cl in res["clusters"]:
        assert cl["exemplar"]["id"] in {m["id"] for m in cl["members"]}
        assert cl["confirmed_symbol"] is None
    assert body["timings"]["total_s"] > 0


def test_a_confirmed_cluster_becomes_a_symbol_once(owner, takes):
    c = client_for(owner)
    body = start_and_run(c, [x for x, _ in takes])
    cluster = body["result"]["clusters"][0]
    r = c.post(
        f"/api/suggestions/{body['id']}/confirm/",
        {"cluster": 0, "title_ja": "型", "title_en": "Form"},
        format="json",
    )
    assert r.status_code == 201, r.json()
    symbol = r.json()
    assert symbol["n_members"] == len(cluster["members"]) and symbol["title_ja"] == "型"
    assert symbol["suggestion"] == body["id"]
    h = c.get(f"/api/symbols/{symbol['id']}/history/").json()
    assert h[0]["kind"] == "confirmed" and h[0]["data"]["cluster"] == 0
    again = c.get(f"/api/suggestions/{body['id']}/").json()
    assert again["result"]["clusters"][0]["confirmed_symbol"] == symbol["id"]
    r = c.post(f"/api/suggestions/{body['id']}/confirm/", {"cluster": 0}, format="json")
    assert r.status_code == 409
    r = c.post(f"/api/suggestions/{body['id']}/confirm/", {"cluster": 999}, format="json")
    assert r.status_code == 400 and r.json()["field"] == "cluster"


def test_a_suggestion_can_use_a_manual_run_and_a_forced_number(owner, takes):
    (capture, _), (b, _), _ = takes
    n = capture.n_frames
    manual = create_manual_run(
        capture, owner, {PART: {"boundaries": [n // 5, 2 * n // 5, 3 * n // 5, 4 * n // 5]}}
    )
    body = start_and_run(
        client_for(owner), [capture, b], runs={str(capture.id): str(manual.id)}, n_symbols=2
    )
    assert body["params"]["runs"][str(capture.id)] == str(manual.id)
    assert body["result"]["n_symbols"] == 2
    manual_prims = set(prims(capture)) - set(
        str(p)
        for p in Primitive.objects.filter(run=takes[0][1], part=PART).values_list("pk", flat=True)
    )
    listed = {m["id"] for cl in body["result"]["clusters"] for m in cl["members"]}
    listed |= {m["id"] for m in body["result"]["unassigned"]}
    assert manual_prims and manual_prims <= listed  # described lazily by the worker


def test_bad_suggestion_input_names_the_field(owner, takes):
    c = client_for(owner)
    cid = str(takes[0][0].id)
    cases = [
        ({"part": "XX", "captures": [cid]}, "part"),
        ({"part": PART, "captures": []}, "captures"),
        ({"part": PART, "captures": [cid], "method": "nope"}, "method"),
        ({"part": PART, "captures": [cid], "n_symbols": 0}, "n_symbols"),
        ({"part": PART, "captures": [cid, cid]}, "captures.1"),
        ({"part": PART, "captures": [cid], "runs": {cid: str(uuid.uuid4())}}, f"runs.{cid}"),
        (
            {"part": PART, "captures": [cid], "runs": {str(takes[1][0].id): str(takes[1][1].id)}},
            f"runs.{takes[1][0].id}",
        ),
    ]
    for body, field in cases:
        r = c.post("/api/suggestions/", body, format="json")
        assert r.status_code == 400, (body, r.json())
        assert r.json()["field"] == field, (body, r.json())
    assert Suggestion.objects.count() == 0
    assert client_for().post("/api/suggestions/", cases[0][0], format="json").status_code == 401


def test_a_canceled_suggestion_stops_at_its_next_step(owner, takes):
    from archive import jobs

    c = client_for(owner)
    r = c.post(
        "/api/suggestions/", {"part": PART, "captures": [str(takes[0][0].id)]}, format="json"
    )
    sid = r.json()["id"]
    assert jobs.claim(Suggestion, sid, "test-worker")
    assert c.post(f"/api/suggestions/{sid}/cancel/").json()["status"] == "running"
    assert execute_suggestion(sid, "test-worker") == "canceled"
    body = c.get(f"/api/suggestions/{sid}/").json()
    assert body["status"] == "canceled" and body["result"] is None
    assert c.post(f"/api/suggestions/{sid}/cancel/").status_code == 409


# --- the working copy: gallery edits before a confirmation ------------------------


def as_written(working):
    """A working copy as read (primitive objects) → as written (ids)."""
    return {
        "clusters": [
            {
                **{k: c[k] for k in ("key", "cluster", "symbol", "code", "title_ja", "title_en")},
                "members": [m["id"] for m in c["members"]],
                "exemplar": c["exemplar"]["id"] if c["exemplar"] else None,
            }
            for c in working["clusters"]
        ],
        "unassigned": [m["id"] for m in working["unassigned"]],
    }


def edited(result):
    """The method's clusters, split, moved, merged and named as a curator would: c0's
    first member split off into c0.1 (named), c1's first member moved into c0, c2 merged
    into c0. Needs three clusters with two members or more."""
    c0, c1, c2 = ([m["id"] for m in c["members"]] for c in result["clusters"][:3])
    rest = [
        {"key": f"c{c['index']}", "cluster": c["index"], "members": [m["id"] for m in c["members"]]}
        for c in result["clusters"][3:]
    ]
    return {
        "clusters": [
            {"key": "c0", "cluster": 0, "members": c0[1:] + [c1[0]] + c2, "exemplar": c2[0]},
            {
                "key": "c0.1",
                "cluster": 0,
                "members": c0[:1],
                "title_ja": "招き",
                "title_en": "Beckon",
            },
            {"key": "c1", "cluster": 1, "members": c1[1:]},
            *rest,
        ],
        "unassigned": [m["id"] for m in result["unassigned"]],
    }


@pytest.fixture
def clustered(owner, takes):
    body = start_and_run(client_for(owner), [c for c, _ in takes], n_symbols=4)
    sizes = [len(c["members"]) for c in body["result"]["clusters"]]
    assert len(sizes) >= 3 and min(sizes[:3]) >= 2, sizes
    return body


def test_gallery_edits_are_stored_with_the_suggestion_the_result_stays_the_methods(
    owner, clustered
):
    sid, result = clustered["id"], clustered["result"]
    assert clustered["working"] is None and clustered["working_revision"] == 0
    url = f"/api/suggestions/{sid}/"
    r = client_for(owner).patch(url, {"working": edited(result), "revision": 0}, format="json")
    assert r.status_code == 200, r.json()
    assert r.json()["working_revision"] == 1 and r.json()["result"] == result
    # another browser of the same user (a new client) reads the edits
    again = client_for(owner).get(url).json()
    assert again["working_revision"] == 1 and again["result"] == result
    w = again["working"]
    assert as_written(w) == {
        "clusters": [
            {"code": "", "title_ja": "", "title_en": "", "symbol": None, **c}
            if "exemplar" in c
            else {
                "code": "",
                "title_ja": "",
                "title_en": "",
                "symbol": None,
                "exemplar": c["members"][0],
                **c,
            }
            for c in edited(result)["clusters"]
        ],
        "unassigned": edited(result)["unassigned"],
    }
    assert w["edited_by"] == "owner" and w["edited_at"]
    # an edit made on the old revision (a browser that did not reload) is refused
    stale = client_for(owner).patch(url, {"working": edited(result), "revision": 0}, format="json")
    assert stale.status_code == 409 and stale.json()["revision"] == 1, stale.json()
    assert stale.json()["field"] == "revision"
    assert client_for(owner).get(url).json()["working_revision"] == 1


def test_a_draft_of_the_working_copy_is_confirmed_from_its_stored_state(owner, clustered):
    c = client_for(owner)
    sid, result = clustered["id"], clustered["result"]
    want = edited(result)
    c.patch(f"/api/suggestions/{sid}/", {"working": want, "revision": 0}, format="json")
    # the split-off half, named before the confirmation: its members, its names
    r = c.post(f"/api/suggestions/{sid}/confirm/", {"draft": "c0.1", "revision": 1}, format="json")
    assert r.status_code == 201, r.json()
    half = r.json()
    assert (half["title_ja"], half["title_en"]) == ("招き", "Beckon")
    got = c.get(f"/api/symbols/{half['id']}/members/?page_size=200").json()["results"]
    assert sorted(m["id"] for m in got) == sorted(want["clusters"][1]["members"])
    h = c.get(f"/api/symbols/{half['id']}/history/").json()
    assert h[0]["kind"] == "confirmed" and h[0]["data"]["cluster"] == 0
    body = c.get(f"/api/suggestions/{sid}/").json()
    assert body["working_revision"] == 2
    card = next(x for x in body["working"]["clusters"] if x["key"] == "c0.1")
    assert card["symbol"] == half["id"] and card["members"] == []
    assert body["result"]["clusters"][0]["confirmed_symbol"] == half["id"]
    # the rest of cluster 0 (its members moved and merged in) is confirmed as a second
    # symbol of the same suggested cluster; a stale revision is refused first
    stale = c.post(
        f"/api/suggestions/{sid}/confirm/", {"draft": "c0", "revision": 1}, format="json"
    )
    assert stale.status_code == 409
    r = c.post(f"/api/suggestions/{sid}/confirm/", {"draft": "c0", "code": ""}, format="json")
    assert r.status_code == 201, r.json()
    rest = c.get(f"/api/symbols/{r.json()['id']}/members/?page_size=200").json()["results"]
    assert sorted(m["id"] for m in rest) == sorted(want["clusters"][0]["members"])
    assert r.json()["exemplar"]["id"] == want["clusters"][0]["exemplar"]
    body = c.get(f"/api/suggestions/{sid}/").json()
    assert body["result"]["clusters"][0]["confirmed_symbol"] == half["id"]  # the first's
    assert {x["key"]: x["symbol"] for x in body["working"]["clusters"]}["c0"] == r.json()["id"]
    again = c.post(f"/api/suggestions/{sid}/confirm/", {"draft": "c0"}, format="json")
    assert again.status_code == 409
    # the method's suggestion is still there, and a reset brings it back
    ids = [[m["id"] for m in x["members"]] for x in body["result"]["clusters"]]
    assert ids == [[m["id"] for m in x["members"]] for x in result["clusters"]]
    r = c.patch(f"/api/suggestions/{sid}/", {"working": None}, format="json")
    assert r.status_code == 200 and r.json()["working"] is None
    assert r.json()["working_revision"] == 4


def test_a_confirm_by_cluster_index_shows_in_the_working_copy(owner, clustered):
    c = client_for(owner)
    sid, result = clustered["id"], clustered["result"]
    c.patch(f"/api/suggestions/{sid}/", {"working": edited(result)}, format="json")
    moved = result["clusters"][1]["members"][0]["id"]  # in draft c0 now
    r = c.post(f"/api/suggestions/{sid}/confirm/", {"cluster": 1}, format="json")
    assert r.status_code == 201, r.json()
    w = c.get(f"/api/suggestions/{sid}/").json()["working"]
    listed = [m["id"] for x in w["clusters"] for m in x["members"]]
    assert moved not in listed  # it went into the symbol: out of every draft
    cards = [x for x in w["clusters"] if x["symbol"] == r.json()["id"]]
    assert (
        len(cards) == 1 and cards[0]["cluster"] == 1 and cards[0]["key"] == "c1"
    )  # its draft emptied


def test_bad_working_copies_name_the_field(owner, other, clustered, takes):
    c = client_for(owner)
    sid, result = clustered["id"], clustered["result"]
    url = f"/api/suggestions/{sid}/"
    good = edited(result)
    first = good["clusters"][0]["members"][0]
    foreign = described(owner, "public", 24)[0]
    cases = []

    def case(field, change):
        w = copy.deepcopy(good)
        change(w)
        cases.append((field, w))

    case(
        "working.clusters.1.members.0",
        lambda w: (
            w["clusters"][1]["members"].append(first) or w["clusters"][1]["members"].reverse()
        ),
    )
    case(
        "working.clusters.0.members.0",
        lambda w: w["clusters"][0]["members"].insert(0, prims(foreign)[0]),
    )
    case("working.clusters.1.key", lambda w: w["clusters"][1].update(key="c0"))
    case("working.clusters.1.key", lambda w: w["clusters"][1].update(key="x"))
    case("working.clusters.1.cluster", lambda w: w["clusters"][1].update(cluster=99))
    case("working.clusters.1.code", lambda w: w["clusters"][1].update(code="no code"))
    case("working.clusters.1.members", lambda w: w["clusters"][1].update(members=[]))
    case(
        "working.clusters.0.exemplar", lambda w: w["clusters"][0].update(exemplar=str(uuid.uuid4()))
    )
    case(
        "working.clusters.1.symbol",
        lambda w: w["clusters"][1].update(symbol=str(uuid.uuid4()), members=[]),
    )
    case("working.unassigned.0", lambda w: w["unassigned"].insert(0, first))
    for field, w in cases:
        r = c.patch(url, {"working": w}, format="json")
        assert r.status_code == 400, (field, r.json())
        assert r.json()["field"] == field, (field, r.json())
    # a symbol made by hand, not from this suggestion, is not a card of it
    hand = c.post("/api/symbols/", {"part": PART, "members": prims(foreign)[:1]}, format="json")
    w = copy.deepcopy(good)
    w["clusters"].append({"key": "c9", "cluster": 1, "symbol": hand.json()["id"]})
    r = c.patch(url, {"working": w}, format="json")
    assert r.status_code == 400 and r.json()["field"] == "working.clusters.4.symbol", r.json()
    for body in ({}, {"working": good, "revision": "one"}):
        r = c.patch(url, body, format="json")
        assert r.status_code == 400, r.json()
    assert Suggestion.objects.get(pk=sid).working_revision == 0  # nothing was stored
    # permissions as for the suggestion: another user and anonymous as for a missing one
    for client, code in ((client_for(other), 404), (client_for(), 401)):
        assert client.patch(url, {"working": good}, format="json").status_code == code
    # a suggestion still running has no clusters to edit
    r = c.post(
        "/api/suggestions/", {"part": PART, "captures": [str(takes[0][0].id)]}, format="json"
    )
    queued = c.patch(f"/api/suggestions/{r.json()['id']}/", {"working": good}, format="json")
    assert queued.status_code == 409, queued.json()


def test_a_working_copy_keeps_what_its_writer_may_not_see(owner, other, mixed):
    """The other user's take in the owner's suggestion, made private since: the owner's
    edits neither show nor lose its primitives."""
    theirs = mixed["theirs"]
    body = start_and_run(client_for(owner), [mixed["public"], theirs], n_symbols=2)
    sid = body["id"]
    hidden = set(prims(theirs))
    theirs.visibility = "private"
    theirs.save()
    c = client_for(owner)
    seen = c.get(f"/api/suggestions/{sid}/").json()
    listed = {m["id"] for x in seen["result"]["clusters"] for m in x["members"]}
    assert listed and not listed & hidden
    mine = {
        "clusters": [
            {
                "key": f"c{x['index']}",
                "cluster": x["index"],
                "members": [m["id"] for m in x["members"]],
            }
            for x in seen["result"]["clusters"]
            if x["members"]
        ],
        "unassigned": [m["id"] for m in seen["result"]["unassigned"]],
    }
    mine["clusters"][0]["title_en"] = "Renamed"
    assert c.patch(f"/api/suggestions/{sid}/", {"working": mine}, format="json").status_code == 200
    stored = Suggestion.objects.get(pk=sid).working
    assert hidden <= {m for x in stored["clusters"] for m in x["members"]} | set(
        stored["unassigned"]
    )
    read = str(c.get(f"/api/suggestions/{sid}/").json()["working"])
    assert not [p for p in hidden if p in read]
    theirs.visibility = "public"
    theirs.save()
    w = c.get(f"/api/suggestions/{sid}/").json()["working"]
    back = {m["id"] for x in w["clusters"] for m in x["members"]} | {
        m["id"] for m in w["unassigned"]
    }
    assert hidden <= back


# --- similar primitives ------------------------------------------------------------


def test_similar_primitives_are_the_exact_nearest_of_the_part(owner, takes):
    part_prims = [p for c, _ in takes for p in prims(c)]
    shapes = load_shapes(part_prims)
    assert set(shapes) == {uuid.UUID(p) for p in part_prims}  # index_run described them
    assert SimilarIndex.objects.get(part=PART).n_items == Shape.objects.filter(part=PART).count()
    query = part_prims[0]
    r = client_for().get(f"/api/primitives/{query}/similar/?k=5")
    assert r.status_code == 200, r.json()
    got = r.json()
    exact = sorted(
        (similar_distance(shapes[uuid.UUID(query)], shapes[uuid.UUID(p)]), p)
        for p in part_prims
        if p != query
    )[:5]
    assert [x["primitive"]["id"] for x in got] == [p for _, p in exact]
    assert np.allclose([x["distance"] for x in got], [d for d, _ in exact])
    assert all(x["primitive"]["part"] == PART for x in got)
    for k in ("0", "101", "x"):
        r = client_for().get(f"/api/primitives/{query}/similar/?k={k}")
        assert r.status_code == 400 and r.json()["field"] == "k"


def test_a_run_not_yet_indexed_is_found_at_once(owner, takes):
    capture, run = make_capture(owner, "public", seed=41)
    run = run_now(run)  # succeeded, but its describe task never ran
    fresh = prims(capture)
    r = client_for(owner).get(f"/api/primitives/{fresh[0]}/similar/?k=100")
    assert r.status_code == 200
    found = {x["primitive"]["id"] for x in r.json()}
    assert found & {p for c, _ in takes for p in prims(c)}  # the indexed ones
    before = SimilarIndex.objects.get(part=PART).n_items
    index_run(str(run.id))  # the worker catches up: now in the index
    assert SimilarIndex.objects.get(part=PART).n_items == before + len(fresh)
    r2 = client_for(owner).get(f"/api/primitives/{fresh[0]}/similar/?k=100")
    assert [x["primitive"]["id"] for x in r2.json()][:5] == [
        x["primitive"]["id"] for x in r.json()
    ][:5]


def test_the_schema_has_every_symbols_endpoint():
    paths = client_for().get("/api/schema/?format=json").json()["paths"]
    for path, methods in {
        "/api/symbols/": {"get", "post"},
        "/api/symbols/{id}/": {"get", "patch", "delete"},
        "/api/symbols/{id}/members/": {"get", "post"},
        "/api/symbols/{id}/split/": {"post"},
        "/api/symbols/{id}/merge/": {"post"},
        "/api/symbols/{id}/history/": {"get"},
        "/api/suggestions/": {"get", "post"},
        "/api/suggestions/{id}/": {"get", "patch"},
        "/api/suggestions/{id}/cancel/": {"post"},
        "/api/suggestions/{id}/confirm/": {"post"},
        "/api/primitives/{id}/similar/": {"get"},
    }.items():
        assert path in paths, path
        assert methods <= set(paths[path]), (path, set(paths[path]))
        for m in methods:
            assert paths[path][m]["responses"], (path, m)


@pytest.mark.django_db(transaction=True)
def test_shapes_of_primitives_changed_while_they_were_described_are_not_stored(owner):
    # the e2e suite's worker: a curator split or deleted primitives while describe_run
    # computed their shapes, and its commit failed on the foreign key
    from symbols.shapes import describe_run

    capture, run = make_capture(owner, "private", seed=31)
    run = run_now(run)
    todo = list(run.primitives.filter(part=PART).order_by("index"))
    assert len(todo) >= 3
    Shape.objects.filter(primitive__run=run).delete()
    gone, moved, kept = todo[0], todo[1], todo[2]
    Primitive.objects.filter(pk=gone.pk).delete()
    Primitive.objects.filter(pk=moved.pk).update(end_frame=moved.end_frame - 1)
    stored = describe_run(run, todo)
    assert stored == len(todo) - 2
    have = set(Shape.objects.filter(primitive__run=run).values_list("primitive_id", flat=True))
    assert kept.pk in have and moved.pk not in have and gone.pk not in have

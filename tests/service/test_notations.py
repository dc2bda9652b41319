"""The notation API (/api/notations/): records, permissions, the C3D refusal, the generated
motion (the capture motion endpoint's format), its BVH (read back by the project's reader
and by bvhio to the same joint positions), and a transcribed draft."""

from __future__ import annotations

import uuid

import numpy as np
import pytest

from archive.models import Capture, Primitive, SegmentationRun
from buyofu.readers.bvh import parse_bvh
from notations.models import Notation
from symbols.models import Symbol, SymbolMember
from tests.service.conftest import client_for
from tests.service.test_api import make_capture, run_now

pytestmark = pytest.mark.django_db


def make_symbol(owner, prims, code, visibility="internal"):
    sym = Symbol.objects.create(
        owner=owner, part=prims[0].part, code=code, visibility=visibility, exemplar=prims[0]
    )
    for p in prims:
        SymbolMember.objects.create(symbol=sym, primitive=p, added_by=owner)
    return sym


@pytest.fixture
def take(owner):
    capture, run = make_capture(owner, "internal", seed=21, title="Demo take")
    run = run_now(run)
    assert run.status == "succeeded"
    return capture, run


def prims_of(run, part):
    return list(Primitive.objects.filter(run=run, part=part).order_by("index"))


def c3d_capture(owner) -> Capture:
    """A marker-only capture as rows (the refusal looks at the format, not the file)."""
    c = Capture.objects.create(
        owner=owner,
        visibility="internal",
        format="c3d",
        sha256=uuid.uuid4().hex * 2,
        original_name="markers.c3d",
        size_bytes=1,
        fps=60.0,
        n_frames=600,
        duration_s=10.0,
        units="mm",
        n_points=40,
    )
    run = SegmentationRun.objects.create(
        capture=c, method="manual", kind="manual", status="succeeded"
    )
    for i in range(3):
        Primitive.objects.create(
            run=run,
            capture=c,
            part="RAM",
            index=i,
            start_frame=i * 100,
            end_frame=i * 100 + 100,
            start_s=i * 100 / 60,
            end_s=(i + 1) * 100 / 60,
            duration_s=100 / 60,
        )
    return c


def notation_body(symbols, title="Kata 型"):
    items, t = [], {"LG": 0, "RAM": 0, "LAM": 0, "BD": 0, "HD": 0}
    for s, length in symbols:
        items.append({"part": s.part, "start": t[s.part], "length": length, "symbol": str(s.id)})
        t[s.part] += length
    return {"title": title, "items": items}


def test_it_creates_reads_updates_and_deletes_a_notation(owner, take):
    _, run = take
    legs = prims_of(run, "LG")
    arm = prims_of(run, "RAM")
    s_leg = make_symbol(owner, legs[:2], "LG-1")
    s_arm = make_symbol(owner, arm[:1], "RAM-1")
    c = client_for(owner)
    r = c.post(
        "/api/notations/", notation_body([(s_leg, 40), (s_leg, 30), (s_arm, 50)]), format="json"
    )
    assert r.status_code == 201, r.json()
    body = r.json()
    assert body["owner"] == "owner" and body["visibility"] == "private" and body["fps"] == 30.0
    assert [(i["part"], i["start"], i["length"]) for i in body["items"]] == [
        ("LG", 0, 40),
        ("LG", 40, 30),
        ("RAM", 0, 50),
    ]
    assert body["items"][0]["symbol"]["code"] == "LG-1"
    assert body["items"][0]["example"]["primitive"] == str(legs[0].id)
    assert body["skeleton"]["parents"][0] == -1
    nid = body["id"]
    # stretch the arm, make it internal
    items = body["items"]
    patch = [
        {"part": i["part"], "start": i["start"], "length": i["length"], "symbol": i["symbol"]["id"]}
        for i in items
    ]
    patch[2]["length"] = 80
    r = c.patch(f"/api/notations/{nid}/", {"items": patch, "visibility": "internal"}, format="json")
    assert r.status_code == 200, r.json()
    assert r.json()["items"][2]["length"] == 80 and r.json()["visibility"] == "internal"
    listed = c.get("/api/notations/").json()["results"]
    assert [n["id"] for n in listed] == [nid] and listed[0]["n_items"] == 3
    assert c.delete(f"/api/notations/{nid}/").status_code == 204
    assert not Notation.objects.filter(pk=nid).exists()


def test_others_cannot_see_a_private_notation_or_change_an_internal_one(owner, other, take):
    _, run = take
    sym = make_symbol(owner, prims_of(run, "LG")[:1], "LG-1")
    mine = client_for(owner)
    nid = mine.post("/api/notations/", notation_body([(sym, 30)]), format="json").json()["id"]
    missing = str(uuid.uuid4())
    for client, want in ((client_for(other), 404), (client_for(), 404)):
        for suffix in ("", "motion/", "bvh/"):
            seen = client.get(f"/api/notations/{nid}/{suffix}")
            blank = client.get(f"/api/notations/{missing}/{suffix}")
            assert seen.status_code == blank.status_code == want
            assert seen.json() == blank.json()
        assert nid not in client.get("/api/notations/").content.decode()
    theirs = client_for(other)
    assert (
        theirs.patch(f"/api/notations/{nid}/", {"title": "mine now"}, format="json").status_code
        == 404
    )
    assert theirs.delete(f"/api/notations/{nid}/").status_code == 404
    mine.patch(f"/api/notations/{nid}/", {"visibility": "internal"}, format="json")
    assert theirs.get(f"/api/notations/{nid}/").status_code == 200
    assert (
        theirs.patch(f"/api/notations/{nid}/", {"title": "mine now"}, format="json").status_code
        == 403
    )
    assert theirs.delete(f"/api/notations/{nid}/").status_code == 403
    assert client_for().get(f"/api/notations/{nid}/").status_code == 404  # internal: signed in only
    assert client_for().post("/api/notations/", {"title": "x"}, format="json").status_code == 401
    assert Notation.objects.get(pk=nid).title == "Kata 型"


def test_a_private_symbol_of_another_user_cannot_be_placed(owner, other, take):
    _, run = take
    sym = make_symbol(owner, prims_of(run, "LG")[:1], "LG-secret", visibility="private")
    r = client_for(other).post("/api/notations/", notation_body([(sym, 30)]), format="json")
    assert r.status_code == 400
    assert r.json()["field"] == "items[0].symbol" and "no such symbol" in r.json()["detail"]


def test_a_symbol_whose_example_is_a_marker_only_capture_is_refused(owner, take):
    c3d = c3d_capture(owner)
    sym = make_symbol(owner, list(Primitive.objects.filter(capture=c3d)), "RAM-c3d")
    before = Notation.objects.count()
    r = client_for(owner).post("/api/notations/", notation_body([(sym, 30)]), format="json")
    assert r.status_code == 400
    body = r.json()
    assert body["field"] == "items[0].symbol"
    assert "marker-only capture (C3D)" in body["detail"] and "joint rotations" in body["detail"]
    assert Notation.objects.count() == before  # nothing half-written


@pytest.mark.parametrize(
    ("item", "field"),
    [
        ({"part": "XX", "start": 0, "length": 3}, "items[0].part"),
        ({"part": "LG", "start": -1, "length": 3}, "items[0].start"),
        ({"part": "LG", "start": 0, "length": 0}, "items[0].length"),
        ({"part": "LG", "start": 0, "length": 3}, "items[0]"),
        ({"part": "LG", "start": 0, "length": 3, "symbol": "nope"}, "items[0].symbol"),
    ],
)
def test_bad_items_are_refused_naming_the_item(owner, item, field):
    r = client_for(owner).post("/api/notations/", {"title": "t", "items": [item]}, format="json")
    assert r.status_code == 400 and r.json()["field"] == field, r.json()


def test_overlapping_items_on_a_lane_and_a_symbol_of_another_part_are_refused(owner, take):
    _, run = take
    sym = make_symbol(owner, prims_of(run, "LG")[:1], "LG-1")
    c = client_for(owner)
    body = {
        "title": "t",
        "items": [
            {"part": "LG", "start": 0, "length": 30, "symbol": str(sym.id)},
            {"part": "LG", "start": 20, "length": 30, "symbol": str(sym.id)},
        ],
    }
    r = c.post("/api/notations/", body, format="json")
    assert r.status_code == 400 and "may not overlap" in r.json()["detail"]
    body = {
        "title": "t",
        "items": [{"part": "RAM", "start": 0, "length": 30, "symbol": str(sym.id)}],
    }
    r = c.post("/api/notations/", body, format="json")
    assert r.status_code == 400 and "is a LG symbol, not RAM" in r.json()["detail"]


def test_the_generated_motion_plays_and_its_bvh_reads_back_to_the_same_joints(
    owner, take, tmp_path
):
    _, run = take
    legs, arm = prims_of(run, "LG"), prims_of(run, "RAM")
    syms = [make_symbol(owner, legs[:1], "LG-1"), make_symbol(owner, legs[1:2], "LG-2")]
    syms.append(make_symbol(owner, arm[:1], "RAM-1"))
    c = client_for(owner)
    n = c.post(
        "/api/notations/",
        notation_body([(syms[0], 45), (syms[1], 30), (syms[2], 60)]),
        format="json",
    ).json()
    r = c.get(f"/api/notations/{n['id']}/motion/")
    assert r.status_code == 200 and r["Content-Type"] == "application/octet-stream"
    frames, points = int(r["X-Buyofu-Frames"]), int(r["X-Buyofu-Points"])
    assert (
        frames == 75 and points == len(n["skeleton"]["names"]) and float(r["X-Buyofu-Fps"]) == 30.0
    )
    pos = np.frombuffer(r.content, dtype="<f4").reshape(frames, points, 3)
    assert np.isfinite(pos).all()
    r = c.get(f"/api/notations/{n['id']}/bvh/")
    assert r.status_code == 200 and "attachment" in r["Content-Disposition"]
    text = r.content
    ours = parse_bvh(text, "notation.bvh", units="cm")
    assert ours.n_frames == frames and ours.names == tuple(n["skeleton"]["names"])
    assert np.abs(ours.positions - pos).max() < 1e-4  # metres; written with 5 decimals in cm
    bvhio = pytest.importorskip("bvhio")
    path = tmp_path / "notation.bvh"
    path.write_bytes(text)
    root = bvhio.readAsHierarchy(str(path))
    layout = root.layout()
    by_name = {j.Name: j for j, *_ in layout}
    for f in (0, frames // 2, frames - 1):
        root.loadPose(f)
        for k, name in enumerate(ours.names):
            if ours.is_end_site[k] or name not in by_name:
                continue
            p = np.array(by_name[name].PositionWorld) / 100.0
            assert np.abs(p - pos[f, k]).max() < 1e-4, (f, name)


def test_a_notation_without_items_has_no_motion_to_play(owner):
    c = client_for(owner)
    n = c.post("/api/notations/", {"title": "empty"}, format="json").json()
    r = c.get(f"/api/notations/{n['id']}/motion/")
    assert r.status_code == 400 and "no placed symbol" in r.json()["detail"]


def test_a_capture_is_transcribed_into_a_draft_of_its_nearest_symbols(owner, take):
    capture, run = take
    arm = prims_of(run, "RAM")
    assert len(arm) >= 3
    sym = make_symbol(owner, arm[:2], "RAM-1")
    c = client_for(owner)
    r = c.post(
        "/api/notations/transcribe/", {"capture": str(capture.id), "threshold": 0.0}, format="json"
    )
    assert r.status_code == 201, r.json()
    d = r.json()
    assert d["source_capture"] == str(capture.id) and d["transcription"]["threshold"] == 0.0
    ram = [i for i in d["items"] if i["part"] == "RAM"]
    assert len(ram) == len(arm)
    # its own members are at distance 0: placed as the symbol; the others unknown at threshold 0
    placed = {i["primitive"]: i for i in ram}
    for p in arm[:2]:
        assert (
            placed[str(p.id)]["symbol"]["id"] == str(sym.id)
            and placed[str(p.id)]["distance"] == 0.0
        )
    for p in arm[2:]:
        item = placed[str(p.id)]
        if item["distance"] > 0:
            assert item["unknown"] and item["symbol"] is None
    # every other part has no symbol: all unknown
    assert all(i["unknown"] for i in d["items"] if i["part"] != "RAM")
    # with no threshold to speak of, every RAM primitive is placed
    r = c.post(
        "/api/notations/transcribe/", {"capture": str(capture.id), "threshold": 1e9}, format="json"
    )
    assert all(i["symbol"] for i in r.json()["items"] if i["part"] == "RAM")
    # the draft is edited like any notation: saved back as it came
    items = [
        {
            "part": i["part"],
            "start": i["start"],
            "length": i["length"],
            "symbol": i["symbol"]["id"] if i["symbol"] else None,
            "primitive": i["primitive"],
            "unknown": i["unknown"],
            "distance": i["distance"],
        }
        for i in d["items"]
    ]
    r = c.patch(f"/api/notations/{d['id']}/", {"items": items}, format="json")
    assert r.status_code == 200
    # unchanged, distances kept
    key = lambda i: (i["part"], i["start"])  # noqa: E731
    again = sorted(r.json()["items"], key=key)
    first = sorted(d["items"], key=key)
    assert [(i["symbol"], i["unknown"], i["distance"]) for i in again] == [
        (i["symbol"], i["unknown"], i["distance"]) for i in first
    ]


def test_transcribing_needs_a_visible_capture(owner, other, take):
    capture, _ = take
    hidden, _ = make_capture(owner, "private", seed=22)
    r = client_for(other).post(
        "/api/notations/transcribe/", {"capture": str(hidden.id)}, format="json"
    )
    assert r.status_code == 400 and r.json()["field"] == "capture"
    assert (
        client_for()
        .post("/api/notations/transcribe/", {"capture": str(capture.id)}, format="json")
        .status_code
        == 401
    )


def test_the_palette_lists_visible_symbols_and_says_why_a_c3d_one_cannot_be_placed(
    owner, other, take
):
    _, run = take
    ok = make_symbol(owner, prims_of(run, "LG")[:1], "LG-1")
    hidden = make_symbol(owner, prims_of(run, "RAM")[:1], "RAM-hidden", visibility="private")
    c3d = make_symbol(owner, list(Primitive.objects.filter(capture=c3d_capture(owner))), "RAM-c3d")
    mine = {s["code"]: s for s in client_for(owner).get("/api/notations/palette/").json()}
    assert set(mine) == {"LG-1", "RAM-hidden", "RAM-c3d"}
    assert mine["LG-1"]["usable"] and mine["LG-1"]["example"]["primitive"] == str(ok.exemplar_id)
    assert (
        not mine["RAM-c3d"]["usable"] and "marker-only capture (C3D)" in mine["RAM-c3d"]["refusal"]
    )
    theirs = client_for(other).get("/api/notations/palette/?part=RAM").json()
    assert [s["code"] for s in theirs] == ["RAM-c3d"]
    assert str(hidden.id) not in str(theirs) and c3d.part == "RAM"
    assert client_for(owner).get("/api/notations/palette/?part=XX").status_code == 400


def test_transcription_proposes_no_symbol_a_notation_would_refuse(owner, take):
    capture, run = take
    c3d = c3d_capture(owner)
    make_symbol(owner, list(Primitive.objects.filter(capture=c3d)), "RAM-c3d")
    r = client_for(owner).post(
        "/api/notations/transcribe/", {"capture": str(capture.id), "threshold": 1e9}, format="json"
    )
    assert r.status_code == 201
    d = r.json()
    assert d["transcription"]["symbols_without_rotations"] == 1
    assert all(i["unknown"] and i["symbol"] is None for i in d["items"])


def test_the_list_and_the_detail_take_a_fixed_number_of_queries(
    owner, take, django_assert_max_num_queries
):
    _, run = take
    syms = [make_symbol(owner, [p], f"LG-{i}") for i, p in enumerate(prims_of(run, "LG")[:4])]
    c = client_for(owner)
    ids = [
        c.post(
            "/api/notations/", notation_body([(s, 20) for s in syms], title=f"n{i}"), format="json"
        ).json()["id"]
        for i in range(5)
    ]
    with django_assert_max_num_queries(6):
        r = c.get("/api/notations/?page_size=50")
    assert r.status_code == 200 and len(r.json()["results"]) == 5
    with django_assert_max_num_queries(10):
        r = c.get(f"/api/notations/{ids[0]}/")
    assert len(r.json()["items"]) == 4
    with django_assert_max_num_queries(6):
        assert len(c.get("/api/notations/palette/").json()) == 4

"""Hostile and careless input answers 400 or 404 in the API's one JSON error shape, never
a 500 or Django's HTML page; a refused request changes nothing."""

from __future__ import annotations

import io
import json
import uuid

import pytest

from archive.models import Capture, SegmentationRun
from tests.service.conftest import client_for
from tests.service.test_api import demo_bytes, make_capture, upload

pytestmark = pytest.mark.django_db


def assert_error(r, status: int, field: str | None = None) -> dict:
    """The one error shape: ``{"detail": str, "field": str | None, "errors"?: {...}}``."""
    assert r.status_code == status, (r.status_code, r.content[:300])
    assert r["Content-Type"].startswith("application/json"), r["Content-Type"]
    body = r.json()
    assert isinstance(body["detail"], str) and body["detail"], body
    assert "field" in body and body["field"] == field, body
    if field is not None:
        assert field in body["errors"] and all(isinstance(m, str) for m in body["errors"][field])
    return body


def nested(depth: int) -> str:
    return "[" * depth + "]" * depth


# --- metadata over the database's limits -------------------------------------------


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("title", "t" * 256),
        ("performer_name", "舞" * 256),
        ("piece", "p" * 256),
        ("place", "x" * 256),
        ("capture_system", "x" * 256),
        ("licence", "x" * 256),
        ("genre", "1." * 40 + "1"),
        ("genre", "karate"),
        ("visibility", "secret"),
        ("capture_date", "yesterday"),
    ],
)
def test_metadata_over_the_limits_is_a_400_naming_the_field_and_nothing_is_kept(
    owner, field, value
):
    body = assert_error(upload(client_for(owner), **{field: value}), 400, field)
    assert body["detail"].startswith(f"{field}: ")
    assert Capture.objects.count() == 0 and SegmentationRun.objects.count() == 0


@pytest.mark.parametrize("fps", ["0.5", "10001", "1e9"])
def test_a_frame_rate_the_analysis_cannot_take_is_a_400_naming_fps(owner, fps):
    # before: anything from 0.001 to 1e6 was taken, and the worker's resampling grew
    # with the rate until memory ran out
    body = assert_error(upload(client_for(owner), fps=fps), 400, "fps")
    assert ("1.0" if float(fps) < 1 else "10000.0") in body["detail"], body
    assert Capture.objects.count() == 0 and SegmentationRun.objects.count() == 0


def test_a_tag_over_64_characters_is_a_400(owner):
    assert_error(upload(client_for(owner), tags="kata, " + "k" * 65), 400, "tags")
    assert Capture.objects.count() == 0


@pytest.mark.parametrize(("field", "value"), [("title", "t" * 256), ("genre", "1." * 40 + "1")])
def test_a_patch_over_the_limits_is_a_400(owner, field, value):
    capture, _ = make_capture(owner)
    r = client_for(owner).patch(f"/api/captures/{capture.id}/", {field: value}, format="json")
    assert_error(r, 400, field)


@pytest.mark.parametrize("name", ["あ" * 86 + ".bvh", "é" * 200 + ".bvh", "😀" * 70 + ".bvh"])
def test_a_file_name_over_255_bytes_is_a_400(owner, name):
    assert len(name.encode()) > 255
    body = assert_error(upload(client_for(owner), name=name), 400, "file")
    assert "255 bytes" in body["detail"]
    assert Capture.objects.count() == 0 and SegmentationRun.objects.count() == 0


def test_an_ascii_name_over_255_characters_is_cut_by_django_keeping_its_extension(owner):
    r = upload(client_for(owner), name="a" * 300 + ".bvh")
    assert r.status_code == 201, r.json()
    assert r.json()["capture"]["original_name"] == "a" * 251 + ".bvh"


def test_a_file_name_of_255_bytes_is_taken(owner):
    name = "あ" * 83 + ".bvh"  # 253 bytes
    r = upload(client_for(owner), name=name)
    assert r.status_code == 201, r.json()
    assert r.json()["capture"]["original_name"] == name
    capture = Capture.objects.get()
    assert capture.files.get().original_name == name


# --- JSON nested deeper than a parser can follow ----------------------------------


def test_a_deeply_nested_marker_map_is_a_400(owner, shared_data):
    c3d = shared_data / "dfki" / "subject1_run1.c3d"
    markers = io.BytesIO(nested(100_000).encode())
    markers.name = "markers.json"
    with open(c3d, "rb") as f:
        r = client_for(owner).post(
            "/api/captures/", {"file": f, "markers": markers}, format="multipart"
        )
    body = assert_error(r, 400, field="markers")
    assert "markers.json" in body["detail"] and "nests too deeply" in body["detail"]
    assert Capture.objects.count() == 0


@pytest.mark.parametrize("depth", [10_000, 100_000])
def test_a_deeply_nested_json_body_is_a_400(owner, depth):
    capture, _ = make_capture(owner)
    c = client_for(owner)
    for method, url in [
        ("post", f"/api/captures/{capture.id}/runs/"),
        ("patch", f"/api/captures/{capture.id}/"),
        ("post", "/api/auth/token/"),
    ]:
        payload = '{"truth": ' + nested(depth) + "}"
        r = getattr(c, method)(url, payload, content_type="application/json")
        body = assert_error(r, 400)
        assert "nested" in body["detail"], body
    assert SegmentationRun.objects.count() == 1


def test_a_malformed_json_body_is_a_400_in_the_shape(owner):
    capture, _ = make_capture(owner)
    r = client_for(owner).post(
        f"/api/captures/{capture.id}/runs/", '{"method": ', content_type="application/json"
    )
    assert_error(r, 400)


def test_a_json_body_over_the_memory_limit_is_a_413(owner, settings):
    settings.DATA_UPLOAD_MAX_MEMORY_SIZE = 2048
    capture, _ = make_capture(owner)
    payload = json.dumps({"source": "x" * 5000, "kind": "manual"})
    r = client_for(owner).post(
        f"/api/captures/{capture.id}/runs/", payload, content_type="application/json"
    )
    assert_error(r, 413)


# --- ids that are not UUIDs -------------------------------------------------------


@pytest.mark.parametrize(
    "path",
    [
        "/api/runs/{bad}/curves/",
        "/api/runs/{bad}/",
        "/api/runs/{bad}/score/?against={bad}",
        "/api/runs/{bad}/cancel/",
        "/api/captures/{bad}/",
        "/api/captures/{bad}/file/",
        "/api/captures/{bad}/motion/",
        "/api/captures/{bad}/runs/",
        "/api/no-such-endpoint/",
        "/api/captures/{bad}/no-such-action/",
    ],
)
def test_an_id_that_is_not_a_uuid_is_a_json_404(owner, path):
    c = client_for(owner)
    for bad in ["null,null", "not-a-uuid", "1", "%00", "a.b", "..", "x" * 300]:
        url = path.format(bad=bad)
        method = "post" if url.endswith("cancel/") else "get"
        assert_error(getattr(c, method)(url), 404)


def test_a_uuid_that_names_nothing_is_a_json_404_everywhere(owner):
    c = client_for(owner)
    missing = uuid.uuid4()
    for url in [
        f"/api/runs/{missing}/curves/",
        f"/api/runs/{missing}/",
        f"/api/captures/{missing}/",
        f"/api/captures/{missing}/motion/",
        f"/api/captures/{missing}/file/",
    ]:
        assert_error(c.get(url), 404)


@pytest.mark.parametrize("query", ["capture=null,null", "run=not-a-uuid", "capture=1"])
def test_a_filter_that_is_not_a_uuid_is_a_400_naming_it(owner, query):
    field = query.split("=")[0]
    assert_error(client_for(owner).get(f"/api/primitives/?{query}"), 400, field)


@pytest.mark.parametrize(
    "url, field, says",
    [
        ("/api/primitives/?part=ZZ", "part", "ZZ"),
        ("/api/primitives/?part=ram", "part", "ram"),
        ("/api/primitives/?genre=abc", "genre", "genre code"),
        ("/api/captures/?genre=karate", "genre", "genre code"),
        ("/api/captures/?genre=1.6.", "genre", "genre code"),
        ("/api/captures/?file_format=fbx", "file_format", "fbx"),
        ("/api/symbols/?part=ZZ", "part", "HD, BD, RAM, LAM, LG"),
        ("/api/symbols/?genre=abc", "genre", "genre code"),
        ("/api/primitives/?current=maybe", "current", "maybe"),  # was read as false
        ("/api/captures/?ordering=nope", "ordering", "'nope'"),  # was the default order
        ("/api/captures/?ordering=title,-nope", "ordering", "'-nope'"),
        ("/api/primitives/?ordering=capture", "ordering", "start_s"),
        ("/api/captures/?page_size=abc", "page_size", "whole number"),  # was ignored
        ("/api/primitives/?page_size=0", "page_size", "whole number"),
        ("/api/captures/?page_size=-1", "page_size", "whole number"),
    ],
)
def test_a_filter_value_that_cannot_match_is_a_400_naming_it(owner, url, field, says):
    # before: 200 and an empty list, as if nothing in the archive matched
    body = assert_error(client_for(owner).get(url), 400, field)
    assert says in " ".join(body["errors"][field]), body


def test_good_filter_values_still_filter(owner):
    make_capture(owner, genre="1.6.40", title="Sanchin")
    c = client_for(owner)
    for url in [
        "/api/primitives/?part=RAM",
        "/api/captures/?genre=1.6",
        "/api/captures/?file_format=bvh",
        "/api/symbols/?part=LG&genre=1",
        "/api/primitives/?current=true",
        "/api/primitives/?current=false&ordering=-duration_s",
        "/api/captures/?ordering=-title,duration_s",
        "/api/captures/?page_size=500",  # over 200: cut to 200, as before
    ]:
        assert c.get(url).status_code == 200, url
    assert [x["title"] for x in c.get("/api/captures/?genre=1.6").json()["results"]] == ["Sanchin"]
    assert c.get("/api/captures/?file_format=c3d").json()["results"] == []
    assert len(c.get("/api/captures/?file_format=bvh").json()["results"]) == 1


def test_score_against_a_non_uuid_is_a_404(owner):
    capture, run = make_capture(owner)
    r = client_for(owner).get(f"/api/runs/{run.id}/score/?against=null,null")
    assert_error(r, 404)


def test_an_unknown_file_role_is_a_json_404(owner):
    capture, _ = make_capture(owner)
    assert_error(client_for(owner).get(f"/api/captures/{capture.id}/file/?role=nope"), 404)


# --- characters the database cannot keep -------------------------------------------


def test_a_nul_character_is_a_400_not_a_database_error(owner):
    capture, _ = make_capture(owner)
    c = client_for(owner)
    assert_error(
        c.patch(f"/api/captures/{capture.id}/", {"title": "a\x00b"}, format="json"), 400, "title"
    )
    r = c.post(
        f"/api/captures/{capture.id}/runs/",
        {"kind": "manual", "parts": {"RAM": {"boundaries": [10]}}, "source": "a\x00"},
        format="json",
    )
    assert_error(r, 400, "source")
    r = c.post(
        f"/api/captures/{capture.id}/runs/",
        {"part_map": {"roles": {"right_hand": "a\x00"}}},
        format="json",
    )
    assert r.status_code == 400, r.content
    assert SegmentationRun.objects.count() == 1


def test_the_demo_bytes_still_upload(owner):
    assert upload(client_for(owner), demo_bytes(seed=4)).status_code == 201


# --- a refused request changes nothing --------------------------------------------

PART_MAP = {
    "roles": {
        "root": "root",
        "right_hand": "rwrist",
        "left_hand": "lwrist",
        "head": "head",
        "chest": "thorax",
        "right_foot": "rfoot",
        "left_foot": "lfoot",
    }
}


def _state(capture: Capture) -> tuple:
    capture.refresh_from_db()
    return (
        capture.part_map,
        capture.title,
        capture.genre,
        capture.updated_at,
        sorted(t.name for t in capture.tags.all()),
        sorted(str(r.id) for r in capture.runs.all()),
    )


@pytest.mark.parametrize(
    "body",
    [
        {"part_map": PART_MAP, "genre": "karate"},
        {"part_map": PART_MAP, "title": "t" * 256},
        {"part_map": PART_MAP, "tags": ["kata", "k" * 65]},
        {"part_map": PART_MAP, "visibility": "secret"},
        {"title": "renamed", "part_map": {"roles": {"right_hand": "no_such_joint"}}},
        {"title": "renamed", "part_map": "not an object"},
        {"title": "renamed", "tags": ["kata"], "genre": "1.6.40", "capture_date": "never"},
    ],
)
def test_a_patch_answered_400_changes_nothing_and_queues_no_run(
    owner, body, django_capture_on_commit_callbacks
):
    capture, _ = make_capture(owner, title="Sanchin", genre="1.6")
    before = _state(capture)
    with django_capture_on_commit_callbacks() as sends:  # what would go to the broker
        r = client_for(owner).patch(f"/api/captures/{capture.id}/", body, format="json")
    assert r.status_code == 400, r.json()
    assert isinstance(r.json()["detail"], str) and r.json()["field"], r.json()
    assert _state(capture) == before
    assert sends == []


def test_a_valid_patch_changes_the_metadata_and_the_part_map_together(owner):
    capture, first = make_capture(owner, title="Sanchin")
    r = client_for(owner).patch(
        f"/api/captures/{capture.id}/",
        {"part_map": PART_MAP, "title": "Sanchin kata", "tags": ["kata"]},
        format="json",
    )
    assert r.status_code == 200, r.json()
    body = r.json()
    assert body["title"] == "Sanchin kata" and body["tags"] == ["kata"]
    assert body["part_map"]["roles"]["right_hand"] == "rwrist"
    assert body["latest_run"]["id"] == body["new_run"]["id"] != str(first.id)
    capture.refresh_from_db()
    assert capture.part_map["source"] == "explicit" and capture.title == "Sanchin kata"


def test_skeleton_and_ingest_cannot_be_patched(owner):
    capture, _ = make_capture(owner)
    skeleton = capture.skeleton
    r = client_for(owner).patch(
        f"/api/captures/{capture.id}/", {"skeleton": {"names": []}, "ingest": {}}, format="json"
    )
    assert r.status_code == 200
    capture.refresh_from_db()
    assert capture.skeleton == skeleton and capture.ingest


@pytest.mark.parametrize("param", ["search", "genre", "tag", "owner", "performer", "ordering"])
def test_a_nul_in_a_query_parameter_is_a_400_naming_it(owner, param):
    make_capture(owner, "public")
    for base in ("/api/captures/", "/api/primitives/"):
        assert_error(client_for(owner).get(f"{base}?{param}=a%00b"), 400, param)


def test_an_upload_whose_form_fields_are_over_the_memory_limit_is_a_413(owner, settings):
    settings.DATA_UPLOAD_MAX_MEMORY_SIZE = 2048
    assert_error(upload(client_for(owner), notes="n" * 5000), 413)
    assert Capture.objects.count() == 0


def test_an_upload_with_too_many_form_fields_is_a_400(owner, settings):
    settings.DATA_UPLOAD_MAX_NUMBER_FIELDS = 20
    fields = {f"x{i}": "1" for i in range(50)}
    assert_error(upload(client_for(owner), **fields), 400)
    assert Capture.objects.count() == 0


# --- a refused file names its upload field ------------------------------------------

BAD_ASF = (
    b":version 1.10\n:name x\n:units\n  mass 1.0\n  length 0.45\n  angle deg\n:root\n"
    b"  order TX TY TZ RX RY RZ\n  axis XYZ\n  position 0 0 0\n  orientation 0 0 0\n"
    b":bonedata\n  begin\n    id 1\n    name lhipjoint\n    direction 0 1 0\n    length abc\n"
)


def named(data: bytes, name: str) -> io.BytesIO:
    f = io.BytesIO(data)
    f.name = name
    return f


def test_a_refused_file_names_its_field_and_its_own_name(owner, shared_data):
    c = client_for(owner)
    amc = (shared_data / "cmu" / "86_01.amc").read_bytes()
    # a bad skeleton: named as the user named it (before: its temporary file's name) and
    # the field is asf (before: null)
    r = c.post(
        "/api/captures/",
        {"file": named(amc, "86_01.amc"), "asf": named(BAD_ASF, "bad86.asf")},
        format="multipart",
    )
    body = assert_error(r, 400, "asf")
    assert body["detail"].startswith("bad86.asf: line 17: length"), body
    r = c.post("/api/captures/", {"file": named(amc, "86_01.amc")}, format="multipart")
    assert_error(r, 400, "asf")
    c3d = (shared_data / "dfki" / "subject1_run2.c3d").read_bytes()
    r = c.post(
        "/api/captures/",
        {"file": named(c3d, "s2.c3d"), "markers": named(b'{"points": 5}', "mymap.json")},
        format="multipart",
    )
    assert assert_error(r, 400, "markers")["detail"].startswith("mymap.json: points")
    r = c.post("/api/captures/", {"file": named(b"hello world\n", "x.bvh")}, format="multipart")
    assert (
        assert_error(r, 400, "file")["detail"] == "x.bvh: line 1: expected HIERARCHY, got 'hello'"
    )
    assert Capture.objects.count() == 0

"""Marker maps in the archive: the lab's named maps (CRUD, who sees which), an upload
that chooses one, a capture's raw markers, and a new map for a marker capture."""

from __future__ import annotations

import io
import json
from pathlib import Path
from urllib.parse import unquote

import numpy as np
import pytest

from archive.models import Capture, CaptureFile, LabMarkerMap, SegmentationRun
from buyofu.body import PARTS
from buyofu.kinematics import to_y_up
from buyofu.readers.c3d import read_c3d_markers
from buyofu.readers.marker_maps import parse_marker_map
from tests.core.test_marker_inference import DANCE_27, marker_take
from tests.service.conftest import client_for
from tests.service.test_api import run_now

pytestmark = pytest.mark.django_db

DFKI_MAP = {
    "name": "dfki_right_arm",
    "description": "DFKI pick-and-place: right arm and back",
    "points": {
        "root": ["Back top", "Back right", "Back left"],
        "right_hand": ["Hand top", "Hand right", "Hand left"],
        "right_elbow": ["Elbow"],
        "right_shoulder": ["Shoulder"],
    },
}


def post_map(client, doc=DFKI_MAP, **extra):
    return client.post("/api/marker-maps/", {**doc, **extra}, format="json")


def upload_file(client, path: Path, **fields):
    with open(path, "rb") as f:
        data = io.BytesIO(f.read())
    data.name = path.name
    return client.post("/api/captures/", {"file": data, **fields}, format="multipart")


# --- named maps ----------------------------------------------------------------------


def test_a_named_map_is_created_read_and_downloaded_in_the_markers_format(owner):
    c = client_for(owner)
    r = post_map(c)
    assert r.status_code == 201, r.json()
    body = r.json()
    assert body["owner"] == "owner" and body["visibility"] == "internal"
    assert body["points"]["right_hand"] == ["Hand top", "Hand right", "Hand left"]
    got = c.get(f"/api/marker-maps/{body['id']}/download/")
    assert got.status_code == 200
    assert "attachment" in got["Content-Disposition"]
    # The same JSON `buyofu segment --markers` reads.
    m = parse_marker_map(got.content.decode(), name="dl.json")
    assert m.name == "dfki_right_arm" and m.points["right_shoulder"] == ("Shoulder",)
    assert c.get("/api/marker-maps/").json()["count"] == 1


def test_the_shared_dfki_markers_file_is_accepted_as_is(owner, shared_data):
    doc = json.loads((shared_data / "dfki" / "markers.json").read_text())
    r = post_map(client_for(owner), {**doc, "name": "dfki"})
    assert r.status_code == 201, r.json()


def test_who_sees_which_named_map(owner, other):
    c = client_for(owner)
    private = post_map(c, visibility="private").json()["id"]
    internal = post_map(c, {**DFKI_MAP, "name": "shared"}).json()["id"]
    public = post_map(c, {**DFKI_MAP, "name": "open"}, visibility="public").json()["id"]
    assert client_for(other).get(f"/api/marker-maps/{private}/").status_code == 404
    assert client_for(other).get(f"/api/marker-maps/{internal}/").status_code == 200
    assert client_for().get(f"/api/marker-maps/{internal}/").status_code == 404
    assert client_for().get(f"/api/marker-maps/{public}/").status_code == 200
    assert {m["id"] for m in client_for().get("/api/marker-maps/").json()["results"]} == {public}


def test_only_the_owner_changes_or_deletes_a_named_map(owner, other):
    mid = post_map(client_for(owner)).json()["id"]
    o = client_for(other)
    assert (
        o.patch(f"/api/marker-maps/{mid}/", {"description": "x"}, format="json").status_code == 403
    )
    assert o.delete(f"/api/marker-maps/{mid}/").status_code == 403
    r = client_for(owner).patch(
        f"/api/marker-maps/{mid}/", {"points": {"head": ["Hand top"]}}, format="json"
    )
    assert r.status_code == 200 and r.json()["points"] == {"head": ["Hand top"]}
    assert r.json()["name"] == "dfki_right_arm"
    assert client_for(owner).delete(f"/api/marker-maps/{mid}/").status_code == 204
    assert client_for().post("/api/marker-maps/", DFKI_MAP, format="json").status_code == 401


def test_a_bad_named_map_names_the_field_and_a_second_one_by_that_name_is_409(owner):
    c = client_for(owner)
    r = post_map(c, {**DFKI_MAP, "points": {"right_hand": []}})
    assert r.status_code == 400
    assert "right_hand" in json.dumps(r.json())
    r = post_map(c, {**DFKI_MAP, "points": {"head": ["A", "A"]}})
    assert r.status_code == 400 and "listed twice" in r.json()["detail"]
    assert r.json()["field"] == "points.head"
    r = post_map(c, {**DFKI_MAP, "min_label_share": 2})
    assert r.status_code == 400 and r.json()["field"] == "min_label_share"
    assert post_map(c).status_code == 201
    r = post_map(c)
    assert r.status_code == 409 and r.json()["field"] == "name"
    # the field named once in each: the page showed errors.name as "name: name: you ..."
    said = r.json()["errors"]["name"]
    assert said == [f"you already have a marker map named {DFKI_MAP['name']!r}"], said
    assert r.json()["detail"] == f"name: {said[0]}"
    assert LabMarkerMap.objects.count() == 1


# --- uploads that choose a named map ---------------------------------------------------


def test_an_upload_chooses_a_named_map(owner, other, shared_data):
    c3d = shared_data / "dfki" / "subject1_run1.c3d"
    mid = post_map(client_for(owner)).json()["id"]
    r = upload_file(client_for(other), c3d, marker_map=mid)  # an internal map: others use it
    assert r.status_code == 201, r.json()
    cap = Capture.objects.get(pk=r.json()["capture"]["id"])
    assert cap.skeleton["names"] == ["root", "right_hand", "right_elbow", "right_shoulder"]
    assert cap.ingest["extra"]["marker_map"]["name"] == "dfki_right_arm"
    kept = cap.files.get(role=CaptureFile.Role.MARKERS)
    with kept.file.open("rb") as f:
        assert parse_marker_map(f.read().decode(), name="kept").points["root"] == (
            "Back top",
            "Back right",
            "Back left",
        )
    run = run_now(SegmentationRun.objects.get(pk=r.json()["first_run"]["id"]))
    assert run.status == "succeeded" and run.result["parts"]["RAM"]["available"]


def test_an_upload_refuses_a_map_file_and_a_named_map_together_or_an_unknown_id(owner, shared_data):
    c3d = shared_data / "dfki" / "subject1_run2.c3d"
    c = client_for(owner)
    mid = post_map(c, visibility="private").json()["id"]
    with open(shared_data / "dfki" / "markers.json", "rb") as m:
        mf = io.BytesIO(m.read())
    mf.name = "markers.json"
    r = upload_file(c, c3d, marker_map=mid, markers=mf)
    assert r.status_code == 400 and r.json()["field"] == "marker_map"
    r = upload_file(c, c3d, marker_map="7d0f6a4e-0000-4000-8000-000000000000")
    assert r.status_code == 400 and "no marker map" in r.json()["detail"]
    assert not Capture.objects.exists()


# --- raw markers and a new map for a capture ------------------------------------------------


def test_the_raw_markers_of_a_c3d_capture(owner, other, shared_data):
    c3d = shared_data / "dfki" / "subject1_run1.c3d"
    r_up = upload_file(client_for(owner), c3d).json()
    cap = r_up["capture"]
    r = client_for(owner).get(f"/api/captures/{cap['id']}/markers/")
    assert r.status_code == 200
    raw = read_c3d_markers(c3d)
    labels = json.loads(unquote(r["X-Buyofu-Labels"]))
    assert labels == list(raw.labels)
    n_frames, n_markers = int(r["X-Buyofu-Frames"]), int(r["X-Buyofu-Markers"])
    pos = np.frombuffer(r.content, "<f4").reshape(n_frames, n_markers, 3)
    expect = to_y_up(raw.positions * 0.001, r_up["summary"]["up_axis"])
    np.testing.assert_allclose(pos, expect, atol=1e-5, equal_nan=True)
    assert client_for(other).get(f"/api/captures/{cap['id']}/markers/").status_code == 404


def test_a_new_map_for_a_capture_starts_a_run_and_can_be_kept_as_a_named_map(
    owner, other, shared_data
):
    c3d = shared_data / "dfki" / "subject1_run3.c3d"
    c = client_for(owner)
    body = upload_file(c, c3d).json()
    cid = body["capture"]["id"]
    assert c.get(body["summary"]["report"]).json()["extra"]["marker_map"]["source"] == "inferred"
    first = run_now(SegmentationRun.objects.get(pk=body["first_run"]["id"]))
    assert not first.result["parts"]["RAM"]["available"]
    assert "--markers" in first.result["parts"]["RAM"]["reason"]

    url = f"/api/captures/{cid}/marker-map/"
    queued = c.post(f"/api/captures/{cid}/runs/", {"method": "yukawa2004"}, format="json").json()
    r = c.post(url, {"marker_map": DFKI_MAP}, format="json")
    assert r.status_code == 409 and r.json()["run"] == queued["id"]  # not while a run waits
    c.post(f"/api/runs/{queued['id']}/cancel/")
    assert client_for(other).post(url, {"marker_map": DFKI_MAP}, format="json").status_code == 404
    # seen but not owned: 403 as every other write (it was a 404 with a permission message)
    Capture.objects.filter(pk=cid).update(visibility="internal")
    r = client_for(other).post(url, {"marker_map": DFKI_MAP}, format="json")
    assert r.status_code == 403 and "only its owner" in r.json()["detail"], r.json()
    r = c.post(url, {"marker_map": DFKI_MAP, "save_as": {"name": "lab dfki"}}, format="json")
    assert r.status_code == 202, r.json()
    out = r.json()
    assert out["marker_map"]["source"] == "given" and out["saved_map"]["name"] == "lab dfki"
    cap = Capture.objects.get(pk=cid)
    assert cap.n_points == 4 and "right_hand" in cap.skeleton["names"]
    assert cap.part_map["roles"]["right_hand"] == "right_hand"
    blob = b"".join(c.get(f"/api/captures/{cid}/motion/").streaming_content)
    assert len(blob) == cap.n_frames * 4 * 3 * 4
    run = run_now(SegmentationRun.objects.get(pk=out["new_run"]["id"]))
    assert run.status == "succeeded" and run.result["parts"]["RAM"]["available"]
    assert LabMarkerMap.objects.get(name="lab dfki").points == DFKI_MAP["points"]
    # The first run keeps its own result.
    first.refresh_from_db()
    assert not first.result["parts"]["RAM"]["available"]


def test_a_map_that_does_not_fit_the_capture_changes_nothing(owner, shared_data):
    c3d = shared_data / "dfki" / "subject1_run4.c3d"
    c = client_for(owner)
    cid = upload_file(c, c3d).json()["capture"]["id"]
    before = Capture.objects.get(pk=cid)
    bad = {"name": "x", "points": {"right_hand": ["No such marker"]}}
    r = c.post(f"/api/captures/{cid}/marker-map/", {"marker_map": bad}, format="json")
    assert r.status_code == 400 and "No such marker" in r.json()["detail"]
    r = c.post(f"/api/captures/{cid}/marker-map/", {"marker_map": []}, format="json")
    assert r.status_code == 400 and r.json()["field"] == "marker_map"
    r = c.post(
        f"/api/captures/{cid}/marker-map/",
        {"marker_map": {"points": {"head": [1]}}},
        format="json",
    )
    assert r.status_code == 400 and r.json()["field"] == "marker_map.points.head", r.json()
    after = Capture.objects.get(pk=cid)
    assert after.skeleton == before.skeleton and after.runs.count() == 1
    assert not after.files.filter(role=CaptureFile.Role.MARKERS).exists()


def test_a_renamed_marker_set_uploaded_without_a_map_is_segmented_on_all_parts(owner, tmp_path):
    path, _ = marker_take(tmp_path, DANCE_27)
    r = upload_file(client_for(owner), path)
    assert r.status_code == 201, r.json()
    inference = (
        client_for(owner)
        .get(r.json()["summary"]["report"])
        .json()["extra"]["marker_map"]["inference"]
    )
    assert len(inference["assignments"]) == 25
    run = run_now(SegmentationRun.objects.get(pk=r.json()["first_run"]["id"]))
    assert all(run.result["parts"][p]["available"] for p in PARTS)


def test_the_schema_lists_the_marker_map_endpoints():
    r = client_for().get("/api/schema/")
    for path in (
        b"/api/marker-maps/",
        b"/api/marker-maps/{id}/download/",
        b"/api/captures/{id}/markers/",
        b"/api/captures/{id}/marker-map/",
    ):
        assert path in r.content, path
    assert b"marker_map" in r.content

"""A run's boundaries and primitives as files (CSV, JSON), the ingest report at its own
URL, and /api/primitives/?current=true (each capture's current run only)."""

from __future__ import annotations

import csv
import io

import numpy as np
import pytest

from archive.current import current_run
from archive.models import Primitive
from archive.runs import create_manual_run, start_run
from tests.service.conftest import client_for
from tests.service.test_api import make_capture, run_now

pytestmark = pytest.mark.django_db


def test_boundaries_download_as_csv_and_json_match_the_run(owner):
    capture, run = make_capture(owner, visibility="public")
    run = run_now(run)
    c = client_for()
    r = c.get(f"/api/runs/{run.id}/boundaries/?as=csv")
    assert r.status_code == 200 and r["Content-Type"].startswith("text/csv")
    assert (
        r["Content-Disposition"] == f'attachment; filename="run-{str(run.id)[:8]}-boundaries.csv"'
    )
    rows = list(csv.DictReader(io.StringIO(r.content.decode())))
    parts = run.result["parts"]
    expected = [
        (p, b)
        for p in ("HD", "BD", "RAM", "LAM", "LG")
        if parts[p]["available"]
        for b in parts[p]["boundaries"]
    ]
    assert expected, "the synthetic take has boundaries"
    assert [(row["part"], int(row["frame"])) for row in rows] == expected
    first = rows[0]
    assert float(first["time_s"]) == pytest.approx(int(first["frame"]) / capture.fps)
    assert all(row["cases"] and row["filled"] in ("true", "false") for row in rows)
    doc = c.get(f"/api/runs/{run.id}/boundaries/").json()
    assert doc["run"] == str(run.id) and doc["fps"] == capture.fps
    assert [(b["part"], b["frame"]) for b in doc["boundaries"]] == expected


def test_primitives_download_lists_the_stored_primitives(owner):
    _, run = make_capture(owner, visibility="public")
    run = run_now(run)
    c = client_for()
    rows = list(
        csv.DictReader(
            io.StringIO(c.get(f"/api/runs/{run.id}/primitives/?as=csv").content.decode())
        )
    )
    assert len(rows) == Primitive.objects.filter(run=run).count() > 0
    ram = [r for r in rows if r["part"] == "RAM"]
    assert [[int(r["start_frame"]), int(r["end_frame"])] for r in ram] == run.result["parts"][
        "RAM"
    ]["primitives"]
    doc = c.get(f"/api/runs/{run.id}/primitives/?as=json").json()
    assert len(doc["primitives"]) == len(rows)


def test_a_download_of_an_unfinished_run_or_a_bad_kind_is_refused_in_the_error_shape(owner):
    _, run = make_capture(owner, visibility="public")
    r = client_for().get(f"/api/runs/{run.id}/boundaries/?as=csv")
    assert r.status_code == 409 and "queued" in r.json()["detail"]
    run = run_now(run)
    r = client_for().get(f"/api/runs/{run.id}/primitives/?as=xlsx")
    assert r.status_code == 400 and r.json()["field"] == "as"


def test_a_private_runs_download_answers_others_404(owner, other):
    _, run = make_capture(owner, visibility="private")
    run = run_now(run)
    assert client_for(owner).get(f"/api/runs/{run.id}/boundaries/").status_code == 200
    for who in (client_for(other), client_for()):
        assert who.get(f"/api/runs/{run.id}/boundaries/?as=csv").status_code == 404
        assert who.get(f"/api/runs/{run.id}/primitives/").status_code == 404


def test_a_manual_runs_boundaries_download_with_case_0(owner):
    capture, run = make_capture(owner, visibility="public")
    manual = create_manual_run(capture, owner, {"RAM": {"boundaries": [30, 90]}})
    rows = client_for().get(f"/api/runs/{manual.id}/boundaries/").json()["boundaries"]
    assert [(r["part"], r["frame"], r["cases"]) for r in rows] == [
        ("RAM", 30, "0"),
        ("RAM", 90, "0"),
    ]


def test_primitives_current_true_lists_only_each_captures_current_run(owner):
    a, first_a = make_capture(owner, visibility="public", seed=1)
    b, first_b = make_capture(owner, visibility="public", seed=2)
    run_now(first_a)
    run_now(first_b)
    newer = run_now(start_run(a, owner, "yukawa2004", {"thr_d_s": 0.5}, None, None))
    create_manual_run(a, owner, {"RAM": {"boundaries": [30, 90]}})
    assert current_run(a) == newer
    c = client_for()
    every = c.get("/api/primitives/?page_size=1").json()["count"]
    current = c.get("/api/primitives/?current=true&page_size=500").json()
    runs = {p["run"] for p in current["results"]}
    assert runs == {str(newer.id), str(first_b.id)}
    assert current["count"] == Primitive.objects.filter(run__in=[newer, first_b]).count()
    assert every == Primitive.objects.count() > current["count"]
    assert c.get("/api/primitives/?current=false&page_size=1").json()["count"] == every
    one = c.get(f"/api/primitives/?current=true&capture={a.id}&page_size=1").json()["count"]
    assert one == Primitive.objects.filter(run=newer).count()


def test_the_ingest_report_has_its_own_url(owner, other):
    capture, _ = make_capture(owner, visibility="private")
    r = client_for(owner).get(f"/api/captures/{capture.id}/report/")
    assert r.status_code == 200 and r.json() == capture.ingest and r.json()["format"] == "bvh"
    assert client_for(other).get(f"/api/captures/{capture.id}/report/").status_code == 404


def test_a_pose_strip_reads_a_few_frames_of_the_stored_positions(owner, other):
    from archive.storage import motion_of

    capture, _ = make_capture(owner, visibility="private")
    r = client_for(owner).get(f"/api/captures/{capture.id}/poses/?n=4")
    assert r.status_code == 200, r.json()
    body = r.json()
    assert body["parents"] == capture.skeleton["parents"]
    frames = [p["frame"] for p in body["poses"]]
    assert frames == [30, 90, 150, 210]  # the middles of four stretches of 240 frames
    motion = motion_of(capture)
    for pose in body["poses"]:
        xy = motion.positions[pose["frame"], :, :2]
        assert np.allclose(np.array(pose["points"], float), xy, atol=0.0006)
    assert client_for(other).get(f"/api/captures/{capture.id}/poses/").status_code == 404
    bad = client_for(owner).get(f"/api/captures/{capture.id}/poses/?n=99")
    assert bad.status_code == 400 and bad.json()["field"] == "n"


def test_the_library_list_and_the_detail_count_the_current_runs_primitives(owner):
    a, first = make_capture(owner, visibility="public", seed=1)
    b, _ = make_capture(owner, visibility="public", seed=2)  # its run never ran
    run_now(first)
    newer = run_now(start_run(a, owner, "yukawa2004", {"thr_d_s": 0.6}, None, None))
    create_manual_run(a, owner, {"RAM": {"boundaries": [30, 90]}})
    c = client_for()
    items = {i["id"]: i for i in c.get("/api/captures/").json()["results"]}
    endpoint = c.get(f"/api/primitives/?current=true&capture={a.id}&page_size=1").json()["count"]
    assert items[str(a.id)]["current_primitives"] == endpoint == newer.primitives.count() > 0
    assert items[str(b.id)]["current_primitives"] is None
    assert c.get(f"/api/captures/{a.id}/").json()["current_primitives"] == endpoint


def test_pose_strips_of_several_captures_in_one_request(owner, other):
    mine, _ = make_capture(owner, visibility="private", seed=1)
    shared, _ = make_capture(owner, visibility="public", seed=2)
    url = f"/api/captures/pose-strips/?capture={mine.id}&capture={shared.id}&n=3"
    both = client_for(owner).get(url).json()["results"]
    assert set(both) == {str(mine.id), str(shared.id)}
    one = client_for(owner).get(f"/api/captures/{shared.id}/poses/?n=3").json()
    assert both[str(shared.id)] == one
    assert set(client_for(other).get(url).json()["results"]) == {str(shared.id)}
    bad = client_for().get("/api/captures/pose-strips/?capture=nope")
    assert bad.status_code == 400 and bad.json()["field"] == "capture"
    many = "&".join(f"capture={shared.id}" for _ in range(25))
    assert client_for().get(f"/api/captures/pose-strips/?{many}").status_code == 400
    assert client_for().get("/api/captures/pose-strips/").status_code == 400


def test_a_capture_without_stored_positions_has_no_strip_and_a_404_that_says_so(owner):
    # an archive can bring a capture without its positions: the strips left it out and
    # its poses and motion answered 500 ("no file associated")
    with_motion, _ = make_capture(owner, visibility="private", seed=1)
    bare, _ = make_capture(owner, visibility="private", seed=2)
    bare.motion_file.name = ""
    bare.save(update_fields=["motion_file"])
    c = client_for(owner)
    url = f"/api/captures/pose-strips/?capture={with_motion.id}&capture={bare.id}"
    r = c.get(url)
    assert r.status_code == 200, r.content
    assert set(r.json()["results"]) == {str(with_motion.id)}
    for what in ("poses", "motion"):
        r = c.get(f"/api/captures/{bare.id}/{what}/")
        assert r.status_code == 404, (what, r.content)
        assert "has no stored positions" in r.json()["detail"]


def test_a_current_run_without_primitives_counts_none_not_an_older_runs(owner):
    from archive.models import RunKind, RunStatus, SegmentationRun

    a, first = make_capture(owner, visibility="public", seed=1)
    run_now(first)
    empty = SegmentationRun.objects.create(
        capture=a,
        created_by=owner,
        method="yukawa2004",
        algorithm_version="1.0",
        kind=RunKind.AUTO,
        status=RunStatus.SUCCEEDED,
        result={"parts": {}},
    )
    assert current_run(a) == empty
    item = client_for().get("/api/captures/").json()["results"][0]
    assert item["current_primitives"] is None
    assert client_for().get("/api/primitives/?current=true").json()["count"] == 0

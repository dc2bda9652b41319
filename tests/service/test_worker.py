"""End to end: upload over the API, a real Celery worker process on real Redis segments
the take in PostgreSQL, and the boundaries equal the core's on the same file."""

from __future__ import annotations

import io
import time

import pytest

from buyofu.readers import read_motion
from buyofu.readers.marker_maps import load_marker_map
from buyofu.segment import segment
from tests.service.conftest import client_for, wait_for_run

pytestmark = pytest.mark.django_db(transaction=True)


def post_file(client, path, **extra_files):
    files = {"file": io.BytesIO(path.read_bytes())}
    files["file"].name = path.name
    for key, p in extra_files.items():
        files[key] = io.BytesIO(p.read_bytes())
        files[key].name = p.name
    return client.post("/api/captures/", {**files, "visibility": "public"}, format="multipart")


def test_a_cmu_bvh_is_segmented_by_the_worker_like_the_core_does(
    worker_process, owner, shared_data
):
    path = shared_data / "cmu" / "86_01.bvh"
    t0 = time.monotonic()
    r = post_file(client_for(owner), path)
    assert r.status_code == 201, r.json()
    run = wait_for_run(client_for(), r.json()["first_run"]["id"])
    elapsed = time.monotonic() - t0
    assert run["status"] == "succeeded", run
    core = segment(read_motion(path)).to_dict()
    for part, pr in core["parts"].items():
        assert run["result"]["parts"][part]["boundaries"] == pr["boundaries"], part
        assert run["result"]["parts"][part]["cases"] == pr["cases"], part
    assert run["progress"] == 1.0 and run["timings"]["total_s"] > 0
    print(f"86_01.bvh upload to succeeded: {elapsed:.2f} s")


def test_a_dfki_c3d_with_its_marker_map(worker_process, owner, shared_data):
    c3d = shared_data / "dfki" / "subject1_run3.c3d"
    markers = shared_data / "dfki" / "markers.json"
    r = post_file(client_for(owner), c3d, markers=markers)
    assert r.status_code == 201, r.json()
    assert r.json()["summary"]["up_axis"] == "Z"
    run = wait_for_run(client_for(), r.json()["first_run"]["id"])
    assert run["status"] == "succeeded", run
    core = segment(read_motion(c3d, markers=load_marker_map(markers))).to_dict()
    assert run["result"]["parts"]["RAM"]["boundaries"] == core["parts"]["RAM"]["boundaries"]
    assert run["result"]["parts"]["LAM"] == {
        "available": False,
        "reason": core["parts"]["LAM"]["reason"],
    }


def test_a_second_method_and_parameters_run_as_new_runs(worker_process, owner, shared_data):
    path = shared_data / "cmu" / "13_29.bvh"
    c = client_for(owner)
    r = post_file(c, path)
    cid = r.json()["capture"]["id"]
    first = wait_for_run(c, r.json()["first_run"]["id"])
    r2 = c.post(
        f"/api/captures/{cid}/runs/",
        {"method": "speedvalley2026", "parts": ["RAM", "LG"]},
        format="json",
    )
    assert r2.status_code == 202
    second = wait_for_run(c, r2.json()["id"])
    assert second["status"] == "succeeded" and set(second["result"]["parts"]) == {"RAM", "LG"}
    assert c.get(f"/api/runs/{first['id']}/").json()["result"] == first["result"]  # untouched


def test_a_rejected_upload_leaves_no_run_running(worker_process, owner, tmp_path):
    bad = tmp_path / "cut.bvh"
    bad.write_bytes(
        b"HIERARCHY\nROOT a\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Xrotation Yrotation Zrotation\n"
    )
    r = post_file(client_for(owner), bad)
    assert r.status_code == 400
    from archive.models import Capture, SegmentationRun

    assert Capture.objects.count() == 0
    assert not SegmentationRun.objects.filter(status__in=["queued", "running"]).exists()

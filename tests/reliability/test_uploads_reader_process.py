"""Uploads over BUYOFU_UPLOAD_INLINE_READ_BYTES are read in a process of their own
(archive/reader_process.py): the same capture as when read in the web process, the
reader's message as a 400 for a bad file, and the extra files (ASF, marker map) and the
`fps` field passed through."""

from __future__ import annotations

import io

import pytest

from archive.models import Capture, CaptureFile
from tests.service.conftest import client_for

pytestmark = pytest.mark.django_db(transaction=True)


def post(user, **files_and_fields):
    data = {}
    for key, value in files_and_fields.items():
        if isinstance(value, tuple):
            f = io.BytesIO(value[1])
            f.name = value[0]
            data[key] = f
        else:
            data[key] = value
    return client_for(user).post("/api/captures/", data, format="multipart")


def report(body: dict) -> dict:
    """The whole ingest report of an uploaded capture (the upload answer has a summary)."""
    return Capture.objects.get(pk=body["capture"]["id"]).ingest


def test_a_take_read_in_its_own_process_is_the_capture_read_inline(
    settings, owner, other, shared_data
):
    path = shared_data / "cmu" / "13_29.bvh"
    settings.BUYOFU_UPLOAD_INLINE_READ_BYTES = 10**12
    inline = post(owner, file=(path.name, path.read_bytes()))
    settings.BUYOFU_UPLOAD_INLINE_READ_BYTES = 0
    child = post(other, file=(path.name, path.read_bytes()))
    assert inline.status_code == child.status_code == 201, child.content
    a, b = inline.json(), child.json()
    for key in ("fps", "n_frames", "duration_s", "n_points", "skeleton", "part_map", "units"):
        assert a["capture"][key] == b["capture"][key], key
    assert {k: v for k, v in a["summary"].items() if k != "report"} == {
        k: v for k, v in b["summary"].items() if k != "report"
    }
    assert report(a) == report(b)
    stored = []
    for x in (a, b):
        with Capture.objects.get(pk=x["capture"]["id"]).motion_file.open("rb") as f:
            stored.append(f.read())
    first, second = stored
    assert (
        first == second and len(first) == a["capture"]["n_frames"] * a["capture"]["n_points"] * 12
    )


def test_a_bad_file_read_in_its_own_process_is_a_400_with_the_readers_words(settings, owner):
    settings.BUYOFU_UPLOAD_INLINE_READ_BYTES = 0
    r = post(owner, file=("cut.bvh", b"HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n"))
    assert r.status_code == 400, r.content
    assert r.json()["detail"].startswith("cut.bvh")
    assert Capture.objects.count() == 0 and CaptureFile.objects.count() == 0


def test_an_amc_with_its_asf_and_fps_and_a_c3d_with_its_marker_map(settings, owner, shared_data):
    settings.BUYOFU_UPLOAD_INLINE_READ_BYTES = 0
    cmu, dfki = shared_data / "cmu", shared_data / "dfki"
    amc = post(
        owner,
        file=("13_29.amc", (cmu / "13_29.amc").read_bytes()),
        asf=("13.asf", (cmu / "13.asf").read_bytes()),
        fps="60",
    )
    assert amc.status_code == 201, amc.content
    assert amc.json()["capture"]["fps"] == 60.0 and report(amc.json())["fps_given"] == 60.0
    c3d = post(
        owner,
        file=("subject1_run3.c3d", (dfki / "subject1_run3.c3d").read_bytes()),
        markers=("markers.json", (dfki / "markers.json").read_bytes()),
    )
    assert c3d.status_code == 201, c3d.content
    assert c3d.json()["summary"]["up_axis"] == "Z"
    roles = sorted(
        CaptureFile.objects.filter(capture_id=c3d.json()["capture"]["id"]).values_list(
            "role", flat=True
        )
    )
    assert roles == ["main", "markers"]

"""The upload's optional `fps` field (issue 9, point 4): AMC files store no frame rate, so
the archive takes one on upload, says it in the ingest report, and the worker reads the
stored take at the same rate."""

from __future__ import annotations

import io
import json
from pathlib import Path

import pytest

from archive.models import Capture
from archive.storage import motion_of
from tests.service.conftest import client_for

pytestmark = pytest.mark.django_db(transaction=True)


def post_amc(user, shared_data: Path, **fields):
    amc = io.BytesIO((shared_data / "cmu" / "86_01.amc").read_bytes())
    amc.name = "86_01.amc"
    asf = io.BytesIO((shared_data / "cmu" / "86.asf").read_bytes())
    asf.name = "86.asf"
    return client_for(user).post(
        "/api/captures/", {"file": amc, "asf": asf, **fields}, format="multipart"
    )


def report(r) -> dict:
    """The whole ingest report of an uploaded capture (the upload answer has a summary)."""
    return Capture.objects.get(pk=r.json()["capture"]["id"]).ingest


def test_an_amc_uploaded_with_fps_60_is_a_60_fps_capture(owner, shared_data):
    r = post_amc(owner, shared_data, fps="60")
    assert r.status_code == 201, r.json()
    cap = r.json()["capture"]
    assert cap["fps"] == 60.0
    assert cap["duration_s"] == pytest.approx(cap["n_frames"] / 60.0)
    ingest = Capture.objects.get(pk=cap["id"]).ingest
    assert ingest["fps_given"] == 60.0
    assert any("fps 60 given" in a for a in ingest["assumptions"]), ingest["assumptions"]
    # the worker reads the stored take back at the rate given on upload
    assert motion_of(Capture.objects.get(pk=cap["id"])).fps == 60.0


def test_without_fps_an_amc_is_read_at_120_and_the_report_says_so(owner, shared_data):
    r = post_amc(owner, shared_data)
    assert r.status_code == 201, r.json()
    assert r.json()["capture"]["fps"] == 120.0
    assert "fps_given" not in report(r)
    assert any("120 fps assumed" in a for a in r.json()["summary"]["assumptions"])
    assert motion_of(Capture.objects.get(pk=r.json()["capture"]["id"])).fps == 120.0


@pytest.mark.parametrize("bad", ["0", "-30", "abc", "nan"])
def test_a_bad_fps_is_a_400_naming_the_field_and_stores_nothing(owner, shared_data, bad):
    r = post_amc(owner, shared_data, fps=bad)
    assert r.status_code == 400, r.content
    assert "fps" in json.dumps(r.json())
    assert Capture.objects.count() == 0


def test_the_upload_page_offers_the_frame_rate_in_both_languages(owner):
    from django.test import Client

    c = Client()
    c.force_login(owner)
    en = c.get("/upload/").content.decode()
    assert 'name="fps" type="number"' in en and "Frame rate in frames per second" in en
    c.post("/i18n/setlang/", {"language": "ja", "next": "/upload/"})
    ja = c.get("/upload/").content.decode()
    assert 'name="fps"' in ja and "フレームレート（毎秒フレーム数" in ja

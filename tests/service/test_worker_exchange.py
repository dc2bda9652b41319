"""The archive API end to end with a real Celery worker on Redis: export, download with a
token, import (twice), an ELAN file, refusals; the statuses are the runs'.

Named to run after test_execution.py: the session's worker (its sweeper) must not be up
while that file races claims on runs whose leases it expires on purpose."""

from __future__ import annotations

import io
import json
import time
import zipfile
from pathlib import Path

import pytest
from django.conf import settings
from rest_framework.test import APIClient

from archive.ingest import delete_capture
from archive.models import Capture, SegmentationRun
from exchange.models import Import
from tests.service.conftest import client_for, wait_for_run
from tests.service.test_worker import post_file

pytestmark = pytest.mark.django_db(transaction=True)


def token_client(username: str, password: str) -> APIClient:
    c = APIClient()
    r = c.post("/api/auth/token/", {"username": username, "password": password}, format="json")
    assert r.status_code == 200, r.content
    c.credentials(HTTP_AUTHORIZATION=f"Token {r.json()['token']}")
    return c


def wait_for(client: APIClient, url: str, timeout: float = 120.0) -> dict:
    deadline = time.monotonic() + timeout
    body: dict = {}
    while time.monotonic() < deadline:
        body = client.get(url).json()
        if body["status"] in ("succeeded", "failed", "canceled"):
            return body
        time.sleep(0.1)
    raise AssertionError(f"{url} did not finish: {body}")


def upload_archive(client: APIClient, data: bytes, name: str = "archive.zip", **extra):
    f = io.BytesIO(data)
    f.name = name
    return client.post("/api/imports/", {"file": f, **extra}, format="multipart")


def imports_left(wait_s: float = 20.0) -> list[str]:
    """The uploaded archives still stored. The worker removes an import's upload right
    after it records the job's outcome (so a retry of a lost job still has it): a test
    that has just seen the outcome waits for the removal, up to ``wait_s``."""
    folder = Path(settings.MEDIA_ROOT) / "imports"
    deadline = time.monotonic() + wait_s
    while True:
        left = sorted(p.name for p in folder.iterdir()) if folder.is_dir() else []
        if not left or time.monotonic() > deadline:
            return left
        time.sleep(0.1)


def test_export_download_and_import_through_the_api_and_the_worker(
    worker_process, owner, shared_data
):
    c = token_client("owner", "owner-pass")
    r = post_file(c, shared_data / "cmu" / "86_01.bvh")
    cid = r.json()["capture"]["id"]
    run = wait_for_run(c, r.json()["first_run"]["id"])
    assert run["status"] == "succeeded"

    r = c.post("/api/exports/", {"captures": [cid]}, format="json")
    assert r.status_code == 202 and set(r.json()) == {"id", "status"}
    assert r.json()["status"] == "queued"
    export = wait_for(c, f"/api/exports/{r.json()['id']}/")
    assert export["status"] == "succeeded", export
    assert export["progress"] == 1.0 and export["error"] == ""
    assert export["download"] == f"/api/exports/{export['id']}/download/"
    got = c.get(export["download"])  # token authentication, as every endpoint
    assert got.status_code == 200 and got["Content-Type"] == "application/zip"
    data = b"".join(got.streaming_content)
    assert len(data) == export["size_bytes"]
    with zipfile.ZipFile(io.BytesIO(data)) as zf:
        manifest = json.loads(zf.read("manifest.json"))
    assert [x["id"] for x in manifest["captures"]] == [cid]
    assert client_for().get(export["download"]).status_code == 401

    runs_before = set(SegmentationRun.objects.filter(capture_id=cid).values_list("id", flat=True))
    delete_capture(Capture.objects.get(pk=cid))
    r = upload_archive(c, data)
    assert r.status_code == 202 and r.json()["status"] == "queued"
    job = wait_for(c, f"/api/imports/{r.json()['id']}/")
    assert job["status"] == "succeeded", job
    assert job["captures"] == [cid] and job["summary"]["added"]["captures"] == 1
    assert (
        set(SegmentationRun.objects.filter(capture_id=cid).values_list("id", flat=True))
        == runs_before
    )
    assert c.get(f"/api/captures/{cid}/").status_code == 200

    r = upload_archive(c, data)  # the same archive again: nothing added, and it says so
    again = wait_for(c, f"/api/imports/{r.json()['id']}/")
    assert again["status"] == "succeeded" and again["captures"] == [cid]
    assert again["summary"]["message"].startswith("nothing added")
    assert imports_left() == []  # the uploads are not kept


def test_a_refused_archive_fails_the_import_with_the_member_and_the_reason(
    worker_process, owner, shared_data
):
    c = token_client("owner", "owner-pass")
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as zf:
        zf.writestr("manifest.json", json.dumps({"format": "buyofu-archive", "format_version": 7}))
    captures = Capture.objects.count()
    r = upload_archive(c, buf.getvalue(), "old.zip")
    assert r.status_code == 202
    job = wait_for(c, f"/api/imports/{r.json()['id']}/")
    assert job["status"] == "failed"
    assert job["error"].startswith("manifest.json: unknown format_version 7")
    assert Capture.objects.count() == captures and imports_left() == []


def test_an_eaf_imports_as_a_manual_run_through_the_worker(worker_process, owner, shared_data):
    c = token_client("owner", "owner-pass")
    r = post_file(c, shared_data / "cmu" / "86_01.bvh")
    cid = r.json()["capture"]["id"]
    wait_for_run(c, r.json()["first_run"]["id"])
    export = wait_for(
        c,
        f"/api/exports/{c.post('/api/exports/', {'captures': [cid]}, format='json').json()['id']}/",
    )
    data = b"".join(c.get(export["download"]).streaming_content)
    with zipfile.ZipFile(io.BytesIO(data)) as zf:
        eaf = zf.read(f"captures/{cid}/86_01.eaf")
    r = upload_archive(c, eaf, "86_01.eaf", capture=cid)
    assert r.status_code == 202, r.json()
    job = wait_for(c, f"/api/imports/{r.json()['id']}/")
    assert job["status"] == "succeeded", job
    assert job["kind"] == "eaf" and job["captures"] == [cid]
    run = c.get(f"/api/runs/{job['summary']['run']}/").json()
    assert run["kind"] == "manual" and run["source"] == "ELAN 86_01.eaf"
    auto = SegmentationRun.objects.filter(capture_id=cid, kind="auto").get()
    # unchanged in ELAN: the manual run has the automatic run's boundaries (ms rounding aside)
    for part, pr in run["result"]["parts"].items():
        want = auto.result["parts"][part]["boundaries"]
        assert len(pr["boundaries"]) == len(want), part
        assert max(abs(a - b) for a, b in zip(pr["boundaries"], want, strict=True)) <= 1


@pytest.mark.parametrize(
    "name, data, extra, field, words",
    [
        ("take.eaf", b"<ANNOTATION_DOCUMENT/>", {}, "capture", "give capture="),
        ("a.zip", b"not a zip", {}, "file", "not a zip archive"),
        (
            "a.zip",
            b"PK\x03\x04rest",
            {"capture": "00000000-0000-0000-0000-000000000000"},
            "capture",
            "only an ELAN file",
        ),
        (
            "take.eaf",
            b"<x/>",
            {"capture": "00000000-0000-0000-0000-000000000000"},
            "capture",
            "no capture with id",
        ),
    ],
)
def test_what_can_be_refused_before_reading_is_refused_at_once(
    owner, name, data, extra, field, words
):
    r = upload_archive(client_for(owner), data, name, **extra)
    assert r.status_code == 400, r.content
    assert r.json()["field"] == field and words in r.json()["detail"], r.json()
    assert not Import.objects.exists() and imports_left() == []


def test_an_import_needs_a_file(owner):
    r = client_for(owner).post("/api/imports/", {}, format="multipart")
    assert r.status_code == 400 and r.json()["field"] == "file"


def test_an_export_whose_worker_died_is_sent_again_by_the_sweep_and_finished(
    worker_process, owner, shared_data
):
    from datetime import timedelta

    from django.utils import timezone

    from archive import jobs
    from exchange.models import Export

    assert {k.model_label for k in jobs.kinds()} >= {"exchange.Export", "exchange.Import"}
    c = token_client("owner", "owner-pass")
    r = post_file(c, shared_data / "cmu" / "13_29.bvh")
    cid = r.json()["capture"]["id"]
    wait_for_run(c, r.json()["first_run"]["id"])
    past = timezone.now() - timedelta(hours=1)
    # as a worker killed mid-export leaves it: running, its lease expired, one attempt
    export = Export.objects.create(
        owner=owner,
        captures=[cid],
        status="running",
        worker="another-host:4242:lost-delivery",
        lease_until=past,
        attempts=1,
        sent_at=past,
        started_at=past,
    )
    counts = jobs.sweep()
    assert counts["sent"] >= 1
    done = wait_for(c, f"/api/exports/{export.id}/")
    assert done["status"] == "succeeded", done
    export.refresh_from_db()
    assert export.attempts == 2 and export.worker != "another-host:4242:lost-delivery"
    assert done["summary"]["captures"] == 1

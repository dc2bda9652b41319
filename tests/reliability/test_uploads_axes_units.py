"""The upload's optional `up_axis` and `units` fields: the overrides the command line has
(`--up`, `--units`) for a file whose axes or units the reader cannot know or guesses
wrong. Before, the fields were dropped without a word, and a Z-up BVH, which the
reader's own warning says to read with up_axis Z, could not be read so through the
service."""

from __future__ import annotations

import io

import numpy as np
import pytest

from archive.models import Capture
from archive.storage import motion_of
from buyofu.readers.bvh import parse_bvh
from buyofu.synthetic import bvh_text, generate
from tests.core.test_axes_units import z_up_bvh
from tests.service.conftest import client_for
from tests.service.test_marker_maps import DFKI_MAP, upload_file

pytestmark = pytest.mark.django_db(transaction=True)


@pytest.fixture(scope="module")
def takes() -> tuple[bytes, bytes]:
    y_up = bvh_text(generate(seconds=4, fps=30, seed=11))
    return y_up, z_up_bvh(y_up, scale=10.0)  # the same take, Z up, in millimetres


def post(user, data: bytes, name: str = "take.bvh", **fields):
    f = io.BytesIO(data)
    f.name = name
    return client_for(user).post("/api/captures/", {"file": f, **fields}, format="multipart")


def test_a_z_up_bvh_uploaded_with_up_axis_z_reads_as_its_y_up_original(owner, takes):
    y_up, z_up = takes
    r = post(owner, z_up, up_axis="z", units="mm")  # either case, as --up takes it
    assert r.status_code == 201, r.json()
    summary = r.json()["summary"]
    assert (summary["up_axis"], summary["source_units"]) == ("Z", "mm")
    cap = Capture.objects.get(pk=r.json()["capture"]["id"])
    assert cap.ingest["up_axis_source"] == "override" and cap.units == "mm"
    assert (cap.ingest["up_axis_given"], cap.ingest["units_given"]) == ("Z", "mm")
    assert not any("up_axis Z" in w for w in cap.ingest["warnings"])
    # the worker reads the stored take back the same way: the Y-up original's positions
    original = parse_bvh(y_up, "y.bvh")
    np.testing.assert_allclose(motion_of(cap).positions, original.positions, atol=2e-4)


def test_without_the_fields_the_z_up_take_lies_on_its_side_and_the_report_says_so(owner, takes):
    r = post(owner, takes[1])
    assert r.status_code == 201, r.json()
    s = r.json()["summary"]
    assert s["up_axis"] == "Y" and any("up_axis Z" in w for w in s["warnings"])


@pytest.mark.parametrize(
    ("field", "value"), [("up_axis", "X"), ("up_axis", "-Y"), ("units", "furlong")]
)
def test_a_bad_override_is_a_400_naming_the_field_and_stores_nothing(owner, takes, field, value):
    r = post(owner, takes[0], **{field: value})
    assert r.status_code == 400, r.content
    body = r.json()
    assert body["field"] == field and field in body["errors"], body
    assert Capture.objects.count() == 0


def test_a_new_marker_map_reads_the_take_with_what_the_upload_gave(owner, shared_data):
    """The rate given on upload survives a new marker map (before, the re-read used the
    file's POINT:RATE and dropped `fps_given`)."""
    c = client_for(owner)
    body = upload_file(c, shared_data / "dfki" / "subject1_run3.c3d", fps="120").json()
    cid = body["capture"]["id"]
    assert Capture.objects.get(pk=cid).fps == 120.0
    from archive.models import SegmentationRun
    from tests.service.test_api import run_now

    run_now(SegmentationRun.objects.get(pk=body["first_run"]["id"]))
    r = c.post(f"/api/captures/{cid}/marker-map/", {"marker_map": DFKI_MAP}, format="json")
    assert r.status_code == 202, r.json()
    cap = Capture.objects.get(pk=cid)
    assert cap.ingest["fps_given"] == 120.0 and cap.ingest["fps"] == 120.0
    assert motion_of(cap).fps == 120.0

"""The REST API through DRF's client, with personas on every endpoint."""

from __future__ import annotations

import hashlib
import io
import json
import uuid

import numpy as np
import pytest
from django.db import connection
from django.test.utils import CaptureQueriesContext

from archive.errors import InvalidInput
from archive.execution import claim_run, execute_run
from archive.ingest import create_capture
from archive.models import Capture, Primitive, SegmentationRun, Tag
from archive.runs import create_manual_run
from buyofu.synthetic import bvh_text, generate
from tests.service.conftest import client_for

pytestmark = pytest.mark.django_db


def demo_bytes(seed: int = 1, seconds: float = 8) -> bytes:
    return bvh_text(generate(seconds=seconds, fps=30, seed=seed))


def upload(client, data: bytes | None = None, name: str = "take.bvh", **fields):
    f = io.BytesIO(demo_bytes() if data is None else data)
    f.name = name
    return client.post("/api/captures/", {"file": f, **fields}, format="multipart")


def make_capture(user, visibility="private", seed=1, **meta):
    f = io.BytesIO(demo_bytes(seed))
    capture, run = create_capture(
        user, f, f"take{seed}.bvh", metadata={"visibility": visibility, **meta}
    )
    return capture, run


def run_now(run: SegmentationRun) -> SegmentationRun:
    """Execute a queued run in this process with the real service code (no worker)."""
    assert claim_run(str(run.id), "test-worker")
    execute_run(str(run.id), "test-worker")
    run.refresh_from_db()
    return run


# --- auth ------------------------------------------------------------------------


def test_a_token_is_issued_for_a_username_and_password(owner):
    c = client_for()
    r = c.post("/api/auth/token/", {"username": "owner", "password": "owner-pass"}, format="json")
    assert r.status_code == 200 and len(r.json()["token"]) >= 20
    token = r.json()["token"]
    r = c.post("/api/auth/token/", {"username": "owner", "password": "wrong"}, format="json")
    assert r.status_code == 400
    c.credentials(HTTP_AUTHORIZATION=f"Token {token}")
    assert upload(c).status_code == 201


def test_anonymous_users_cannot_upload():
    assert upload(client_for()).status_code == 401


# --- upload ----------------------------------------------------------------------


def test_an_upload_is_read_at_once_and_queues_the_first_run(owner):
    r = upload(
        client_for(owner),
        title="Sanchin",
        genre="1.6.40",
        tags="kata, karate",
        performer_name="山田",
    )
    assert r.status_code == 201, r.json()
    body = r.json()
    cap = body["capture"]
    assert (
        cap["title"] == "Sanchin"
        and cap["genre"] == "1.6.40"
        and sorted(cap["tags"]) == ["karate", "kata"]
    )
    assert cap["fps"] == 30.0 and cap["n_frames"] == 240 and cap["format"] == "bvh"
    assert cap["units"] == "cm" and cap["visibility"] == "private"
    # the answer has a summary; the whole ingest report is at its own URL
    assert "ingest" not in body and "ingest" not in cap
    summary = body["summary"]
    assert summary["format"] == "bvh" and summary["n_frames"] == 240 and summary["fps"] == 30.0
    assert summary["report"] == f"/api/captures/{cap['id']}/report/"
    report = client_for(owner).get(summary["report"])
    assert report.status_code == 200
    assert report.json()["rotation_orders"]["root"] == "ZYX"
    assert report.json()["n_frames"] == 240
    assert client_for().get(summary["report"]).status_code == 404  # private: as if missing
    assert body["first_run"]["status"] == "queued"
    run = SegmentationRun.objects.get(pk=body["first_run"]["id"])
    assert run.method == "yukawa2004" and run.params["thr_d_s"] == pytest.approx(1 / 3)
    assert cap["sha256"] == hashlib.sha256(demo_bytes()).hexdigest()


def test_the_same_bytes_twice_are_recognised(owner):
    c = client_for(owner)
    first = upload(c).json()["capture"]["id"]
    r = upload(c, name="again.bvh")
    assert r.status_code == 409 and r.json()["existing"] == first
    assert Capture.objects.count() == 1


def _bad_inputs() -> list[tuple[str, bytes, str]]:
    good = demo_bytes().decode()
    last = good.rstrip("\n").split("\n")[-1]
    return [
        ("empty.bvh", b"", "empty"),
        ("take.txt", b"hello", "unsupported file type"),
        # a lone skeleton: said so (it was "an AMC motion file needs its ASF skeleton")
        ("86.asf", b":version 1.10\n", "an ASF file is a skeleton only"),
        ("truncated.bvh", good[: len(good) // 2].rsplit("\n", 1)[0].encode(), "declared"),
        ("garbage.bvh", bytes(range(256)) * 8, "binary"),
        ("zero.bvh", good.replace("Frames: 240", "Frames: 0").encode(), "0 frames"),
        ("nan.bvh", good.replace(last, "nan " + " ".join(last.split()[1:])).encode(), "finite"),
        ("huge.bvh", good.replace("Frames: 240", "Frames: 2000000000").encode(), "declared"),
        ("garbage.c3d", b"\x00" * 1000, "c3d"),
    ]


@pytest.mark.parametrize(("name", "data", "words"), _bad_inputs())
def test_bad_input_is_refused_with_the_readers_message_and_nothing_is_kept(
    owner, name, data, words
):
    r = upload(client_for(owner), data, name=name)
    assert r.status_code == 400, r.json()
    assert name in r.json()["detail"] and words.lower() in r.json()["detail"].lower()
    assert Capture.objects.count() == 0 and SegmentationRun.objects.count() == 0


def test_an_upload_over_the_limit_is_413(owner, settings):
    settings.BUYOFU_MAX_UPLOAD_BYTES = 1000
    r = upload(client_for(owner))
    assert r.status_code == 413 and "limit" in r.json()["detail"]
    assert Capture.objects.count() == 0


def test_metadata_is_validated(owner):
    r = upload(client_for(owner), genre="karate")
    assert r.status_code == 400 and r.json()["field"] == "genre"
    assert r.json()["detail"].startswith("genre: ") and r.json()["errors"]["genre"]


# --- reading and permissions -----------------------------------------------------


def test_who_sees_which_capture(owner, other):
    private, _ = make_capture(owner, "private", seed=1)
    internal, _ = make_capture(owner, "internal", seed=2)
    public, _ = make_capture(owner, "public", seed=3)

    def ids(client):
        return {c["id"] for c in client.get("/api/captures/").json()["results"]}

    assert ids(client_for(owner)) == {str(private.id), str(internal.id), str(public.id)}
    assert ids(client_for(other)) == {str(internal.id), str(public.id)}
    assert ids(client_for()) == {str(public.id)}
    for client, code in ((client_for(other), 404), (client_for(), 404), (client_for(owner), 200)):
        for sub in ("", "file/", "motion/", "runs/"):
            r = client.get(f"/api/captures/{private.id}/{sub}")
            assert r.status_code == code, sub
            if r.streaming:  # read to the end: the test client then closes the file
                b"".join(r.streaming_content)
    assert client_for().get(f"/api/captures/{internal.id}/").status_code == 404
    assert client_for().get(f"/api/captures/{public.id}/").status_code == 200


def test_only_the_owner_changes_or_deletes(owner, other, django_user_model):
    internal, _ = make_capture(owner, "internal")
    url = f"/api/captures/{internal.id}/"
    assert client_for(other).patch(url, {"title": "mine now"}, format="json").status_code == 403
    assert client_for().patch(url, {"title": "x"}, format="json").status_code == 401
    assert client_for(other).delete(url).status_code == 403
    r = client_for(owner).patch(url, {"title": "Tensho", "tags": ["kata"]}, format="json")
    assert r.status_code == 200 and r.json()["title"] == "Tensho" and r.json()["tags"] == ["kata"]
    assert (
        client_for(owner).patch(url, {"fps": 1}, format="json").json()["fps"] == 30.0
    )  # read-only
    staff = django_user_model.objects.create_user("curator", password="x", is_staff=True)
    assert client_for(staff).patch(url, {"notes": "checked"}, format="json").status_code == 200
    assert client_for(owner).delete(url).status_code == 204
    assert not Capture.objects.filter(pk=internal.pk).exists()


def test_the_original_file_comes_back_byte_for_byte(owner):
    capture, _ = make_capture(owner)
    r = client_for(owner).get(f"/api/captures/{capture.id}/file/")
    assert r.status_code == 200
    data = b"".join(r.streaming_content)
    assert data == demo_bytes(1) and r["X-Content-SHA256"] == hashlib.sha256(data).hexdigest()


def test_the_motion_is_float32_frames_by_points_by_3(owner):
    capture, _ = make_capture(owner)
    r = client_for(owner).get(f"/api/captures/{capture.id}/motion/")
    data = b"".join(r.streaming_content)
    n, p = int(r["X-Buyofu-Frames"]), int(r["X-Buyofu-Points"])
    assert len(data) == n * p * 3 * 4
    pos = np.frombuffer(data, dtype="<f4").reshape(n, p, 3)
    root = capture.skeleton["names"].index("root")
    assert pos[0, root, 1] == pytest.approx(0.92, abs=1e-5)  # 92 cm above the floor, in metres


def test_filters_search_and_ordering(owner, other):
    make_capture(
        owner, "public", seed=1, genre="1.6.40", performer_romanized="Yamada", title="Sanchin"
    )
    make_capture(owner, "public", seed=2, genre="1.6.41", title="Tensho")
    make_capture(other, "public", seed=3, genre="2.1", title="Hanagasa Ondo")
    c = client_for()

    def titles(q):
        return sorted(x["title"] for x in c.get(f"/api/captures/?{q}").json()["results"])

    assert titles("genre=1.6") == ["Sanchin", "Tensho"]
    assert titles("genre=1.6.40") == ["Sanchin"]
    assert titles("performer=yamada") == ["Sanchin"]
    assert titles("owner=other") == ["Hanagasa Ondo"]
    assert titles("search=ondo") == ["Hanagasa Ondo"]
    from archive.models import Capture, Tag

    sanchin = Capture.objects.get(title="Sanchin")
    sanchin.tags.add(Tag.objects.create(name="kata"), Tag.objects.create(name="Kata"))
    assert titles("tag=KATA") == ["Sanchin"]  # case-blind, and listed once
    got = [x["title"] for x in c.get("/api/captures/?ordering=title").json()["results"]]
    assert got == sorted(got)
    page = c.get("/api/captures/?page_size=2").json()
    assert page["count"] == 3 and len(page["results"]) == 2 and page["next"]


def test_the_list_makes_the_same_number_of_queries_for_any_page_size(owner):
    for seed in range(12):
        make_capture(owner, "public", seed=100 + seed, title=f"t{seed}")
    c = client_for(owner)
    counts = []
    for size in (2, 12):
        with CaptureQueriesContext(connection) as ctx:
            assert len(c.get(f"/api/captures/?page_size={size}").json()["results"]) == size
        counts.append(len(ctx.captured_queries))
    assert counts[0] == counts[1]


# --- runs --------------------------------------------------------------------------


def test_runs_are_never_overwritten(owner):
    capture, first = make_capture(owner)
    c = client_for(owner)
    r = c.post(
        f"/api/captures/{capture.id}/runs/",
        {"method": "yukawa2004", "params": {"thr_d_s": 0.5}},
        format="json",
    )
    assert r.status_code == 202 and r.json()["status"] == "queued"
    assert r.json()["params"]["thr_d_s"] == 0.5 and r.json()["params"]["thr_v"] == 0.02
    listed = c.get(f"/api/captures/{capture.id}/runs/").json()["results"]
    assert {x["id"] for x in listed} == {str(first.id), r.json()["id"]}


def test_bad_run_requests_say_what_is_wrong(owner):
    capture, _ = make_capture(owner)
    c = client_for(owner)
    url = f"/api/captures/{capture.id}/runs/"
    for body, words, field in [
        ({"method": "magic"}, "unknown method", "method"),
        ({"params": {"thr_v": "high"}}, "must be a number", "params"),
        ({"params": {"nonsense": 1}}, "unknown parameter", "params"),
        ({"params": {"thr_d_s": 1e9}}, "thr_d_s must be between", "params"),
        ({"parts": ["ARM"]}, "unknown body part", "parts"),
        ({"part_map": {"roles": 5}}, "a part map is a JSON object", "part_map"),
        ({"kind": "manual", "parts": {"RAM": {"boundaries": [0, 10]}}}, "must lie in", None),
        ({"kind": "manual", "parts": {"XX": {"boundaries": [10]}}}, "unknown body part", None),
    ]:
        r = c.post(url, body, format="json")
        assert r.status_code == 400 and words in str(r.json()), (body, r.json())
        # the one error shape names the field (it was null for the automatic run's)
        if field is not None:
            assert r.json()["field"] == field, (body, r.json())
            assert r.json()["detail"].startswith(f"{field}: "), r.json()


def _manual_cases(n: int) -> list[tuple[object, str, str]]:
    """(parts, the field named, words of what was expected) for a capture of n frames."""
    return [
        ([], "parts", "expected an object mapping part codes"),
        ({}, "parts", "expected an object mapping part codes"),
        ({"XX": {"boundaries": [10]}}, "parts.XX", "unknown body part"),
        ({"RAM": {"boundaries": "10"}}, "parts.RAM.boundaries", "a list of integer frame"),
        ({"RAM": {"boundaries": [True]}}, "parts.RAM.boundaries", "a list of integer frame"),
        ({"RAM": {"boundaries": [1.5]}}, "parts.RAM.boundaries", "a list of integer frame"),
        ({"RAM": {"boundaries": [0, 10]}}, "parts.RAM.boundaries", f"lie in 1 .. {n - 1}"),
        ({"RAM": {"boundaries": [10, n]}}, "parts.RAM.boundaries", f"lie in 1 .. {n - 1}"),
        ({"RAM": [10], "LG": {"boundaries": [-3]}}, "parts.LG.boundaries", "lie in 1 .."),
    ]


def test_each_manual_run_check_raises_a_typed_error_naming_the_field(owner):
    capture, _ = make_capture(owner)
    n = capture.n_frames
    for parts, field, words in _manual_cases(n):
        with pytest.raises(InvalidInput) as caught:
            create_manual_run(capture, owner, parts)
        assert caught.value.field == field and words in caught.value.message, parts
        assert caught.value.message.startswith(f"{field}: ") and caught.value.status == 400
    assert not SegmentationRun.objects.filter(kind="manual").exists()
    edges = create_manual_run(capture, owner, {"RAM": {"boundaries": [n - 1, 1, 1]}})
    assert edges.result["parts"]["RAM"]["boundaries"] == [1, n - 1]  # sorted, no repeats


def test_the_api_answers_a_bad_manual_run_with_the_field(owner):
    capture, _ = make_capture(owner)
    c = client_for(owner)
    for parts, field, words in _manual_cases(capture.n_frames):
        r = c.post(
            f"/api/captures/{capture.id}/runs/", {"kind": "manual", "parts": parts}, format="json"
        )
        assert r.status_code == 400 and r.json()["field"] == field, (parts, r.json())
        assert r.json()["detail"].startswith(f"{field}: ") and words in r.json()["detail"]


def test_bad_score_and_truth_requests_name_the_field(owner, other):
    capture, run = make_capture(owner, "public")
    run_now(run)
    c = client_for(owner)
    url = f"/api/runs/{run.id}/score/"
    manual = create_manual_run(capture, owner, {"RAM": {"boundaries": [10]}})
    elsewhere, _ = make_capture(owner, "public", seed=2)
    foreign = create_manual_run(elsewhere, owner, {"RAM": {"boundaries": [10]}})
    for query, status, field in [
        ("", 400, "against"),
        ("?against=not-a-uuid", 404, None),
        (f"?against={uuid.uuid4()}", 404, None),
        (f"?against={run.id}", 400, "against"),  # not a manual run
        (f"?against={foreign.id}", 400, "against"),  # another capture's
        (f"?against={manual.id}&tolerance=abc", 400, "tolerance"),
        (f"?against={manual.id}&tolerance=11", 400, "tolerance"),
    ]:
        r = c.get(url + query)
        assert r.status_code == status and r.json().get("field") == field, (query, r.json())
    r = c.post(
        f"/api/captures/{capture.id}/runs/",
        {
            "kind": "manual",
            "truth": {"fps": 30, "n_frames": 10, "boundaries": []},
            "truth_part": "ARM",
        },
        format="json",
    )
    assert r.status_code == 400 and r.json()["field"] == "truth_part", r.json()
    r = c.post(f"/api/captures/{capture.id}/runs/", {"parts": "RAM"}, format="json")
    assert r.status_code == 400 and r.json()["field"] == "parts", r.json()
    r = c.patch(f"/api/captures/{capture.id}/", {"part_map": ["RAM"]}, format="json")
    assert r.status_code == 400 and r.json()["field"] == "part_map", r.json()


def test_state_conflicts_are_409(owner):
    capture, run = make_capture(owner, "public")
    c = client_for(owner)
    r = c.get(f"/api/runs/{run.id}/curves/")
    assert r.status_code == 409 and "curves come when it succeeds" in r.json()["detail"]
    run_now(run)
    r = c.post(f"/api/runs/{run.id}/cancel/")
    assert r.status_code == 409 and "only a queued or running run" in r.json()["detail"]
    manual = create_manual_run(capture, owner, {"RAM": {"boundaries": [10]}})
    assert c.get(f"/api/runs/{manual.id}/curves/").status_code == 409


def test_only_the_owner_starts_runs(owner, other):
    capture, _ = make_capture(owner, "public")
    url = f"/api/captures/{capture.id}/runs/"
    assert client_for(other).post(url, {"method": "yukawa2004"}, format="json").status_code == 403
    assert client_for().post(url, {"method": "yukawa2004"}, format="json").status_code == 401


def test_a_run_succeeds_with_the_cores_shape_and_its_primitives(owner):
    capture, run = make_capture(owner, "public")
    run = run_now(run)
    assert run.status == "succeeded" and run.progress == 1.0
    body = client_for().get(f"/api/runs/{run.id}/").json()
    ram = body["result"]["parts"]["RAM"]
    assert (
        ram["available"]
        and ram["boundaries"] == sorted(ram["boundaries"])
        and len(ram["cases"]) == len(ram["boundaries"])
    )
    prims = client_for().get(f"/api/primitives/?run={run.id}&part=RAM&page_size=200").json()
    assert prims["count"] == len(ram["primitives"])
    assert [p["start_frame"] for p in prims["results"]] == [a for a, _ in ram["primitives"]]
    curves = client_for().get(f"/api/runs/{run.id}/curves/").json()
    assert set(curves["parts"]) == {"HD", "BD", "RAM", "LAM", "LG"}
    assert len(curves["parts"]["LG"]["curves"]) == 2  # both feet
    assert Capture.objects.get(pk=capture.pk).n_parts_available == 5


def test_primitives_filter_by_time_window_and_duration(owner):
    capture, run = make_capture(owner, "public")
    run_now(run)
    c = client_for()
    every = c.get(f"/api/primitives/?run={run.id}&part=RAM&page_size=200").json()["results"]
    a, b = 2.0, 4.0
    for mode, keep in [
        ("starts_in", lambda p: a <= p["start_s"] < b),
        ("intersects", lambda p: p["start_s"] < b and p["end_s"] > a),
        ("contains", lambda p: p["start_s"] >= a and p["end_s"] <= b),
    ]:
        got = c.get(
            f"/api/primitives/?run={run.id}&part=RAM&window_start={a}&window_end={b}&window={mode}&page_size=200"
        ).json()
        assert {p["id"] for p in got["results"]} == {p["id"] for p in every if keep(p)}, mode
    long = c.get(f"/api/primitives/?run={run.id}&min_duration=1.0&page_size=200").json()["results"]
    assert long and all(p["duration_s"] >= 1.0 for p in long)


def test_private_runs_and_primitives_are_hidden(owner, other):
    capture, run = make_capture(owner, "private")
    run_now(run)
    assert client_for(other).get(f"/api/runs/{run.id}/").status_code == 404
    assert client_for(other).get(f"/api/runs/{run.id}/curves/").status_code == 404
    assert client_for(other).get(f"/api/primitives/?run={run.id}").json()["count"] == 0
    assert client_for(owner).get(f"/api/primitives/?run={run.id}").json()["count"] > 0


def test_a_queued_run_can_be_canceled_and_a_finished_one_cannot(owner, other):
    capture, run = make_capture(owner, "internal")
    assert client_for(other).post(f"/api/runs/{run.id}/cancel/").status_code == 403
    r = client_for(owner).post(f"/api/runs/{run.id}/cancel/")
    assert r.status_code == 200 and r.json()["status"] == "canceled"
    assert not claim_run(str(run.id), "late-worker")  # a late delivery does nothing
    assert client_for(owner).post(f"/api/runs/{run.id}/cancel/").status_code == 409


def test_a_duplicate_delivery_does_nothing_while_the_lease_holds(owner):
    _, run = make_capture(owner)
    assert claim_run(str(run.id), "worker-a")
    assert not claim_run(str(run.id), "worker-b")
    # the lease expires (the worker died): a redelivery takes over
    SegmentationRun.objects.filter(pk=run.pk).update(lease_until="2000-01-01T00:00:00Z")
    assert claim_run(str(run.id), "worker-b")
    assert SegmentationRun.objects.get(pk=run.pk).attempts == 2
    assert execute_run(str(run.id), "worker-a") == "canceled"  # the old one lost it
    assert execute_run(str(run.id), "worker-b") == "succeeded"


def test_manual_runs_and_scores(owner):
    capture, run = make_capture(owner, "public")
    run_now(run)
    auto = run.result["parts"]["RAM"]["boundaries"]
    c = client_for(owner)
    manual = c.post(
        f"/api/captures/{capture.id}/runs/",
        {"kind": "manual", "parts": {"RAM": {"boundaries": auto[:3] + [auto[3] + 40]}}},
        format="json",
    )
    assert (
        manual.status_code == 201
        and manual.json()["kind"] == "manual"
        and manual.json()["status"] == "succeeded"
    )
    mid = manual.json()["id"]
    s = c.get(f"/api/runs/{run.id}/score/?against={mid}&tolerance=0.3333").json()
    ram = s["parts"]["RAM"]
    assert ram["n_c"] == 4 and ram["matched"] == 3 and ram["recall"] == pytest.approx(0.75)
    assert 0 <= ram["c_n"] <= 100 and ram["f1"] > 0
    assert c.get(f"/api/runs/{run.id}/score/?against={run.id}").status_code == 400  # not manual
    assert c.get(f"/api/runs/{run.id}/score/").status_code == 400
    assert c.get(f"/api/runs/{run.id}/score/?against={mid}&tolerance=abc").status_code == 400
    assert Primitive.objects.filter(run_id=mid, part="RAM").count() == 5


def test_a_run_scored_against_a_manual_copy_of_itself_is_perfect(owner):
    # before: a boundary within the tolerance of an end was dropped from the run but kept
    # in the manual copy, so identical boundaries scored R < 1 (RAM 56 against 55) and
    # the greedy matching paired shifted boundaries (a mean offset of 0.08 s)
    capture, run = make_capture(owner, "public")
    run_now(run)
    parts = {
        p: {"boundaries": r["boundaries"]}
        for p, r in run.result["parts"].items()
        if r.get("available")
    }
    c = client_for(owner)
    # a boundary near the start, in both: the case that went wrong
    parts["RAM"]["boundaries"] = sorted({3, *parts["RAM"]["boundaries"]})
    SegmentationRun.objects.filter(pk=run.pk).update(
        result={
            **run.result,
            "parts": {
                **run.result["parts"],
                "RAM": {**run.result["parts"]["RAM"], "boundaries": parts["RAM"]["boundaries"]},
            },
        }
    )
    manual = c.post(
        f"/api/captures/{capture.id}/runs/", {"kind": "manual", "parts": parts}, format="json"
    )
    assert manual.status_code == 201, manual.content
    s = c.get(f"/api/runs/{run.id}/score/?against={manual.json()['id']}").json()
    for part, r in s["parts"].items():
        assert r["available"], part
        assert r["precision"] == r["recall"] == r["f1"] == 1.0, (part, r)
        assert r["mean_offset"] in (0.0, None) and r["n_c"] == r["n_d"], (part, r)


def test_a_run_on_a_part_map_naming_a_missing_joint_is_a_400_and_queues_nothing(owner):
    # before: 202, and the run failed in the worker with the reason
    capture, _ = make_capture(owner)
    runs = SegmentationRun.objects.count()
    r = client_for(owner).post(
        f"/api/captures/{capture.id}/runs/",
        {"part_map": {"roles": {"right_hand": "no_such_joint", "root": "root"}}},
        format="json",
    )
    assert r.status_code == 400 and r.json()["field"] == "part_map", r.json()
    assert "no_such_joint" in r.json()["detail"]
    assert SegmentationRun.objects.count() == runs


@pytest.mark.parametrize(
    ("part_map", "says"),
    [
        ({"right_hand": "rwrist"}, "'roles' object"),  # before: taken as an empty map
        ({}, "'roles' object"),
        ({"roles": {"right_hand": "rwrist"}, "role": {}}, "unknown key 'role'"),
        ({"roles": {"right_hand": None}}, "names no joint"),
        ({"roles": {"right_hand": "rwrist"}, "membership": []}, "'membership' is an object"),
    ],
)
def test_a_part_map_of_the_wrong_shape_is_a_400_and_keeps_the_map(owner, part_map, says):
    capture, _ = make_capture(owner)
    before = Capture.objects.get(pk=capture.pk).part_map
    r = client_for(owner).patch(
        f"/api/captures/{capture.id}/", {"part_map": part_map}, format="json"
    )
    assert r.status_code == 400 and r.json()["field"] == "part_map", r.json()
    assert says in r.json()["detail"], r.json()
    assert Capture.objects.get(pk=capture.pk).part_map == before


def test_a_null_part_map_goes_back_to_the_automatic_one(owner):
    capture, _ = make_capture(owner)
    auto = Capture.objects.get(pk=capture.pk).part_map
    c = client_for(owner)
    own = {"roles": {"root": "root", "right_hand": "rwrist"}}
    assert (
        c.patch(f"/api/captures/{capture.id}/", {"part_map": own}, format="json").status_code == 200
    )
    assert Capture.objects.get(pk=capture.pk).part_map["source"] == "explicit"
    r = c.patch(f"/api/captures/{capture.id}/", {"part_map": None}, format="json")
    assert r.status_code == 200, r.json()
    assert r.json()["part_map"]["roles"] == auto["roles"] and "new_run" in r.json()
    assert Capture.objects.get(pk=capture.pk).part_map["source"] == auto["source"]


def test_the_openapi_schema_and_docs_are_served():
    c = client_for()
    r = c.get("/api/schema/")
    assert r.status_code == 200 and b"/api/captures/{id}/motion/" in r.content
    assert c.get("/api/docs/").status_code == 200


def test_requests_are_throttled_per_user_and_per_anonymous_address(owner, monkeypatch):
    from django.core.cache import cache
    from rest_framework.throttling import SimpleRateThrottle

    monkeypatch.setattr(
        SimpleRateThrottle, "THROTTLE_RATES", {"anon": "3/minute", "user": "5/minute"}
    )
    cache.clear()
    anon = [client_for().get("/api/captures/").status_code for _ in range(4)]
    assert anon == [200, 200, 200, 429]
    user = [client_for(owner).get("/api/captures/").status_code for _ in range(6)]
    assert user == [200] * 5 + [429]
    r = client_for(owner).get("/api/captures/")
    assert r.status_code == 429 and "Retry-After" in r
    cache.clear()


def test_a_truth_file_becomes_a_manual_run(owner, shared_data):
    c3d = shared_data / "dfki" / "subject1_run1.c3d"
    markers = shared_data / "dfki" / "markers.json"
    with open(c3d, "rb") as f, open(markers, "rb") as m:
        capture, run = create_capture(owner, f, c3d.name, markers=m, markers_name=markers.name)
    truth = json.loads((shared_data / "dfki" / "subject1_run1.truth.json").read_text())
    c = client_for(owner)
    r = c.post(
        f"/api/captures/{capture.id}/runs/",
        {"kind": "manual", "truth": truth, "truth_part": "RAM"},
        format="json",
    )
    assert r.status_code == 201, r.json()
    assert r.json()["result"]["parts"]["RAM"]["boundaries"] == truth["boundaries"]
    assert r.json()["source"].startswith("truth file")
    run_now(run)
    s = c.get(f"/api/runs/{run.id}/score/?against={r.json()['id']}").json()
    assert s["parts"]["RAM"]["n_c"] == len(truth["boundaries"])
    wrong = dict(truth, n_frames=truth["n_frames"] * 2)
    r = c.post(
        f"/api/captures/{capture.id}/runs/", {"kind": "manual", "truth": wrong}, format="json"
    )
    assert r.status_code == 400 and "n_frames" in r.json()["detail"]


def test_changing_the_part_map_starts_a_new_run(owner):
    capture, first = make_capture(owner)
    c = client_for(owner)
    pm = {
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
    r = c.patch(f"/api/captures/{capture.id}/", {"part_map": pm}, format="json")
    assert r.status_code == 200 and r.json()["part_map"]["roles"]["right_hand"] == "rwrist"
    new = SegmentationRun.objects.get(pk=r.json()["new_run"]["id"])
    assert new.pk != first.pk and new.part_map["source"] == "explicit"
    run = run_now(new)
    assert run.status == "succeeded" and run.result["parts"]["RAM"]["points"] == ["rwrist"]
    r = c.patch(
        f"/api/captures/{capture.id}/",
        {"part_map": {"roles": {"right_hand": "nope"}}},
        format="json",
    )
    assert r.status_code == 400 and "nope" in r.json()["detail"]


def test_a_list_item_is_the_detail_without_the_heavy_fields(owner):
    capture, _ = make_capture(owner, "public", seed=7, title="Sanchin", capture_date="2004-02-02")
    capture.tags.set([Tag.objects.create(name="kata")])
    c = client_for(owner)
    item = c.get("/api/captures/").json()["results"][0]
    detail = c.get(f"/api/captures/{capture.id}/").json()
    for key in ("skeleton", "ingest", "part_map"):
        detail.pop(key)
    assert item == detail


def test_the_owner_names_a_run_and_others_cannot(owner, other):
    capture, run = make_capture(owner, "internal")
    url = f"/api/runs/{run.id}/"
    r = client_for(owner).patch(url, {"label": "  thr_d 20, fast passages  "}, format="json")
    assert r.status_code == 200, r.content
    assert r.json()["label"] == "thr_d 20, fast passages"  # trimmed
    listed = client_for(owner).get(f"/api/captures/{capture.id}/runs/").json()["results"]
    assert [x["label"] for x in listed] == ["thr_d 20, fast passages"]
    # another user sees the capture (internal) but may not rename its run
    r = client_for(other).patch(url, {"label": "mine now"}, format="json")
    assert r.status_code == 403 and set(r.json()) >= {"detail"}
    assert client_for().patch(url, {"label": "anon"}, format="json").status_code == 401
    assert SegmentationRun.objects.get(pk=run.pk).label == "thr_d 20, fast passages"
    # a private capture's run answers another user as a missing one
    _, secret_run = make_capture(owner, "private", seed=2)
    r = client_for(other).patch(f"/api/runs/{secret_run.id}/", {"label": "x"}, format="json")
    assert r.status_code == 404
    # bad input names the field; "" removes the name; the results never change
    r = client_for(owner).patch(url, {"label": "x" * 121}, format="json")
    assert r.status_code == 400 and r.json()["field"] == "label"
    r = client_for(owner).patch(url, {}, format="json")
    assert r.status_code == 400 and r.json()["field"] == "label"
    r = client_for(owner).patch(url, {"label": ""}, format="json")
    assert r.status_code == 200 and r.json()["label"] == ""
    assert client_for(owner).put(url, {"label": "y"}, format="json").status_code == 405


def test_a_run_shows_the_parameters_it_changed_and_its_shortest_primitive(owner):
    capture, first = make_capture(owner, "private")
    c = client_for(owner)
    body = c.get(f"/api/runs/{first.id}/").json()
    assert body["params_changed"] == {}
    assert body["min_primitive_s"] == pytest.approx(10 / 30)
    r = c.post(
        f"/api/captures/{capture.id}/runs/",
        {"method": "yukawa2004", "params": {"thr_d_s": 20 / 30, "localise": "speed"}},
        format="json",
    )
    assert r.status_code == 202, r.content
    assert r.json()["params_changed"] == {"thr_d_s": pytest.approx(20 / 30), "localise": "speed"}
    assert r.json()["min_primitive_s"] == pytest.approx(20 / 30)
    r = c.post(
        f"/api/captures/{capture.id}/runs/",
        {"method": "speedvalley2026", "params": {"min_rest_s": 0.6}},
        format="json",
    )
    assert r.json()["params_changed"] == {"min_rest_s": 0.6}
    assert r.json()["min_primitive_s"] == pytest.approx(0.1)  # 2 × smooth_s
    manual = c.post(
        f"/api/captures/{capture.id}/runs/",
        {"kind": "manual", "parts": {"RAM": {"boundaries": [30]}}},
        format="json",
    ).json()
    assert manual["params_changed"] == {} and manual["min_primitive_s"] is None


def test_the_schema_documents_naming_a_run():
    r = client_for().get("/api/schema/?format=json")
    op = r.json()["paths"]["/api/runs/{id}/"]["patch"]
    assert {"200", "400", "401", "403", "404"} <= set(op["responses"])
    ref = op["requestBody"]["content"]["application/json"]["schema"]["$ref"]
    body = r.json()["components"]["schemas"][ref.rsplit("/", 1)[1]]
    assert set(body["properties"]) == {"label"} and body["properties"]["label"]["maxLength"] == 120
    run = r.json()["components"]["schemas"]["Run"]["properties"]
    assert {"label", "params_changed", "min_primitive_s"} <= set(run)
    assert "put" not in r.json()["paths"]["/api/runs/{id}/"]

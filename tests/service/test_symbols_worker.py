"""The symbol tasks in a real Celery worker on real Redis and PostgreSQL: a succeeded run
is described and indexed by ``describe_run``; a suggestion is clustered by
``suggest_symbols`` with its progress and its result stored; a canceled one is never
clustered; one canceled while the worker clusters it (6,000 synthetic primitives, the
benchmark's, so the clustering takes seconds) stops there and stores nothing."""

from __future__ import annotations

import time

import pytest

from symbols.models import Shape, SimilarIndex
from tests.service.conftest import client_for, wait_for_run
from tests.service.test_api import upload

pytestmark = pytest.mark.django_db(transaction=True)


def wait_for(client, url: str, timeout: float = 120.0) -> tuple[dict, list[float]]:
    seen: list[float] = []
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        body = client.get(url).json()
        seen.append(body["progress"])
        if body["status"] in ("succeeded", "failed", "canceled"):
            return body, seen
        time.sleep(0.05)
    raise AssertionError(f"{url} did not finish: {body}")


def three_takes(client) -> list[str]:
    from tests.service.test_api import demo_bytes

    ids = []
    for seed in (51, 52, 53):
        r = upload(client, demo_bytes(seed), name=f"take{seed}.bvh", visibility="public")
        assert r.status_code == 201, r.json()
        run = wait_for_run(client, r.json()["first_run"]["id"])
        assert run["status"] == "succeeded", run
        ids.append(r.json()["capture"]["id"])
    return ids


def test_the_worker_describes_runs_and_clusters_a_suggestion(worker_process, owner):
    c = client_for(owner)
    captures = three_takes(c)
    # describe_run followed each run: shapes stored, the part's index built
    n_ram = c.get("/api/primitives/?part=RAM&page_size=1").json()["count"]
    deadline = time.monotonic() + 60
    while not SimilarIndex.objects.filter(part="RAM", n_items=n_ram).exists():
        assert time.monotonic() < deadline, list(SimilarIndex.objects.values("part", "n_items"))
        time.sleep(0.2)
    assert Shape.objects.filter(part="RAM").count() == n_ram > 0
    r = c.post("/api/suggestions/", {"part": "RAM", "captures": captures}, format="json")
    assert r.status_code == 202 and r.json()["status"] == "queued", r.json()
    body, progress = wait_for(c, f"/api/suggestions/{r.json()['id']}/")
    assert body["status"] == "succeeded", body
    assert progress == sorted(progress) and progress[-1] == 1.0  # never backwards
    assert body["attempts"] == 1 and body["finished_at"]
    res = body["result"]
    members = sum(len(cl["members"]) for cl in res["clusters"]) + len(res["unassigned"])
    assert members == res["n_primitives"] == n_ram and res["n_symbols"] >= 1
    assert body["method_version"] and body["params"]["runs"].keys() == set(captures)
    # stored: it reads the same later, and lists among mine
    assert c.get(f"/api/suggestions/{body['id']}/").json()["result"] == res
    assert body["id"] in {s["id"] for s in c.get("/api/suggestions/").json()["results"]}


def test_a_suggestion_canceled_while_queued_is_never_clustered(worker_process, owner):
    from django.db import transaction

    from symbols.suggestions import cancel_suggestion, start_suggestion

    _, log = worker_process
    c = client_for(owner)
    captures = three_takes(c)
    with transaction.atomic():  # the task is sent when this commits: after the cancel
        suggestion = start_suggestion(owner, "RAM", captures)
        assert cancel_suggestion(suggestion).status == "canceled"
    deadline = time.monotonic() + 60
    while "suggest_symbols[" not in log.read_text() or "'skipped'" not in log.read_text():
        assert time.monotonic() < deadline, log.read_text()[-2000:]
        time.sleep(0.1)
    body = c.get(f"/api/suggestions/{suggestion.id}/").json()
    assert body["status"] == "canceled" and body["result"] is None, body
    assert body["attempts"] == 0  # the worker never claimed it


# Big enough that the clustering runs for seconds after the shapes (50 %): about 6 s of
# pairwise distances on this machine (the benchmark's 10,000 take 16 s in the worker)
BIG = 6000


def big_takes(owner) -> list[str]:
    """Six captures of 1,000 RAM primitives each, with their shapes stored (as the
    benchmark makes them: ``bench/bench_symbols.py``), current runs succeeded."""
    from bench.bench_symbols import populate

    made = populate(BIG, BIG // 6, seed=7, user=owner)
    return [str(r.capture_id) for r in made["runs"]]


def wait_clustering(client, url: str, timeout: float = 180.0) -> dict:
    """Until the worker is past the shapes and into the clustering (progress > 50 %)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        body = client.get(url).json()
        if body["status"] == "running" and body["progress"] > 0.5:
            return body
        assert body["status"] in ("queued", "running"), body
        time.sleep(0.05)
    raise AssertionError(f"{url} never reached the clustering: {body}")


def test_a_suggestion_canceled_while_the_worker_clusters_stops_and_stores_nothing(
    worker_process, owner
):
    from symbols.models import Suggestion, Symbol

    _, log = worker_process
    c = client_for(owner)
    captures = big_takes(owner)
    r = c.post("/api/suggestions/", {"part": "RAM", "captures": captures}, format="json")
    assert r.status_code == 202, r.json()
    sid = r.json()["id"]
    url = f"/api/suggestions/{sid}/"
    running = wait_clustering(c, url)
    cancel = c.post(f"{url}cancel/")
    assert cancel.status_code == 200, cancel.json()
    assert cancel.json()["status"] == "running"  # the cancel reached a running job
    assert Suggestion.objects.get(pk=sid).cancel_requested
    body, progress = wait_for(c, url)
    assert body["status"] == "canceled", body
    assert body["result"] is None and body["working"] is None and body["timings"] == {}
    assert running["progress"] <= body["progress"] < 1.0, (running, body)
    assert body["attempts"] == 1 and body["finished_at"] and not body["error"]
    # the worker stopped on the cancel (its task answered "canceled"), not at the end
    deadline = time.monotonic() + 30
    while "suggest_symbols[" not in log.read_text() or "'canceled'" not in log.read_text():
        assert time.monotonic() < deadline, log.read_text()[-2000:]
        time.sleep(0.1)
    # and the API says so: nothing to confirm or edit, no symbol, no second cancel
    for method, path, data in (
        ("post", f"{url}confirm/", {"cluster": 0}),
        ("patch", url, {"working": None}),
        ("post", f"{url}cancel/", {}),
    ):
        r = getattr(c, method)(path, data, format="json")
        assert r.status_code == 409, (path, r.json())
    assert Symbol.objects.count() == 0
    listed = {s["id"]: s for s in c.get("/api/suggestions/").json()["results"]}
    assert listed[sid]["status"] == "canceled"

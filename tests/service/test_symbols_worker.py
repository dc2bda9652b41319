"""The symbol tasks in a real Celery worker on real Redis and PostgreSQL: a succeeded run
is described and indexed by ``describe_run``; a suggestion is clustered by
``suggest_symbols`` with its progress and its result stored; a canceled one is never
clustered. (A cancel while running: test_symbols.py, with the same service code.)"""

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

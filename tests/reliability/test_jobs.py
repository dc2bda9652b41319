"""archive.jobs: the runs' claim discipline for other worker jobs, on the real database
and a throw-away Redis (a symbol suggestion row stands in for every job kind)."""

from __future__ import annotations

import json
import threading
from datetime import timedelta

import pytest
import redis
from django.db import connection
from django.utils import timezone

from archive import jobs
from archive.dispatch import SEGMENT_RUN
from archive.errors import Canceled, Conflict
from symbols.models import Suggestion

pytestmark = pytest.mark.django_db(transaction=True)
LABEL = "symbols.Suggestion"


@pytest.fixture
def kind(monkeypatch):
    """Suggestion rows as a registered job kind, sent under a task name dispatch knows
    (the name only matters to the broker's queue here)."""
    monkeypatch.setattr(jobs, "_KINDS", {LABEL: jobs.JobKind(LABEL, SEGMENT_RUN)})


def _job(owner, **fields):
    return Suggestion.objects.create(owner=owner, part="RAM", method="test", **fields)


def test_one_of_two_claims_at_the_same_time_takes_the_job(kind, owner):
    job = _job(owner)
    results: list[bool] = []
    start = threading.Barrier(2)

    def take(name: str) -> None:
        start.wait()
        results.append(jobs.claim(Suggestion, job.pk, name))
        connection.close()

    threads = [threading.Thread(target=take, args=(f"here:{i}:d{i}",)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert sorted(results) == [False, True]
    job.refresh_from_db()
    assert (job.status, job.attempts) == ("running", 1)


def test_an_expired_lease_is_taken_over_and_the_last_attempt_fails(kind, owner, settings):
    past = timezone.now() - timedelta(minutes=1)
    job = _job(owner, status="running", worker="elsewhere:1:a", lease_until=past, attempts=1)
    assert jobs.claim(Suggestion, job.pk, "here:2:b")
    job.refresh_from_db()
    assert (job.worker, job.attempts) == ("here:2:b", 2)
    assert not jobs.finish(Suggestion, job.pk, "elsewhere:1:a", result={})  # lost its claim
    settings.BUYOFU_RUN_MAX_ATTEMPTS = 2
    Suggestion.objects.filter(pk=job.pk).update(lease_until=past)
    assert not jobs.claim(Suggestion, job.pk, "here:3:c")
    job.refresh_from_db()
    assert job.status == "failed" and "BUYOFU_RUN_MAX_ATTEMPTS" in job.error


def test_step_renews_the_lease_and_stops_on_a_cancel(kind, owner):
    job = _job(owner)
    assert jobs.claim(Suggestion, job.pk, "here:1:a")
    before = Suggestion.objects.get(pk=job.pk).lease_until
    jobs.step(Suggestion, job.pk, "here:1:a", 0.5)
    job.refresh_from_db()
    assert job.progress == 0.5 and job.lease_until >= before
    with pytest.raises(Canceled):
        jobs.step(Suggestion, job.pk, "someone:else:b", 0.6)  # not the holder
    jobs.cancel(job)
    with pytest.raises(Canceled):
        jobs.step(Suggestion, job.pk, "here:1:a", 0.7)
    assert jobs.canceled(Suggestion, job.pk, "here:1:a")
    job.refresh_from_db()
    assert job.status == "canceled"
    with pytest.raises(Conflict):
        jobs.cancel(job)


def test_a_queued_job_is_canceled_at_once_and_never_claimed(kind, owner):
    job = jobs.cancel(_job(owner))
    assert job.status == "canceled"
    assert not jobs.claim(Suggestion, job.pk, "here:1:a")


def test_the_sweep_sends_unsent_and_lost_jobs_once(kind, owner, use_broker, redis_url):
    use_broker(redis_url)
    old = timezone.now() - timedelta(minutes=5)
    unsent = _job(owner)
    Suggestion.objects.filter(pk=unsent.pk).update(created_at=old)
    lost = _job(owner, status="running", worker="elsewhere:1:a", lease_until=old, attempts=1)
    fresh = _job(owner)  # just made: its own request sends it
    queue = redis.Redis.from_url(redis_url)
    counts = jobs.sweep()
    assert counts["sent"] == 2
    assert jobs.sweep()["sent"] == 0  # sent_at taken: not again
    sent = {json.loads(m)["headers"]["argsrepr"] for m in queue.lrange("celery", 0, -1)}
    assert sent == {repr([str(unsent.pk)]), repr([str(lost.pk)])}
    assert Suggestion.objects.get(pk=fresh.pk).sent_at is None


def test_enqueue_of_an_unregistered_kind_fails_in_the_caller(owner, monkeypatch):
    monkeypatch.setattr(jobs, "_KINDS", {})
    with pytest.raises(LookupError, match="symbols.Suggestion"):
        jobs.enqueue(_job(owner))

"""Worker jobs other than runs, with the runs' claim discipline (``archive.execution``).

A job is a row of an ``archive.models.Job`` subclass (a symbol suggestion, an archive
export or import). The web side makes the row and calls ``enqueue``; the task (thin, in
``workers/tasks.py``) calls ``claim``, then the app's service, which calls ``step`` as it
goes (renewing the lease; ``Canceled`` when a cancel was asked for or the claim is lost),
and ``finish`` or ``fail``. Every write is a conditional UPDATE on the job's status and
holder (``worker``), so a duplicate delivery does nothing and a worker that lost its
claim cannot finish the job.

Apps register their job kinds (``register``, from their ``AppConfig.ready``) with the
task name that runs them; the sweep every worker runs (``workers/sweeper.py``) then
treats those rows as it treats runs: a job whose lease expired is sent again or failed
after ``BUYOFU_RUN_MAX_ATTEMPTS``, a queued job never handed to the broker is sent.
The lease and the attempts are the runs' settings (``BUYOFU_RUN_LEASE_SECONDS``).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from datetime import datetime, timedelta
from typing import Any

from django.apps import apps
from django.conf import settings
from django.db import transaction
from django.db.models import F, Q
from django.utils import timezone

from archive.dispatch import send_now
from archive.errors import Canceled, Conflict
from archive.models import FINISHED, Job, RunStatus

log = logging.getLogger(__name__)

# As for runs: a queued job not sent this long after it was made is sent by the sweep.
SEND_GRACE_SECONDS = 10.0


@dataclass(frozen=True)
class JobKind:
    model_label: str  # "app_label.ModelName"
    task: str  # the task name in archive.dispatch.TASK_NAMES, called with the job's id

    @property
    def model(self) -> type[Job]:
        return apps.get_model(self.model_label)  # type: ignore[return-value]


_KINDS: dict[str, JobKind] = {}


def register(model_label: str, task: str) -> None:
    """Make the sweep look after the jobs of ``model_label``, sent with ``task``."""
    _KINDS[model_label] = JobKind(model_label, task)


def kinds() -> list[JobKind]:
    return list(_KINDS.values())


def _kind_of(model: type[Job]) -> JobKind:
    label = model._meta.label
    try:
        return _KINDS[label]
    except KeyError:
        raise LookupError(f"{label} is not a registered job kind (archive.jobs.register)") from None


def _lease() -> datetime:
    return timezone.now() + timedelta(seconds=settings.BUYOFU_RUN_LEASE_SECONDS)


def send(model: type[Job], pk: Any) -> bool:
    """Send the job's task now and, if the broker took it, record when."""
    if not send_now(_kind_of(model).task, str(pk)):
        return False
    try:
        model.objects.filter(pk=pk).update(sent_at=timezone.now())
    except Exception as exc:  # the message is out; at worst the sweep sends it twice
        log.warning("%s %s sent, but sent_at not recorded: %s", model._meta.label, pk, exc)
    return True


def enqueue(job: Job) -> None:
    """Send the job's task once the current transaction commits; if the broker cannot
    take it, the job stays queued for the sweep."""
    model, pk = type(job), job.pk
    _kind_of(model)  # fail here, in the caller, for an unregistered kind
    transaction.on_commit(lambda: send(model, pk), robust=True)


def _last_attempt_lost() -> str:
    n = settings.BUYOFU_RUN_MAX_ATTEMPTS
    return (
        f"the worker running it stopped (killed or lost) in the last of {n} attempts"
        " (BUYOFU_RUN_MAX_ATTEMPTS); not retried"
    )


def claim(model: type[Job], pk: Any, worker: str) -> bool:
    """Take the job (queued → running) under a lease, or take over a running one whose
    lease expired; each take counts an attempt. False: someone else holds it, or it is
    finished, canceled or gone. After the last attempt a lost job is failed instead."""
    now = timezone.now()
    fresh = model.objects.filter(pk=pk, status=RunStatus.QUEUED, cancel_requested=False)
    took = fresh.update(
        status=RunStatus.RUNNING,
        worker=worker,
        lease_until=_lease(),
        started_at=now,
        progress=0.0,
        attempts=F("attempts") + 1,
    )
    if took == 1:
        return True
    running = model.objects.filter(pk=pk, status=RunStatus.RUNNING, cancel_requested=False)
    if running.filter(worker=worker).update(lease_until=_lease()) == 1:
        return True  # the same delivery again (a retry in this process)
    lost = running.filter(Q(lease_until__lt=now) | Q(lease_until__isnull=True))
    if lost.filter(attempts__gte=settings.BUYOFU_RUN_MAX_ATTEMPTS).update(
        status=RunStatus.FAILED, error=_last_attempt_lost(), finished_at=now, lease_until=None
    ):
        return False
    return (
        lost.filter(attempts__lt=settings.BUYOFU_RUN_MAX_ATTEMPTS).update(
            worker=worker,
            lease_until=_lease(),
            started_at=now,
            progress=0.0,
            attempts=F("attempts") + 1,
        )
        == 1
    )


def step(model: type[Job], pk: Any, worker: str, progress: float) -> None:
    """Record progress (0–1) and renew the lease; raises ``Canceled`` if a cancel was
    asked for or this worker no longer holds the job."""
    held = model.objects.filter(pk=pk, status=RunStatus.RUNNING, worker=worker)
    if not held.update(progress=max(0.0, min(1.0, progress)), lease_until=_lease()):
        raise Canceled()
    if held.filter(cancel_requested=True).exists():
        raise Canceled()


def finish(model: type[Job], pk: Any, worker: str, **fields: Any) -> bool:
    """Succeed the job with ``fields`` (its result); False if this worker lost it."""
    return (
        model.objects.filter(pk=pk, status=RunStatus.RUNNING, worker=worker).update(
            status=RunStatus.SUCCEEDED,
            progress=1.0,
            finished_at=timezone.now(),
            lease_until=None,
            **fields,
        )
        == 1
    )


def fail(model: type[Job], pk: Any, worker: str, message: str) -> bool:
    """Fail the job with a message a user can read (never a traceback)."""
    return (
        model.objects.filter(pk=pk, status=RunStatus.RUNNING, worker=worker).update(
            status=RunStatus.FAILED,
            error=message[:4000],
            finished_at=timezone.now(),
            lease_until=None,
        )
        == 1
    )


def canceled(model: type[Job], pk: Any, worker: str) -> bool:
    """Record that the worker stopped on a cancel (after ``Canceled`` from ``step``)."""
    return (
        model.objects.filter(pk=pk, status=RunStatus.RUNNING, worker=worker).update(
            status=RunStatus.CANCELED, finished_at=timezone.now(), lease_until=None
        )
        == 1
    )


def cancel(job: Job) -> Job:
    """Ask for a cancel: a queued job is canceled at once, a running one at the worker's
    next ``step`` (or at once if its lease expired: no worker would see the flag)."""
    if job.status in FINISHED:
        raise Conflict(f"{job.id} is {job.status}; only a queued or running job can be canceled")
    model, now = type(job), timezone.now()
    model.objects.filter(pk=job.pk, status=RunStatus.QUEUED).update(
        status=RunStatus.CANCELED, cancel_requested=True, finished_at=now
    )
    model.objects.filter(pk=job.pk, status=RunStatus.RUNNING, lease_until__lt=now).update(
        status=RunStatus.CANCELED, cancel_requested=True, finished_at=now, lease_until=None
    )
    model.objects.filter(pk=job.pk, status=RunStatus.RUNNING).update(cancel_requested=True)
    job.refresh_from_db()
    return job


def sweep(now: datetime | None = None, limit: int = 200) -> dict[str, int]:
    """One pass over every registered job kind, as ``archive.execution.sweep`` does for
    runs; several at once are safe (conditional UPDATEs, a send taken by ``sent_at``)."""
    now = now or timezone.now()
    lease = timedelta(seconds=settings.BUYOFU_RUN_LEASE_SECONDS)
    counts = {"sent": 0, "failed": 0, "canceled": 0, "unsent": 0}
    for kind in kinds():
        model = kind.model
        expired = model.objects.filter(status=RunStatus.RUNNING, lease_until__lt=now)
        counts["canceled"] += expired.filter(cancel_requested=True).update(
            status=RunStatus.CANCELED, finished_at=now, lease_until=None
        )
        counts["failed"] += expired.filter(
            cancel_requested=False, attempts__gte=settings.BUYOFU_RUN_MAX_ATTEMPTS
        ).update(
            status=RunStatus.FAILED, error=_last_attempt_lost(), finished_at=now, lease_until=None
        )
        not_sent_since = (
            Q(sent_at__isnull=True) | Q(sent_at__lt=now - lease) | Q(sent_at__lt=F("lease_until"))
        )
        lost = expired.filter(
            not_sent_since, cancel_requested=False, attempts__lt=settings.BUYOFU_RUN_MAX_ATTEMPTS
        )
        unsent = model.objects.filter(
            Q(sent_at__isnull=True, created_at__lt=now - timedelta(seconds=SEND_GRACE_SECONDS))
            | Q(sent_at__lt=now - lease),
            status=RunStatus.QUEUED,
            cancel_requested=False,
        )
        due = list(lost.values_list("pk", "status", "sent_at")[:limit])
        due += list(unsent.values_list("pk", "status", "sent_at")[: max(0, limit - len(due))])
        for pk, status, sent_at in due:
            taken = model.objects.filter(pk=pk, status=status)
            taken = (
                taken.filter(sent_at__isnull=True)
                if sent_at is None
                else taken.filter(sent_at=sent_at)
            )
            if taken.update(sent_at=now) != 1:
                continue
            if send_now(kind.task, str(pk)):
                counts["sent"] += 1
            else:  # the broker is down: leave it for the next sweep
                model.objects.filter(pk=pk, sent_at=now).update(sent_at=sent_at)
                counts["unsent"] += 1
                break
    if any(counts.values()):
        log.warning("job sweep: %s", counts)
    return counts

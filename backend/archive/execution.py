"""The worker's side of a run: claim it, execute it, finish or fail it, and the sweep.

Every write is conditional on the run's state and on who holds it (``worker``), so a
duplicate delivery does nothing and a worker that lost its claim cannot finish the run.
A run is held under a lease (``lease_until``) that progress renews; a redelivery takes
over a run whose lease has expired, or at once when the process holding it is gone from
this machine. ``sweep`` (every worker runs it, see ``workers/sweeper.py``) sends again
the runs whose lease expired, fails them after the last attempt, and sends queued runs
whose task never reached the broker. See docs/reliability.md.
"""

from __future__ import annotations

import logging
import os
import socket
import time
from collections.abc import Callable
from datetime import datetime, timedelta
from typing import Any

from django.conf import settings
from django.db import transaction
from django.db.models import F, Q
from django.utils import timezone

from archive.dispatch import DESCRIBE_RUN, send_after_commit, send_run
from archive.errors import Canceled, ServiceError
from archive.models import Capture, Primitive, RunStatus, SegmentationRun
from archive.runs import store_primitives
from archive.storage import motion_of
from buyofu.body import PARTS, PartMap, auto_part_map
from buyofu.errors import MotionFormatError, ParameterError
from buyofu.segment import segment

log = logging.getLogger(__name__)

# A queued run whose task has not been sent this long after it was made is sent by the
# sweep (the web request sends at once; this leaves it time to, under a slow broker).
SEND_GRACE_SECONDS = 10.0


def worker_name(delivery: str) -> str:
    """Who holds a claim: ``host:pid:delivery``, the pid of the process that claims (a
    prefork pool child, not the worker's parent) and the task's id."""
    return f"{socket.gethostname()}:{os.getpid()}:{delivery}"


def _holder_gone(worker: str) -> bool:
    """True if ``worker`` (``host:pid:delivery``) names a process on this machine that no
    longer runs (a pool child killed, a worker restarted). Anything else: False, and the
    lease decides."""
    host, _, rest = worker.partition(":")
    pid_text = rest.partition(":")[0]
    if host != socket.gethostname() or not pid_text.isdigit():
        return False
    pid = int(pid_text)
    if pid == os.getpid():
        return False
    try:
        with open(f"/proc/{pid}/stat") as f:  # a zombie (killed, not reaped yet) is gone
            return f.read().rpartition(")")[2].split()[0] == "Z"
    except FileNotFoundError:
        return True
    except OSError:
        return False


def _last_attempt_lost() -> str:
    n = settings.BUYOFU_RUN_MAX_ATTEMPTS
    return (
        f"the worker running it stopped (killed or lost) in the last of {n} attempts"
        " (BUYOFU_RUN_MAX_ATTEMPTS); not retried"
    )


def claim_run(run_id: str, worker: str, *, retry: bool = False) -> bool:
    """Take the run with a conditional UPDATE and a lease. A duplicate delivery finds it
    running under a live lease and does nothing; after a worker died, the redelivery
    takes over once the lease has expired (or at once if the holder was a process on
    this machine that is gone). Each delivery that takes the run counts one attempt in
    the same UPDATE (``F("attempts") + 1``), so claims at the same time never lose a
    count; the same delivery retried after a transient error (``retry``: Celery's
    retry of this task id, in this process or another) is not a new one. After
    ``BUYOFU_RUN_MAX_ATTEMPTS`` attempts a lost run is failed with the reason, not
    taken over."""
    now = timezone.now()
    lease = now + timedelta(seconds=settings.BUYOFU_RUN_LEASE_SECONDS)
    fresh = SegmentationRun.objects.filter(
        pk=run_id, status=RunStatus.QUEUED, cancel_requested=False
    )
    if (
        fresh.update(
            status=RunStatus.RUNNING,
            worker=worker,
            lease_until=lease,
            started_at=now,
            progress=0.0,
            attempts=F("attempts") + 1,
        )
        == 1
    ):
        return True
    running = SegmentationRun.objects.filter(
        pk=run_id, status=RunStatus.RUNNING, cancel_requested=False
    )
    delivery = worker.split(":", 2)[-1]
    mine = Q(worker=worker)
    if retry:
        mine |= Q(worker__endswith=f":{delivery}")
    if running.filter(mine).update(worker=worker, lease_until=lease, progress=0.0) == 1:
        Primitive.objects.filter(run_id=run_id).delete()  # this delivery, retried
        return True
    holder = running.values_list("worker", "attempts").first()
    if holder is None:
        return False  # finished, canceled, or not there
    held_by, attempts = holder
    lost = Q(lease_until__lt=now) | Q(lease_until__isnull=True)
    if _holder_gone(held_by):
        lost |= Q(worker=held_by)
    if attempts >= settings.BUYOFU_RUN_MAX_ATTEMPTS:
        running.filter(lost, attempts__gte=settings.BUYOFU_RUN_MAX_ATTEMPTS).update(
            status=RunStatus.FAILED,
            error=_last_attempt_lost(),
            finished_at=now,
            lease_until=None,
        )
        return False
    if (
        running.filter(lost, worker=held_by).update(
            worker=worker,
            lease_until=lease,
            started_at=now,
            progress=0.0,
            attempts=F("attempts") + 1,
        )
        == 1
    ):
        Primitive.objects.filter(run_id=run_id).delete()  # a dead worker may have left some
        return True
    return False


def _finish(run_id: str, worker: str, status: str, **fields: Any) -> bool:
    return (
        SegmentationRun.objects.filter(pk=run_id, status=RunStatus.RUNNING, worker=worker).update(
            status=status, finished_at=timezone.now(), lease_until=None, **fields
        )
        == 1
    )


def execute_run(run_id: str, worker: str, progress: Callable[[float], None] | None = None) -> str:
    """Segment a claimed run; returns the final status. Domain errors fail the run."""
    run = SegmentationRun.objects.select_related("capture").get(pk=run_id)
    t0 = time.perf_counter()

    def step(share: float) -> None:
        updated = SegmentationRun.objects.filter(
            pk=run_id, worker=worker, status=RunStatus.RUNNING
        ).update(
            progress=share,
            lease_until=timezone.now() + timedelta(seconds=settings.BUYOFU_RUN_LEASE_SECONDS),
        )
        if not updated or SegmentationRun.objects.filter(pk=run_id, cancel_requested=True).exists():
            raise Canceled()
        if progress:
            progress(share)

    try:
        motion = motion_of(run.capture)
        t_read = time.perf_counter()
        step(0.2)
        pm = (
            PartMap.from_dict(run.part_map, motion)
            if run.part_map.get("source") == "explicit"
            else auto_part_map(motion)
        )
        parts_out: dict[str, Any] = {}
        curves: dict[str, Any] = {}
        meta: dict[str, Any] = {}
        wanted = run.parts or list(PARTS)
        for k, part in enumerate(wanted):
            res = segment(motion, method=run.method, params=run.params, parts=[part], part_map=pm)
            d = res.to_dict(curves=True)
            pr = d["parts"][part]
            if pr.get("available"):
                curves[part] = {"curves_fps": pr.pop("curves_fps"), "curves": pr.pop("curves")}
            parts_out[part] = pr
            meta = {k2: v for k2, v in d.items() if k2 != "parts"}
            if settings.BUYOFU_RUN_PART_DELAY_SECONDS:  # fault-injection tests only
                time.sleep(settings.BUYOFU_RUN_PART_DELAY_SECONDS)
            step(0.2 + 0.75 * (k + 1) / len(wanted))
        t_seg = time.perf_counter()
        result = {**meta, "parts": parts_out}
        result.pop("ingest", None)
        with transaction.atomic():
            Primitive.objects.filter(run_id=run_id).delete()
            if not _finish(
                run_id,
                worker,
                RunStatus.SUCCEEDED,
                result=result,
                curves=curves,
                progress=1.0,
                timings={
                    "read_s": t_read - t0,
                    "segment_s": t_seg - t_read,
                    "total_s": time.perf_counter() - t0,
                },
            ):
                raise Canceled()
            store_primitives(run, parts_out)
            Capture.objects.filter(pk=run.capture_id).update(
                n_parts_available=sum(1 for p in parts_out.values() if p.get("available"))
            )
            # the symbol layer describes the primitives (shapes, similar index); by name,
            # archive does not import symbols
            send_after_commit(DESCRIBE_RUN, str(run_id))
        return RunStatus.SUCCEEDED
    except Canceled:
        SegmentationRun.objects.filter(pk=run_id, status=RunStatus.RUNNING, worker=worker).update(
            status=RunStatus.CANCELED, finished_at=timezone.now(), lease_until=None
        )
        return RunStatus.CANCELED
    except (ServiceError, ParameterError, MotionFormatError) as exc:
        _finish(run_id, worker, RunStatus.FAILED, error=str(exc)[:4000])
        return RunStatus.FAILED


def fail_run(run_id: str, worker: str, message: str) -> None:
    """Record an error that will not be retried (time limit, unexpected exception)."""
    SegmentationRun.objects.filter(pk=run_id, status=RunStatus.RUNNING, worker=worker).update(
        status=RunStatus.FAILED, error=message[:4000], finished_at=timezone.now(), lease_until=None
    )


def sweep(now: datetime | None = None, limit: int = 500) -> dict[str, int]:
    """One pass of the sweep; every worker runs it on a timer, several at once is safe.

    - A running run whose lease expired (its worker died: the message may be gone, as on
      the filesystem broker, or wait for the broker's visibility timeout) is sent again,
      once per lease; the delivery that takes it over counts the attempt. After the last
      attempt (``BUYOFU_RUN_MAX_ATTEMPTS``) it is failed with the reason instead, and one
      whose cancel was asked for is canceled.
    - A queued run whose task never reached the broker (``sent_at`` empty after
      ``SEND_GRACE_SECONDS``, e.g. the broker was down at upload), or was sent longer than
      a lease ago (the message lost), is sent.

    Every change is a conditional UPDATE (and a send is taken by setting ``sent_at``
    from the value read), so two sweeps never move a run twice or both send it. Returns
    the counts: ``{"sent", "failed", "canceled", "unsent"}`` (unsent: the broker refused).
    """
    now = now or timezone.now()
    lease = timedelta(seconds=settings.BUYOFU_RUN_LEASE_SECONDS)
    expired = SegmentationRun.objects.filter(status=RunStatus.RUNNING, lease_until__lt=now)
    counts = {"sent": 0, "failed": 0, "canceled": 0, "unsent": 0}
    counts["canceled"] = expired.filter(cancel_requested=True).update(
        status=RunStatus.CANCELED, finished_at=now, lease_until=None
    )
    counts["failed"] = expired.filter(
        cancel_requested=False, attempts__gte=settings.BUYOFU_RUN_MAX_ATTEMPTS
    ).update(status=RunStatus.FAILED, error=_last_attempt_lost(), finished_at=now, lease_until=None)
    not_sent_since = (
        Q(sent_at__isnull=True) | Q(sent_at__lt=now - lease) | Q(sent_at__lt=F("lease_until"))
    )
    lost = expired.filter(
        not_sent_since, cancel_requested=False, attempts__lt=settings.BUYOFU_RUN_MAX_ATTEMPTS
    )
    unsent = SegmentationRun.objects.filter(
        Q(sent_at__isnull=True, created_at__lt=now - timedelta(seconds=SEND_GRACE_SECONDS))
        | Q(sent_at__lt=now - lease),
        status=RunStatus.QUEUED,
        cancel_requested=False,
    )
    due = list(lost.values_list("pk", "status", "sent_at")[:limit])
    due += list(unsent.values_list("pk", "status", "sent_at")[: max(0, limit - len(due))])
    for pk, status, sent_at in due:
        taken = SegmentationRun.objects.filter(pk=pk, status=status)
        taken = (
            taken.filter(sent_at__isnull=True) if sent_at is None else taken.filter(sent_at=sent_at)
        )
        if taken.update(sent_at=now) != 1:
            continue  # another sweep sent it, or it moved on
        if send_run(pk):
            counts["sent"] += 1
        else:  # the broker is down: leave it for the next sweep, stop for this one
            SegmentationRun.objects.filter(pk=pk, sent_at=now).update(sent_at=sent_at)
            counts["unsent"] = len(due) - counts["sent"]
            break
    if any(counts.values()):
        log.warning("sweep: %s", counts)
    return counts

"""Thin tasks: take an id, claim the row, call the service, record the outcome.

Only transient errors (the database or broker going away) are retried, with backoff;
domain errors are recorded on the run by the service and never retried.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from typing import Any

from celery import shared_task
from celery.exceptions import SoftTimeLimitExceeded
from django.conf import settings
from django.db import InterfaceError, OperationalError

from archive import jobs
from archive.dispatch import (
    DESCRIBE_RUN,
    EXPORT_ARCHIVE,
    IMPORT_ARCHIVE,
    SEGMENT_RUN,
    SUGGEST_SYMBOLS,
)
from archive.execution import claim_run, execute_run, fail_run, worker_name
from buyofu.errors import MotionFormatError
from symbols.models import Suggestion
from symbols.similar import index_run
from symbols.suggestions import execute_suggestion

log = logging.getLogger(__name__)

# Every task's delivery options: acknowledged after it ran (a killed worker's message is
# delivered again), transient database errors retried with backoff, the time limits.
_TASK: dict[str, Any] = dict(
    bind=True,
    acks_late=True,
    reject_on_worker_lost=True,
    autoretry_for=(OperationalError, InterfaceError),
    retry_backoff=2,
    retry_backoff_max=120,
    retry_jitter=True,
    max_retries=8,
    soft_time_limit=settings.BUYOFU_TASK_SOFT_TIME_LIMIT,
    time_limit=settings.BUYOFU_TASK_TIME_LIMIT,
)


@shared_task(name=SEGMENT_RUN, **_TASK)  # archive.dispatch sends it by this name
def segment_run(self, run_id: str) -> str:  # type: ignore[no-untyped-def]
    # the process that runs this delivery, named now (a pool child, not the parent)
    worker = worker_name(self.request.id)
    if not claim_run(run_id, worker, retry=bool(self.request.retries)):
        return "skipped"  # another delivery holds it, or it is finished or canceled
    try:
        return execute_run(run_id, worker)
    except SoftTimeLimitExceeded:
        fail_run(run_id, worker, f"time limit of {settings.BUYOFU_TASK_SOFT_TIME_LIMIT} s exceeded")
        return "failed"
    except (OperationalError, InterfaceError):
        raise  # transient: Celery retries; the lease lets the retry take the run over
    except Exception as exc:  # unexpected: record it, do not retry
        log.exception("run %s failed", run_id)
        fail_run(run_id, worker, f"internal error ({type(exc).__name__})")
        return "failed"


@shared_task(name=DESCRIBE_RUN, **_TASK)
def describe_run(self, run_id: str) -> str:  # type: ignore[no-untyped-def]
    """A succeeded run's primitive shapes and its parts' similar indexes. Idempotent (a
    duplicate delivery finds the shapes made); lost, the suggestion worker and the
    similar endpoint describe what is missing lazily."""
    try:
        done = index_run(run_id)
    except (OperationalError, InterfaceError):
        raise
    except MotionFormatError as exc:  # the take no longer reads: nothing to describe
        log.warning("run %s not described: %s", run_id, exc)
        return "failed"
    return f"described {sum(done.values())}"


@shared_task(name=SUGGEST_SYMBOLS, **_TASK)
def suggest_symbols(self, suggestion_id: str) -> str:  # type: ignore[no-untyped-def]
    worker = worker_name(self.request.id)
    if not jobs.claim(Suggestion, suggestion_id, worker):
        return "skipped"
    try:
        return execute_suggestion(suggestion_id, worker)
    except SoftTimeLimitExceeded:
        limit = settings.BUYOFU_TASK_SOFT_TIME_LIMIT
        jobs.fail(Suggestion, suggestion_id, worker, f"time limit of {limit} s exceeded")
        return "failed"
    except (OperationalError, InterfaceError):
        raise
    except Exception as exc:
        log.exception("suggestion %s failed", suggestion_id)
        jobs.fail(Suggestion, suggestion_id, worker, f"internal error ({type(exc).__name__})")
        return "failed"


def _job_task(model_label: str, run: Callable[[str, str], None], job_id: str, delivery: str) -> str:
    """Claim an archive job, run its service, record the outcome (``archive.jobs``)."""
    from django.apps import apps

    from archive import jobs
    from archive.errors import Canceled, ServiceError

    model = apps.get_model(model_label)
    worker = worker_name(delivery)
    if not jobs.claim(model, job_id, worker):
        return "skipped"
    try:
        run(job_id, worker)
        return "succeeded"
    except Canceled:
        jobs.canceled(model, job_id, worker)
        return "canceled"
    except ServiceError as exc:
        jobs.fail(model, job_id, worker, exc.message)
        return "failed"
    except SoftTimeLimitExceeded:
        jobs.fail(
            model,
            job_id,
            worker,
            f"time limit of {settings.BUYOFU_TASK_SOFT_TIME_LIMIT} s exceeded",
        )
        return "failed"
    except (OperationalError, InterfaceError):
        raise
    except Exception as exc:
        log.exception("%s %s failed", model_label, job_id)
        jobs.fail(model, job_id, worker, f"internal error ({type(exc).__name__})")
        return "failed"


@shared_task(name=EXPORT_ARCHIVE, **_TASK)
def export_archive(self, export_id: str) -> str:  # type: ignore[no-untyped-def]
    from exchange.export import run_export

    return _job_task("exchange.Export", run_export, export_id, self.request.id)


@shared_task(name=IMPORT_ARCHIVE, **_TASK)
def import_archive(self, import_id: str) -> str:  # type: ignore[no-untyped-def]
    from exchange.importer import discard_upload, run_import

    outcome = _job_task("exchange.Import", run_import, import_id, self.request.id)
    if outcome != "skipped":
        discard_upload(import_id)  # finished either way: the uploaded file is not kept
    return outcome

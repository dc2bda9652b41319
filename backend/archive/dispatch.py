"""The one way the Django apps reach the workers: tasks sent by name, after commit.

Nothing here imports ``workers/`` (import-linter enforces it). A task is named by the
dotted name it is registered under in the worker (``workers.tasks.segment_run``), and
the message goes out through a Celery app that only sends, configured from the same
``CELERY_*`` settings the worker reads. So the services can queue work without
importing the task code that calls them (no import circle), and the web process never
loads the worker's code. See docs/architecture.md ("Reaching the workers").

Messages are sent only after the database transaction that made their rows commits, so
a worker never sees a row that is not there yet, and carry JSON arguments only (ids).
Other apps (symbols, notations, exchange) send their tasks with ``send_after_commit``
and add their task names here.

A send that fails (the broker down or refusing) never fails the request that committed
the rows: it is logged, and the run stays queued with no ``sent_at`` until the sweep
(``archive.execution.sweep``, run by every worker) sends it. Sending is bounded
(``BUYOFU_BROKER_CONNECT_TIMEOUT_SECONDS``, one publish retry), so a web request never
hangs on the broker. See docs/reliability.md.
"""

from __future__ import annotations

import json
import logging
from functools import cache
from typing import Any
from uuid import UUID

from celery import Celery
from django.core.signals import setting_changed
from django.db import transaction
from django.utils import timezone

from archive.models import SegmentationRun

log = logging.getLogger(__name__)

# Task names: the worker registers its tasks under these (workers/tasks.py imports them).
SEGMENT_RUN = "workers.tasks.segment_run"
# symbols: describe a succeeded run's primitives (shapes, similar index); suggest symbols
DESCRIBE_RUN = "workers.tasks.describe_run"
SUGGEST_SYMBOLS = "workers.tasks.suggest_symbols"
EXPORT_ARCHIVE = "workers.tasks.export_archive"  # exchange.export (an Export's id)
IMPORT_ARCHIVE = "workers.tasks.import_archive"  # exchange.importer (an Import's id)

TASK_NAMES = (SEGMENT_RUN, DESCRIBE_RUN, SUGGEST_SYMBOLS, EXPORT_ARCHIVE, IMPORT_ARCHIVE)


@cache
def _sender() -> Celery:
    """A Celery app that only sends; the worker's app in ``workers/app.py`` reads the
    same settings. Not set as the current app, so it never replaces the worker's."""
    app = Celery("buyofu", set_as_current=False)
    app.config_from_object("django.conf:settings", namespace="CELERY")
    return app


def _broker_changed(setting: str, **_: Any) -> None:
    if setting.startswith("CELERY_"):  # settings changed at run time (tests): a new sender
        _sender.cache_clear()


setting_changed.connect(_broker_changed)


def _payload(task: str, args: tuple[Any, ...]) -> list[Any]:
    if task not in TASK_NAMES:
        raise ValueError(f"{task!r} is not a task name listed in archive.dispatch.TASK_NAMES")
    try:
        return json.loads(json.dumps(list(args)))
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{task}: task arguments must be JSON values ({exc})") from None


def send_now(task: str, *args: Any) -> bool:
    """Send the task now; False (and a warning in the log) if the broker could not take
    it. Never raises for the broker: the caller's rows are committed already."""
    payload = _payload(task, args)
    try:
        _sender().send_task(task, args=payload)
    except Exception as exc:  # any failure to hand it over; the sweep sends it again
        log.warning("%s%s not sent, the broker refused it: %s", task, payload, exc)
        return False
    return True


def send_after_commit(task: str, *args: Any) -> None:
    """Send the task named ``task`` with ``args`` once the current transaction commits
    (at once outside a transaction). ``args`` must be JSON values (ids as strings); a
    TypeError says so here, in the caller, rather than later in the broker."""
    _payload(task, args)
    transaction.on_commit(lambda: send_now(task, *args), robust=True)


def send_run(run_id: UUID | str) -> bool:
    """Send a run's task now and, if the broker took it, record when (``sent_at``)."""
    if not send_now(SEGMENT_RUN, str(run_id)):
        return False
    try:
        SegmentationRun.objects.filter(pk=run_id).update(sent_at=timezone.now())
    except Exception as exc:  # the message is out; at worst the sweep sends it twice
        log.warning("run %s sent, but sent_at not recorded: %s", run_id, exc)
    return True


def enqueue_run(run_id: UUID | str) -> None:
    """Queue the segmentation of a run (the worker claims it by id) once the transaction
    commits. If the broker cannot take it, the run stays queued for the sweep."""
    transaction.on_commit(lambda: send_run(run_id), robust=True)

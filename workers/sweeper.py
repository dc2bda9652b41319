"""The sweep on a timer in every worker: started when the worker is ready, stopped when
it shuts down. Nothing more than a plain ``celery -A workers worker`` is needed (no beat):
each worker sweeps every ``BUYOFU_SWEEP_SECONDS``, and ``archive.execution.sweep`` is
safe when several run at once (conditional UPDATEs)."""

from __future__ import annotations

import logging
import threading
from typing import Any

from celery.signals import worker_ready, worker_shutdown

log = logging.getLogger(__name__)
_stop = threading.Event()
_thread: threading.Thread | None = None


def _loop(interval: float) -> None:
    from django.db import connection

    from archive import jobs
    from archive.execution import sweep

    while not _stop.is_set():
        try:
            sweep()
            jobs.sweep()
        except Exception:  # the database away, for one: try again next time
            log.warning("sweep failed; trying again in %.0f s", interval, exc_info=True)
        finally:
            connection.close()  # this thread's own connection; a fresh one each pass
        _stop.wait(interval)


@worker_ready.connect
def start_sweeper(**_: Any) -> None:
    """One timer per worker process (the signal comes again after a broker reconnect)."""
    global _thread
    from django.conf import settings

    if _thread is not None and _thread.is_alive():
        return
    _stop.clear()
    _thread = threading.Thread(
        target=_loop, args=(settings.BUYOFU_SWEEP_SECONDS,), name="buyofu-sweep", daemon=True
    )
    _thread.start()


@worker_shutdown.connect
def stop_sweeper(**_: Any) -> None:
    _stop.set()

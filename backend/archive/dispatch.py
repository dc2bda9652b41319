"""The one place the web layer reaches the workers (import-linter enforces it).

Runs are enqueued only after the database transaction that created them commits, with
JSON arguments only (the run's id).
"""

from __future__ import annotations

from uuid import UUID

from django.db import transaction


def enqueue_run(run_id: UUID | str) -> None:
    def send() -> None:
        from workers.tasks import segment_run

        segment_run.delay(str(run_id))

    transaction.on_commit(send)

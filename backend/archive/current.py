"""A capture's *current run*: its newest succeeded automatic run.

The one definition the API (``/api/primitives/?current=true``, the library's counts) and
the symbol layer (suggestions, similar primitives) share. A manual run or an imported
truth file is never current by itself; a curator picks one explicitly where a choice is
offered.
"""

from __future__ import annotations

from typing import Any

from django.db.models import OuterRef, QuerySet, Subquery

from archive.models import Capture, RunKind, RunStatus, SegmentationRun


def current_runs() -> QuerySet[SegmentationRun]:
    """Succeeded automatic runs, newest first (filter by capture for one capture's)."""
    return SegmentationRun.objects.filter(kind=RunKind.AUTO, status=RunStatus.SUCCEEDED).order_by(
        "-created_at", "-id"
    )


def current_run(capture: Capture | Any) -> SegmentationRun | None:
    """The capture's current run, or None while it has no succeeded automatic run."""
    return current_runs().filter(capture=capture).first()


def with_current_run(captures: QuerySet[Capture]) -> QuerySet[Capture]:
    """``captures`` annotated with ``current_run_id`` (None where there is none)."""
    newest = current_runs().filter(capture=OuterRef("pk")).values("id")[:1]
    return captures.annotate(current_run_id=Subquery(newest))


def current_run_ids(captures: QuerySet[Capture]) -> QuerySet[Any]:
    """The ids of the current runs of ``captures`` (a subquery, for ``run__in=``)."""
    return with_current_run(captures).exclude(current_run_id=None).values("current_run_id")

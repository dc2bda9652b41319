"""Which captures a user sees, and the library list built from plain rows (the same
shape as ``serializers.CaptureSerializer``, without per-field objects)."""

from __future__ import annotations

from typing import Any

from django.contrib.auth import get_user_model
from django.db import connection
from django.db.models import Count, Q
from django.utils import timezone

from archive.current import current_runs
from archive.models import CAPTURE_COLUMNS, Capture, SegmentationRun

LIST_COLUMNS = CAPTURE_COLUMNS


def visible(qs: Any, user: Any) -> Any:
    """The records of ``qs`` (any model with ``owner`` and ``visibility``: captures,
    marker maps, symbols, notations) that ``user`` may read: staff all; a user their own
    and the internal and public ones; anonymous visitors the public ones."""
    if user is not None and user.is_authenticated:
        if user.is_staff:
            return qs
        return qs.filter(Q(owner=user) | Q(visibility__in=["internal", "public"]))
    return qs.filter(visibility="public")


def visible_captures(user: Any) -> Any:
    """The captures ``user`` may read (``visible``)."""
    return visible(Capture.objects.all(), user)


def visible_to(user: Any, owner_id: Any, visibility: str) -> bool:
    """The rule of ``visible_captures`` for one record of any kind (a symbol, a map)."""
    if user is not None and user.is_authenticated:
        return bool(user.is_staff or owner_id == user.id or visibility in ("internal", "public"))
    return visibility == "public"


def _iso(value: Any) -> Any:
    if value is None:
        return None
    if hasattr(value, "utcoffset") and hasattr(value, "hour"):
        text = timezone.localtime(value, timezone.get_default_timezone()).isoformat()
        return text[:-6] + "Z" if text.endswith("+00:00") else text
    return value.isoformat()


def current_primitive_counts(capture_ids: list[Any]) -> dict[Any, int]:
    """capture id → how many primitives its current run has (archive.current: the newest
    succeeded automatic run; what ``/api/primitives/?current=true`` lists). A capture
    without a current run, or whose current run has none, is absent.

    One plain query: the page's succeeded automatic runs, newest first, each with its
    primitive count; the first per capture is its current run (cheaper than a correlated
    subquery per capture on every list page).
    """
    out: dict[Any, int] = {}
    seen: set[Any] = set()
    runs = (
        current_runs()
        .filter(capture_id__in=capture_ids)
        .annotate(n=Count("primitives"))
        .values_list("capture_id", "n")
    )
    for cid, n in runs:
        if cid not in seen:
            seen.add(cid)
            if n:
                out[cid] = n
    return out


def list_items(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Rows of ``LIST_COLUMNS`` (+ ``owner_id``) → API items, with four more queries."""
    ids = [r["id"] for r in rows]
    owners = dict(
        get_user_model()
        .objects.filter(pk__in={r["owner_id"] for r in rows})
        .values_list("pk", "username")
    )
    tags: dict[Any, list[str]] = {i: [] for i in ids}
    for cid, name in Capture.tags.through.objects.filter(capture_id__in=ids).values_list(
        "capture_id", "tag__name"
    ):
        tags[cid].append(name)
    runs = SegmentationRun.objects.filter(capture_id__in=ids).order_by("capture_id", "-created_at")
    if connection.vendor == "postgresql":
        runs = runs.distinct("capture_id")
    latest: dict[Any, dict[str, Any]] = {}
    for r in runs.values("capture_id", "id", "status", "kind", "method"):
        latest.setdefault(
            r["capture_id"],
            {"id": str(r["id"]), "status": r["status"], "kind": r["kind"], "method": r["method"]},
        )
    counts = current_primitive_counts(ids)
    out = []
    for r in rows:
        item: dict[str, Any] = {"id": str(r["id"]), "owner": owners.get(r["owner_id"])}
        for key in LIST_COLUMNS[1:]:
            item[key] = r[key]
        item["capture_date"] = _iso(r["capture_date"])
        item["created_at"] = _iso(r["created_at"])
        item["updated_at"] = _iso(r["updated_at"])
        item["tags"] = tags[r["id"]]
        item["latest_run"] = latest.get(r["id"])
        item["current_primitives"] = counts.get(r["id"])
        out.append(item)
    return out

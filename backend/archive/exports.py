"""A run's boundaries and primitives as downloadable tables (CSV or JSON).

Boundaries follow the archive's one convention: a 0-based frame index at the capture's
own rate where a new primitive starts; ``time_s`` is ``frame / fps``. Primitives are
``[start_frame, end_frame)`` with their times in seconds, as ``/api/primitives/`` lists
them. Both tables list the parts in the order HD, BD, RAM, LAM, LG; a part the run could
not segment has no rows (its reason is in the JSON's ``unavailable``).
"""

from __future__ import annotations

import csv
import io
from typing import Any

from archive.errors import Conflict
from archive.models import Primitive, RunStatus, SegmentationRun
from buyofu.body import PARTS

BOUNDARY_COLUMNS = ["part", "frame", "time_s", "cases", "filled"]
PRIMITIVE_COLUMNS = ["part", "index", "start_frame", "end_frame", "start_s", "end_s", "duration_s"]


def _parts(run: SegmentationRun) -> dict[str, Any]:
    if run.status != RunStatus.SUCCEEDED:
        raise Conflict(f"run {run.id} is {run.status}; it has boundaries only once it succeeds")
    return (run.result or {}).get("parts", {})


def _order(part: str) -> int:
    return PARTS.index(part) if part in PARTS else len(PARTS)


def boundary_rows(run: SegmentationRun) -> list[dict[str, Any]]:
    """One row per boundary: part, frame, time_s, cases ("3+5"; 0 for a manual one), filled."""
    fps = run.capture.fps
    rows = []
    for part, pr in sorted(_parts(run).items(), key=lambda kv: _order(kv[0])):
        if not pr.get("available"):
            continue
        cases = pr.get("cases") or []
        filled = set(pr.get("filled_boundaries") or [])
        for i, frame in enumerate(pr.get("boundaries") or []):
            c = cases[i] if i < len(cases) else []
            rows.append(
                {
                    "part": part,
                    "frame": int(frame),
                    "time_s": round(frame / fps, 6),
                    "cases": "+".join(str(x) for x in c) if c else "0",
                    "filled": frame in filled,
                }
            )
    return rows


def unavailable_parts(run: SegmentationRun) -> dict[str, str]:
    return {
        part: pr.get("reason", "") for part, pr in _parts(run).items() if not pr.get("available")
    }


def primitive_rows(run: SegmentationRun) -> list[dict[str, Any]]:
    """The run's stored primitives, part by part in index order."""
    _parts(run)  # refuses a run that has not succeeded
    rows = list(
        Primitive.objects.filter(run=run).order_by("part", "index").values(*PRIMITIVE_COLUMNS)
    )
    rows.sort(key=lambda r: (_order(r["part"]), r["index"]))
    return rows


def to_csv(rows: list[dict[str, Any]], columns: list[str]) -> str:
    out = io.StringIO()
    w = csv.DictWriter(out, fieldnames=columns, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow(
            {k: ("true" if v is True else "false" if v is False else v) for k, v in r.items()}
        )
    return out.getvalue()


def export_document(run: SegmentationRun, what: str) -> dict[str, Any]:
    """The JSON download: the run's identity and the rows of ``what`` (boundaries or primitives)."""
    rows = boundary_rows(run) if what == "boundaries" else primitive_rows(run)
    return {
        "run": str(run.id),
        "capture": str(run.capture_id),
        "kind": run.kind,
        "method": run.method,
        "fps": run.capture.fps,
        "convention": (
            "boundary: 0-based frame at the capture's rate where a new primitive starts;"
            " primitive: [start_frame, end_frame); times in seconds"
        ),
        "unavailable": unavailable_parts(run),
        what: rows,
    }


def file_name(run: SegmentationRun, what: str, ext: str) -> str:
    return f"run-{str(run.id)[:8]}-{what}.{ext}"

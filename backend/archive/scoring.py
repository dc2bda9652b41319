"""A run scored against a manual run: the paper's metrics and P/R/F1 per part."""

from __future__ import annotations

from typing import Any

from archive.errors import Conflict, InvalidInput
from archive.models import RunKind, RunStatus, SegmentationRun
from buyofu.metrics import score as score_boundaries


def score_run(run: SegmentationRun, against: SegmentationRun, tolerance_s: float) -> dict[str, Any]:
    """The paper's metrics and P/R/F1 of a run against a manual run, per part."""
    if against.kind != RunKind.MANUAL:
        raise InvalidInput(
            "against", "expected a manual run (boundaries a person set or a truth file)"
        )
    if against.capture_id != run.capture_id:
        raise InvalidInput("against", "expected a run of the same capture; it belongs to another")
    if run.status != RunStatus.SUCCEEDED:
        raise Conflict(f"run {run.id} is {run.status}; it has no boundaries to score")
    fps = run.capture.fps
    tol30 = tolerance_s * 30.0
    out: dict[str, Any] = {}
    mine = (run.result or {}).get("parts", {})
    theirs = (against.result or {}).get("parts", {})
    for part, truth in theirs.items():
        pr = mine.get(part)
        if not pr or not pr.get("available"):
            out[part] = {"available": False, "reason": "the run has no boundaries for this part"}
            continue
        s = score_boundaries(
            pr["boundaries"],
            truth["boundaries"],
            fps=fps,
            n_frames=run.capture.n_frames,
            tolerance=tol30,
            # the ends are implicit boundaries for both runs: identical runs score 1
            manual_at_ends=False,
        )
        d = s.to_dict()
        d["mean_offset_s"] = (
            d["mean_offset"] / 30.0 if d["mean_offset"] == d["mean_offset"] else None
        )
        d["e_n_s"] = d["e_n"] / 30.0 if d["e_n"] == d["e_n"] else None
        out[part] = {
            "available": True,
            **{k: (None if isinstance(v, float) and v != v else v) for k, v in d.items()},
        }
    return {
        "run": str(run.id),
        "against": str(against.id),
        "tolerance_s": tolerance_s,
        "tolerance_frames_30fps": tol30,
        "parts": out,
    }

"""Runs asked for by people: automatic runs queued for the worker, manual runs (by hand or
from a truth file), a new part map, canceling; and storing a run's primitives.

The worker's side of a run (claim, execute, finish, fail) is in ``archive.execution``.
"""

from __future__ import annotations

from typing import Any

from django.db import transaction
from django.utils import timezone

from archive.dispatch import enqueue_run
from archive.errors import Conflict, InvalidInput, ServiceError
from archive.models import (
    FINISHED,
    Capture,
    Primitive,
    RunKind,
    RunStatus,
    SegmentationRun,
)
from archive.storage import motion_of
from buyofu.body import PARTS, PartMap, auto_part_map, resolve_parts
from buyofu.errors import MotionFormatError, ParameterError
from buyofu.segment import DEFAULT_METHOD, get_method
from buyofu.segment.result import primitives_from


def queue_auto_run(
    capture: Capture,
    user: Any,
    method: str,
    params: dict[str, Any],
    part_map: dict[str, Any],
    parts: list[str],
) -> SegmentationRun:
    """A queued automatic run; the worker is sent its id when the transaction commits."""
    m = get_method(method)
    p = m.params_type.from_dict(params)  # validates; stored with every default filled in
    run = SegmentationRun.objects.create(
        capture=capture,
        kind=RunKind.AUTO,
        method=method,
        params=p.to_dict(),
        part_map=part_map,
        parts=parts,
        algorithm_version=m.version,
        created_by=user if user is not None and user.is_authenticated else None,
    )
    enqueue_run(run.id)
    return run


def start_run(
    capture: Capture,
    user: Any,
    method: str,
    params: dict[str, Any],
    parts: list[str] | None = None,
    part_map: dict[str, Any] | None = None,
) -> SegmentationRun:
    """A new run with other parameters (or another part map): nothing is overwritten.

    Each input is checked in turn, so a refusal names its field (``parts``, ``method``,
    ``params`` or ``part_map``)."""
    try:
        wanted = list(resolve_parts(parts))
    except ParameterError as exc:
        raise InvalidInput("parts", str(exc)) from None
    try:
        m = get_method(method)
    except ParameterError as exc:
        raise InvalidInput("method", str(exc)) from None
    try:
        m.params_type.from_dict(params)
    except ParameterError as exc:
        raise InvalidInput("params", str(exc)) from None
    pm = capture.part_map
    if part_map is not None:  # checked here against the stored skeleton's names
        try:
            names = (capture.skeleton or {}).get("names")
            pm = PartMap.from_dict(part_map, names=names).to_dict()
        except ParameterError as exc:
            raise InvalidInput("part_map", str(exc)) from None
    with transaction.atomic():
        return queue_auto_run(capture, user, method, params, pm, wanted)


def manual_boundaries(code: str, body: Any, n_frames: int) -> list[int]:
    """The boundaries of one part of a manual run, sorted, without repeats, checked to be
    integer frame indices in ``1 .. n_frames - 1`` (the output convention); raises
    InvalidInput naming ``parts.{code}.boundaries`` otherwise."""
    field = f"parts.{code}.boundaries"
    bounds = body.get("boundaries") if isinstance(body, dict) else body
    if not isinstance(bounds, list) or not all(
        isinstance(b, int) and not isinstance(b, bool) for b in bounds
    ):
        raise InvalidInput(field, "expected a list of integer frame indices")
    bounds = sorted(set(bounds))
    if bounds and not (1 <= bounds[0] and bounds[-1] <= n_frames - 1):
        raise InvalidInput(field, f"frames must lie in 1 .. {n_frames - 1}")
    return bounds


def create_manual_run(
    capture: Capture, user: Any, parts: dict[str, Any], source: str = "hand"
) -> SegmentationRun:
    """Boundaries a person set (or imported from a truth file): a run of kind manual."""
    if not isinstance(parts, dict) or not parts:
        raise InvalidInput(
            "parts", "expected an object mapping part codes to {'boundaries': [frame, ...]}"
        )
    result_parts: dict[str, Any] = {}
    for code, body in parts.items():
        if code not in PARTS:
            raise InvalidInput(
                f"parts.{code}", f"unknown body part; expected one of {', '.join(PARTS)}"
            )
        bounds = manual_boundaries(code, body, capture.n_frames)
        result_parts[code] = {
            "available": True,
            "boundaries": bounds,
            "cases": [[] for _ in bounds],
            "primitives": primitives_from(bounds, capture.n_frames),
        }
    now = timezone.now()
    with transaction.atomic():
        run = SegmentationRun.objects.create(
            capture=capture,
            kind=RunKind.MANUAL,
            method="manual",
            params={},
            part_map=capture.part_map,
            parts=sorted(result_parts, key=PARTS.index),
            algorithm_version="",
            source=source[:255],
            created_by=user,
            status=RunStatus.SUCCEEDED,
            progress=1.0,
            started_at=now,
            finished_at=now,
            result={
                "method": "manual",
                "fps": capture.fps,
                "n_frames": capture.n_frames,
                "parts": result_parts,
            },
        )
        store_primitives(run, result_parts)
    return run


def manual_parts_from_truth(capture: Capture, truth: Any, part: str) -> dict[str, Any]:
    """A truth file (``shared/data/README.md`` format) as the ``parts`` of a manual run.

    Boundaries are mapped to the capture's rate (``round(b * fps / truth_fps)``); a
    truth file for a take of another length is refused.
    """
    from buyofu.metrics import truth_from_dict

    if part not in PARTS:
        raise InvalidInput(
            "truth_part", f"unknown body part {part!r}; expected one of {', '.join(PARTS)}"
        )
    try:
        t = truth_from_dict(truth, "truth")
    except MotionFormatError as exc:
        raise ServiceError(str(exc)) from None
    seconds = t.n_frames / t.fps
    if abs(seconds - capture.duration_s) > 2.0 / min(t.fps, capture.fps):
        raise InvalidInput(
            "truth",
            f"n_frames {t.n_frames} at {t.fps:g} fps is {seconds:.3f} s; the capture is"
            f" {capture.duration_s:.3f} s ({capture.n_frames} frames at {capture.fps:g} fps)",
        )
    scale = capture.fps / t.fps
    bounds = sorted(
        {min(max(int(round(b * scale)), 1), capture.n_frames - 1) for b in t.boundaries}
    )
    return {part: {"boundaries": bounds}}


def change_part_map(
    capture: Capture, user: Any, part_map: dict[str, Any] | None
) -> SegmentationRun:
    """A new body-part map is stored on the capture and starts a new run (paper defaults);
    None goes back to the automatic map, chosen from the capture's point names."""
    if part_map is None:
        pm = auto_part_map(motion_of(capture)).to_dict()
    else:
        try:
            names = (capture.skeleton or {}).get("names") or motion_of(capture).names
            pm = PartMap.from_dict(part_map, names=names).to_dict()
        except ParameterError as exc:
            raise ServiceError(str(exc)) from None
    with transaction.atomic():
        capture.part_map = pm
        capture.save(update_fields=["part_map", "updated_at"])
        return queue_auto_run(capture, user, DEFAULT_METHOD, {}, pm, list(PARTS))


def set_run_label(run: SegmentationRun, label: str) -> SegmentationRun:
    """Name a run (or unname it with ""): the one field of a run that may change."""
    SegmentationRun.objects.filter(pk=run.pk).update(label=label[:120])
    run.label = label[:120]
    return run


def cancel_run(run: SegmentationRun) -> SegmentationRun:
    """A queued run is canceled at once; a running one at the worker's next progress step,
    or at once if its lease expired (its worker died: nothing would ever see the flag)."""
    if run.status in FINISHED:
        raise Conflict(
            f"run {run.id} is {run.status}; only a queued or running run can be canceled"
        )
    now = timezone.now()
    SegmentationRun.objects.filter(pk=run.pk, status=RunStatus.QUEUED).update(
        status=RunStatus.CANCELED, cancel_requested=True, finished_at=now
    )
    SegmentationRun.objects.filter(pk=run.pk, status=RunStatus.RUNNING, lease_until__lt=now).update(
        status=RunStatus.CANCELED, cancel_requested=True, finished_at=now, lease_until=None
    )
    SegmentationRun.objects.filter(pk=run.pk, status=RunStatus.RUNNING).update(
        cancel_requested=True
    )
    run.refresh_from_db()
    return run


def store_primitives(run: SegmentationRun, parts: dict[str, Any]) -> None:
    """One row per primitive of every available part of a run's result."""
    fps = run.capture.fps
    rows = []
    for code, pr in parts.items():
        if not pr.get("available"):
            continue
        for i, (a, b) in enumerate(pr["primitives"]):
            rows.append(
                Primitive(
                    run=run,
                    capture_id=run.capture_id,
                    part=code,
                    index=i,
                    start_frame=a,
                    end_frame=b,
                    start_s=a / fps,
                    end_s=b / fps,
                    duration_s=(b - a) / fps,
                )
            )
    Primitive.objects.bulk_create(rows, batch_size=2000)

"""The one place that maps ORM rows to core calls; views and tasks both call it."""

from __future__ import annotations

import hashlib
import tempfile
import time
from collections.abc import Callable
from datetime import timedelta
from pathlib import Path
from typing import Any

from django.conf import settings
from django.core.files.base import ContentFile, File
from django.core.files.storage import default_storage
from django.db import transaction
from django.db.models import Q
from django.utils import timezone

from archive.dispatch import enqueue_run
from archive.models import (
    CAPTURE_COLUMNS,
    CAPTURE_METADATA,
    FINISHED,
    Capture,
    CaptureFile,
    Primitive,
    RunKind,
    RunStatus,
    SegmentationRun,
    Tag,
)
from buyofu.body import PARTS, PartMap, auto_part_map
from buyofu.errors import MotionFormatError, ParameterError
from buyofu.metrics import score as score_boundaries
from buyofu.motion import Motion
from buyofu.readers import detect_format, read_motion
from buyofu.readers.marker_maps import parse_marker_map
from buyofu.segment import DEFAULT_METHOD, get_method, segment
from buyofu.segment.result import check_boundaries, primitives_from


class ServiceError(Exception):
    """A domain error with a message for the user and an HTTP status."""

    def __init__(self, message: str, status: int = 400, **extra: Any) -> None:
        super().__init__(message)
        self.message = message
        self.status = status
        self.extra = extra


# ---------------------------------------------------------------------------
# Reading captures


def _sha256(fileobj: Any) -> tuple[str, int]:
    h = hashlib.sha256()
    size = 0
    fileobj.seek(0)
    for chunk in iter(lambda: fileobj.read(1 << 20), b""):
        h.update(chunk)
        size += len(chunk)
    fileobj.seek(0)
    return h.hexdigest(), size


def _to_temp(fileobj: Any, suffix: str, folder: str) -> Path:
    fileobj.seek(0)
    tmp = tempfile.NamedTemporaryFile(delete=False, suffix=suffix, dir=folder)
    with tmp:
        for chunk in iter(lambda: fileobj.read(1 << 20), b""):
            tmp.write(chunk)
    fileobj.seek(0)
    return Path(tmp.name)


def read_upload(
    main: Any,
    main_name: str,
    asf: Any = None,
    asf_name: str = "",
    markers: Any = None,
    markers_name: str = "",
) -> Motion:
    """Read uploaded file objects with the core; raises ServiceError with the reader's words."""
    try:
        fmt = detect_format(main_name)
    except MotionFormatError as exc:
        raise ServiceError(str(exc)) from None
    if fmt == "asf_amc" and asf is None:
        raise ServiceError(f"{main_name}: an AMC motion file needs its ASF skeleton (field 'asf')")
    with tempfile.TemporaryDirectory(prefix="buyofu-") as folder:
        path = _to_temp(main, Path(main_name).suffix.lower(), folder)
        asf_path = _to_temp(asf, ".asf", folder) if asf is not None else None
        marker_map = None
        try:
            if markers is not None:
                markers.seek(0)
                raw = markers.read()
                mname = markers_name or "markers.json"
                try:
                    text = raw.decode("utf-8") if isinstance(raw, bytes) else raw
                except UnicodeDecodeError:
                    raise ServiceError(f"{mname}: a marker map is UTF-8 JSON text") from None
                marker_map = parse_marker_map(text, name=mname, stem=Path(mname).stem)
                markers.seek(0)
            return read_motion(path, asf=asf_path, markers=marker_map, name=main_name)
        except MotionFormatError as exc:
            raise ServiceError(str(exc)) from None
        except MemoryError:
            raise ServiceError(f"{main_name}: too large to read") from None


def motion_of(capture: Capture) -> Motion:
    """Read a stored capture back from its original files."""
    files = {f.role: f for f in capture.files.all()}
    main = files[CaptureFile.Role.MAIN]
    asf = files.get(CaptureFile.Role.ASF)
    mk = files.get(CaptureFile.Role.MARKERS)
    with main.file.open("rb") as m:
        a = asf.file.open("rb") if asf else None
        k = mk.file.open("rb") if mk else None
        try:
            return read_upload(
                m,
                main.original_name,
                a,
                asf.original_name if asf else "",
                k,
                mk.original_name if mk else "",
            )
        finally:
            if a:
                a.close()
            if k:
                k.close()


METADATA_FIELDS = CAPTURE_METADATA


def visible_captures(user: Any) -> Any:
    qs = Capture.objects.all()
    if user is not None and user.is_authenticated:
        if user.is_staff:
            return qs
        return qs.filter(Q(owner=user) | Q(visibility__in=["internal", "public"]))
    return qs.filter(visibility="public")


def create_capture(
    user: Any,
    main: Any,
    main_name: str,
    *,
    asf: Any = None,
    asf_name: str = "",
    markers: Any = None,
    markers_name: str = "",
    metadata: dict[str, Any] | None = None,
    tags: list[str] | None = None,
) -> tuple[Capture, SegmentationRun]:
    """Read the file at once, keep it byte for byte, and queue the first run (paper defaults).

    Nothing is stored unless the file reads: the database rows and the files are written
    in one transaction, and files are removed again if it fails.
    """
    sha, size = _sha256(main)
    existing = Capture.objects.filter(owner=user, sha256=sha).first()
    if existing is not None:
        raise ServiceError(
            f"{main_name}: the same bytes were uploaded before as capture {existing.id}",
            status=409,
            existing=str(existing.id),
        )
    motion = read_upload(main, main_name, asf, asf_name, markers, markers_name)
    part_map = auto_part_map(motion)
    report = motion.report.to_dict() if motion.report else {}
    saved: list[CaptureFile] = []
    saved_motion = ""
    try:
        with transaction.atomic():
            capture = Capture(
                owner=user,
                format=report.get("format", ""),
                sha256=sha,
                original_name=main_name[:255],
                size_bytes=size,
                fps=motion.fps,
                n_frames=motion.n_frames,
                duration_s=motion.duration,
                units=report.get("source_units", ""),
                n_points=motion.n_points,
                skeleton={
                    "names": list(motion.names),
                    "parents": list(motion.parents),
                    "end_sites": [bool(x) for x in motion.is_end_site]
                    if motion.is_end_site is not None
                    else [],
                },
                ingest=report,
                part_map=part_map.to_dict(),
            )
            for key, value in (metadata or {}).items():
                if key in METADATA_FIELDS:
                    setattr(capture, key, value)
            capture.full_clean(exclude=["owner"])
            capture.save()
            if tags:
                capture.tags.set(
                    [Tag.objects.get_or_create(name=t.strip()[:64])[0] for t in tags if t.strip()]
                )
            for role, fobj, name in (
                (CaptureFile.Role.MAIN, main, main_name),
                (CaptureFile.Role.ASF, asf, asf_name),
                (CaptureFile.Role.MARKERS, markers, markers_name),
            ):
                if fobj is None:
                    continue
                fsha, fsize = _sha256(fobj)
                cf = CaptureFile(
                    capture=capture,
                    role=role,
                    original_name=name[:255] or role,
                    sha256=fsha,
                    size_bytes=fsize,
                )
                cf.file.save(Path(name).name or role, File(fobj), save=False)
                saved.append(cf)
                cf.save()
            blob = motion.positions.astype("<f4", copy=False).tobytes()
            capture.motion_file.save(f"{capture.id}.f32", ContentFile(blob), save=False)
            saved_motion = capture.motion_file.name
            capture.save(update_fields=["motion_file"])
            run = _new_auto_run(capture, user, DEFAULT_METHOD, {}, part_map.to_dict(), list(PARTS))
            capture.n_parts_available = 0
            capture.save(update_fields=["n_parts_available"])
    except Exception:
        for cf in saved:
            cf.file.delete(save=False)
        if saved_motion:
            default_storage.delete(saved_motion)
        raise
    return capture, run


def _new_auto_run(
    capture: Capture,
    user: Any,
    method: str,
    params: dict[str, Any],
    part_map: dict[str, Any],
    parts: list[str],
) -> SegmentationRun:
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
    """A new run with other parameters (or another part map): nothing is overwritten."""
    try:
        from buyofu.body import resolve_parts

        wanted = list(resolve_parts(parts))
        pm = capture.part_map
        if part_map is not None:
            PartMap.from_dict(part_map)  # shape check; names are checked by the worker
            pm = PartMap.from_dict(part_map).to_dict()
        with transaction.atomic():
            return _new_auto_run(capture, user, method, params, pm, wanted)
    except ParameterError as exc:
        raise ServiceError(str(exc)) from None


def create_manual_run(
    capture: Capture, user: Any, parts: dict[str, Any], source: str = "hand"
) -> SegmentationRun:
    """Boundaries a person set (or imported from a truth file): a run of kind manual."""
    if not isinstance(parts, dict) or not parts:
        raise ServiceError("'parts' must map part codes to {'boundaries': [frame, ...]}")
    result_parts: dict[str, Any] = {}
    for code, body in parts.items():
        if code not in PARTS:
            raise ServiceError(
                f"parts.{code}: unknown body part; expected one of {', '.join(PARTS)}"
            )
        bounds = body.get("boundaries") if isinstance(body, dict) else body
        if not isinstance(bounds, list) or not all(
            isinstance(b, int) and not isinstance(b, bool) for b in bounds
        ):
            raise ServiceError(f"parts.{code}.boundaries: expected a list of integer frame indices")
        bounds = sorted(set(bounds))
        try:
            check_boundaries(bounds, capture.n_frames)
        except AssertionError:
            raise ServiceError(
                f"parts.{code}.boundaries: frames must lie in 1 .. {capture.n_frames - 1}"
            ) from None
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
        _store_primitives(run, result_parts)
    return run


def manual_parts_from_truth(capture: Capture, truth: Any, part: str) -> dict[str, Any]:
    """A truth file (``shared/data/README.md`` format) as the ``parts`` of a manual run.

    Boundaries are mapped to the capture's rate (``round(b * fps / truth_fps)``); a
    truth file for a take of another length is refused.
    """
    from buyofu.metrics import truth_from_dict

    if part not in PARTS:
        raise ServiceError(
            f"truth_part: unknown body part {part!r}; expected one of {', '.join(PARTS)}"
        )
    try:
        t = truth_from_dict(truth, "truth")
    except MotionFormatError as exc:
        raise ServiceError(str(exc)) from None
    seconds = t.n_frames / t.fps
    if abs(seconds - capture.duration_s) > 2.0 / min(t.fps, capture.fps):
        raise ServiceError(
            f"truth: n_frames {t.n_frames} at {t.fps:g} fps is {seconds:.3f} s; the capture is"
            f" {capture.duration_s:.3f} s ({capture.n_frames} frames at {capture.fps:g} fps)"
        )
    scale = capture.fps / t.fps
    bounds = sorted(
        {min(max(int(round(b * scale)), 1), capture.n_frames - 1) for b in t.boundaries}
    )
    return {part: {"boundaries": bounds}}


def change_part_map(capture: Capture, user: Any, part_map: dict[str, Any]) -> SegmentationRun:
    """A new body-part map is stored on the capture and starts a new run (paper defaults)."""
    try:
        pm = PartMap.from_dict(part_map, motion_of(capture)).to_dict()
    except ParameterError as exc:
        raise ServiceError(str(exc)) from None
    with transaction.atomic():
        capture.part_map = pm
        capture.save(update_fields=["part_map", "updated_at"])
        return _new_auto_run(capture, user, DEFAULT_METHOD, {}, pm, list(PARTS))


def _store_primitives(run: SegmentationRun, parts: dict[str, Any]) -> None:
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


# ---------------------------------------------------------------------------
# Running (called by the worker task)


class Canceled(Exception):
    pass


def claim_run(run_id: str, worker: str) -> bool:
    """Take the run with a conditional UPDATE and a lease. A duplicate delivery finds it
    running under a live lease and does nothing; after a worker died, the redelivery
    takes over once the lease has expired."""
    now = timezone.now()
    lease = now + timedelta(seconds=settings.BUYOFU_RUN_LEASE_SECONDS)
    fresh = SegmentationRun.objects.filter(
        pk=run_id, status=RunStatus.QUEUED, cancel_requested=False
    )
    if (
        fresh.update(
            status=RunStatus.RUNNING, worker=worker, lease_until=lease, started_at=now, progress=0.0
        )
        == 1
    ):
        SegmentationRun.objects.filter(pk=run_id).update(attempts=1)
        return True
    mine = SegmentationRun.objects.filter(
        pk=run_id, status=RunStatus.RUNNING, worker=worker, cancel_requested=False
    )
    if (
        mine.update(lease_until=lease, progress=0.0) == 1
    ):  # this delivery, retried after a transient error
        Primitive.objects.filter(run_id=run_id).delete()
        return True
    stale = SegmentationRun.objects.filter(
        pk=run_id, status=RunStatus.RUNNING, lease_until__lt=now, cancel_requested=False
    )
    if stale.update(worker=worker, lease_until=lease, started_at=now, progress=0.0) == 1:
        run = SegmentationRun.objects.get(pk=run_id)
        SegmentationRun.objects.filter(pk=run_id).update(attempts=run.attempts + 1)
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
            _store_primitives(run, parts_out)
            Capture.objects.filter(pk=run.capture_id).update(
                n_parts_available=sum(1 for p in parts_out.values() if p.get("available"))
            )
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


def cancel_run(run: SegmentationRun) -> SegmentationRun:
    if run.status in FINISHED:
        raise ServiceError(
            f"run {run.id} is {run.status}; only a queued or running run can be canceled",
            status=409,
        )
    now = timezone.now()
    SegmentationRun.objects.filter(pk=run.pk, status=RunStatus.QUEUED).update(
        status=RunStatus.CANCELED, cancel_requested=True, finished_at=now
    )
    SegmentationRun.objects.filter(pk=run.pk, status=RunStatus.RUNNING).update(
        cancel_requested=True
    )
    run.refresh_from_db()
    return run


# ---------------------------------------------------------------------------
# Reading results


def score_run(run: SegmentationRun, against: SegmentationRun, tolerance_s: float) -> dict[str, Any]:
    """The paper's metrics and P/R/F1 of a run against a manual run, per part."""
    if against.kind != RunKind.MANUAL:
        raise ServiceError(
            "'against' must be a manual run (boundaries a person set or a truth file)"
        )
    if against.capture_id != run.capture_id:
        raise ServiceError("'against' belongs to another capture")
    if run.status != RunStatus.SUCCEEDED:
        raise ServiceError(
            f"run {run.id} is {run.status}; it has no boundaries to score", status=409
        )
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


def delete_capture(capture: Capture) -> None:
    """Delete the rows, then the stored files (originals and the viewer's motion)."""
    names = [f.file.name for f in capture.files.all()]
    if capture.motion_file:
        names.append(capture.motion_file.name)
    capture.delete()
    for name in names:
        default_storage.delete(name)


# ---------------------------------------------------------------------------
# The library list, built from rows (the same shape as serializers.CaptureSerializer)

LIST_COLUMNS = CAPTURE_COLUMNS


def _iso(value: Any) -> Any:
    if value is None:
        return None
    if hasattr(value, "utcoffset") and hasattr(value, "hour"):
        text = timezone.localtime(value, timezone.get_default_timezone()).isoformat()
        return text[:-6] + "Z" if text.endswith("+00:00") else text
    return value.isoformat()


def list_items(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Rows of ``LIST_COLUMNS`` (+ ``owner_id``) → API items, with three more queries."""
    from django.contrib.auth import get_user_model
    from django.db import connection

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
        out.append(item)
    return out

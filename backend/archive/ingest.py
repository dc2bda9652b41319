"""An upload in, a capture stored: ``create_capture`` and ``delete_capture``."""

from __future__ import annotations

import tempfile
import uuid
from pathlib import Path
from typing import Any

from django.db import IntegrityError, transaction

from archive.errors import Conflict
from archive.models import CAPTURE_METADATA, Capture, CaptureFile, SegmentationRun, Tag
from archive.runs import queue_auto_run
from archive.storage import (
    delete_stored,
    read_for_ingest,
    sha256_of,
    store_file,
    temp_folder,
)
from buyofu.body import PARTS
from buyofu.segment import DEFAULT_METHOD

METADATA_FIELDS = CAPTURE_METADATA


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
    fps: float | None = None,
    up_axis: str | None = None,
    units: str | None = None,
) -> tuple[Capture, SegmentationRun]:
    """Read the file at once, keep it byte for byte, and queue the first run (paper defaults).

    ``fps`` overrides the take's frame rate (AMC files store none; 120 fps is assumed
    without it), ``up_axis`` its vertical axis (``"Y"`` or ``"Z"``) and ``units`` the
    unit of its lengths; each given one is kept in ``ingest`` (``fps_given``,
    ``up_axis_given``, ``units_given``: :func:`archive.storage.overrides_of`) so the
    worker, and a new marker map, read the take the same way.

    Nothing is stored unless the file reads, and nothing is left half-stored: the files
    are stored first (under names that carry the new capture's id), then the rows are
    written in one short transaction; if either fails, the stored files are removed
    again. A full disk answers 507 (``archive.storage.store_file``). The file is read in
    a process of its own when it is large (``archive.storage.read_for_ingest``).
    """
    sha, size = sha256_of(main)
    _refuse_duplicate(user, sha, main_name)
    with tempfile.TemporaryDirectory(prefix="buyofu-ingest-", dir=temp_folder()) as folder:
        info, motion_path = read_for_ingest(
            main,
            main_name,
            folder,
            size=size,
            asf=asf,
            asf_name=asf_name,
            markers=markers,
            markers_name=markers_name,
            fps=fps,
            up_axis=up_axis,
            units=units,
        )
        report = info["ingest"]
        if fps is not None:
            report["fps_given"] = info["fps"]
        if up_axis is not None:
            report["up_axis_given"] = up_axis
        if units is not None:
            report["units_given"] = units
        capture = Capture(
            id=uuid.uuid4(),
            owner=user,
            format=report.get("format", ""),
            sha256=sha,
            original_name=main_name[:255],
            size_bytes=size,
            fps=info["fps"],
            n_frames=info["n_frames"],
            duration_s=info["duration_s"],
            units=report.get("source_units", ""),
            n_points=info["n_points"],
            skeleton=info["skeleton"],
            ingest=report,
            part_map=info["part_map"],
        )
        for key, value in (metadata or {}).items():
            if key in METADATA_FIELDS:
                setattr(capture, key, value)
        capture.full_clean(exclude=["owner"])
        saved: list[str] = []
        try:
            files = []
            for role, fobj, name in (
                (CaptureFile.Role.MAIN, main, main_name),
                (CaptureFile.Role.ASF, asf, asf_name),
                (CaptureFile.Role.MARKERS, markers, markers_name),
            ):
                if fobj is None:
                    continue
                fsha, fsize = (sha, size) if role == CaptureFile.Role.MAIN else sha256_of(fobj)
                cf = CaptureFile(
                    capture=capture,
                    role=role,
                    original_name=name[:255] or role,
                    sha256=fsha,
                    size_bytes=fsize,
                )
                stored = store_file(_stored_name(cf, capture, role, name), fobj)
                saved.append(stored)
                cf.file.name = stored
                files.append(cf)
            with open(motion_path, "rb") as positions:
                capture.motion_file.name = store_file(
                    capture.motion_file.field.generate_filename(capture, f"{capture.id}.f32"),
                    positions,
                )
            saved.append(capture.motion_file.name)
            with transaction.atomic():
                _refuse_duplicate(user, sha, main_name)  # another upload of it may have won
                try:
                    with transaction.atomic():
                        capture.save(force_insert=True)
                except IntegrityError:
                    # it won between the check and the insert (the unique constraint)
                    _refuse_duplicate(user, sha, main_name)
                    raise
                if tags:
                    capture.tags.set(
                        [
                            Tag.objects.get_or_create(name=t.strip()[:64])[0]
                            for t in tags
                            if t.strip()
                        ]
                    )
                for cf in files:
                    cf.save(force_insert=True)
                run = queue_auto_run(
                    capture, user, DEFAULT_METHOD, {}, info["part_map"], list(PARTS)
                )
        except Exception:
            delete_stored(saved)
            raise
    return capture, run


def _refuse_duplicate(user: Any, sha: str, main_name: str) -> None:
    existing = Capture.objects.filter(owner=user, sha256=sha).first()
    if existing is not None:
        raise Conflict(
            f"{main_name}: the same bytes were uploaded before as capture {existing.id}",
            existing=str(existing.id),
        )


def _stored_name(cf: CaptureFile, capture: Capture, role: str, name: str) -> str:
    """A storage name unique to this capture (``captures/YYYY/MM/<id>.<role>.<ext>``), so a
    failed store can remove its own partial file and nobody else's."""
    suffix = Path(name).suffix.lower()[:16]
    return cf.file.field.generate_filename(cf, f"{capture.id}.{role}{suffix}")


def delete_capture(capture: Capture) -> None:
    """Delete the rows, then the stored files (originals and the viewer's motion)."""
    names = [f.file.name for f in capture.files.all()]
    if capture.motion_file:
        names.append(capture.motion_file.name)
    capture.delete()
    delete_stored(names)


def ingest_summary(capture: Capture) -> dict[str, Any]:
    """The upload answer's short form of the ingest report (the whole one: `report`)."""
    ingest = capture.ingest or {}
    return {
        "format": ingest.get("format", capture.format),
        "fps": capture.fps,
        "n_frames": capture.n_frames,
        "n_points": capture.n_points,
        "source_units": ingest.get("source_units", ""),
        "up_axis": ingest.get("up_axis", ""),
        "assumptions": list(ingest.get("assumptions") or []),
        "warnings": list(ingest.get("warnings") or []),
        "report": f"/api/captures/{capture.id}/report/",
    }

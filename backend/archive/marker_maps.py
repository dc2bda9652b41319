"""Marker maps in the archive: the lab's named maps, a capture's raw markers, and
remapping a marker capture (a new map for its markers, then a run with it).

A map here is the JSON document ``buyofu segment --markers`` reads
(:mod:`buyofu.readers.marker_maps`): ``{"name", "description", "points": {role:
[labels]}}``. A capture keeps the map it was read with as its ``markers`` file, byte for
byte, so the worker (``storage.motion_of``) reads it back the same way.
"""

from __future__ import annotations

import io
import json
import re
import tempfile
from pathlib import Path
from typing import Any
from uuid import UUID

import numpy as np
from django.core.files.base import ContentFile
from django.db import IntegrityError, transaction

from archive.errors import Conflict, InvalidInput, ServiceError
from archive.listing import visible
from archive.models import Capture, CaptureFile, LabMarkerMap, RunStatus, SegmentationRun
from archive.runs import queue_auto_run
from archive.storage import delete_stored, overrides_of, read_upload, sha256_of
from buyofu.body import PARTS, auto_part_map
from buyofu.errors import MotionFormatError
from buyofu.kinematics import to_y_up
from buyofu.readers.c3d import read_c3d_markers
from buyofu.readers.marker_maps import MarkerMap, marker_map_from_dict
from buyofu.readers.units import scale_for
from buyofu.segment import DEFAULT_METHOD


def visible_marker_maps(user: Any) -> Any:
    """The lab's named maps ``user`` may read, as for captures (``archive.listing.visible``)."""
    return visible(LabMarkerMap.objects.all(), user)


def _field_of(where: str) -> str:
    """The core's place in a map (``point 'head'``) as a dotted field (``points.head``)."""
    m = re.fullmatch(r"point '(.*)'", where)
    return f"points.{m.group(1)}" if m else where


def check_map(data: Any, prefix: str = "") -> MarkerMap:
    """A map document validated by the core; bad input names the field (``prefix``
    first: ``marker_map.points.head``) and what was expected."""
    try:
        return marker_map_from_dict(data, name="marker map")
    except MotionFormatError as exc:
        field = ".".join(x for x in (prefix, _field_of(exc.where)) if x) or "marker_map"
        raise InvalidInput(field, exc.message) from None


def save_named_map(
    user: Any,
    data: dict[str, Any],
    *,
    visibility: str = "internal",
    instance: LabMarkerMap | None = None,
) -> LabMarkerMap:
    """Create (or, with ``instance``, replace) a named map from its JSON document."""
    m = check_map(data)
    row = instance or LabMarkerMap(owner=user)
    row.name = m.name
    row.description = m.description
    row.reference = m.reference
    row.min_label_share = m.min_label_share
    row.points = {k: list(v) for k, v in m.points.items()}
    row.visibility = visibility
    try:
        with transaction.atomic():
            row.save()
    except IntegrityError:
        raise Conflict(
            f"name: you already have a marker map named {m.name!r}", field="name"
        ) from None
    return row


def check_name_free(user: Any, name: str) -> None:
    if LabMarkerMap.objects.filter(owner=user, name=name).exists():
        raise Conflict(f"name: you already have a marker map named {name!r}", field="name")


def named_map(user: Any, map_id: Any, field: str = "marker_map") -> LabMarkerMap:
    """A named map the user may see, by id; 400 naming ``field`` if there is none."""
    try:
        key = UUID(str(map_id))
    except ValueError:
        raise InvalidInput(field, f"expected the id of a marker map; got {map_id!r}") from None
    row = visible_marker_maps(user).filter(pk=key).first()
    if row is None:
        raise InvalidInput(field, f"no marker map {map_id} that you may use")
    return row


def map_file(document: dict[str, Any]) -> tuple[ContentFile[bytes], str]:
    """A map document as the JSON file a capture keeps (and an upload sends)."""
    name = str(document.get("name") or "markers")
    body = json.dumps(document, ensure_ascii=False, indent=2).encode("utf-8")
    safe = "".join(c if c.isalnum() or c in "-_." else "_" for c in name)[:64] or "markers"
    return ContentFile(body, name=f"{safe}.json"), f"{safe}.json"


def raw_markers(capture: Capture) -> tuple[np.ndarray, list[str]]:
    """``(n_frames, n_markers, 3)`` float32 metres, Y up, NaN missing; and the labels.

    The marker cloud of a C3D capture, before any map, in the axes of its points.
    """
    if capture.format != "c3d":
        raise Conflict(
            f"capture {capture.id} is {capture.format or 'not a C3D file'}; only a C3D capture has markers"
        )
    main = capture.files.get(role=CaptureFile.Role.MAIN)
    ingest = capture.ingest or {}
    with tempfile.TemporaryDirectory(prefix="buyofu-") as folder:
        path = Path(folder) / "take.c3d"
        with main.file.open("rb") as src, open(path, "wb") as dst:
            for chunk in iter(lambda: src.read(1 << 20), b""):
                dst.write(chunk)
        try:
            raw = read_c3d_markers(path, name=main.original_name)
            scale = float(
                ingest.get("scale_to_metres")
                or scale_for(raw.units or "mm", main.original_name, "units")
            )
        except MotionFormatError as exc:
            raise ServiceError(str(exc)) from None
    up = str(ingest.get("up_axis") or "Z")
    pos = to_y_up(raw.positions * scale, up).astype("<f4")
    return pos, list(raw.labels)


def apply_marker_map(capture: Capture, user: Any, document: dict[str, Any]) -> SegmentationRun:
    """Read ``capture`` again with a new marker map, keep the map as its ``markers``
    file, and queue a run with the new points (paper defaults, all parts).

    The capture's points, skeleton, ingest report and part map follow the new map; the
    runs made before keep their own results. Refused (409) while a run of the capture is
    queued or running (it would read the capture with the new map half way); the map
    is checked first, so bad input is a 400 either way.
    """
    if capture.format != "c3d":
        raise InvalidInput("marker_map", "only a C3D capture has markers to map")
    check_map(document, "marker_map")
    fobj, fname = map_file(document)
    main = capture.files.get(role=CaptureFile.Role.MAIN)
    with main.file.open("rb") as m:
        motion = read_upload(
            m,
            main.original_name,
            None,
            "",
            io.BytesIO(fobj.read()),
            fname,
            **overrides_of(capture),
        )
    fobj.seek(0)
    busy = capture.runs.filter(status__in=[RunStatus.QUEUED, RunStatus.RUNNING]).first()
    if busy is not None:
        raise Conflict(
            f"run {busy.id} of this capture is {busy.status}; wait for it or cancel it,"
            " then map the markers",
            run=str(busy.id),
        )
    part_map = auto_part_map(motion)
    report = motion.report.to_dict() if motion.report else {}
    # what the upload gave stays given (before, a new map dropped a given rate)
    given = {"fps_given", "up_axis_given", "units_given"}
    report.update({k: v for k, v in (capture.ingest or {}).items() if k in given})
    old = [f.file.name for f in capture.files.filter(role=CaptureFile.Role.MARKERS)]
    old_motion = capture.motion_file.name if capture.motion_file else ""
    saved: list[str] = []
    try:
        with transaction.atomic():
            capture.files.filter(role=CaptureFile.Role.MARKERS).delete()
            sha, size = sha256_of(fobj)
            cf = CaptureFile(
                capture=capture,
                role=CaptureFile.Role.MARKERS,
                original_name=fname,
                sha256=sha,
                size_bytes=size,
            )
            cf.file.save(fname, fobj, save=False)
            saved.append(cf.file.name)
            cf.save()
            blob = motion.positions.astype("<f4", copy=False).tobytes()
            capture.motion_file.save(f"{capture.id}.f32", ContentFile(blob), save=False)
            saved.append(capture.motion_file.name)
            capture.n_points = motion.n_points
            capture.skeleton = {
                "names": list(motion.names),
                "parents": list(motion.parents),
                "end_sites": [],
            }
            capture.ingest = report
            capture.part_map = part_map.to_dict()
            capture.save(
                update_fields=[
                    "motion_file",
                    "n_points",
                    "skeleton",
                    "ingest",
                    "part_map",
                    "updated_at",
                ]
            )
            run = queue_auto_run(capture, user, DEFAULT_METHOD, {}, part_map.to_dict(), list(PARTS))
    except Exception:
        delete_stored(saved)
        raise
    delete_stored([n for n in [*old, old_motion] if n and n not in saved])
    return run


def check_upload_choice(markers: Any, marker_map_id: Any) -> None:
    if markers is not None and marker_map_id:
        raise InvalidInput(
            "marker_map", "give either a marker map file ('markers') or a named map, not both"
        )


def upload_map_file(user: Any, marker_map_id: Any) -> tuple[Any, str]:
    """The named map an upload chose, as the file the capture will keep."""
    row = named_map(user, marker_map_id)
    return map_file(row.to_json())


__all__ = [
    "apply_marker_map",
    "check_map",
    "check_name_free",
    "check_upload_choice",
    "map_file",
    "named_map",
    "raw_markers",
    "save_named_map",
    "upload_map_file",
    "visible_marker_maps",
]

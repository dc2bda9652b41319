"""Stored files: hashing, temporary copies, storing files (a full disk answers 507), and
reading uploads and stored captures back with the core (``read_for_ingest``,
``read_upload``, ``motion_of``)."""

from __future__ import annotations

import errno
import hashlib
import json
import subprocess
import sys
import tempfile
import threading
from pathlib import Path
from typing import Any

from django.conf import settings
from django.core.files.base import File
from django.core.files.storage import default_storage

from archive import reader_process
from archive.errors import ServiceError
from archive.models import Capture, CaptureFile
from buyofu.errors import MotionFormatError
from buyofu.motion import Motion
from buyofu.readers import detect_format, read_motion
from buyofu.readers.marker_maps import parse_marker_map


def sha256_of(fileobj: Any) -> tuple[str, int]:
    """The SHA-256 (hex) and size in bytes of a file object; leaves it at its start."""
    h = hashlib.sha256()
    size = 0
    fileobj.seek(0)
    for chunk in iter(lambda: fileobj.read(1 << 20), b""):
        h.update(chunk)
        size += len(chunk)
    fileobj.seek(0)
    return h.hexdigest(), size


def temp_folder() -> str | None:
    """Where uploads and their readings are staged (``BUYOFU_UPLOAD_TEMP_DIR``, else the
    system's temporary folder)."""
    return settings.FILE_UPLOAD_TEMP_DIR or None


def _needs_its_skeleton(main_name: str, fmt: str, asf: Any) -> None:
    """An ASF is a skeleton, not a take; an AMC needs one (ServiceError 400 otherwise)."""
    if fmt != "asf_amc":
        return
    if Path(main_name).suffix.lower() == ".asf":
        raise ServiceError(
            f"{main_name}: an ASF file is a skeleton only; upload the AMC motion file, with"
            " this ASF in the field 'asf'",
            field="file",
        )
    if asf is None:
        raise ServiceError(
            f"{main_name}: an AMC motion file needs its ASF skeleton (field 'asf')", field="asf"
        )


def _named_temp(fileobj: Any, name: str, folder: str) -> Path:
    """A copy of ``fileobj`` under its user's file name (in a folder of its own in
    ``folder``), so a reader naming it in a message names the user's file: an ASF the
    reader refused was named by its temporary name (``tmp51kcaa4d.asf: line 17: ...``)."""
    base = Path(name.replace("\\", "/")).name or "skeleton.asf"
    path = Path(tempfile.mkdtemp(dir=folder)) / base
    fileobj.seek(0)
    with open(path, "wb") as out:
        for chunk in iter(lambda: fileobj.read(1 << 20), b""):
            out.write(chunk)
    fileobj.seek(0)
    return path


def refused(message: str, file: str, names: dict[str, str]) -> ServiceError:
    """A reader's refusal as a 400 naming the upload field of the file it names
    (``names``: field → the file name given in it; the main file's is ``file``)."""
    field = next((f for f, n in names.items() if n and Path(n).name == file), "file")
    return ServiceError(message, field=field)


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
    fps: float | None = None,
    up_axis: str | None = None,
    units: str | None = None,
) -> Motion:
    """Read uploaded file objects with the core; raises ServiceError with the reader's words."""
    try:
        fmt = detect_format(main_name)
    except MotionFormatError as exc:
        raise ServiceError(str(exc), field="file") from None
    _needs_its_skeleton(main_name, fmt, asf)
    with tempfile.TemporaryDirectory(prefix="buyofu-") as folder:
        path = _to_temp(main, Path(main_name).suffix.lower(), folder)
        asf_path = _named_temp(asf, asf_name, folder) if asf is not None else None
        marker_map = None
        try:
            if markers is not None:
                markers.seek(0)
                raw = markers.read()
                mname = markers_name or "markers.json"
                try:
                    text = raw.decode("utf-8") if isinstance(raw, bytes) else raw
                except UnicodeDecodeError:
                    raise ServiceError(
                        f"{mname}: a marker map is UTF-8 JSON text", field="markers"
                    ) from None
                marker_map = parse_marker_map(text, name=mname, stem=Path(mname).stem)
                markers.seek(0)
            return read_motion(
                path,
                asf=asf_path,
                markers=marker_map,
                fps=fps,
                up_axis=up_axis,
                units=units,
                name=main_name,
            )
        except MotionFormatError as exc:
            names = {"asf": asf_name, "markers": markers_name or "markers.json", "file": main_name}
            raise refused(str(exc), exc.file, names) from None
        except MemoryError:
            raise ServiceError(f"{main_name}: too large to read", field="file") from None


# One reading process at a time per web process: big uploads wait their turn rather
# than each holding several times its size in memory at once.
_READER_SLOT = threading.BoundedSemaphore(1)


def _path_of(fileobj: Any, suffix: str, folder: str) -> Path:
    """A file on disk with the upload's bytes: Django's own temporary file when the upload
    was streamed to one, else a copy."""
    path = getattr(fileobj, "temporary_file_path", None)
    if path is not None:
        return Path(path())
    return _to_temp(fileobj, suffix, folder)


def read_for_ingest(
    main: Any,
    main_name: str,
    folder: str,
    *,
    size: int,
    asf: Any = None,
    asf_name: str = "",
    markers: Any = None,
    markers_name: str = "",
    fps: float | None = None,
    up_axis: str | None = None,
    units: str | None = None,
) -> tuple[dict[str, Any], Path]:
    """Read an upload for a new capture: what its row stores (``archive.reader_process.
    summary``) and the path of the viewer's positions, written in ``folder``.

    A file up to ``BUYOFU_UPLOAD_INLINE_READ_BYTES`` is read in this process; a larger
    one in a process of its own (``archive.reader_process``), so the web process keeps
    its size whatever the upload's. Either way a file the core refuses raises
    ServiceError (400) with the reader's words.
    """
    try:
        fmt = detect_format(main_name)
    except MotionFormatError as exc:
        raise ServiceError(str(exc), field="file") from None
    _needs_its_skeleton(main_name, fmt, asf)
    request = {
        "path": str(_path_of(main, Path(main_name).suffix.lower(), folder)),
        "name": main_name,
        "asf": str(_named_temp(asf, asf_name, folder)) if asf is not None else None,
        "markers": str(_to_temp(markers, ".json", folder)) if markers is not None else None,
        "markers_name": markers_name or "markers.json",
        "fps": fps,
        "up_axis": up_axis,
        "units": units,
        "motion_out": str(Path(folder) / "motion.f32"),
    }
    if size <= settings.BUYOFU_UPLOAD_INLINE_READ_BYTES:
        out = reader_process.read(request)
    else:
        out = _read_in_child(request, folder)
    if "error" in out:
        names = {"asf": asf_name, "markers": request["markers_name"], "file": main_name}
        raise refused(out["error"], out.get("error_file", main_name), names)
    return out, Path(request["motion_out"])


def _read_in_child(request: dict[str, Any], folder: str) -> dict[str, Any]:
    req = Path(folder) / "request.json"
    req.write_text(json.dumps(request))
    with _READER_SLOT:
        proc = subprocess.run(
            [sys.executable, "-m", "archive.reader_process", str(req)],
            capture_output=True,
            text=True,
            cwd=Path(reader_process.__file__).resolve().parents[1],
        )
    if proc.returncode == 0 and proc.stdout.strip():
        result: dict[str, Any] = json.loads(proc.stdout.strip().splitlines()[-1])
        return result
    if proc.returncode < 0:  # killed (out of memory, most likely)
        raise ServiceError(
            f"{request['name']}: the reading process was stopped (signal {-proc.returncode});"
            " the server could not read the file now",
            status=503,
        )
    tail = proc.stderr.strip().splitlines()[-1:] or ["no output"]
    raise ServiceError(f"{request['name']}: could not be read ({tail[0][:200]})", status=503)


def store_file(name: str, fileobj: Any) -> str:
    """Save ``fileobj`` under ``name`` in the default storage; returns the stored name.

    A full disk (or quota) answers 507 with nothing left behind: the partial file is
    removed. Names passed here are unique (they carry the capture's id), so the partial
    file is this call's own.
    """
    try:
        if hasattr(fileobj, "seek"):
            fileobj.seek(0)
        return default_storage.save(name, File(fileobj, name=name))
    except OSError as exc:
        if exc.errno not in (errno.ENOSPC, errno.EDQUOT, errno.EFBIG):
            raise
        try:
            default_storage.delete(name)
        except OSError:
            pass
        raise ServiceError(
            f"{Path(name).name}: the archive's storage is full; nothing was stored",
            status=507,
        ) from None


def overrides_of(capture: Capture) -> dict[str, Any]:
    """What the upload gave in place of the file's own say (``read_upload``'s ``fps``,
    ``up_axis`` and ``units``; None where nothing was given), so every later read of the
    capture reads it the same way."""
    ingest = capture.ingest or {}
    return {
        "fps": ingest.get("fps_given"),
        "up_axis": ingest.get("up_axis_given"),
        "units": ingest.get("units_given"),
    }


def motion_of(capture: Capture) -> Motion:
    """Read a stored capture back from its original files, with what the upload gave
    (:func:`overrides_of`: the rate, the up axis, the units)."""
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
                **overrides_of(capture),
            )
        finally:
            if a:
                a.close()
            if k:
                k.close()


def delete_stored(names: list[str]) -> None:
    """Remove stored files by their storage names (after their rows are gone)."""
    for name in names:
        if name:
            default_storage.delete(name)

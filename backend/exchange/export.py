"""An export: captures and everything under them, as one zip (docs/archives.md).

``build_archive`` writes the zip (it is what the worker's job and ``manage.py
export_archive`` both call); ``start_export`` makes the job and queues it;
``run_export`` is the worker's side. An export holds only what its requester may read:
captures they see (``archive.listing.visible_captures``), the finished runs of those,
their primitives, and the symbols they see that have a member among those primitives
(with only those members, and the symbol's whole history).

Layout of the zip::

    manifest.json
    captures/<id>/original/<role>/<original name>   the files as uploaded, byte for byte
    captures/<id>/motion.f32                          the viewer's positions
    captures/<id>/<stem>.eaf | .mpeg7.xml | .csv      from the capture's chosen run
    captures/<id>/clips/<primitive id>.bvh            one per primitive that belongs to a symbol
"""

from __future__ import annotations

import csv
import hashlib
import io
import re
import stat
import tempfile
import time
import uuid
import zipfile
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

from django.contrib.auth import get_user_model
from django.core.files.storage import default_storage
from django.db import transaction
from django.db.models import Q
from django.utils import timezone

import buyofu
from archive import jobs
from archive.current import current_run
from archive.errors import InvalidInput, ServiceError
from archive.listing import visible_captures
from archive.models import (
    FINISHED,
    Capture,
    CaptureFile,
    Primitive,
    RunKind,
    RunStatus,
    SegmentationRun,
)
from archive.storage import motion_of, store_file, temp_folder
from buyofu.body import PARTS
from buyofu.writers.bvh import bvh_refusal, bvh_text
from exchange import manifest as mf
from exchange.eaf import write_eaf
from exchange.models import Export
from exchange.mpeg7 import Mpeg7Document, Segment, to_xml
from notations.models import Notation
from notations.services import base_capture, bvh_document, visible_notations
from symbols.models import Symbol, SymbolEvent, SymbolMember
from symbols.services import visible_symbols

MAX_CAPTURES = 500
TOOL = f"Buyo-fu Archive {buyofu.__version__}"
_UNSAFE = re.compile(r"[^\w.-]", re.UNICODE)


def safe_name(name: str, fallback: str) -> str:
    """A file name that is one path component and no trick: letters, digits, ``. - _``."""
    text = _UNSAFE.sub("_", Path(name).name).strip("._") or fallback
    return text[:120]


def chosen_run(capture: Capture) -> SegmentationRun | None:
    """The run the EAF, MPEG-7 and CSV are written from: the capture's current run
    (``archive.current``), else its newest succeeded manual run."""
    run = current_run(capture)
    if run is None:
        run = (
            SegmentationRun.objects.filter(
                capture=capture, kind=RunKind.MANUAL, status=RunStatus.SUCCEEDED
            )
            .order_by("-created_at", "-id")
            .first()
        )
    return run


def parse_capture_ids(value: Any) -> list[uuid.UUID]:
    """``captures`` of a request: a non-empty list of capture ids; InvalidInput names the
    entry at fault."""
    if not isinstance(value, list) or not value:
        raise InvalidInput("captures", "expected a non-empty list of capture ids")
    if len(value) > MAX_CAPTURES:
        raise InvalidInput("captures", f"at most {MAX_CAPTURES} captures per export")
    out: list[uuid.UUID] = []
    for i, item in enumerate(value):
        try:
            out.append(uuid.UUID(str(item)))
        except ValueError:
            raise InvalidInput(
                f"captures[{i}]", f"{str(item)[:60]!r} is not a capture id"
            ) from None
    return list(dict.fromkeys(out))


def start_export(user: Any, value: Any) -> Export:
    """A queued export of the captures ``value`` names, all of which ``user`` may read
    (one they may not answers as a missing one)."""
    ids = parse_capture_ids(value)
    seen = set(visible_captures(user).filter(pk__in=ids).values_list("pk", flat=True))
    for i, cid in enumerate(ids):
        if cid not in seen:
            raise InvalidInput(f"captures[{i}]", f"no capture with id {cid}")
    with transaction.atomic():
        export = Export.objects.create(owner=user, captures=[str(c) for c in ids])
        jobs.enqueue(export)
    return export


class _Writer:
    """Members into the zip, each with its SHA-256 and size for the manifest."""

    def __init__(self, zf: zipfile.ZipFile) -> None:
        self.zf = zf
        self.members: list[dict[str, Any]] = []

    def add_stream(self, path: str, chunks: Iterable[bytes]) -> dict[str, Any]:
        h, size = hashlib.sha256(), 0
        info = zipfile.ZipInfo(path, date_time=time.gmtime()[:6])
        info.compress_type = zipfile.ZIP_DEFLATED
        info.external_attr = (stat.S_IFREG | 0o644) << 16  # a plain file, as unzip shows it
        with self.zf.open(info, "w", force_zip64=True) as out:
            for chunk in chunks:
                h.update(chunk)
                size += len(chunk)
                out.write(chunk)
        entry = {"path": path, "sha256": h.hexdigest(), "size_bytes": size}
        self.members.append(entry)
        return entry

    def add_bytes(self, path: str, data: bytes) -> dict[str, Any]:
        return self.add_stream(path, [data])

    def add_stored(self, path: str, field_file: Any) -> dict[str, Any]:
        with field_file.open("rb") as f:
            return self.add_stream(path, iter(lambda: f.read(1 << 20), b""))


def _split_name(romanized: str) -> tuple[str, str]:
    """Given and family name from a romanized name: the last word is the family name."""
    words = romanized.split()
    if len(words) < 2:
        return "", romanized
    return " ".join(words[:-1]), words[-1]


def _boundaries_csv(run: SegmentationRun) -> bytes:
    """One row per boundary of the run: part, its index, frame, time in seconds, cases."""
    fps = run.capture.fps
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["part", "index", "frame", "time_s", "cases"])
    for part in PARTS:
        pr = (run.result or {}).get("parts", {}).get(part)
        if not pr or not pr.get("available"):
            continue
        cases = pr.get("cases") or []
        for i, frame in enumerate(pr.get("boundaries") or []):
            case = cases[i] if i < len(cases) else []
            w.writerow([part, i, frame, f"{frame / fps:.6f}", "+".join(str(c) for c in case)])
    return buf.getvalue().encode("utf-8")


def _derived_files(
    w: _Writer,
    capture: Capture,
    run: SegmentationRun | None,
    code_of: dict[uuid.UUID, Symbol],
    cv: dict[str, dict[str, str]],
    author: str,
    folder: Path,
) -> dict[str, Any]:
    """The EAF, MPEG-7 and CSV of a capture's chosen run (none without a run)."""
    out: dict[str, Any] = {"eaf": None, "mpeg7": None, "csv": None}
    if run is None:
        return out
    base = f"captures/{capture.id}/{safe_name(Path(capture.original_name).stem, 'capture')}"
    prims = list(Primitive.objects.filter(run=run).order_by("part", "index"))
    by_part: dict[str, list[dict[str, Any]]] = {}
    segments: dict[str, list[Segment]] = {}
    for p in sorted(prims, key=lambda p: (PARTS.index(p.part), p.index)):
        sym = code_of.get(p.id)
        by_part.setdefault(p.part, []).append(
            {"start_s": p.start_s, "end_s": p.end_s, "code": sym.code if sym else ""}
        )
        segments.setdefault(p.part, []).append(
            Segment(
                key=sym.code if sym else str(p.id),
                start_s=p.start_s,
                end_s=p.end_s,
                title=(sym.title_en or sym.title_ja) if sym else "",
                abstract=(sym.description_en or sym.description_ja) if sym else "",
                is_code=sym is not None,
            )
        )
    eaf_path = folder / f"{capture.id}.eaf"
    write_eaf(eaf_path, by_part, cv, capture.original_name, author)
    out["eaf"] = w.add_bytes(f"{base}.eaf", eaf_path.read_bytes())["path"]
    given, family = _split_name(capture.performer_romanized)
    doc = Mpeg7Document(
        author=author,
        tool=TOOL,
        sensors=capture.n_points,
        title=capture.title or capture.original_name,
        creator_given=given,
        creator_family=family or capture.performer_name,
        parts=segments,
    )
    out["mpeg7"] = w.add_bytes(f"{base}.mpeg7.xml", to_xml(doc))["path"]
    out["csv"] = w.add_bytes(f"{base}.csv", _boundaries_csv(run))["path"]
    return out


def _clips(
    w: _Writer, capture: Capture, members: list[SymbolMember], prim_by_id: dict[Any, Primitive]
) -> tuple[list[dict[str, Any]], str | None]:
    """A BVH clip (``buyofu.writers.bvh``) per primitive of this capture that belongs to
    a symbol: the primitive's frames of the whole skeleton, at the take's rate. A
    marker-only capture (C3D) has no joint rotations: no clip is written, and the reason
    is recorded (``clips_skipped``); so is a clip whose frames have missing samples."""
    mine = sorted(
        (m for m in members if prim_by_id[m.primitive_id].capture_id == capture.id),
        key=lambda m: (prim_by_id[m.primitive_id].part, prim_by_id[m.primitive_id].start_frame),
    )
    if not mine:
        return [], None
    try:
        motion = motion_of(capture)
    except ServiceError as exc:
        return [], f"no BVH clips: the capture could not be read again ({exc.message})"
    reason = bvh_refusal(motion)
    if reason:
        return [], f"no BVH clips: {reason}"
    clips, skipped = [], []
    for m in mine:
        p = prim_by_id[m.primitive_id]
        try:
            text = bvh_text(motion, frames=slice(p.start_frame, p.end_frame))
        except ValueError as exc:
            skipped.append(f"primitive {p.id}: {exc}")
            continue
        path = f"captures/{capture.id}/clips/{p.id}.bvh"
        w.add_bytes(path, text.encode("utf-8"))
        clips.append({"primitive": str(p.id), "symbol": str(m.symbol_id), "path": path})
    return clips, ("; ".join(skipped)[:2000] if skipped else None)


def notations_of(user: Any, captures: list[Capture], runs: list[SegmentationRun],
                 prim_ids: Iterable[Any], symbol_ids: Iterable[Any]) -> list[Notation]:  # fmt: skip
    """The scores (notations) ``user`` may read that rest on the archive: an item places
    one of its symbols or primitives, or it was transcribed from one of its captures."""
    return list(
        visible_notations(user)
        .filter(
            Q(items__symbol_id__in=list(symbol_ids))
            | Q(items__primitive_id__in=list(prim_ids))
            | Q(source_capture__in=captures)
            | Q(transcribed_from__in=runs)
        )
        .distinct()
        .order_by("created_at", "id")
    )


def _notation_record(
    w: _Writer, notation: Notation, users: dict[Any, str], author: str, readable: set[Any]
) -> dict[str, Any]:
    """A score's record and items; its MPEG-7 (lanes as parts, placed items as segments,
    docs/archives.md) and its generated motion as BVH, or why there is none."""
    rec = mf.record_of(notation, users)
    items = list(
        notation.items.select_related("symbol", "primitive").order_by("part", "start", "id")
    )
    rec["items"] = [mf.record_of(i, users) for i in items]
    base = f"notations/{notation.id}/{safe_name(notation.title, 'notation')}"
    segments: dict[str, list[Segment]] = {}
    for part in PARTS:
        for item in (i for i in items if i.part == part):
            start_s, end_s = item.start / notation.fps, (item.start + item.length) / notation.fps
            if item.symbol is not None and item.symbol_id in readable:
                sym = item.symbol
                seg = Segment(
                    sym.code, start_s, end_s, sym.title_en or sym.title_ja,
                    sym.description_en or sym.description_ja,
                )  # fmt: skip
            elif item.primitive_id is not None:
                seg = Segment(str(item.primitive_id), start_s, end_s, is_code=False)
            else:
                continue  # an unknown span with nothing placed
            segments.setdefault(part, []).append(seg)
    capture = base_capture(notation)
    owner = notation.owner
    doc = Mpeg7Document(
        author=author,
        tool=TOOL,
        sensors=capture.n_points if capture is not None else 0,
        title=notation.title,
        creator_given=owner.first_name,
        creator_family=owner.last_name or owner.username,
        parts=segments,
    )
    exports: dict[str, Any] = {"mpeg7": None, "bvh": None, "bvh_skipped": None}
    exports["mpeg7"] = w.add_bytes(f"{base}.mpeg7.xml", to_xml(doc))["path"]
    try:
        exports["bvh"] = w.add_bytes(f"{base}.bvh", bvh_document(notation).encode("utf-8"))["path"]
    except ServiceError as exc:
        exports["bvh_skipped"] = f"no generated motion: {exc.message}"[:2000]
    rec["exports"] = exports
    return rec


def build_archive(
    user: Any,
    capture_ids: list[str] | list[uuid.UUID],
    out_path: Path,
    step: Callable[[float], None] | None = None,
) -> dict[str, Any]:
    """Write the archive of the captures ``user`` may read among ``capture_ids`` to
    ``out_path``; returns the summary (counts of records, files and bytes)."""
    step = step or (lambda share: None)
    ids = [uuid.UUID(str(c)) for c in capture_ids]
    visible = {c.id: c for c in visible_captures(user).filter(pk__in=ids).prefetch_related("tags")}
    captures = [visible[c] for c in ids if c in visible]
    if not captures:
        raise ServiceError("none of the captures of this export can be read any more")
    users = dict(get_user_model().objects.values_list("pk", "username"))
    runs = list(
        SegmentationRun.objects.filter(capture__in=captures, status__in=FINISHED).order_by(
            "capture_id", "created_at", "id"
        )
    )
    prims = list(Primitive.objects.filter(run__in=runs).order_by("run_id", "part", "index"))
    prim_by_id = {p.id: p for p in prims}
    readable = visible_symbols(user)
    members = list(
        SymbolMember.objects.filter(primitive_id__in=prim_by_id, symbol__in=readable)
        .select_related("symbol")
        .order_by("symbol_id", "primitive_id")
    )
    symbols = {m.symbol_id: m.symbol for m in members}
    code_of = {m.primitive_id: m.symbol for m in members}
    cv = {
        s.code: {"title": s.title_en or s.title_ja, "description": s.description_en}
        for s in symbols.values()
    }
    events = list(SymbolEvent.objects.filter(symbol_uuid__in=symbols).order_by("at", "id"))
    author = user.get_full_name() or user.username
    t0 = time.perf_counter()
    capture_records = []
    with tempfile.TemporaryDirectory(prefix="buyofu-export-", dir=temp_folder()) as tmp:
        folder = Path(tmp)
        with zipfile.ZipFile(out_path, "w", compression=zipfile.ZIP_DEFLATED) as zf:
            w = _Writer(zf)
            for k, capture in enumerate(captures):
                rec = mf.record_of(capture, users)
                rec["owner"] = users.get(capture.owner_id)
                rec["tags"] = sorted(t.name for t in capture.tags.all())
                files = []
                for cf in CaptureFile.objects.filter(capture=capture).order_by("role"):
                    path = (
                        f"captures/{capture.id}/original/{cf.role}/"
                        f"{safe_name(cf.original_name, cf.role)}"
                    )
                    entry = w.add_stored(path, cf.file)
                    if entry["sha256"] != cf.sha256:
                        raise ServiceError(
                            f"{cf.original_name} of capture {capture.id}: the stored file's"
                            " SHA-256 differs from the one recorded at upload; not exported"
                        )
                    files.append(
                        {
                            "id": str(cf.id),
                            "role": cf.role,
                            "original_name": cf.original_name,
                            "sha256": cf.sha256,
                            "size_bytes": cf.size_bytes,
                            "path": path,
                        }
                    )
                rec["files"] = files
                rec["motion"] = (
                    w.add_stored(f"captures/{capture.id}/motion.f32", capture.motion_file)
                    if capture.motion_file
                    else None
                )
                run = chosen_run(capture)
                rec["chosen_run"] = str(run.id) if run else None
                exports = _derived_files(w, capture, run, code_of, cv, author, folder)
                clips, skipped = _clips(w, capture, members, prim_by_id)
                exports["clips"] = clips
                exports["clips_skipped"] = skipped
                rec["exports"] = exports
                capture_records.append(rec)
                step(0.05 + 0.85 * (k + 1) / len(captures))
            symbol_records = []
            for sym in sorted(symbols.values(), key=lambda s: (s.part, s.code, str(s.id))):
                rec = mf.record_of(sym, users)
                rec["members"] = [
                    {
                        "primitive": str(m.primitive_id),
                        "added_at": mf.iso(m.added_at),
                        "added_by": users.get(m.added_by_id) if m.added_by_id else None,
                    }
                    for m in members
                    if m.symbol_id == sym.id
                ]
                rec["events"] = [mf.record_of(e, users) for e in events if e.symbol_uuid == sym.id]
                symbol_records.append(rec)
            notation_records = [
                _notation_record(w, n, users, author, set(symbols))
                for n in notations_of(user, captures, runs, prim_by_id, symbols)
            ]
            manifest = {
                "format": mf.FORMAT,
                "format_version": mf.FORMAT_VERSION,
                "exporter": {"name": "buyofu-archive", "version": buyofu.__version__},
                "exported_at": mf.iso(timezone.now()),
                "exported_by": user.username,
                "captures": capture_records,
                "runs": [mf.record_of(r, users) for r in runs],
                "primitives": [mf.record_of(p, users) for p in prims],
                "symbols": symbol_records,
                "notations": notation_records,
                "members": w.members,
            }
            mf.validate(manifest)  # never write an archive our own importer would refuse
            zf.writestr("manifest.json", mf.dumps(manifest))
    summary = {
        "captures": len(capture_records),
        "runs": len(runs),
        "primitives": len(prims),
        "symbols": len(symbol_records),
        "notations": len(notation_records),
        "files": len(w.members) + 1,
        "size_bytes": out_path.stat().st_size,
        "seconds": round(time.perf_counter() - t0, 3),
    }
    step(0.95)
    return summary


def run_export(export_id: str, worker: str) -> None:
    """The worker's side of a claimed export: build, store, finish (``archive.jobs``).
    Domain errors fail the job with their message; a cancel stops it."""
    export = Export.objects.select_related("owner").get(pk=export_id)
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="buyofu-export-", dir=temp_folder()) as tmp:
        path = Path(tmp) / f"{export.id}.zip"
        summary = build_archive(
            export.owner,
            export.captures,
            path,
            step=lambda share: jobs.step(Export, export_id, worker, share),
        )
        target = f"exports/{export.id}.zip"
        if default_storage.exists(target):  # an attempt whose worker was killed after storing
            default_storage.delete(target)
        with path.open("rb") as f:
            name = store_file(target, f)
    try:
        if not jobs.finish(
            Export,
            export_id,
            worker,
            archive=name,
            size_bytes=summary["size_bytes"],
            summary=summary,
            timings={"total_s": time.perf_counter() - t0},
        ):
            raise ServiceError("the export was taken over or canceled while it ran")
    except Exception:
        from archive.storage import delete_stored

        delete_stored([name])
        raise


def delete_export(export: Export) -> None:
    """Remove an export's row and its zip."""
    from archive.storage import delete_stored

    name = export.archive.name if export.archive else ""
    export.delete()
    delete_stored([name])

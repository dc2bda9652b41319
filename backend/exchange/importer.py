"""An import: an archive's records into this installation, or an ELAN file as a manual
run (docs/archives.md).

``import_archive`` reads a zip in four steps, and stores nothing until the first three
have passed:

1. the members: a name with ``..`` or an absolute one, a link (or anything but a plain
   file or folder), a name twice, a member over ``BUYOFU_ARCHIVE_MAX_MEMBER_BYTES`` or
   members adding up to more than ``BUYOFU_ARCHIVE_MAX_TOTAL_BYTES`` uncompressed (a
   decompression bomb; sizes from the zip's directory, and counted again while
   extracting, so a directory that lies is caught too) are refused;
2. ``manifest.json``: JSON, ``format`` ``buyofu-archive``, a ``format_version`` this
   installation reads, then the JSON Schema; the members it lists are the zip's members,
   every reference points at a record of the archive;
3. every member extracted to a temporary folder, its SHA-256 compared with the
   manifest's;
4. the files of new captures stored, then every new record written in one transaction
   with its id and values; a failure removes the stored files again.

A refusal is an ``ArchiveRefused`` (400) whose message names the member and the
reason. Records already here (the same id) are left as they are and counted as
``existing``: the same archive twice adds nothing the second time, and says so.
Imported records are owned by the importing user; the user names they had are kept in
``Provenance``. No run is made that the archive does not hold (no automatic first run).
"""

from __future__ import annotations

import hashlib
import json
import re
import stat
import tempfile
import time
import uuid
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

from django.conf import settings
from django.core.files.storage import default_storage
from django.db import IntegrityError, transaction
from django.utils import timezone

from archive import jobs
from archive.errors import InvalidInput, ServiceError
from archive.listing import visible_captures
from archive.models import Capture, CaptureFile, Primitive, SegmentationRun, Tag
from archive.runs import create_manual_run
from archive.storage import delete_stored, store_file, temp_folder
from exchange import manifest as mf
from exchange.eaf import boundaries_from_eaf
from exchange.models import Import, Provenance
from notations.models import Notation, NotationItem
from symbols.models import Suggestion, Symbol, SymbolEvent, SymbolMember

MANIFEST = "manifest.json"
MAX_MANIFEST_BYTES = 512 * 1024**2
_DRIVE = re.compile(r"^[A-Za-z]:")


class ArchiveRefused(ServiceError):
    """An archive (or a member of it) that is not imported: ``<member>: <reason>``."""

    def __init__(self, member: str, reason: str) -> None:
        super().__init__(f"{member}: {reason}", status=400, field="file", member=member)
        self.member = member
        self.reason = reason


def check_members(zf: zipfile.ZipFile) -> dict[str, zipfile.ZipInfo]:
    """The zip's plain-file members by name; refuses the hostile ones (step 1)."""
    infos = zf.infolist()
    if len(infos) > settings.BUYOFU_ARCHIVE_MAX_MEMBERS:
        raise ArchiveRefused(
            "(archive)",
            f"{len(infos)} members, over the limit of {settings.BUYOFU_ARCHIVE_MAX_MEMBERS}"
            " (BUYOFU_ARCHIVE_MAX_MEMBERS)",
        )
    out: dict[str, zipfile.ZipInfo] = {}
    total = 0
    for info in infos:
        name = info.filename
        shown = name.replace("\x00", "\\0")[:300]
        if "\x00" in name:
            raise ArchiveRefused(shown, "a member name with a NUL character")
        if name.startswith(("/", "\\")) or _DRIVE.match(name):
            raise ArchiveRefused(shown, "an absolute member name; members must be relative")
        if ".." in re.split(r"[\\/]", name):
            raise ArchiveRefused(shown, "a member name with '..' (it would leave the folder)")
        mode = info.external_attr >> 16
        if stat.S_ISLNK(mode):
            raise ArchiveRefused(shown, "a symbolic link; an archive holds plain files only")
        if stat.S_IFMT(mode) not in (0, stat.S_IFREG, stat.S_IFDIR):  # 0: no type written
            raise ArchiveRefused(shown, "not a plain file (a device, pipe or socket)")
        if info.is_dir():
            continue
        if info.flag_bits & 0x1:
            raise ArchiveRefused(shown, "an encrypted member; archives are not encrypted")
        if name in out:
            raise ArchiveRefused(shown, "the same member name twice")
        if info.file_size > settings.BUYOFU_ARCHIVE_MAX_MEMBER_BYTES:
            raise ArchiveRefused(
                shown,
                f"{info.file_size} bytes uncompressed, over the limit of"
                f" {settings.BUYOFU_ARCHIVE_MAX_MEMBER_BYTES} (BUYOFU_ARCHIVE_MAX_MEMBER_BYTES)",
            )
        total += info.file_size
        if total > settings.BUYOFU_ARCHIVE_MAX_TOTAL_BYTES:
            raise ArchiveRefused(
                shown,
                f"the members up to this one add up to {total} bytes uncompressed, over the"
                f" limit of {settings.BUYOFU_ARCHIVE_MAX_TOTAL_BYTES}"
                " (BUYOFU_ARCHIVE_MAX_TOTAL_BYTES): a decompression bomb is not extracted",
            )
        out[name] = info
    return out


def _read_capped(zf: zipfile.ZipFile, info: zipfile.ZipInfo, cap: int) -> bytes:
    with zf.open(info) as f:
        data = f.read(cap + 1)
    if len(data) > cap:
        raise ArchiveRefused(info.filename, f"larger than {cap} bytes uncompressed")
    return data


def read_manifest(zf: zipfile.ZipFile, members: dict[str, zipfile.ZipInfo]) -> dict[str, Any]:
    """The manifest, checked (step 2)."""
    info = members.get(MANIFEST)
    if info is None:
        raise ArchiveRefused(MANIFEST, "missing; a Buyo-fu archive has one at its root")
    try:
        manifest = json.loads(_read_capped(zf, info, MAX_MANIFEST_BYTES).decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ArchiveRefused(MANIFEST, f"not UTF-8 JSON ({exc})") from None
    except (zipfile.BadZipFile, EOFError, OSError, NotImplementedError, RuntimeError) as exc:
        raise ArchiveRefused(MANIFEST, f"cannot be read ({exc})") from None
    if not isinstance(manifest, dict) or manifest.get("format") != mf.FORMAT:
        got = manifest.get("format") if isinstance(manifest, dict) else None
        raise ArchiveRefused(MANIFEST, f"format is {got!r}, expected {mf.FORMAT!r}")
    version = manifest.get("format_version")
    if version not in mf.SUPPORTED_VERSIONS or isinstance(version, bool):
        raise ArchiveRefused(
            MANIFEST,
            f"unknown format_version {version!r}; this installation reads"
            f" {', '.join(str(v) for v in mf.SUPPORTED_VERSIONS)}",
        )
    errors = mf.schema_errors(manifest)
    if errors:
        raise ArchiveRefused(MANIFEST, "fails the schema: " + "; ".join(errors))
    _check_consistent(manifest, members)
    return manifest


def _check_consistent(manifest: dict[str, Any], members: dict[str, zipfile.ZipInfo]) -> None:
    listed = {m["path"]: m for m in manifest["members"]}
    if len(listed) != len(manifest["members"]):
        raise ArchiveRefused(MANIFEST, "members lists a path twice")
    for name in members:
        if name != MANIFEST and name not in listed:
            raise ArchiveRefused(name, "not listed in the manifest's members")
    for path in listed:
        if path not in members:
            raise ArchiveRefused(path, "listed in the manifest but not in the archive")
    ids: dict[str, set[str]] = {}
    for kind in ("captures", "runs", "primitives", "symbols"):
        seen = [r["id"] for r in manifest[kind]]
        if len(set(seen)) != len(seen):
            raise ArchiveRefused(MANIFEST, f"{kind}: the same id twice")
        ids[kind] = set(seen)
    for i, c in enumerate(manifest["captures"]):
        for f in c["files"]:
            m = listed.get(f["path"])
            if m is None:
                raise ArchiveRefused(f["path"], f"captures[{i}].files names it; not a member")
            if m["sha256"] != f["sha256"] or m["size_bytes"] != f["size_bytes"]:
                raise ArchiveRefused(f["path"], "its file record and its member entry differ")
        if c["motion"] is not None:
            expected = c["n_frames"] * c["n_points"] * 12
            if c["motion"]["size_bytes"] != expected or c["motion"]["path"] not in listed:
                raise ArchiveRefused(
                    c["motion"]["path"],
                    f"the viewer's positions must be {expected} bytes (frames x points x 3"
                    " float32) and a member",
                )
    for i, r in enumerate(manifest["runs"]):
        if r["capture"] not in ids["captures"]:
            raise ArchiveRefused(MANIFEST, f"runs[{i}].capture: no capture {r['capture']}")
    run_capture = {r["id"]: r["capture"] for r in manifest["runs"]}
    for i, p in enumerate(manifest["primitives"]):
        if run_capture.get(p["run"]) != p["capture"]:
            raise ArchiveRefused(
                MANIFEST, f"primitives[{i}]: run {p['run']} is not a run of capture {p['capture']}"
            )
    seen_notes = [n["id"] for n in manifest["notations"]]
    if len(set(seen_notes)) != len(seen_notes):
        raise ArchiveRefused(MANIFEST, "notations: the same id twice")
    for i, n in enumerate(manifest["notations"]):
        for j, item in enumerate(n["items"]):
            if item["notation"] != n["id"]:
                raise ArchiveRefused(
                    MANIFEST, f"notations[{i}].items[{j}].notation: not its notation {n['id']}"
                )
    for i, s in enumerate(manifest["symbols"]):
        for j, m in enumerate(s["members"]):
            if m["primitive"] not in ids["primitives"]:
                raise ArchiveRefused(
                    MANIFEST, f"symbols[{i}].members[{j}]: no primitive {m['primitive']}"
                )


def extract(
    zf: zipfile.ZipFile, manifest: dict[str, Any], members: dict[str, zipfile.ZipInfo], into: Path
) -> dict[str, Path]:
    """Every listed member into ``into`` under a name of ours, its SHA-256 and size
    checked against the manifest (step 3)."""
    out: dict[str, Path] = {}
    for k, entry in enumerate(manifest["members"]):
        info = members[entry["path"]]
        target = into / f"m{k}"
        h, size = hashlib.sha256(), 0
        try:
            with zf.open(info) as src, target.open("wb") as dst:
                for chunk in iter(lambda: src.read(1 << 20), b""):
                    size += len(chunk)
                    if size > entry["size_bytes"] or size > info.file_size:
                        raise ArchiveRefused(
                            entry["path"], "larger than the manifest or the zip's directory says"
                        )
                    h.update(chunk)
                    dst.write(chunk)
        except (zipfile.BadZipFile, EOFError, OSError, NotImplementedError, RuntimeError) as exc:
            raise ArchiveRefused(entry["path"], f"cannot be extracted ({exc})") from None
        if h.hexdigest() != entry["sha256"] or size != entry["size_bytes"]:
            raise ArchiveRefused(
                entry["path"],
                f"SHA-256 {h.hexdigest()} ({size} bytes) differs from the manifest's"
                f" {entry['sha256']} ({entry['size_bytes']} bytes)",
            )
        out[entry["path"]] = target
    return out


def _stored_name(prefix: str, capture_id: str, role: str, name: str) -> str:
    now = timezone.now()
    suffix = Path(name).suffix.lower()[:16]
    return f"{prefix}/{now:%Y}/{now:%m}/{capture_id}.{role}{suffix}"


def _store_fresh(name: str, fobj: Any) -> str:
    """Store under ``name``; a file already there that no record points at is the
    leftover of an attempt whose worker was killed, and is replaced, not kept beside."""
    if (
        default_storage.exists(name)
        and not CaptureFile.objects.filter(file=name).exists()
        and not Capture.objects.filter(motion_file=name).exists()
    ):
        default_storage.delete(name)
    return store_file(name, fobj)


def _counts() -> dict[str, int]:
    return {"captures": 0, "runs": 0, "primitives": 0, "symbols": 0, "symbol_members": 0,
            "symbol_events": 0, "notations": 0}  # fmt: skip


def _message(added: dict[str, int], existing: dict[str, int]) -> str:
    if not any(added.values()):
        return "nothing added: every record of this archive is on this installation already"
    parts = [f"{n} {kind.replace('_', ' ')}" for kind, n in added.items() if n]
    same = sum(existing.values())
    return "added " + ", ".join(parts) + (f"; {same} records were here already" if same else "")


def import_archive(
    path: Path,
    user: Any,
    *,
    name: str = "archive.zip",
    job: Import | None = None,
    step: Callable[[float], None] | None = None,
    commit: Callable[[dict[str, Any]], bool] | None = None,
) -> dict[str, Any]:
    """Import the archive at ``path`` for ``user``; returns ``{"captures": [ids],
    "added": {...}, "existing": {...}, "message"}``. Refuses with ``ArchiveRefused``.
    ``commit`` (the job's finish) is called with the result inside the transaction; if it
    answers False nothing is kept."""
    step = step or (lambda share: None)
    try:
        zf = zipfile.ZipFile(path)
    except (zipfile.BadZipFile, OSError) as exc:
        raise ArchiveRefused(name, f"not a zip archive ({exc})") from None
    saved: list[str] = []
    with zf, tempfile.TemporaryDirectory(prefix="buyofu-import-", dir=temp_folder()) as tmp:
        members = check_members(zf)
        manifest = read_manifest(zf, members)
        step(0.1)
        files = extract(zf, manifest, members, Path(tmp))
        step(0.5)
        plan = _plan(manifest, user)
        try:
            for c in plan["new_captures"]:
                for f in c["files"]:
                    with files[f["path"]].open("rb") as fobj:
                        stored = _store_fresh(
                            _stored_name("captures", c["id"], f["role"], f["original_name"]), fobj
                        )
                    saved.append(stored)
                    f["_stored"] = stored
                if c["motion"] is not None:
                    with files[c["motion"]["path"]].open("rb") as fobj:
                        stored = _store_fresh(
                            _stored_name("motion", c["id"], "motion", "x.f32"), fobj
                        )
                    saved.append(stored)
                    c["_motion_stored"] = stored
            step(0.7)
            with transaction.atomic():
                added = _write(manifest, plan, user, job)
                result = {
                    "captures": [c["id"] for c in manifest["captures"]],
                    "added": added,
                    "existing": plan["existing"],
                    "message": _message(added, plan["existing"]),
                }
                if commit is not None and not commit(result):
                    raise ServiceError("the import was taken over or canceled while it ran")
        except IntegrityError as exc:
            delete_stored(saved)
            raise ArchiveRefused(MANIFEST, f"a record conflicts with one here ({exc})") from None
        except BaseException:
            delete_stored(saved)
            raise
    return result


def _plan(manifest: dict[str, Any], user: Any) -> dict[str, Any]:
    """Which records are new and which are here already; refuses what cannot be
    imported for ``user`` (an id taken by a record they cannot read, the same bytes
    as another of their captures)."""
    existing = _counts()
    ids = [uuid.UUID(c["id"]) for c in manifest["captures"]]
    here = set(Capture.objects.filter(pk__in=ids).values_list("pk", flat=True))
    readable = set(visible_captures(user).filter(pk__in=ids).values_list("pk", flat=True))
    mine = set(Capture.objects.filter(pk__in=ids, owner=user).values_list("pk", flat=True))
    new_captures = []
    for i, c in enumerate(manifest["captures"]):
        cid = uuid.UUID(c["id"])
        if cid in here:
            if cid not in readable:
                raise ArchiveRefused(
                    MANIFEST, f"captures[{i}]: capture {cid} is on this installation, not yours"
                )
            existing["captures"] += 1
            continue
        twin = Capture.objects.filter(owner=user, sha256=c["sha256"]).first()
        if twin is not None:
            raise ArchiveRefused(
                c["files"][0]["path"],
                f"the same bytes are your capture {twin.id} already (captures[{i}] is {cid});"
                " delete one of them or import as another user",
            )
        new_captures.append(c)
    # runs and primitives go with a capture that is new or the importing user's own
    writable = {c["id"] for c in new_captures} | {str(c) for c in mine}
    run_ids = [uuid.UUID(r["id"]) for r in manifest["runs"]]
    runs_here = set(
        str(r) for r in SegmentationRun.objects.filter(pk__in=run_ids).values_list("pk", flat=True)
    )
    new_runs = []
    for r in manifest["runs"]:
        if r["id"] in runs_here:
            existing["runs"] += 1
        elif r["capture"] in writable:
            new_runs.append(r)
    new_run_ids = {r["id"] for r in new_runs}
    prim_ids = [uuid.UUID(p["id"]) for p in manifest["primitives"]]
    prims_here = set(
        str(p) for p in Primitive.objects.filter(pk__in=prim_ids).values_list("pk", flat=True)
    )
    existing["primitives"] = len(prims_here)
    new_prims = [
        p for p in manifest["primitives"] if p["id"] not in prims_here and p["run"] in new_run_ids
    ]
    sym_ids = [uuid.UUID(s["id"]) for s in manifest["symbols"]]
    syms_here = set(
        str(s) for s in Symbol.objects.filter(pk__in=sym_ids).values_list("pk", flat=True)
    )
    existing["symbols"] = len(syms_here)
    member_prims = [uuid.UUID(m["primitive"]) for s in manifest["symbols"] for m in s["members"]]
    members_here = set(
        str(p)
        for p in SymbolMember.objects.filter(primitive_id__in=member_prims).values_list(
            "primitive_id", flat=True
        )
    )
    existing["symbol_members"] = len(members_here)
    event_ids = [uuid.UUID(e["id"]) for s in manifest["symbols"] for e in s["events"]]
    events_here = set(
        str(e) for e in SymbolEvent.objects.filter(pk__in=event_ids).values_list("pk", flat=True)
    )
    existing["symbol_events"] = len(events_here)
    note_ids = [uuid.UUID(n["id"]) for n in manifest["notations"]]
    notes_here = set(
        str(n) for n in Notation.objects.filter(pk__in=note_ids).values_list("pk", flat=True)
    )
    existing["notations"] = len(notes_here)
    return {
        "existing": existing,
        "notes_here": notes_here,
        "new_captures": new_captures,
        "new_runs": new_runs,
        "new_primitives": new_prims,
        "symbols_here": syms_here,
        "members_here": members_here,
        "events_here": events_here,
    }


def _provenance(
    rows: list[Provenance],
    job: Import | None,
    manifest: dict[str, Any],
    kind: str,
    rec: dict[str, Any],
    model: Any,
) -> None:
    rows.append(
        Provenance(
            import_job=job,
            kind=kind,
            record_id=uuid.UUID(rec["id"]),
            users=mf.user_names(rec, model),
            exported_by=manifest["exported_by"][:150],
            exported_at=manifest["exported_at"][:40],
            exporter=f"{manifest['exporter']['name']} {manifest['exporter']['version']}"[:64],
        )
    )


def _write(
    manifest: dict[str, Any], plan: dict[str, Any], user: Any, job: Import | None
) -> dict[str, int]:
    """Every new record, with its id and values (step 4; inside one transaction)."""
    added = _counts()
    prov: list[Provenance] = []
    for c in plan["new_captures"]:
        capture = Capture(**mf.fields_of(Capture, c, user), owner=user)
        capture.motion_file.name = c.get("_motion_stored", "")
        capture.save(force_insert=True)
        # created_at/updated_at are set on insert (auto_now); put the archive's back
        Capture.objects.filter(pk=capture.pk).update(
            created_at=mf._in(Capture._meta.get_field("created_at"), c["created_at"]),
            updated_at=mf._in(Capture._meta.get_field("updated_at"), c["updated_at"]),
        )
        if c["tags"]:
            capture.tags.set([Tag.objects.get_or_create(name=t[:64])[0] for t in c["tags"]])
        for f in c["files"]:
            CaptureFile.objects.create(
                id=uuid.UUID(f["id"]),
                capture=capture,
                role=f["role"],
                file=f["_stored"],
                original_name=f["original_name"],
                sha256=f["sha256"],
                size_bytes=f["size_bytes"],
            )
        _provenance(prov, job, manifest, "capture", c, Capture)
        added["captures"] += 1
    for r in plan["new_runs"]:
        run = SegmentationRun(**mf.fields_of(SegmentationRun, r, user))
        run.save(force_insert=True)
        SegmentationRun.objects.filter(pk=run.pk).update(
            created_at=mf._in(SegmentationRun._meta.get_field("created_at"), r["created_at"])
        )
        _provenance(prov, job, manifest, "run", r, SegmentationRun)
        added["runs"] += 1
    Primitive.objects.bulk_create(
        [Primitive(**mf.fields_of(Primitive, p, user)) for p in plan["new_primitives"]],
        batch_size=2000,
    )
    added["primitives"] = len(plan["new_primitives"])
    local_prims = {
        str(p)
        for p in Primitive.objects.filter(
            pk__in=[uuid.UUID(m["primitive"]) for s in manifest["symbols"] for m in s["members"]]
            + [uuid.UUID(s["exemplar"]) for s in manifest["symbols"] if s["exemplar"]]
        ).values_list("pk", flat=True)
    }
    for s in manifest["symbols"]:
        if s["id"] not in plan["symbols_here"]:
            fields = mf.fields_of(Symbol, s, user)
            if s["exemplar"] and s["exemplar"] not in local_prims:
                fields["exemplar_id"] = None  # not in the archive, not here
            if s["suggestion"] and not Suggestion.objects.filter(pk=s["suggestion"]).exists():
                fields["suggestion_id"] = None  # suggestions are not exported
            sym = Symbol(**fields)
            sym.save(force_insert=True)
            Symbol.objects.filter(pk=sym.pk).update(
                created_at=mf._in(Symbol._meta.get_field("created_at"), s["created_at"]),
                updated_at=mf._in(Symbol._meta.get_field("updated_at"), s["updated_at"]),
            )
            _provenance(prov, job, manifest, "symbol", s, Symbol)
            added["symbols"] += 1
        for m in s["members"]:
            if m["primitive"] in plan["members_here"] or m["primitive"] not in local_prims:
                continue
            member = SymbolMember.objects.create(
                symbol_id=uuid.UUID(s["id"]),
                primitive_id=uuid.UUID(m["primitive"]),
                added_by=user if m["added_by"] else None,
            )
            SymbolMember.objects.filter(pk=member.pk).update(
                added_at=mf._in(SymbolMember._meta.get_field("added_at"), m["added_at"])
            )
            added["symbol_members"] += 1
        for e in s["events"]:
            if e["id"] in plan["events_here"]:
                continue
            event = SymbolEvent(**mf.fields_of(SymbolEvent, e, user))
            event.save(force_insert=True)
            SymbolEvent.objects.filter(pk=event.pk).update(
                at=mf._in(SymbolEvent._meta.get_field("at"), e["at"])
            )
            _provenance(prov, job, manifest, "symbol_event", e, SymbolEvent)
            added["symbol_events"] += 1
    _write_notations(manifest, plan, user, job, prov, added)
    Provenance.objects.bulk_create(prov, ignore_conflicts=True)
    return added


def _here(model: Any, ids: set[str]) -> set[str]:
    wanted = [uuid.UUID(i) for i in ids if i]
    return {str(pk) for pk in model.objects.filter(pk__in=wanted).values_list("pk", flat=True)}


def _write_notations(
    manifest: dict[str, Any],
    plan: dict[str, Any],
    user: Any,
    job: Import | None,
    prov: list[Provenance],
    added: dict[str, int],
) -> None:
    """New scores with their items; a reference to a record that is neither in the
    archive nor here (a symbol not exported, say) becomes null, as for an exemplar."""
    new = [n for n in manifest["notations"] if n["id"] not in plan["notes_here"]]
    if not new:
        return
    items = [i for n in new for i in n["items"]]
    symbols = _here(Symbol, {i["symbol"] for i in items})
    prims = _here(Primitive, {i["primitive"] for i in items})
    captures = _here(Capture, {n["source_capture"] for n in new})
    runs = _here(SegmentationRun, {n["transcribed_from"] for n in new})
    rows = []
    for n in new:
        fields = mf.fields_of(Notation, n, user)
        if n["source_capture"] not in captures:
            fields["source_capture_id"] = None
        if n["transcribed_from"] not in runs:
            fields["transcribed_from_id"] = None
        notation = Notation(**fields)
        notation.save(force_insert=True)
        Notation.objects.filter(pk=notation.pk).update(
            created_at=mf._in(Notation._meta.get_field("created_at"), n["created_at"]),
            updated_at=mf._in(Notation._meta.get_field("updated_at"), n["updated_at"]),
        )
        for i in n["items"]:
            f = mf.fields_of(NotationItem, i, user)
            if i["symbol"] not in symbols:
                f["symbol_id"] = None
            if i["primitive"] not in prims:
                f["primitive_id"] = None
            rows.append(NotationItem(**f))
        _provenance(prov, job, manifest, "notation", n, Notation)
        added["notations"] += 1
    NotationItem.objects.bulk_create(rows, batch_size=2000)


def import_eaf(
    user: Any, capture: Capture, data: bytes, name: str, warnings: list[str] | None = None
) -> SegmentationRun:
    """An ELAN file (as exported, then corrected in ELAN) as a manual run of ``capture``;
    what suggests it is of another take (the media it links) goes into ``warnings``."""
    parts, said = boundaries_from_eaf(
        data, name, capture.fps, capture.n_frames, take_name=capture.original_name
    )
    if warnings is not None:
        warnings.extend(said)
    return create_manual_run(capture, user, parts, source=f"ELAN {Path(name).name}"[:255])


# --- the job ---------------------------------------------------------------------------


def _writable_capture(user: Any, value: Any) -> Capture:
    try:
        cid = uuid.UUID(str(value))
    except ValueError:
        raise InvalidInput("capture", f"{str(value)[:60]!r} is not a capture id") from None
    capture = visible_captures(user).filter(pk=cid).first()
    if capture is None:
        raise InvalidInput("capture", f"no capture with id {cid}")
    if not (user.is_staff or capture.owner_id == user.id):
        raise ServiceError(f"capture {cid}: only its owner can add a run to it", status=403)
    return capture


def start_import(user: Any, upload: Any, capture_value: Any = None) -> Import:
    """A queued import of an uploaded zip (or ``.eaf`` with ``capture``); what can be
    refused without reading the file is refused here (400)."""
    if upload is None:
        raise InvalidInput("file", "the archive (.zip) or an ELAN file (.eaf) is required")
    name = Path(getattr(upload, "name", "") or "upload").name[:255]
    upload.seek(0)
    head = upload.read(4)
    upload.seek(0)
    if name.lower().endswith(".eaf"):
        kind = Import.Kind.EAF
        if capture_value in (None, ""):
            raise InvalidInput(
                "capture",
                f"{name}: an ELAN file imports as a manual run of a capture; give capture=",
            )
        capture: Capture | None = _writable_capture(user, capture_value)
    else:
        kind = Import.Kind.ARCHIVE
        if capture_value not in (None, ""):
            raise InvalidInput("capture", "only an ELAN file (.eaf) is imported for a capture")
        if head != b"PK\x03\x04":
            raise InvalidInput("file", f"{name}: not a zip archive (nor an .eaf file)")
        capture = None
    job = Import(owner=user, kind=kind, original_name=name, capture=capture, size_bytes=upload.size)
    stored = store_file(f"imports/{job.id}{'.eaf' if kind == Import.Kind.EAF else '.zip'}", upload)
    try:
        job.upload.name = stored
        with transaction.atomic():
            job.save(force_insert=True)
            jobs.enqueue(job)
    except BaseException:
        delete_stored([stored])
        raise
    return job


def run_import(import_id: str, worker: str) -> None:
    """The worker's side of a claimed import. A refusal fails the job with its message."""
    job = Import.objects.select_related("owner", "capture").get(pk=import_id)
    t0 = time.perf_counter()

    def step(share: float) -> None:
        jobs.step(Import, import_id, worker, share)

    with tempfile.TemporaryDirectory(prefix="buyofu-import-", dir=temp_folder()) as tmp:
        local = Path(tmp) / "upload"
        with job.upload.open("rb") as src, local.open("wb") as dst:
            for chunk in iter(lambda: src.read(1 << 20), b""):
                dst.write(chunk)
        if job.kind == Import.Kind.EAF:
            if job.capture is None:
                raise ServiceError("the capture of this ELAN file was deleted")
            step(0.3)
            with transaction.atomic():
                warned: list[str] = []
                run = import_eaf(
                    job.owner, job.capture, local.read_bytes(), job.original_name, warned
                )
                done = jobs.finish(
                    Import,
                    import_id,
                    worker,
                    captures=[str(job.capture_id)],
                    summary={"added": {"runs": 1}, "run": str(run.id),
                             "message": f"added manual run {run.id} of capture {job.capture_id}",
                             "warnings": warned},
                    timings={"total_s": time.perf_counter() - t0},
                )  # fmt: skip
                if not done:
                    raise ServiceError("the import was taken over or canceled while it ran")
        else:

            def commit(out: dict[str, Any]) -> bool:
                return jobs.finish(
                    Import,
                    import_id,
                    worker,
                    captures=out["captures"],
                    summary={k: out[k] for k in ("added", "existing", "message")},
                    timings={"total_s": time.perf_counter() - t0},
                )

            import_archive(
                local, job.owner, name=job.original_name, job=job, step=step, commit=commit
            )


def discard_upload(import_id: str) -> None:
    """Remove an import's uploaded file once the job is finished (either way)."""
    job = Import.objects.filter(pk=import_id).first()
    if job is not None and job.upload:
        name = job.upload.name
        Import.objects.filter(pk=import_id).update(upload="")
        delete_stored([name])

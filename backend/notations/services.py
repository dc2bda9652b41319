"""Notations (舞踊譜): who sees which, saving lanes, generating the motion, BVH, drafts.

The one place that maps notation rows to core calls (``buyofu.notation``); the views and
tests call these functions. Rules (docs/scores.md):

- A notation is seen as a capture is: its owner, staff, any signed-in user when it is
  ``internal``, everyone when ``public``; others get the same 404 as for a missing one.
- An item names a symbol the editor may see, or a single primitive of a capture the
  editor may see; its part is the symbol's (primitive's) part.
- Generating motion needs joint rotations: a symbol whose example comes from a capture
  without them (a marker-only C3D, a sensor CSV) is refused in a notation, with a message
  saying so. Nothing is retargeted.
- The generated motion is served to whoever may read the notation: publishing a notation
  publishes the motion made from its examples (the owner chose them).
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from typing import Any

import numpy as np
from django.db import transaction
from django.db.models import Count, Q

from archive.errors import InvalidInput
from archive.listing import visible, visible_captures
from archive.models import Capture, Primitive
from archive.storage import motion_of
from buyofu.body import PARTS, PartMap
from buyofu.motion import Motion
from buyofu.notation.generate import Clip, Generated, NotationError, Placement, generate
from notations.models import Notation, NotationItem
from symbols.models import Symbol
from symbols.services import visible_symbols

# Capture formats whose motion carries joint rotations (a kinematic tree)
ROTATION_FORMATS = {"bvh", "asf_amc"}
MAX_ITEMS = 2000
MAX_FRAMES = 30 * 60 * 30  # 30 minutes at 30 fps: the longest notation generated


def visible_notations(user: Any) -> Any:
    """The notations ``user`` may read, as for captures (``archive.listing.visible``)."""
    return visible(Notation.objects.all(), user)


def example_of(symbol: Symbol) -> Primitive | None:
    """A symbol's example: its exemplar, else its earliest member."""
    if symbol.exemplar_id is not None:
        return symbol.exemplar
    m = symbol.members.select_related("primitive").order_by("added_at", "id").first()
    return m.primitive if m else None


def refuse_without_rotations(capture: Capture, what: str, field: str) -> None:
    if capture.format not in ROTATION_FORMATS:
        kind = "a marker-only capture (C3D)" if capture.format == "c3d" else "a sensor capture"
        raise InvalidInput(
            field,
            f"{what} comes from {kind}, which has no joint rotations: a notation needs them to"
            " generate motion (use a symbol whose example is a BVH or ASF/AMC capture)",
        )


def _clean_items(user: Any, items: Any, fps: float) -> list[dict[str, Any]]:
    """Check the items a client sent; the rows to store (nothing is stored yet)."""
    if not isinstance(items, list):
        raise InvalidInput("items", "a list of {part, start, length, symbol | primitive}")
    if len(items) > MAX_ITEMS:
        raise InvalidInput("items", f"at most {MAX_ITEMS} items")
    symbols = visible_symbols(user)
    captures = visible_captures(user)
    rows: list[dict[str, Any]] = []
    for i, item in enumerate(items):
        f = f"items[{i}]"
        if not isinstance(item, dict):
            raise InvalidInput(f, "an object {part, start, length, symbol | primitive}")
        part = item.get("part")
        if part not in PARTS:
            raise InvalidInput(f"{f}.part", f"one of {', '.join(PARTS)}")
        start, length = item.get("start"), item.get("length")
        for name, value, low in (("start", start, 0), ("length", length, 1)):
            if not isinstance(value, int) or isinstance(value, bool) or value < low:
                raise InvalidInput(f"{f}.{name}", f"a whole number of frames >= {low}")
        assert isinstance(start, int) and isinstance(length, int)
        if start + length > MAX_FRAMES:
            raise InvalidInput(f"{f}.length", f"a notation ends by frame {MAX_FRAMES}")
        unknown = bool(item.get("unknown", False))
        sym_id, prim_id = item.get("symbol"), item.get("primitive")
        if sym_id is None and prim_id is None:
            raise InvalidInput(f, "a symbol or a primitive (an unknown item: its primitive)")
        row: dict[str, Any] = {"part": part, "start": start, "length": length}
        row["unknown"] = unknown and sym_id is None
        dist = item.get("distance")
        ok = isinstance(dist, int | float) and not isinstance(dist, bool) and dist >= 0
        row["distance"] = float(dist) if ok else None  # a draft's, kept as provenance
        if sym_id is not None:
            sym = _by_id(symbols, sym_id, f"{f}.symbol", "no such symbol")
            if sym.part != part:
                raise InvalidInput(
                    f"{f}.symbol", f"symbol {sym.code} is a {sym.part} symbol, not {part}"
                )
            ex = example_of(sym)
            if ex is None:
                raise InvalidInput(f"{f}.symbol", f"symbol {sym.code} has no example primitive")
            refuse_without_rotations(ex.capture, f"symbol {sym.code}'s example", f"{f}.symbol")
            row["symbol"] = sym
        if prim_id is not None:
            prim = _by_id(
                Primitive.objects.filter(capture__in=captures).select_related("capture"),
                prim_id,
                f"{f}.primitive",
                "no such primitive",
            )
            if prim.part != part:
                raise InvalidInput(
                    f"{f}.primitive", f"the primitive is a {prim.part} primitive, not {part}"
                )
            if not row["unknown"] and sym_id is None:  # with a symbol: provenance only
                refuse_without_rotations(prim.capture, "the primitive", f"{f}.primitive")
            row["primitive"] = prim
        rows.append(row)
    lanes: dict[str, list[dict[str, Any]]] = {}
    for r in rows:
        lanes.setdefault(r["part"], []).append(r)
    for part, lane in lanes.items():
        lane.sort(key=lambda r: r["start"])
        for a, b in zip(lane, lane[1:], strict=False):
            if b["start"] < a["start"] + a["length"]:
                raise InvalidInput(
                    "items",
                    f"{part}: an item starts at frame {b['start']}, before the previous one ends"
                    f" (frame {a['start'] + a['length']}); items on a lane may not overlap",
                )
    return rows


def _by_id(qs: Any, value: Any, field: str, missing: str) -> Any:
    import uuid

    try:
        key = uuid.UUID(str(value))
    except ValueError:
        raise InvalidInput(field, "a record id (UUID)") from None
    obj = qs.filter(pk=key).first()
    if obj is None:
        raise InvalidInput(field, missing)
    return obj


def _check_fields(data: dict[str, Any], creating: bool) -> dict[str, Any]:
    out: dict[str, Any] = {}
    if "title" in data or creating:
        title = data.get("title")
        if not isinstance(title, str) or not title.strip():
            raise InvalidInput("title", "a title (text)")
        if len(title) > 255:
            raise InvalidInput("title", "at most 255 characters")
        out["title"] = title.strip()
    if "description" in data:
        if not isinstance(data["description"], str):
            raise InvalidInput("description", "text")
        out["description"] = data["description"][:20000]
    if "visibility" in data:
        if data["visibility"] not in ("private", "internal", "public"):
            raise InvalidInput("visibility", "one of private, internal, public")
        out["visibility"] = data["visibility"]
    if "fps" in data:
        fps = data["fps"]
        if not isinstance(fps, int | float) or isinstance(fps, bool) or not (1 <= fps <= 240):
            raise InvalidInput("fps", "frames per second, 1 to 240")
        out["fps"] = float(fps)
    return out


@transaction.atomic
def create_notation(user: Any, data: dict[str, Any]) -> Notation:
    fields = _check_fields(data, creating=True)
    rows = _clean_items(user, data.get("items", []), fields.get("fps", 30.0))
    n = Notation.objects.create(owner=user, **fields)
    _store_items(n, rows)
    return n


@transaction.atomic
def update_notation(notation: Notation, user: Any, data: dict[str, Any]) -> Notation:
    fields = _check_fields(data, creating=False)
    rows = _clean_items(user, data["items"], notation.fps) if "items" in data else None
    for k, v in fields.items():
        setattr(notation, k, v)
    notation.save()
    if rows is not None:
        notation.items.all().delete()
        _store_items(notation, rows)
    return notation


def _store_items(n: Notation, rows: list[dict[str, Any]]) -> None:
    NotationItem.objects.bulk_create(NotationItem(notation=n, **r) for r in rows)


# --- generating ---------------------------------------------------------------------

_CACHE_LOCK = threading.Lock()
_MOTIONS: OrderedDict[Any, Motion] = OrderedDict()  # capture id → its motion (a few)
_GENERATED: OrderedDict[Any, Generated] = OrderedDict()  # (notation id, updated_at)


def _remember(cache: OrderedDict[Any, Any], key: Any, value: Any, size: int) -> None:
    with _CACHE_LOCK:
        cache[key] = value
        cache.move_to_end(key)
        while len(cache) > size:
            cache.popitem(last=False)


def _capture_motion(capture: Capture) -> Motion:
    with _CACHE_LOCK:
        m = _MOTIONS.get(capture.id)
    if m is None:
        m = motion_of(capture)
        _remember(_MOTIONS, capture.id, m, 4)
    return m


def item_example(item: NotationItem) -> Primitive | None:
    if item.symbol_id is not None:
        assert item.symbol is not None
        return example_of(item.symbol)
    return item.primitive


def placements(notation: Notation) -> list[Placement]:
    """The notation's items as the core's placements (unknown items are left out)."""
    out: list[Placement] = []
    items = notation.items.select_related("symbol__exemplar__capture", "primitive__capture")
    for i, item in enumerate(items):
        if item.unknown:
            continue
        prim = item_example(item)
        field = f"items[{i}]"
        if prim is None:
            raise InvalidInput(field, "its symbol has no example primitive any more")
        label = item.symbol.code if item.symbol is not None else f"primitive {prim.id}"
        refuse_without_rotations(prim.capture, label, field)
        m = _capture_motion(prim.capture)
        pm = PartMap.from_dict(prim.capture.part_map) if prim.capture.part_map else None
        clip = Clip(m, prim.start_frame, min(prim.end_frame, m.n_frames), label, pm)
        out.append(Placement(item.part, item.start, item.length, clip))
    return out


def generated(notation: Notation) -> Generated:
    """The notation's motion (cached per notation and last change)."""
    key = (notation.id, notation.updated_at)
    with _CACHE_LOCK:
        g = _GENERATED.get(key)
    if g is not None:
        return g
    pl = placements(notation)
    if not pl:
        raise InvalidInput("items", "the notation has no placed symbol to generate motion from")
    try:
        g = generate(pl, notation.fps)
    except NotationError as exc:
        raise InvalidInput("items", str(exc)) from None
    _remember(_GENERATED, key, g, 8)
    return g


def motion_bytes(motion: Motion) -> bytes:
    """The capture motion endpoint's format: little-endian float32 frames × points × 3."""
    return np.ascontiguousarray(motion.positions, dtype="<f4").tobytes()


def skeleton_of(motion: Motion) -> dict[str, Any]:
    """As ``Capture.skeleton``: names, parents, End Sites."""
    ends = motion.is_end_site if motion.is_end_site is not None else np.zeros(motion.n_points)
    return {
        "names": list(motion.names),
        "parents": list(motion.parents),
        "end_sites": [bool(e) for e in ends],
    }


def base_capture(notation: Notation) -> Capture | None:
    """The capture whose skeleton the generated motion has (the first legs item's
    example, else the earliest item's): its ``skeleton`` is the motion's."""
    items = [i for i in notation.items.all() if not i.unknown]
    items.sort(key=lambda i: (i.part != "LG", i.start))
    for item in items:
        prim = item_example(item)
        if prim is not None:
            return prim.capture
    return None


# --- transcribing -------------------------------------------------------------------


def _shapes(capture: Capture, part: str, prims: list[Primitive]) -> list[Any]:
    from buyofu.symbols import describe

    m = _capture_motion(capture)
    pm = PartMap.from_dict(capture.part_map) if capture.part_map else None
    spans = [(p.start_frame, min(p.end_frame, m.n_frames)) for p in prims]
    return describe(m, part, spans, pm)


@transaction.atomic
def transcribe_capture(user: Any, data: dict[str, Any]) -> Notation:
    """A draft notation of a capture: each primitive of its run placed as the nearest
    confirmed symbol the user may see (buyofu.notation.transcribe), unknown beyond the
    threshold. Symbols from marker-only captures take part (transcribing needs no joint
    rotations); the draft's unknown items keep their primitive."""
    from archive.current import current_run
    from buyofu.features import PartUnavailable
    from buyofu.notation.transcribe import (
        DEFAULT_THRESHOLD,
        SymbolShapes,
        to_notation_frames,
        transcribe,
    )

    capture = _by_id(visible_captures(user), data.get("capture"), "capture", "no such capture")
    if data.get("run") is not None:
        run = _by_id(capture.runs.all(), data["run"], "run", "no such run of this capture")
    else:
        run = current_run(capture)
        if run is None:
            raise InvalidInput("run", "the capture has no succeeded automatic run yet; give one")
    if run.status != "succeeded":
        raise InvalidInput("run", f"run {run.id} is {run.status}; transcribe a succeeded run")
    threshold = data.get("threshold", DEFAULT_THRESHOLD)
    if not isinstance(threshold, int | float) or isinstance(threshold, bool) or threshold < 0:
        raise InvalidInput("threshold", "a distance >= 0")
    title = data.get("title") or f"{capture.title or capture.original_name} (draft)"
    fields = _check_fields({"title": str(title)[:255]}, creating=True)
    prims = list(run.primitives.order_by("part", "index"))
    symbols = list(
        visible_symbols(user)
        .prefetch_related("members__primitive__capture")
        .order_by("part", "code")
    )
    rows: list[dict[str, Any]] = []
    counts = {"placed": 0, "unknown": 0, "parts_unavailable": []}
    notation_fps = 30.0
    skipped: set[str] = set()
    for part in PARTS:
        mine = [p for p in prims if p.part == part]
        if not mine:
            continue
        try:
            shapes = _shapes(capture, part, mine)
        except PartUnavailable:
            counts["parts_unavailable"].append(part)  # type: ignore[union-attr]
            continue
        cands: list[SymbolShapes] = []
        for sym in symbols:
            if sym.part != part:
                continue
            ex_prim = example_of(sym)
            if ex_prim is None or ex_prim.capture.format not in ROTATION_FORMATS:
                # it could not be generated from: a notation refuses it (docs/scores.md)
                skipped.add(str(sym.id))
                continue
            members = [m.primitive for m in sym.members.all()]
            by_capture: dict[Any, list[Primitive]] = {}
            for p in members:
                by_capture.setdefault(p.capture_id, []).append(p)
            sh: list[Any] = []
            ex = 0
            for prs in by_capture.values():
                try:
                    got = _shapes(prs[0].capture, part, prs)
                except PartUnavailable:
                    continue
                for p, s in zip(prs, got, strict=True):
                    if p.id == sym.exemplar_id:
                        ex = len(sh)
                    sh.append(s)
            if sh:
                cands.append(SymbolShapes(sym.id, part, sh, ex))
        by_id = {s.id: s for s in symbols}
        for p, t in zip(mine, transcribe(shapes, cands, threshold=float(threshold)), strict=True):
            start, length = to_notation_frames(
                p.start_frame, p.end_frame, capture.fps, notation_fps
            )
            sym = by_id.get(t.symbol) if t.symbol is not None else None
            dist = None if not np.isfinite(t.distance) else float(t.distance)
            rows.append(
                {
                    "part": part,
                    "start": start,
                    "length": length,
                    "symbol": sym,
                    "primitive": p,
                    "unknown": sym is None,
                    "distance": dist,
                }
            )
            counts["placed" if sym else "unknown"] += 1  # type: ignore[operator]
    n = Notation.objects.create(
        owner=user,
        fps=notation_fps,
        transcribed_from=run,
        source_capture=capture,
        transcription={
            "run": str(run.id),
            "threshold": float(threshold),
            "rule": "member",
            **counts,
            "symbols_without_rotations": len(skipped),
        },
        **fields,
    )
    # a placed item keeps its primitive for provenance; the symbol drives generation
    _store_items(n, rows)
    return n


def bvh_document(notation: Notation) -> str:
    """The generated motion as BVH text (``buyofu.writers.bvh``, centimetres, ZXY)."""
    from buyofu.writers.bvh import bvh_text

    g = generated(notation)
    try:
        return bvh_text(g.motion, units="cm", order="ZXY")
    except ValueError as exc:
        raise InvalidInput("items", str(exc)) from None


def bvh_filename(notation: Notation) -> str:
    import re

    stem = re.sub(r"[^\w.-]+", "_", notation.title, flags=re.UNICODE).strip("._") or "notation"
    return f"{stem[:80]}.bvh"


def palette(user: Any, part: str | None = None, q: str | None = None) -> list[dict[str, Any]]:
    """The symbols an editor may place: every symbol ``user`` sees, with its example and,
    for one whose example has no joint rotations, why it cannot be placed."""
    qs = visible_symbols(user).select_related("exemplar__capture").order_by("part", "code")
    if part:
        qs = qs.filter(part=part)
    if q:
        qs = qs.filter(Q(code__icontains=q) | Q(title_en__icontains=q) | Q(title_ja__icontains=q))
    out: list[dict[str, Any]] = []
    for sym in qs.annotate(n_members=Count("members"))[:500]:
        ex = example_of(sym)
        refusal = None
        if ex is None:
            refusal = "it has no example primitive"
        elif ex.capture.format not in ROTATION_FORMATS:
            kind = (
                "a marker-only capture (C3D)" if ex.capture.format == "c3d" else "a sensor capture"
            )
            refusal = f"its example comes from {kind}, which has no joint rotations"
        out.append(
            {
                "id": sym.id,
                "code": sym.code,
                "part": sym.part,
                "title_en": sym.title_en,
                "title_ja": sym.title_ja,
                "n_members": sym.n_members,
                "example": None
                if ex is None
                else {
                    "primitive": ex.id,
                    "capture": ex.capture_id,
                    "start_frame": ex.start_frame,
                    "end_frame": ex.end_frame,
                    "fps": ex.capture.fps,
                },
                "length": None if ex is None else max(1, round(ex.duration_s * 30.0)),
                "usable": refusal is None,
                "refusal": refusal,
            }
        )
    return out

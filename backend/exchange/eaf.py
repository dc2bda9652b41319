"""ELAN ``.eaf`` files (pympi-ling): a run's primitives out, a corrected file back in.

Written: one time-aligned tier per available part of the chosen run, named by its part
code (``HD``, ``BD``, ``RAM``, ``LAM``, ``LG``); one annotation per primitive, from its
start to its end in milliseconds, whose value is the code of the symbol the primitive
belongs to (empty when it belongs to none). The tiers' linguistic type refers to one
controlled vocabulary, ``buyofu-symbols``, whose entries are the symbol codes (the
entry's description is the symbol's English or Japanese title), so ELAN offers the codes
as the choices when a curator edits a value. The take is linked as the media file.

Read back (``boundaries_from_eaf``): each part tier's annotations as boundaries at the
capture's frame rate (every annotation start and end in ``1 .. n_frames - 1``), which
imports as a manual run of the capture (``exchange.importer.import_eaf``).
"""

from __future__ import annotations

import tempfile
from pathlib import Path, PurePosixPath
from typing import Any

from lxml import etree

from archive.errors import InvalidInput
from buyofu.body import PARTS

CV_ID = "buyofu-symbols"
LINGUISTIC_TYPE = "buyofu-primitive"
# Largest .eaf read back; a corrected take's tiers are far smaller.
MAX_EAF_BYTES = 64 * 1024**2


def write_eaf(
    path: Path,
    parts: dict[str, list[dict[str, Any]]],
    symbols: dict[str, dict[str, str]],
    media_name: str,
    author: str,
) -> None:
    """Write ``path``. ``parts``: part code → primitives in order, each ``{"start_s",
    "end_s", "code"}`` (code "" for none); ``symbols``: code → ``{"title", "description"}``
    for the controlled vocabulary."""
    import pympi

    eaf = pympi.Elan.Eaf(author=author)
    eaf.remove_tier("default")  # pympi starts every file with one
    eaf.add_language("und", lang_label="undetermined")
    eaf.add_controlled_vocabulary(CV_ID)
    eaf.add_cv_description(CV_ID, "und", "Buyo-fu symbol codes (genre-who-when-what-show-times)")
    for n, (code, info) in enumerate(sorted(symbols.items())):
        eaf.add_cv_entry(CV_ID, f"cveid{n}", [(code, "und", info.get("title") or None)])
    eaf.add_linguistic_type(LINGUISTIC_TYPE, timealignable=True)
    eaf.linguistic_types[LINGUISTIC_TYPE]["CONTROLLED_VOCABULARY_REF"] = CV_ID
    eaf.add_linked_file(media_name, relpath=media_name, mimetype="application/octet-stream")
    for part in PARTS:
        if part not in parts:
            continue
        eaf.add_tier(part, ling=LINGUISTIC_TYPE)
        for prim in parts[part]:
            start, end = round(prim["start_s"] * 1000), round(prim["end_s"] * 1000)
            if end > start:
                eaf.add_annotation(part, start, end, prim.get("code") or "")
    pympi.Elan.to_eaf(str(path), eaf, pretty=True)


def _safe_xml(data: bytes, name: str) -> None:
    """Refuse what an ELAN file never needs and a hostile one uses: a DTD (entities),
    and anything that is not well-formed XML."""
    parser = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False)
    try:
        root = etree.fromstring(data, parser)
    except etree.XMLSyntaxError as exc:
        raise InvalidInput("file", f"{name}: not an ELAN file ({exc})") from None
    if root.getroottree().docinfo.internalDTD is not None or b"<!ENTITY" in data:
        raise InvalidInput("file", f"{name}: a DTD or entities are not accepted in an ELAN file")
    if etree.QName(root).localname != "ANNOTATION_DOCUMENT":
        raise InvalidInput("file", f"{name}: not an ELAN file (no ANNOTATION_DOCUMENT)")


def linked_media_warnings(eaf: Any, name: str, take_name: str) -> list[str]:
    """What says an ELAN file may be of another take: it links media files, none of them
    named as the capture's file (``take_name``). An ELAN file that links nothing, or this
    take among others, says nothing."""
    from urllib.parse import unquote

    def base(url: str) -> str:  # "file:///C:/takes/my%20take.BVH" -> "my take.BVH"
        return PurePosixPath(unquote(url).replace("\\", "/")).name

    linked = [
        base(str(m.get("RELATIVE_MEDIA_URL") or m.get("MEDIA_URL") or ""))
        for m in getattr(eaf, "media_descriptors", [])
    ]
    linked = [n for n in linked if n]
    own = base(take_name)
    if not linked or own.casefold() in {n.casefold() for n in linked}:
        return []
    return [
        f"{name}: the ELAN file links the media {linked[0]!r}, not this capture's file"
        f" {own!r}: it may be of another take"
    ]


def boundaries_from_eaf(
    data: bytes, name: str, fps: float, n_frames: int, take_name: str = ""
) -> tuple[dict[str, Any], list[str]]:
    """The part tiers of an ELAN file as a manual run's ``parts`` (``{part:
    {"boundaries": [...]}}``), and warnings (:func:`linked_media_warnings`, for the
    capture's file ``take_name``: a file renamed on the way is not refused); raises
    InvalidInput naming the file and the tier."""
    import pympi

    if len(data) > MAX_EAF_BYTES:
        raise InvalidInput("file", f"{name}: over {MAX_EAF_BYTES} bytes")
    _safe_xml(data, name)
    with tempfile.NamedTemporaryFile(suffix=".eaf") as tmp:
        tmp.write(data)
        tmp.flush()
        try:
            eaf = pympi.Elan.Eaf(tmp.name)
        except Exception as exc:  # pympi raises what its parser raises
            raise InvalidInput("file", f"{name}: not an ELAN file ({exc})") from None
    tiers = [t for t in eaf.get_tier_names() if t in PARTS]
    if not tiers:
        raise InvalidInput("file", f"{name}: no tier named by a part code ({', '.join(PARTS)})")
    parts: dict[str, Any] = {}
    for tier in tiers:
        edges: set[int] = set()
        for ann in eaf.get_annotation_data_for_tier(tier):
            start, end = ann[0], ann[1]
            for ms in (start, end):
                frame = round(ms / 1000 * fps)
                if frame < 0 or frame > n_frames:
                    raise InvalidInput(
                        f"file.{tier}",
                        f"{name}: tier {tier} has an annotation at {ms} ms, outside the"
                        f" capture (0 .. {1000 * n_frames / fps:.0f} ms)",
                    )
                if 1 <= frame <= n_frames - 1:
                    edges.add(frame)
        parts[tier] = {"boundaries": sorted(edges)}
    return parts, (linked_media_warnings(eaf, name, take_name) if take_name else [])

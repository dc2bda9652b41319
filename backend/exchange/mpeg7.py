"""MPEG-7 XML in the layout the Buyo-fu authors' editor ("Motion Composer") writes and
reads (issue 12, docs/archives.md)::

    Mpeg7
    ├─ Description xsi:type="MediaDescriptionType"
    │   └─ MediaInformation/Header/Creator: Role/Name "ContentsDescriptor",
    │      Agent/Name/FamilyName (author), Instrument: Tool/Name (this program),
    │      Setting name="rate" value="30", Setting name="sensors" value=<number of points>
    └─ Description xsi:type="ContentEntityType"
        └─ MultimediaContent xsi:type="VideoType"/Video
            ├─ CreationInformation/Creation: Creator (Role/Name "ContentsDescriptor",
            │   Agent/Contact xsi:type="PersonType"/Name/{GivenName, FamilyName}), Title
            └─ TemporalDecomposition
                └─ VideoSegment id=<part code>
                    └─ TemporalDecomposition id=<part code>.TD
                        └─ VideoSegment id=<symbol code, or P_<primitive id>, made unique>
                            ├─ CreationInformation/Creation: Title, Abstract/FreeTextAnnotation
                            └─ MediaTime: MediaTimePoint "<start>F30", MediaDuration "PT<n>N30F"

Every time is counted in frames at ``RATE`` (30, as the editor writes), converted from
seconds: a segment from ``a`` to ``b`` seconds starts at ``round(a * 30)`` and lasts
``round(b * 30) - round(a * 30)`` frames, so segments that touch in seconds touch here.

Ids (the editor's own files repeat ids; XML ids must be unique NCNames) — the rule:
a part's VideoSegment is the part code (``RAM``), its TemporalDecomposition
``<part>.TD``; a segment's id starts from the symbol code (or ``P_`` and the primitive's
id when it belongs to no symbol), every character outside ``A-Z a-z 0-9 . - _`` becomes
``_``, ``S_`` is put in front when the first character is not a letter or ``_``, and
when that id is taken already in the file ``-2``, ``-3``, ... is added (the first free
one). The code itself is kept in the segment's Title when it has no title, and always at
the head of its FreeTextAnnotation (``code: ...``), which is what ``read_mpeg7`` reads back.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from lxml import etree

NS = "urn:mpeg:mpeg7:schema:2001"
XSI = "http://www.w3.org/2001/XMLSchema-instance"
SCHEMA_LOCATION = f"{NS} Mpeg7-2001.xsd"
RATE = 30
_M = f"{{{NS}}}"
_TYPE = f"{{{XSI}}}type"
_NOT_NAME = re.compile(r"[^A-Za-z0-9._-]")
_TIME_POINT = re.compile(r"^(\d+)F(\d+)$")
_DURATION = re.compile(r"^PT(\d+)N(\d+)F$")


@dataclass
class Segment:
    """One placed item: a primitive (with its symbol's code, if any) or a score's symbol."""

    key: str  # the symbol code, or the primitive's id when it has none
    start_s: float
    end_s: float
    title: str = ""
    abstract: str = ""
    is_code: bool = True  # key is a symbol code (else a primitive's id)


@dataclass
class Mpeg7Document:
    author: str  # who wrote the description (the exporting user)
    tool: str  # the writing program and its version
    sensors: int  # the capture's number of points
    title: str
    creator_given: str = ""
    creator_family: str = ""
    parts: dict[str, list[Segment]] = field(default_factory=dict)


def xml_id(base: str, taken: set[str]) -> str:
    """A unique, valid XML id (NCName) from ``base`` by the module's rule; adds it to
    ``taken``."""
    text = _NOT_NAME.sub("_", base) or "_"
    if not (text[0].isascii() and (text[0].isalpha() or text[0] == "_")):
        text = "S_" + text
    out, n = text, 1
    while out in taken:
        n += 1
        out = f"{text}-{n}"
    taken.add(out)
    return out


def frames_at_rate(seconds: float) -> int:
    return int(round(seconds * RATE))


def _sub(parent: Any, tag: str, text: str | None = None, **attrs: str) -> Any:
    el = etree.SubElement(parent, _M + tag)
    for k, v in attrs.items():
        el.set(_TYPE if k == "xsi_type" else k, v)
    if text is not None:
        el.text = text
    return el


def to_xml(doc: Mpeg7Document) -> bytes:
    """The document as MPEG-7 XML (UTF-8, with its declaration)."""
    root = etree.Element(_M + "Mpeg7", nsmap={None: NS, "xsi": XSI})
    root.set(f"{{{XSI}}}schemaLocation", SCHEMA_LOCATION)
    media = _sub(root, "Description", xsi_type="MediaDescriptionType")
    creator = _sub(_sub(_sub(media, "MediaInformation"), "Header"), "Creator")
    _sub(_sub(creator, "Role"), "Name", "ContentsDescriptor")
    _sub(_sub(_sub(creator, "Agent"), "Name"), "FamilyName", doc.author)
    instrument = _sub(creator, "Instrument")
    _sub(_sub(instrument, "Tool"), "Name", doc.tool)
    _sub(instrument, "Setting", name="rate", value=str(RATE))
    _sub(instrument, "Setting", name="sensors", value=str(doc.sensors))

    content = _sub(root, "Description", xsi_type="ContentEntityType")
    video = _sub(_sub(content, "MultimediaContent", xsi_type="VideoType"), "Video")
    creation = _sub(_sub(video, "CreationInformation"), "Creation")
    who = _sub(creation, "Creator")
    _sub(_sub(who, "Role"), "Name", "ContentsDescriptor")
    name = _sub(_sub(_sub(who, "Agent"), "Contact", xsi_type="PersonType"), "Name")
    _sub(name, "GivenName", doc.creator_given)
    _sub(name, "FamilyName", doc.creator_family)
    _sub(creation, "Title", doc.title)

    taken: set[str] = set(doc.parts)  # the part codes are ids as they are
    decomposition = _sub(video, "TemporalDecomposition")
    for part, segments in doc.parts.items():
        part_segment = _sub(decomposition, "VideoSegment", id=part)
        inner = _sub(part_segment, "TemporalDecomposition", id=xml_id(f"{part}.TD", taken))
        for seg in segments:
            base = seg.key if seg.is_code else f"P_{seg.key}"
            vs = _sub(inner, "VideoSegment", id=xml_id(base, taken))
            c = _sub(_sub(vs, "CreationInformation"), "Creation")
            _sub(c, "Title", seg.title or seg.key)
            note = f"code: {seg.key}" if seg.is_code else f"primitive: {seg.key}"
            if seg.abstract:
                note += f"\n{seg.abstract}"
            _sub(_sub(c, "Abstract"), "FreeTextAnnotation", note)
            start = frames_at_rate(seg.start_s)
            length = frames_at_rate(seg.end_s) - start
            t = _sub(vs, "MediaTime")
            _sub(t, "MediaTimePoint", f"{start}F{RATE}")
            _sub(t, "MediaDuration", f"PT{length}N{RATE}F")
    out: bytes = etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True)
    return out


def write_mpeg7(path: Path, doc: Mpeg7Document) -> None:
    path.write_bytes(to_xml(doc))


def _text(el: Any, path: str) -> str:
    found = el.find(path, {"m": NS})
    return (found.text or "") if found is not None else ""


def read_mpeg7(data: bytes) -> dict[str, Any]:
    """What we read back from such a file (ours or the editor's): the settings, the
    author, the creator, the title, and per part the segments with their id, code (or
    primitive), title, abstract and frames at the file's rate. Ids are read as they are
    (the editor's may repeat)."""
    parser = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False)
    root = etree.fromstring(data, parser)
    ns = {"m": NS, "xsi": XSI}
    settings = {
        s.get("name"): s.get("value")
        for s in root.iterfind(".//m:Header/m:Creator/m:Instrument/m:Setting", ns)
    }
    rate = int(settings.get("rate") or RATE)
    video = root.find(".//m:MultimediaContent/m:Video", ns)
    creation = video.find("m:CreationInformation/m:Creation", ns) if video is not None else None
    parts: dict[str, list[dict[str, Any]]] = {}
    if video is not None:
        for part_segment in video.iterfind("m:TemporalDecomposition/m:VideoSegment", ns):
            segs = []
            for vs in part_segment.iterfind("m:TemporalDecomposition/m:VideoSegment", ns):
                note = _text(vs, "m:CreationInformation/m:Creation/m:Abstract/m:FreeTextAnnotation")
                head, _, rest = note.partition("\n")
                key_kind, _, key = head.partition(": ")
                point = _TIME_POINT.match(_text(vs, "m:MediaTime/m:MediaTimePoint").strip())
                duration = _DURATION.match(_text(vs, "m:MediaTime/m:MediaDuration").strip())
                segs.append(
                    {
                        "id": vs.get("id"),
                        "code": key if key_kind == "code" else None,
                        "primitive": key if key_kind == "primitive" else None,
                        "title": _text(vs, "m:CreationInformation/m:Creation/m:Title"),
                        "abstract": rest if key_kind in ("code", "primitive") else note,
                        "start": int(point[1]) if point else None,
                        "length": int(duration[1]) if duration else None,
                    }
                )
            parts[part_segment.get("id") or ""] = segs
    return {
        "rate": rate,
        "sensors": int(settings["sensors"]) if settings.get("sensors") else None,
        "tool": _text(root, ".//m:Header/m:Creator/m:Instrument/m:Tool/m:Name"),
        "author": _text(root, ".//m:Header/m:Creator/m:Agent/m:Name/m:FamilyName"),
        "title": _text(creation, "m:Title") if creation is not None else "",
        "creator_given": _text(creation, ".//m:Contact/m:Name/m:GivenName")
        if creation is not None
        else "",
        "creator_family": _text(creation, ".//m:Contact/m:Name/m:FamilyName")
        if creation is not None
        else "",
        "parts": parts,
    }

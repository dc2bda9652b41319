"""Infer a marker map from marker labels, when no shipped map fits.

A label is read as ``[prefix:] [side] body-word [position] [side]`` in any spelling:

1. Normalise: drop a subject prefix (``"Subject:Knee-L"`` → ``"Knee-L"``), split on
   separators (space, ``_``, ``-``, ``.``) and on case changes (``"LShoulderBack"`` →
   ``L Shoulder Back``), compare in lower case.
2. Body words (:data:`BODY_WORDS`) say which segment a marker is on: head and forehead;
   sternum, breastbone, clavicle, chest, back, C7, T10 (trunk); hip, ASIS, PSIS, pelvis,
   sacrum, waist (pelvis); shoulder, acromion; elbow, epicondyle; wrist, radius and ulna
   styloid; hand, finger, metacarpal; knee; ankle, malleolus; heel; toe, metatarsal. A
   short token glued to a side letter is split (``RKNE`` → ``R`` + ``KNE``). Where a
   label has several body words, the most specific wins (``LShoulderBack`` is a
   shoulder marker, ``Back top`` a trunk marker). A word that also names a position
   (back, foot, epicondyle, styloid) beside a word that is neither a body, side nor
   position word names a prop's place: ``Box back`` is a prop marker.
3. Side tokens: ``L``/``R``, ``Lt``/``Rt``, ``Left``/``Right``, before or after the
   body word. Position words within one segment are not sides: ``FL``/``FR``/``BL``/``BR``,
   front, back, top, in, out, medial, lateral..., and ``left``/``right`` on a body word
   that also carries a marker with a position word and no side (the DFKI hand's
   ``Hand top``, ``Hand right``, ``Hand left`` are three markers on one hand).
4. Head, trunk and pelvis markers need no side. Limb markers need one: a limb marker
   whose label gives no side is never guessed; it is listed as unused with the reason,
   and the parts it would feed stay unavailable, with a reason that names the marker map
   and the ``--markers`` option (or the upload's marker map field) that would supply it.
5. Each role's point is the centroid of its markers (:mod:`buyofu.readers.c3d`):
   ``head``, ``chest`` (``neck`` from C7 as well), ``root``; per side ``shoulder``,
   ``elbow``, ``hand`` (wrist, hand and finger markers; the wrist alone when there are no
   hand markers),
   ``knee`` and ``foot`` (ankle, heel and toe markers). Markers named for no body word
   (props such as a stick or a fan) are left unused and listed.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from buyofu.readers.marker_maps import MarkerMap, strip_prefix

# Body word (lower case) -> segment class. Classes without a side: head, trunk, pelvis.
BODY_WORDS: dict[str, str] = {
    # head
    "head": "head",
    "forehead": "head",
    "fhd": "head",
    "bhd": "head",
    "hd": "head",
    "skull": "head",
    "crown": "head",
    "temple": "head",
    # trunk
    "sternum": "trunk",
    "strn": "trunk",
    "breastbone": "trunk",
    "chest": "trunk",
    "clavicle": "trunk",
    "clav": "trunk",
    "xiphoid": "trunk",
    "thorax": "trunk",
    "torso": "trunk",
    "spine": "trunk",
    "back": "trunk",
    "bak": "trunk",
    "bac": "trunk",
    "c7": "trunk",
    "t10": "trunk",
    "t8": "trunk",
    "t2": "trunk",
    "scapula": "trunk",
    # pelvis
    "hip": "pelvis",
    "hips": "pelvis",
    "asis": "pelvis",
    "psis": "pelvis",
    "asi": "pelvis",
    "psi": "pelvis",
    "pelvis": "pelvis",
    "sacrum": "pelvis",
    "sacr": "pelvis",
    "waist": "pelvis",
    "iliac": "pelvis",
    "fwt": "pelvis",  # Vicon/CMU front and back waist (LFWT, RBWT)
    "bwt": "pelvis",
    # arms
    "shoulder": "shoulder",
    "sho": "shoulder",
    "shoul": "shoulder",
    "should": "shoulder",
    "fsh": "shoulder",  # front and back shoulder (LFSH, RBSH)
    "bsh": "shoulder",
    "acromion": "shoulder",
    "elbow": "elbow",
    "elb": "elbow",
    "epicondyle": "elbow",
    "wrist": "wrist",
    "wra": "wrist",
    "wrb": "wrist",
    "wri": "wrist",
    "iwr": "wrist",  # inner and outer wrist (LIWR, ROWR)
    "owr": "wrist",
    "radius": "wrist",
    "ulna": "wrist",
    "styloid": "wrist",
    "hand": "hand",
    "finger": "hand",
    "fin": "hand",
    "metacarpal": "hand",
    "knuckle": "hand",
    "thumb": "hand",
    "index": "hand",
    "pinky": "hand",
    "palm": "hand",
    "ihand": "hand",
    "ohand": "hand",
    # legs
    "knee": "knee",
    "kne": "knee",
    "kni": "knee",
    "ankle": "ankle",
    "ank": "ankle",
    "malleolus": "ankle",
    "heel": "heel",
    "hee": "heel",
    "hel": "heel",
    "toe": "toe",
    "toes": "toe",
    "metatarsal": "toe",
    "foot": "toe",
    "forefoot": "toe",
    # limb segments the five parts do not use (thigh, shank, upper arm, forearm wands)
    "thigh": "segment",
    "thi": "segment",
    "shin": "segment",
    "shank": "segment",
    "tib": "segment",
    "shn": "segment",
    "upa": "segment",
    "frm": "segment",
    "tibia": "segment",
    "femur": "segment",
    "upperarm": "segment",
    "uparm": "segment",
    "forearm": "segment",
    "humerus": "segment",
    "arm": "segment",
    "uarm": "segment",
    "farm": "segment",
}
# Where a label has several body words, the first class here wins (the most specific).
_CLASS_ORDER = (
    "hand",
    "wrist",
    "elbow",
    "shoulder",
    "toe",
    "heel",
    "ankle",
    "knee",
    "head",
    "pelvis",
    "trunk",
    "segment",
)
# Words that are only body words when the label has no other (they also name positions).
_WEAK_BODY_WORDS = frozenset({"back", "bak", "epicondyle", "styloid", "foot"})
SIDELESS_CLASSES = frozenset({"head", "trunk", "pelvis"})

SIDE_WORDS: dict[str, str] = {
    "l": "left",
    "lt": "left",
    "lft": "left",
    "left": "left",
    "r": "right",
    "rt": "right",
    "rgt": "right",
    "right": "right",
}
# Position words within one segment; never sides.
POSITION_WORDS = frozenset(
    {
        "fl",
        "fr",
        "bl",
        "br",
        "front",
        "back",
        "top",
        "bottom",
        "upper",
        "lower",
        "up",
        "low",
        "in",
        "out",
        "inner",
        "outer",
        "med",
        "medial",
        "lat",
        "lateral",
        "ant",
        "anterior",
        "post",
        "posterior",
        "sup",
        "inf",
        "mid",
        "middle",
        "center",
        "centre",
        "tip",
        "base",
        "prox",
        "dist",
        "proximal",
        "distal",
        "f",
        "b",
        "a",
        "p",
    }
)

# Segment class -> the role a sided marker feeds ("{side}_{role}").
_SIDED_ROLE = {
    "shoulder": "shoulder",
    "elbow": "elbow",
    "wrist": "hand",
    "hand": "hand",
    "knee": "knee",
    "ankle": "foot",
    "heel": "foot",
    "toe": "foot",
}
_SIDELESS_ROLE = {"head": "head", "trunk": "chest", "pelvis": "root"}

_CASE_SPLIT = re.compile(r"(?<=[a-z])(?=[A-Z])|(?<=[A-Z])(?=[A-Z][a-z])")
_SEPARATORS = re.compile(r"[\s_\-.:/|]+")
_NUMBERED = re.compile(r"^(?P<word>[a-z]+?)(?P<num>\d+)$")
_METATARSAL = re.compile(r"^(mt|mth|met|meta)\d*$")
_METACARPAL = re.compile(r"^(mc|mcp|mcph)\d*$")

# What a user can do when the labels do not give a part.
MAP_HINT = (
    "name the part's markers in a marker map (a JSON file given with `buyofu segment --markers`,"
    " or the marker map field of the upload)"
)


def tokens(label: str) -> list[str]:
    """``"Subject:LShoulderBack"`` → ``["l", "shoulder", "back"]``.

    Parameters
    ----------
    label : str
        Marker label as in the file.

    Returns
    -------
    list of str
        Lower-case tokens of the label without its subject prefix, split on separators
        and case changes (step 1 of the module docstring).
    """
    base = strip_prefix(label)
    out: list[str] = []
    for piece in _SEPARATORS.split(base):
        for part in _CASE_SPLIT.split(piece):
            if part:
                out.append(part.lower())
    return out


@dataclass(frozen=True)
class _Reading:
    """One label read: its body word and class, side, and the other words."""

    body: str | None  # the body word as matched (lower case), None if none
    cls: str | None
    side: str | None  # "left"/"right" or None
    side_word: str | None  # the token that gave the side
    side_after_body: bool  # the side token came after the body word
    positions: tuple[str, ...]  # position words found


def _body_of(tok: str) -> tuple[str, str] | None:
    if tok in BODY_WORDS:
        return tok, BODY_WORDS[tok]
    if _METATARSAL.match(tok):
        return tok, "toe"
    if _METACARPAL.match(tok):
        return tok, "hand"
    m = _NUMBERED.match(tok)  # "toe1", "finger2", "head3"
    if m and m["word"] in BODY_WORDS and m["word"] not in ("c", "t"):
        return tok, BODY_WORDS[m["word"]]
    return None


def _split_glued(tok: str) -> tuple[str | None, tuple[str, str] | None, str | None]:
    """``"rkne"`` → ``("right", ("kne", "knee"), None)``; ``"headfl"`` → position ``fl``."""
    for prefix in ("left", "right", "lt", "rt", "l", "r"):
        if tok.startswith(prefix) and len(tok) > len(prefix):
            body = _body_of(tok[len(prefix) :])
            if body:
                return SIDE_WORDS[prefix], body, None
    for suffix in sorted(POSITION_WORDS | set(SIDE_WORDS), key=len, reverse=True):
        if tok.endswith(suffix) and len(tok) > len(suffix) + 1:
            body = _body_of(tok[: -len(suffix)])
            if body:
                return None, body, suffix
    return None, None, None


def read_label(label: str) -> _Reading:
    """The body word, side and position words of one label.

    Parameters
    ----------
    label : str
        Marker label as in the file.

    Returns
    -------
    _Reading
        Body word and its segment class (None for both when the label names no body
        part), side (``"left"``/``"right"``, None when absent or contradictory) and the
        position words.
    """
    toks = tokens(label)
    bodies: list[tuple[int, str, str]] = []  # (token index, word, class)
    sides: list[tuple[int, str, str]] = []  # (token index, side, word)
    positions: list[str] = []
    unknown: list[str] = []
    for i, tok in enumerate(toks):
        body = _body_of(tok)
        if body:
            bodies.append((i, *body))
            continue
        if tok in SIDE_WORDS:
            sides.append((i, SIDE_WORDS[tok], tok))
            continue
        if tok in POSITION_WORDS:
            positions.append(tok)
            continue
        side, body, extra = _split_glued(tok)
        if body:
            bodies.append((i, *body))
            if side:
                sides.append((i, side, tok))
            if extra in SIDE_WORDS:
                sides.append((i, SIDE_WORDS[extra], extra))
            elif extra:
                positions.append(extra)
        elif not tok.isdigit():
            unknown.append(tok)
    if bodies and unknown and all(b[1] in _WEAK_BODY_WORDS for b in bodies):
        # "Box back": the back of a prop, not the subject's back.
        bodies = []
    if not bodies:
        return _Reading(None, None, None, None, False, tuple(positions))
    strong = [b for b in bodies if b[1] not in _WEAK_BODY_WORDS] or bodies
    idx, word, cls = min(strong, key=lambda b: _CLASS_ORDER.index(b[2]))
    for _, w, _c in bodies:  # a weak body word beside a stronger one is a position
        if w in _WEAK_BODY_WORDS and w != word:
            positions.append(w)
    side = side_word = None
    after = False
    distinct = {s for _, s, _ in sides}
    if len(distinct) == 1:
        si, side, side_word = sides[0]
        after = si > idx
    return _Reading(word, cls, side, side_word, after, tuple(positions))


@dataclass
class Assignment:
    marker: str
    role: str
    rule: str

    def to_dict(self) -> dict[str, str]:
        """The assignment as JSON-ready data.

        Returns
        -------
        dict
            ``marker`` (its label), ``role`` (the point it feeds) and ``rule`` (why).
        """
        return {"marker": self.marker, "role": self.role, "rule": self.rule}


@dataclass
class InferredMap:
    """An inferred marker map and how each label was read."""

    map: MarkerMap
    assignments: list[Assignment] = field(default_factory=list)
    unused: dict[str, str] = field(default_factory=dict)  # marker -> why
    unavailable_parts: dict[str, str] = field(default_factory=dict)  # part code -> why

    @property
    def assigned_markers(self) -> list[str]:
        """The markers assigned to a point, each once (``C7`` feeds both the chest and the
        neck: two assignments, one marker).

        Returns
        -------
        list of str
            Marker labels in assignment order.
        """
        return list(dict.fromkeys(a.marker for a in self.assignments))

    def to_dict(self) -> dict[str, Any]:
        """How the labels were read, as JSON-ready data (the report's ``inference``).

        Returns
        -------
        dict
            ``assignments`` (list of :meth:`Assignment.to_dict`), ``unused`` (list of
            ``{"marker", "reason"}``) and ``unavailable_parts`` (part code -> why); the map
            itself is left out.
        """
        return {
            "assignments": [a.to_dict() for a in self.assignments],
            "unused": [{"marker": k, "reason": v} for k, v in self.unused.items()],
            "unavailable_parts": dict(self.unavailable_parts),
        }


# Part code -> (roles that feed it, words for messages).
_PART_NEEDS: dict[str, tuple[tuple[str, ...], str]] = {
    "HD": (("head",), "a head or forehead marker"),
    "BD": (("chest",), "a trunk marker (sternum, breastbone, clavicle, chest, back, C7, T10)"),
    "RAM": (("right_hand",), "a right hand, finger or wrist marker"),
    "LAM": (("left_hand",), "a left hand, finger or wrist marker"),
    "LG": (("right_foot", "left_foot"), "an ankle, heel or toe marker with its side"),
}
_PART_CLASSES: dict[str, frozenset[str]] = {
    "RAM": frozenset({"shoulder", "elbow", "wrist", "hand"}),
    "LAM": frozenset({"shoulder", "elbow", "wrist", "hand"}),
    "LG": frozenset({"knee", "ankle", "heel", "toe"}),
}

ROLE_ORDER = (
    "root",
    "chest",
    "neck",
    "head",
    "right_shoulder",
    "right_elbow",
    "right_hand",
    "left_shoulder",
    "left_elbow",
    "left_hand",
    "right_knee",
    "right_foot",
    "left_knee",
    "left_foot",
)


def _quoted(labels: Sequence[str], limit: int = 6) -> str:
    shown = ", ".join(repr(x) for x in labels[:limit])
    return shown + (f" … ({len(labels)} in all)" if len(labels) > limit else "")


def infer_marker_map(labels: Sequence[str], *, name: str = "inferred") -> InferredMap:
    """Read every label (see the module docstring) and build a map from them.

    The map may be empty (no label names a body word); then ``map.points`` is empty and
    every part is in ``unavailable_parts``.

    Parameters
    ----------
    labels : Sequence[str]
        The file's marker labels.
    name : str, optional
        Name of the inferred map; default ``"inferred"``.

    Returns
    -------
    InferredMap
        The map (roles in :data:`ROLE_ORDER`, ``source`` ``"inferred"``), each assigned
        marker's role and rule, the unused markers with why, and the parts (``HD``,
        ``BD``, ``RAM``, ``LAM``, ``LG``) no point feeds, with why.
    """
    readings = {lab: read_label(lab) for lab in labels}
    # Left/right beside a position word on one body word are positions (step 3).
    position_lr: set[str] = set()
    for word in {r.body for r in readings.values() if r.cls and r.cls not in SIDELESS_CLASSES}:
        group = [lab for lab, r in readings.items() if r.body == word]
        if any(readings[g].side is None and readings[g].positions for g in group):
            position_lr |= {
                g
                for g in group
                if readings[g].side_word in ("left", "right") and readings[g].side_after_body
            }

    role_markers: dict[str, list[str]] = {}
    rules: dict[str, str] = {}
    wrist: dict[str, list[str]] = {"left": [], "right": []}
    unused: dict[str, str] = {}
    sideless_limb: set[str] = set()  # limb markers whose side the labels do not give
    for lab in labels:
        r = readings[lab]
        if r.cls is None:
            unused[lab] = "named for no body part (a prop or an unknown marker)"
            continue
        if r.cls == "segment":
            unused[lab] = f"on a limb segment ({r.body!r}) that no part point uses"
            continue
        if r.cls in SIDELESS_CLASSES:
            role = _SIDELESS_ROLE[r.cls]
            role_markers.setdefault(role, []).append(lab)
            rules[lab] = f"body word {r.body!r} ({r.cls}; no side needed)"
            if r.body == "c7":
                role_markers.setdefault("neck", []).append(lab)
            continue
        side = None if lab in position_lr else r.side
        if side is None:
            why = "the label gives no side"
            if lab in position_lr:
                why = (
                    f"{r.side_word!r} names a position on the {r.body!r} markers"
                    " (another of them has a position word and no side), not a side"
                )
            unused[lab] = f"{r.cls} marker: {why}; a side is never guessed"
            sideless_limb.add(lab)
            continue
        rule = f"body word {r.body!r} ({r.cls}), side {r.side_word!r} ({side})"
        if r.cls == "wrist":
            wrist[side].append(lab)
            rules[lab] = rule
            continue
        role = f"{side}_{_SIDED_ROLE[r.cls]}"
        role_markers.setdefault(role, []).append(lab)
        rules[lab] = rule
    for side in ("left", "right"):
        # The hand point is its wrist and hand markers together (wrist first, as the
        # shipped maps list them, so the first three give an orientation); with no hand
        # markers, the wrist alone.
        role = f"{side}_hand"
        if not wrist[side]:
            continue
        hand = role_markers.get(role, [])
        note = (
            "; the hand point joins the wrist and hand markers"
            if hand
            else ("; no hand markers, so the hand is the wrist")
        )
        for lab in wrist[side]:
            rules[lab] += note
        role_markers[role] = [*wrist[side], *hand]

    points = {role: tuple(role_markers[role]) for role in ROLE_ORDER if role in role_markers}
    assignments = [
        Assignment(lab, role, rules[lab]) for role, labs in points.items() for lab in labs
    ]
    unavailable: dict[str, str] = {}
    for part, (roles, need) in _PART_NEEDS.items():
        if any(r in points for r in roles):
            continue
        classes = _PART_CLASSES.get(part, frozenset())
        sideless = [lab for lab in labels if lab in sideless_limb and readings[lab].cls in classes]
        if sideless:
            why = (
                f"the labels give no side for the markers {_quoted(sideless)}, and a side is"
                " never guessed"
            )
        else:
            why = f"no marker label names {need}"
        unavailable[part] = f"{why}; {MAP_HINT}"
    m = MarkerMap(
        name=name,
        points=points,
        description="inferred from the marker labels",
        min_label_share=1.0,
        source="inferred",
    )
    return InferredMap(m, assignments, unused, unavailable)


def missing_part_reasons(points: Sequence[str], map_name: str) -> dict[str, str]:
    """Why each part has no point under a given or shipped map named ``map_name``.

    Parameters
    ----------
    points : Sequence[str]
        Point names the map gives in this file.
    map_name : str
        Map name the reasons quote.

    Returns
    -------
    dict of str to str
        Part code (``HD``, ``BD``, ``RAM``, ``LAM``, ``LG``) -> reason, for each part none
        of whose roles is in ``points``; empty when every part has one.
    """
    out: dict[str, str] = {}
    have = set(points)
    for part, (roles, _need) in _PART_NEEDS.items():
        if not have.intersection(roles):
            out[part] = (
                f"marker map {map_name!r} has no {' or '.join(roles)} point"
                f" (or none of its markers is in the file); {MAP_HINT}"
            )
    return out


__all__ = [
    "BODY_WORDS",
    "MAP_HINT",
    "POSITION_WORDS",
    "SIDE_WORDS",
    "Assignment",
    "InferredMap",
    "infer_marker_map",
    "missing_part_reasons",
    "read_label",
    "tokens",
]

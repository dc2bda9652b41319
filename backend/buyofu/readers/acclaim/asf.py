"""Acclaim ASF skeleton files (the CMU Graphics Lab Motion Capture Database format).

:func:`parse_asf` reads the text of an ASF into an :class:`AsfSkeleton`: the ``:units``
block, the ``:root`` (its AMC channel ``order``, ``axis`` and pre-sets), one
:class:`AsfBone` per ``:bonedata`` block (rest ``direction`` in world axes, ``length``,
the local ``axis`` frame and its order, the ``dof`` tokens) and the ``:hierarchy``.
Angles and lengths are kept as written; :mod:`buyofu.readers.acclaim.pose` turns them
into a pose. Every problem is a :class:`~buyofu.errors.MotionFormatError` naming the
line.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from buyofu.errors import MotionFormatError
from buyofu.readers.numbers import is_number, parse_number, parse_numbers, shown

ROTATION_DOFS = ("rx", "ry", "rz")
TRANSLATION_DOFS = ("tx", "ty", "tz")
BONE_DOFS = frozenset(ROTATION_DOFS + TRANSLATION_DOFS + ("l",))
ROOT_CHANNELS = frozenset(ROTATION_DOFS + TRANSLATION_DOFS)
AXIS_ORDERS = frozenset({"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"})
# Bone keys read from ASF bone blocks but not used by the kinematics.
IGNORED_BONE_KEYS = frozenset({"bodymass", "cofmass"})


@dataclass
class AsfBone:
    """One ``:bonedata`` block. Angles in the ASF's angle unit, lengths in file units."""

    name: str
    line: int  # 1-based line of its ``begin``
    direction: np.ndarray  # (3,) rest direction in world axes
    length: float
    axis_angles: np.ndarray  # (3,) angles of the local axis frame, listed X, Y, Z
    axis_order: str  # e.g. "XYZ": fixed-axis sequence of ``axis_angles``
    dof: list[str]  # lower-case tokens in file order, e.g. ["rx", "ry", "rz"]
    bone_id: int | None = None


@dataclass
class AsfRoot:
    order: list[str]  # lower-case channel tokens in AMC order, e.g. ["tx", ..., "rz"]
    axis_order: str  # fixed-axis sequence of the pre-set ``orientation``
    position: np.ndarray  # (3,) pre-set translation, file units
    orientation: np.ndarray  # (3,) pre-set rotation, ASF angle unit, listed X, Y, Z
    line: int


@dataclass
class AsfSkeleton:
    file: str
    name: str
    version: str
    units: dict[str, str]  # the ``:units`` block as written
    length_multiplier: float  # ``length`` of ``:units`` (1.0 if absent)
    angle_unit: str  # "deg" or "rad" (ASF angles; AMC default)
    root: AsfRoot
    bones: dict[str, AsfBone]  # in file order
    children: dict[str, list[str]]  # ``:hierarchy``: parent ("root" or bone) -> children
    assumptions: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)


def read_text(path: str | Path, file: str, kind: str) -> str:
    """The text of an ASF or AMC file, decoded as UTF-8 (bad bytes replaced).

    Parameters
    ----------
    path : str or Path
        File to read.
    file : str
        File name the error messages name.
    kind : str
        ``"ASF"`` or ``"AMC"``, named in the error messages.

    Returns
    -------
    str
        The whole file's text.

    Raises
    ------
    MotionFormatError
        When the file cannot be read, or holds a NUL byte (not a text file).
    """
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise MotionFormatError(file, "", f"cannot read {kind} file ({exc.strerror})") from None
    if b"\x00" in data:
        where = "byte " + str(data.index(b"\x00"))
        raise MotionFormatError(file, where, f"not a text file; expected an Acclaim {kind} file")
    # utf-8-sig: a byte order mark, as some Windows tools write, is not text
    return data.decode("utf-8-sig", errors="replace")


def _axis_order(token: str, file: str, line: int, what: str) -> str:
    order = token.upper()
    if order not in AXIS_ORDERS:
        raise MotionFormatError(
            file, f"line {line}", f"{what}: expected an axis order such as XYZ, got {shown(token)}"
        )
    return order


def _asf_tokens(raw: str) -> list[str]:
    """Tokens of one ASF line: comments dropped; commas and parentheses are whitespace."""
    text = raw.split("#", 1)[0]
    return text.replace(",", " ").replace("(", " ").replace(")", " ").split()


def parse_asf(text: str, file: str) -> AsfSkeleton:
    """Parse the text of an ASF skeleton file (see the module docstring).

    Parameters
    ----------
    text : str
        Whole text of the ASF file.
    file : str
        ASF file name the error messages name (and the skeleton records).

    Returns
    -------
    AsfSkeleton
        Bones in file order, root, hierarchy and units as written; ``length_multiplier``
        1.0 and ``angle_unit`` ``"deg"`` when ``:units`` omits them.

    Raises
    ------
    MotionFormatError
        For an empty file, a missing ``:bonedata``, ``:root`` or ``:hierarchy``, an
        unclosed block, a bad bone key, a non-positive ``length`` or an unknown ``angle``
        unit, or a hierarchy naming unknown bones or with a cycle.
    """
    lines = text.split("\n")
    if not any(_asf_tokens(raw) for raw in lines):
        raise MotionFormatError(file, "", "empty file; expected an ASF skeleton (:bonedata ...)")
    name = ""
    version = ""
    units: dict[str, str] = {}
    root: AsfRoot | None = None
    bones: dict[str, AsfBone] = {}
    hierarchy_entries: list[tuple[int, str, list[str]]] = []
    seen_sections: set[str] = set()
    warnings: list[str] = []
    assumptions: list[str] = []
    section = ""
    bone: dict[str, Any] | None = None  # the open ``begin`` block of :bonedata
    in_hierarchy_block = False
    last_key = ""  # previous key in a bone block (limits continue on later lines)
    hierarchy_line = 0

    for number, raw in enumerate(lines, start=1):
        stripped = raw.strip()
        if stripped.startswith(":"):
            if bone is not None:
                raise MotionFormatError(
                    file, f"line {number}", f"bone block from line {bone['line']} has no 'end'"
                )
            toks = _asf_tokens(stripped)
            keyword = toks[0][1:].lower() if toks else ""
            section = keyword
            seen_sections.add(keyword)
            if keyword == "name":
                # The rest of the line after the keyword (spaces kept); a separator glued
                # to the keyword (``:name(VICON``) is not part of the name.
                rest = stripped.split("#", 1)[0][len(toks[0]) :]
                name = rest.lstrip(" \t,(").strip()
            elif keyword == "version":
                version = toks[1] if len(toks) > 1 else ""
            elif keyword == "root":
                root = AsfRoot(
                    order=[],
                    axis_order="XYZ",
                    position=np.zeros(3),
                    orientation=np.zeros(3),
                    line=number,
                )
            elif keyword == "hierarchy":
                hierarchy_line = number
            elif keyword not in ("units", "documentation", "bonedata"):
                warnings.append(f"ASF line {number}: section {shown(toks[0])} ignored")
            continue
        if section == "documentation":
            continue
        toks = _asf_tokens(raw)
        if not toks:
            continue
        key = toks[0].lower()
        if section == "":
            raise MotionFormatError(
                file,
                f"line {number}",
                f"expected an ASF keyword (:version, :units, :root, :bonedata), got "
                f"{stripped[:40]!r}",
            )
        if section == "units":
            if len(toks) != 2:
                raise MotionFormatError(
                    file, f"line {number}", f"a :units line is 'NAME VALUE', got {stripped[:40]!r}"
                )
            units[key] = toks[1]
        elif section == "root":
            assert root is not None
            if key == "order":
                order = [t.lower() for t in toks[1:]]
                for t in order:
                    if t not in ROOT_CHANNELS:
                        raise MotionFormatError(
                            file,
                            f"line {number}",
                            f"root order: unknown channel {shown(t)}; expected TX TY TZ RX RY RZ",
                        )
                if len(set(order)) != len(order):
                    raise MotionFormatError(
                        file, f"line {number}", "root order lists a channel twice"
                    )
                root.order = order
            elif key == "axis":
                if len(toks) != 2:
                    raise MotionFormatError(
                        file, f"line {number}", "root axis needs one axis order such as XYZ"
                    )
                root.axis_order = _axis_order(toks[1], file, number, "root axis")
            elif key == "position":
                root.position = parse_numbers(toks[1:], 3, file, number, "root position")
            elif key == "orientation":
                root.orientation = parse_numbers(toks[1:], 3, file, number, "root orientation")
            else:
                warnings.append(f"ASF line {number}: root key {shown(toks[0])} ignored")
        elif section == "bonedata":
            if bone is None:
                if key != "begin":
                    raise MotionFormatError(
                        file, f"line {number}", f"expected 'begin' of a bone, got {toks[0][:40]!r}"
                    )
                bone = {"line": number, "dof": []}
                last_key = "begin"
                continue
            if key == "end":
                new_bone = _finish_bone(bone, file, number, assumptions)
                if new_bone.name in bones or new_bone.name == "root":
                    raise MotionFormatError(
                        file, f"line {bone['line']}", f"bone name {shown(new_bone.name)} used twice"
                    )
                bones[new_bone.name] = new_bone
                bone = None
                continue
            if key == "begin":
                raise MotionFormatError(
                    file, f"line {number}", f"bone block from line {bone['line']} has no 'end'"
                )
            if last_key == "limits" and is_number(toks[0]):
                continue  # a limits continuation line
            last_key = key
            _read_bone_key(bone, key, toks, file, number, warnings)
        elif section == "hierarchy":
            if key == "begin" and not in_hierarchy_block:
                in_hierarchy_block = True
                continue
            if key == "end" and in_hierarchy_block:
                in_hierarchy_block = False
                section = "hierarchy-done"
                continue
            if not in_hierarchy_block:
                raise MotionFormatError(
                    file, f"line {number}", f"expected 'begin' in :hierarchy, got {toks[0][:40]!r}"
                )
            if len(toks) < 2:
                raise MotionFormatError(
                    file, f"line {number}", "a :hierarchy line is 'PARENT CHILD [CHILD ...]'"
                )
            hierarchy_entries.append((number, toks[0], toks[1:]))
        elif section == "hierarchy-done":
            raise MotionFormatError(
                file, f"line {number}", f"unexpected {toks[0][:40]!r} after :hierarchy 'end'"
            )
        # other (ignored) sections: skip their lines
    if bone is not None:
        raise MotionFormatError(
            file, f"line {len(lines)}", f"bone block from line {bone['line']} has no 'end'"
        )
    if in_hierarchy_block:
        raise MotionFormatError(file, f"line {len(lines)}", ":hierarchy block has no 'end'")
    if "bonedata" not in seen_sections:
        raise MotionFormatError(
            file, "", "no :bonedata section; expected an ASF skeleton with :bonedata"
        )
    if not bones:
        raise MotionFormatError(file, "", ":bonedata holds no bones")
    if root is None:
        raise MotionFormatError(file, "", "no :root section; expected ':root' with its order")
    if "hierarchy" not in seen_sections:
        raise MotionFormatError(file, "", "no :hierarchy section; expected the bone tree")

    length_multiplier = 1.0
    if "length" in units:
        length_multiplier = parse_number(units["length"], file, ":units", "length")
        if length_multiplier <= 0:
            raise MotionFormatError(file, ":units", "length must be a positive multiplier")
    angle_unit = units.get("angle", "deg").lower()
    if angle_unit in ("degree", "degrees"):
        angle_unit = "deg"
    if angle_unit in ("radian", "radians"):
        angle_unit = "rad"
    if angle_unit not in ("deg", "rad"):
        raise MotionFormatError(
            file, ":units", f"angle must be deg or rad, got {shown(angle_unit)}"
        )
    if "angle" not in units:
        assumptions.append("ASF :units gives no angle unit; degrees assumed")

    children = _check_hierarchy(hierarchy_entries, bones, file, hierarchy_line)
    return AsfSkeleton(
        file=file,
        name=name,
        version=version,
        units=units,
        length_multiplier=length_multiplier,
        angle_unit=angle_unit,
        root=root,
        bones=bones,
        children=children,
        assumptions=assumptions,
        warnings=warnings,
    )


def _read_bone_key(
    bone: dict[str, Any], key: str, toks: list[str], file: str, line: int, warnings: list[str]
) -> None:
    if key == "id":
        bone["id"] = int(parse_number(toks[1], file, line, "id")) if len(toks) == 2 else None
    elif key == "name":
        if len(toks) != 2:
            raise MotionFormatError(file, f"line {line}", "bone name must be one word")
        bone["name"] = toks[1]
    elif key == "direction":
        bone["direction"] = parse_numbers(toks[1:], 3, file, line, "direction")
    elif key == "length":
        bone["length"] = parse_numbers(toks[1:], 1, file, line, "length")[0]
    elif key == "axis":
        if len(toks) not in (4, 5):
            raise MotionFormatError(
                file, f"line {line}", "axis needs 3 angles and an axis order, e.g. '0 0 20 XYZ'"
            )
        bone["axis"] = parse_numbers(toks[1:4], 3, file, line, "axis")
        bone["axis_line"] = line
        if len(toks) == 5:
            bone["axis_order"] = _axis_order(toks[4], file, line, "axis")
    elif key == "dof":
        dof = [t.lower() for t in toks[1:]]
        for t in dof:
            if t not in BONE_DOFS:
                raise MotionFormatError(
                    file,
                    f"line {line}",
                    f"unknown dof {shown(t)}; expected some of rx ry rz tx ty tz l",
                )
        if len(set(dof)) != len(dof):
            raise MotionFormatError(file, f"line {line}", "dof lists a degree of freedom twice")
        bone["dof"] = dof
    elif key == "limits":
        pass  # limits are not used; their values may continue on the following lines
    elif key not in IGNORED_BONE_KEYS:
        warnings.append(f"ASF line {line}: bone key {shown(toks[0])} ignored")


def _finish_bone(bone: dict[str, Any], file: str, line: int, assumptions: list[str]) -> AsfBone:
    where = f"line {bone['line']}"
    for key in ("name", "direction", "length"):
        if key not in bone:
            raise MotionFormatError(file, where, f"bone block has no {key!r}")
    if "axis" not in bone:
        raise MotionFormatError(file, where, f"bone {shown(bone['name'])} has no 'axis'")
    if "axis_order" not in bone:
        assumptions.append(f"bone {shown(bone['name'])}: axis gives no order; XYZ assumed")
    return AsfBone(
        name=bone["name"],
        line=bone["line"],
        direction=bone["direction"],
        length=float(bone["length"]),
        axis_angles=bone["axis"],
        axis_order=bone.get("axis_order", "XYZ"),
        dof=bone["dof"],
        bone_id=bone.get("id"),
    )


def _check_hierarchy(
    entries: list[tuple[int, str, list[str]]],
    bones: dict[str, AsfBone],
    file: str,
    hierarchy_line: int,
) -> dict[str, list[str]]:
    """Check the ``:hierarchy`` lines ``(line, parent, children)``; parent -> children."""
    children: dict[str, list[str]] = {}
    parent_of: dict[str, str] = {}
    for line, parent, kids in entries:
        where = f"line {line}"
        if parent != "root" and parent not in bones:
            raise MotionFormatError(
                file, where, f":hierarchy names {shown(parent)}, which is not a bone in :bonedata"
            )
        for kid in kids:
            if kid not in bones:
                raise MotionFormatError(
                    file, where, f":hierarchy names {shown(kid)}, which is not a bone in :bonedata"
                )
            if kid in parent_of:
                raise MotionFormatError(
                    file, where, f"bone {shown(kid)} has two parents ({parent_of[kid]}, {parent})"
                )
            parent_of[kid] = parent
        children.setdefault(parent, []).extend(kids)
    where = f"line {hierarchy_line}"
    reached: set[str] = set()
    stack = ["root"]
    while stack:
        node = stack.pop()
        for kid in children.get(node, []):
            if kid in reached:
                raise MotionFormatError(file, where, f":hierarchy has a cycle through {shown(kid)}")
            reached.add(kid)
            stack.append(kid)
    missing = [b for b in bones if b not in reached]
    if missing:
        raise MotionFormatError(
            file,
            where,
            f"bone {shown(missing[0])} is not connected to root in :hierarchy"
            + (f" (nor are {len(missing) - 1} more)" if len(missing) > 1 else ""),
        )
    return children


__all__ = ["AsfBone", "AsfRoot", "AsfSkeleton", "parse_asf", "read_text"]

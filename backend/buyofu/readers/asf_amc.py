"""Acclaim ASF/AMC reader (the CMU Graphics Lab Motion Capture Database format).

The ASF file is the skeleton, the AMC file the motion; both are read here.

Kinematics (the Acclaim / CMU convention):

- Every bone has a rest ``direction`` (a unit vector in world axes) and a ``length``.
  A bone starts where its parent ends; the root's children start at the root.
- ``axis A B C ORDER`` gives the bone's local axis frame ``C``: rotations about fixed
  (world) axes in the listed order, first listed applied first, so ``axis a b c XYZ``
  is ``C = Rz(c) Ry(b) Rx(a)`` (column vectors).
- The bone's ``dof`` tokens give both the order of the values on its AMC line and the
  sequence of its rotations about fixed axes (first listed applied first): ``M``.
- The bone's global rotation is ``G = G_parent C M C^-1`` and its end is
  ``start + G (direction * length)``.
- Root: the ``order`` tokens give the order of its AMC values and the sequence of its
  rotations about fixed axes (as the VICON/CMU notes on the Acclaim format say; the
  root ``axis`` token orders only the pre-set ``orientation``). Root translation is
  ``position + (tx, ty, tz)``, root rotation ``R(orientation) M``. CMU files have
  zero pre-sets, where readers agree.

Points of the returned :class:`~buyofu.motion.Motion`, in the order a BVH converted from
the same take lists its joints (depth first, children in ``:hierarchy`` order): the root;
one point per bone, named after the bone, at the bone's *start* (its parent's end); and
one End Site ``<bone>_end`` at the end of every leaf bone (``is_end_site``). A point's
orientation is its bone's global rotation ``G`` (End Sites: their leaf bone's).

Units: an Acclaim ``:units`` ``length L`` is a multiplier (the spec's example: ``2.54``
for data in cm with local units in inches), so a value ``v`` is ``v / L`` inches and
``v / L * 0.0254`` metres; CMU files have ``length 0.45``. ``units=`` overrides this: it
names the unit of the numbers as written in both files (``L`` is then ignored).

The AMC file (most of the data, ~140 000 lines for a CMU take) is parsed with one cheap
Python pass that splits each line into its bone name and the rest; each bone's values
are then converted at once by numpy's C parser (``np.loadtxt`` on the bone's lines).
Per-value Python only runs to locate an error.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any
from warnings import catch_warnings, simplefilter

import numpy as np

from buyofu.errors import MotionFormatError
from buyofu.kinematics import euler_matrices, forward_kinematics, matrices_to_quaternions
from buyofu.motion import IngestReport, Motion
from buyofu.readers.units import scale_for

ROTATION_DOFS = ("rx", "ry", "rz")
TRANSLATION_DOFS = ("tx", "ty", "tz")
BONE_DOFS = frozenset(ROTATION_DOFS + TRANSLATION_DOFS + ("l",))
ROOT_CHANNELS = frozenset(ROTATION_DOFS + TRANSLATION_DOFS)
AXIS_ORDERS = frozenset({"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"})
INCH_IN_METRES = 0.0254
# AMC files store no frame rate; the CMU database is captured at 120 fps.
DEFAULT_FPS = 120.0
# Frames are converted in chunks so the (F, J, 3, 3) arrays stay small.
CHUNK_FRAMES = 16384
# Bone keys read from ASF bone blocks but not used by the kinematics.
IGNORED_BONE_KEYS = frozenset({"bodymass", "cofmass"})


# ---------------------------------------------------------------------------------------
# Skeleton (ASF)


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


def _read_text(path: str | Path, file: str, kind: str) -> str:
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise MotionFormatError(file, "", f"cannot read {kind} file ({exc.strerror})") from None
    if b"\x00" in data:
        where = "byte " + str(data.index(b"\x00"))
        raise MotionFormatError(file, where, f"not a text file; expected an Acclaim {kind} file")
    return data.decode("utf-8", errors="replace")


def _number(token: str, file: str, line: int | str, what: str) -> float:
    """``token`` as a finite float; ``line`` is a line number or a place such as ":units"."""
    where = f"line {line}" if isinstance(line, int) else line
    try:
        value = float(token)
    except ValueError:
        raise MotionFormatError(
            file, where, f"{what}: expected a number, got {token[:40]!r}"
        ) from None
    if not np.isfinite(value):
        raise MotionFormatError(
            file, where, f"{what}: expected a finite number, got {token[:40]!r}"
        )
    return value


def _numbers(tokens: list[str], count: int, file: str, line: int, what: str) -> np.ndarray:
    if len(tokens) != count:
        raise MotionFormatError(
            file, f"line {line}", f"{what} needs {count} numbers, got {len(tokens)}"
        )
    return np.array([_number(t, file, line, what) for t in tokens])


def _axis_order(token: str, file: str, line: int, what: str) -> str:
    order = token.upper()
    if order not in AXIS_ORDERS:
        raise MotionFormatError(
            file, f"line {line}", f"{what}: expected an axis order such as XYZ, got {token!r}"
        )
    return order


def _asf_tokens(raw: str) -> list[str]:
    """Tokens of one ASF line: comments dropped; commas and parentheses are whitespace."""
    text = raw.split("#", 1)[0]
    return text.replace(",", " ").replace("(", " ").replace(")", " ").split()


def parse_asf(text: str, file: str) -> AsfSkeleton:
    """Parse the text of an ASF skeleton file (see the module docstring)."""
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
                name = stripped.split(None, 1)[1].split("#", 1)[0].strip() if len(toks) > 1 else ""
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
                warnings.append(f"ASF line {number}: section {toks[0]!r} ignored")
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
                            f"root order: unknown channel {t!r}; expected TX TY TZ RX RY RZ",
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
                root.position = _numbers(toks[1:], 3, file, number, "root position")
            elif key == "orientation":
                root.orientation = _numbers(toks[1:], 3, file, number, "root orientation")
            else:
                warnings.append(f"ASF line {number}: root key {toks[0]!r} ignored")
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
                        file, f"line {bone['line']}", f"bone name {new_bone.name!r} used twice"
                    )
                bones[new_bone.name] = new_bone
                bone = None
                continue
            if key == "begin":
                raise MotionFormatError(
                    file, f"line {number}", f"bone block from line {bone['line']} has no 'end'"
                )
            if last_key == "limits" and _is_number(toks[0]):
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
        length_multiplier = _number(units["length"], file, ":units", "length")
        if length_multiplier <= 0:
            raise MotionFormatError(file, ":units", "length must be a positive multiplier")
    angle_unit = units.get("angle", "deg").lower()
    if angle_unit in ("degree", "degrees"):
        angle_unit = "deg"
    if angle_unit in ("radian", "radians"):
        angle_unit = "rad"
    if angle_unit not in ("deg", "rad"):
        raise MotionFormatError(file, ":units", f"angle must be deg or rad, got {angle_unit!r}")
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


def _is_frame_number(token: str) -> bool:
    """An AMC frame number: ASCII digits, small enough for an int64."""
    return token.isascii() and token.isdigit() and len(token) <= 15


def _is_number(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def _read_bone_key(
    bone: dict[str, Any], key: str, toks: list[str], file: str, line: int, warnings: list[str]
) -> None:
    if key == "id":
        bone["id"] = int(_number(toks[1], file, line, "id")) if len(toks) == 2 else None
    elif key == "name":
        if len(toks) != 2:
            raise MotionFormatError(file, f"line {line}", "bone name must be one word")
        bone["name"] = toks[1]
    elif key == "direction":
        bone["direction"] = _numbers(toks[1:], 3, file, line, "direction")
    elif key == "length":
        bone["length"] = _numbers(toks[1:], 1, file, line, "length")[0]
    elif key == "axis":
        if len(toks) not in (4, 5):
            raise MotionFormatError(
                file, f"line {line}", "axis needs 3 angles and an axis order, e.g. '0 0 20 XYZ'"
            )
        bone["axis"] = _numbers(toks[1:4], 3, file, line, "axis")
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
                    f"unknown dof {t!r}; expected some of rx ry rz tx ty tz l",
                )
        if len(set(dof)) != len(dof):
            raise MotionFormatError(file, f"line {line}", "dof lists a degree of freedom twice")
        bone["dof"] = dof
    elif key == "limits":
        pass  # limits are not used; their values may continue on the following lines
    elif key not in IGNORED_BONE_KEYS:
        warnings.append(f"ASF line {line}: bone key {toks[0]!r} ignored")


def _finish_bone(bone: dict[str, Any], file: str, line: int, assumptions: list[str]) -> AsfBone:
    where = f"line {bone['line']}"
    for key in ("name", "direction", "length"):
        if key not in bone:
            raise MotionFormatError(file, where, f"bone block has no {key!r}")
    if "axis" not in bone:
        raise MotionFormatError(file, where, f"bone {bone['name']!r} has no 'axis'")
    if "axis_order" not in bone:
        assumptions.append(f"bone {bone['name']!r}: axis gives no order; XYZ assumed")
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
                file, where, f":hierarchy names {parent!r}, which is not a bone in :bonedata"
            )
        for kid in kids:
            if kid not in bones:
                raise MotionFormatError(
                    file, where, f":hierarchy names {kid!r}, which is not a bone in :bonedata"
                )
            if kid in parent_of:
                raise MotionFormatError(
                    file, where, f"bone {kid!r} has two parents ({parent_of[kid]}, {parent})"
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
                raise MotionFormatError(file, where, f":hierarchy has a cycle through {kid!r}")
            reached.add(kid)
            stack.append(kid)
    missing = [b for b in bones if b not in reached]
    if missing:
        raise MotionFormatError(
            file,
            where,
            f"bone {missing[0]!r} is not connected to root in :hierarchy"
            + (f" (nor are {len(missing) - 1} more)" if len(missing) > 1 else ""),
        )
    return children


# ---------------------------------------------------------------------------------------
# Motion (AMC)


@dataclass
class AmcMotion:
    """Values per bone, each ``(n_frames, n_values)`` float64 as written (file units and
    the AMC's angle unit), in the bone's dof order (root: its ``order``)."""

    values: dict[str, np.ndarray]
    n_frames: int
    angle_unit: str  # "deg" or "rad"
    angle_unit_source: str  # ":DEGREES"/":RADIANS" or "ASF"
    fully_specified: bool
    first_frame_number: int
    frame_gaps: int  # how many times a frame number skipped ahead
    samples_per_second: float | None
    warnings: list[str] = field(default_factory=list)


def parse_amc(text: str, file: str, skeleton: AsfSkeleton) -> AmcMotion:
    """Parse the text of an AMC motion file for ``skeleton`` (see the module docstring)."""
    lines = text.split("\n")
    dof_counts = {b.name: len(b.dof) for b in skeleton.bones.values()}
    dof_counts["root"] = len(skeleton.root.order)

    # Header: comments and keywords until the first frame number.
    fully_specified = False
    angle_unit = ""
    samples_per_second: float | None = None
    start = 0
    for start, raw in enumerate(lines):
        toks = raw.split()
        if not toks or toks[0].startswith("#"):
            continue
        keyword = toks[0].upper()
        if keyword == ":FULLY-SPECIFIED":
            fully_specified = True
        elif keyword == ":DEGREES":
            angle_unit = "deg"
        elif keyword == ":RADIANS":
            angle_unit = "rad"
        elif keyword == ":SAMPLES-PER-SECOND" and len(toks) == 2:
            samples_per_second = _number(toks[1], file, start + 1, ":SAMPLES-PER-SECOND")
            if samples_per_second <= 0:
                raise MotionFormatError(
                    file, f"line {start + 1}", ":SAMPLES-PER-SECOND must be positive"
                )
        elif keyword.startswith(":"):
            pass  # other header keywords carry nothing the reader needs
        elif len(toks) == 1 and _is_frame_number(toks[0]):
            break
        else:
            if toks[0] in dof_counts:
                what = f"values of bone {toks[0]!r} before the first frame number"
            else:
                what = (
                    "expected ':FULLY-SPECIFIED', ':DEGREES' or a frame number, got"
                    f" {raw.strip()[:40]!r}"
                )
            raise MotionFormatError(file, f"line {start + 1}", what)
    else:
        if not any(raw.split() for raw in lines):
            raise MotionFormatError(file, "", "empty file; expected an AMC motion file")
        raise MotionFormatError(
            file,
            f"line {len(lines)}",
            "no frames; expected a frame number followed by one line per bone",
        )

    # Body: one pass that files each line's values under its bone.
    rows: dict[str, list[str]] = {b: [] for b in dof_counts}
    row_frames: dict[str, list[int]] = {b: [] for b in dof_counts}
    row_lines: dict[str, list[int]] = {b: [] for b in dof_counts}
    frame_numbers: list[int] = []
    frame_lines: list[int] = []
    frame = -1
    for number, raw in enumerate(lines[start:], start=start + 1):
        parts = raw.split(None, 1)
        if not parts:
            continue
        head = parts[0]
        bone_rows = rows.get(head)
        if bone_rows is not None:
            bone_rows.append(parts[1] if len(parts) > 1 else "")
            row_frames[head].append(frame)
            row_lines[head].append(number)
        elif len(parts) == 1 and _is_frame_number(head):
            frame += 1
            frame_numbers.append(int(head))
            frame_lines.append(number)
        elif head.startswith("#"):
            continue
        elif _is_number(head):
            raise MotionFormatError(
                file,
                f"line {number}",
                f"expected a frame number alone on its line or a bone name, got "
                f"{raw.strip()[:40]!r}",
            )
        else:
            raise MotionFormatError(
                file,
                f"line {number}",
                f"unknown bone {head[:40]!r}: not in the ASF skeleton {skeleton.file}",
            )
    n_frames = frame + 1

    numbers = np.array(frame_numbers)
    steps = np.diff(numbers)
    if (steps <= 0).any():
        k = int(np.argmax(steps <= 0)) + 1
        raise MotionFormatError(
            file,
            f"line {frame_lines[k]}",
            f"frame number {numbers[k]} after {numbers[k - 1]}; expected increasing numbers",
        )

    values: dict[str, np.ndarray] = {}
    notes: list[str] = []
    for bone, count in dof_counts.items():
        frames_of_rows = np.array(row_frames[bone], dtype=np.int64)
        if frames_of_rows.size == 0:
            if count and fully_specified:
                raise MotionFormatError(
                    file,
                    f"line {frame_lines[0]}",
                    f"frame {frame_numbers[0]} has no line for bone {bone!r}; a"
                    " :FULLY-SPECIFIED file gives every bone with dof in every frame",
                )
            values[bone] = np.zeros((n_frames, count))
            if count:
                notes.append(f"bone {bone!r} has no values in the AMC; held at 0")
            continue
        _check_one_row_per_frame(
            frames_of_rows, row_lines[bone], n_frames, frame_numbers, frame_lines, bone, file
        )
        values[bone] = _bone_values(rows[bone], row_lines[bone], count, bone, file)

    return AmcMotion(
        values=values,
        n_frames=n_frames,
        angle_unit=angle_unit or skeleton.angle_unit,
        angle_unit_source={"deg": ":DEGREES", "rad": ":RADIANS"}.get(angle_unit, "ASF"),
        fully_specified=fully_specified,
        first_frame_number=frame_numbers[0],
        frame_gaps=int((steps > 1).sum()),
        samples_per_second=samples_per_second,
        warnings=notes,
    )


def _check_one_row_per_frame(
    frames_of_rows: np.ndarray,
    lines_of_rows: list[int],
    n_frames: int,
    frame_numbers: list[int],
    frame_lines: list[int],
    bone: str,
    file: str,
) -> None:
    """Every frame holds exactly one line for ``bone`` (``frames_of_rows`` is sorted)."""
    if frames_of_rows.size == n_frames and (frames_of_rows == np.arange(n_frames)).all():
        return
    repeated = np.flatnonzero(np.diff(frames_of_rows) == 0)
    present = np.zeros(n_frames, dtype=bool)
    present[frames_of_rows] = True
    missing = np.flatnonzero(~present)
    first_repeat = int(frames_of_rows[repeated[0]]) if repeated.size else n_frames
    first_missing = int(missing[0]) if missing.size else n_frames
    if first_repeat < first_missing:
        line = lines_of_rows[int(repeated[0]) + 1]
        raise MotionFormatError(
            file,
            f"line {line}",
            f"bone {bone!r} appears twice in frame {frame_numbers[first_repeat]}",
        )
    k = first_missing
    truncated = " (the file ends inside this frame)" if k == n_frames - 1 else ""
    raise MotionFormatError(
        file,
        f"line {frame_lines[k]}",
        f"frame {frame_numbers[k]} has no line for bone {bone!r}{truncated}; expected one"
        " line per bone in every frame",
    )


def _bone_values(
    rows: list[str], lines_of_rows: list[int], count: int, bone: str, file: str
) -> np.ndarray:
    """``(n_frames, count)`` float64 values of one bone, parsed by numpy's C parser."""
    if count == 0:
        for text, line in zip(rows, lines_of_rows, strict=True):
            if text.split():
                raise MotionFormatError(
                    file, f"line {line}", f"bone {bone!r} has no dof in the ASF but has values"
                )
        return np.zeros((len(rows), 0))
    try:
        with catch_warnings():
            simplefilter("error")  # e.g. "input contained no data": locate it below
            values = np.loadtxt(rows, dtype=np.float64, ndmin=2, comments="#")
    except (ValueError, Warning):
        raise _locate_row_error(rows, lines_of_rows, count, bone, file) from None
    if values.shape != (len(rows), count):
        raise _locate_row_error(rows, lines_of_rows, count, bone, file)
    bad = ~np.isfinite(values)
    if bad.any():
        row, col = (int(x) for x in np.argwhere(bad)[0])
        raise MotionFormatError(
            file,
            f"line {lines_of_rows[row]}",
            f"value {col + 1} of bone {bone!r} is {values[row, col]}; expected a finite number",
        )
    return values


def _locate_row_error(
    rows: list[str], lines_of_rows: list[int], count: int, bone: str, file: str
) -> MotionFormatError:
    """Find the first bad line of one bone (slow path, only on error)."""
    for text, line in zip(rows, lines_of_rows, strict=True):
        toks = text.split("#", 1)[0].split()
        if len(toks) != count:
            return MotionFormatError(
                file,
                f"line {line}",
                f"bone {bone!r} has {len(toks)} values; the ASF gives it {count} dof",
            )
        for k, tok in enumerate(toks):
            if not _is_number(tok):
                return MotionFormatError(
                    file,
                    f"line {line}",
                    f"value {k + 1} of bone {bone!r}: expected a number, got {tok[:40]!r}",
                )
    return MotionFormatError(file, f"line {lines_of_rows[0]}", f"values of {bone!r} unreadable")


# ---------------------------------------------------------------------------------------
# Kinematics


def fixed_axis_matrices(angles_deg: np.ndarray, axes: str) -> np.ndarray:
    """``(F, k)`` angles in degrees about the fixed axes ``axes`` (e.g. ``"XZ"``), applied
    in the listed order → ``(F, 3, 3)``: ``R = R_axes[-1] @ ... @ R_axes[0]``."""
    n_frames = angles_deg.shape[0]
    if not axes:
        return np.broadcast_to(np.eye(3), (n_frames, 3, 3)).copy()
    return euler_matrices(angles_deg[:, ::-1], axes[::-1])


@dataclass
class PointTree:
    """The Motion's points: root, one per bone (at its start), End Sites at leaf ends."""

    names: list[str]
    parents: list[int]
    bones: list[str]  # the bone each point belongs to ("root" for the root)
    is_end_site: list[bool]


def build_points(skeleton: AsfSkeleton) -> PointTree:
    tree = PointTree(names=[], parents=[], bones=[], is_end_site=[])
    stack: list[tuple[str, int]] = [("root", -1)]
    while stack:
        bone, parent = stack.pop()
        index = len(tree.names)
        tree.names.append(bone)
        tree.parents.append(parent)
        tree.bones.append(bone)
        tree.is_end_site.append(False)
        kids = skeleton.children.get(bone, [])
        if not kids and bone != "root":
            tree.names.append(f"{bone}_end")
            tree.parents.append(index)
            tree.bones.append(bone)
            tree.is_end_site.append(True)
        stack.extend((kid, index) for kid in reversed(kids))
    return tree


def _compute_pose(
    skeleton: AsfSkeleton, motion: AmcMotion, tree: PointTree
) -> tuple[np.ndarray, np.ndarray]:
    """Positions ``(F, P, 3)`` in file units and rotations ``(F, P, 3, 3)``, float64."""
    to_degrees = 180.0 / np.pi
    asf_angle_scale = to_degrees if skeleton.angle_unit == "rad" else 1.0
    amc_angle_scale = to_degrees if motion.angle_unit == "rad" else 1.0
    n_points = len(tree.names)
    root = skeleton.root

    offsets = np.zeros((n_points, 3))
    axis_frames: dict[str, np.ndarray] = {}  # bone -> C
    for p, bone_name in enumerate(tree.bones):
        if bone_name == "root":
            continue
        bone = skeleton.bones[bone_name]
        if tree.is_end_site[p]:
            offsets[p] = bone.direction * bone.length
        else:
            parent_bone = tree.bones[tree.parents[p]]
            if parent_bone != "root":
                parent = skeleton.bones[parent_bone]
                offsets[p] = parent.direction * parent.length
            angles = bone.axis_angles[None, :] * asf_angle_scale
            listed = np.array(["XYZ".index(a) for a in bone.axis_order])
            axis_frames[bone_name] = fixed_axis_matrices(angles[:, listed], bone.axis_order)[0]
    preset_angles = root.orientation[None, :] * asf_angle_scale
    listed = np.array(["XYZ".index(a) for a in root.axis_order])
    root_preset = fixed_axis_matrices(preset_angles[:, listed], root.axis_order)[0]

    translated = any(t in root.order for t in TRANSLATION_DOFS) or bool(root.position.any())
    translated = translated or any(
        d in TRANSLATION_DOFS or d == "l" for b in skeleton.bones.values() for d in b.dof
    )
    n_frames = motion.n_frames
    positions = np.empty((n_frames, n_points, 3))
    rotations = np.empty((n_frames, n_points, 3, 3))
    for start in range(0, n_frames, CHUNK_FRAMES):
        stop = min(start + CHUNK_FRAMES, n_frames)
        f = stop - start
        local = np.empty((f, n_points, 3, 3))
        local[:] = np.eye(3)
        translations = np.zeros((f, n_points, 3)) if translated else None
        for p, bone_name in enumerate(tree.bones):
            if tree.is_end_site[p]:
                continue
            if bone_name == "root":
                dof = root.order
            else:
                dof = skeleton.bones[bone_name].dof
            vals = motion.values[bone_name][start:stop]
            rot_cols = [k for k, d in enumerate(dof) if d in ROTATION_DOFS]
            axes = "".join(dof[k][1].upper() for k in rot_cols)
            rotation = fixed_axis_matrices(vals[:, rot_cols] * amc_angle_scale, axes)
            shift = np.zeros((f, 3))
            for k, d in enumerate(dof):
                if d in TRANSLATION_DOFS:
                    shift[:, TRANSLATION_DOFS.index(d)] = vals[:, k]
            if bone_name == "root":
                local[:, p] = root_preset @ rotation
                if translations is not None:
                    translations[:, p] = root.position + shift
                continue
            frame_c = axis_frames[bone_name]
            local[:, p] = frame_c @ rotation @ frame_c.T
            if translations is not None:
                translations[:, p] += shift @ frame_c.T
                if "l" in dof:
                    stretch = vals[:, dof.index("l"), None] * skeleton.bones[bone_name].direction
                    for q in range(n_points):
                        if tree.parents[q] == p:
                            translations[:, q] += stretch
        pos, rot = forward_kinematics(tree.parents, offsets, local, translations)
        positions[start:stop] = pos
        rotations[start:stop] = rot
    return positions, rotations


# ---------------------------------------------------------------------------------------
# Entry point


def _rotation_sequences_conflict(sequences: list[str]) -> bool:
    """True when two bones rotate about the same pair of axes in opposite sequences."""
    precedes: set[tuple[str, str]] = set()
    for seq in sequences:
        for i, a in enumerate(seq):
            for b in seq[i + 1 :]:
                precedes.add((a, b))
    return any((b, a) in precedes for a, b in precedes)


def read_asf_amc(
    asf_path: str | Path,
    amc_path: str | Path,
    *,
    units: str | None = None,
    name: str | None = None,
    fps: float | None = None,
) -> Motion:
    """Read an Acclaim skeleton (ASF) and motion (AMC) into a :class:`Motion`.

    ``units`` names the unit of the numbers written in the files (``"in"``, ``"cm"``, ...),
    overriding the ASF's ``:units length`` reading. ``name`` is the AMC file's name in
    messages (defaults to its file name). ``fps`` overrides the frame rate (the AMC
    stores none; 120 fps, the CMU rate, is assumed unless the AMC has
    ``:SAMPLES-PER-SECOND``). Positions ``(n_frames, n_points, 3)`` float32 metres, Y up;
    orientations ``(n_frames, n_points, 4)`` float32 global quaternions (x, y, z, w).
    Raises :class:`MotionFormatError` for any bad input.
    """
    asf_file = Path(asf_path).name
    amc_file = name or Path(amc_path).name
    skeleton = parse_asf(_read_text(asf_path, asf_file, "ASF"), asf_file)
    motion = parse_amc(_read_text(amc_path, amc_file, "AMC"), amc_file, skeleton)
    tree = build_points(skeleton)

    assumptions = list(skeleton.assumptions)
    if units is None:
        multiplier = skeleton.length_multiplier
        scale = INCH_IN_METRES / multiplier
        source_units = "in" if multiplier == 1.0 else f"in/{multiplier:g}"
        assumptions.append(
            f"ASF :units length {multiplier:g} read as the Acclaim multiplier to inches: a"
            f" value v is v / {multiplier:g} inches (scale to metres {scale:.6g})"
        )
    else:
        scale = scale_for(units, amc_file)
        source_units = units
        assumptions.append(
            f"units={units!r} given: file values are {units} (ASF :units length ignored)"
        )
    if fps is not None:
        if not (fps > 0 and np.isfinite(fps)):
            raise MotionFormatError(amc_file, "", f"fps must be a positive number, got {fps}")
        frame_rate = float(fps)
    elif motion.samples_per_second is not None:
        frame_rate = motion.samples_per_second
    else:
        frame_rate = DEFAULT_FPS
        assumptions.append(f"AMC stores no frame rate; {DEFAULT_FPS:g} fps assumed (CMU rate)")
    assumptions.append(
        "rotations about fixed axes in the listed order (dof, root order, axis): XYZ is"
        " Rz Ry Rx, the BVH channel order Z Y X; bone rotation G = G_parent C M C^-1"
    )
    if motion.angle_unit_source == "ASF":
        assumptions.append(
            f"AMC has neither :DEGREES nor :RADIANS; the ASF angle unit ({motion.angle_unit})"
            " is used"
        )
    if not motion.fully_specified:
        assumptions.append("AMC is not marked :FULLY-SPECIFIED; values read as absolute")
    if motion.first_frame_number != 0:
        assumptions.append(
            f"AMC frames are numbered from {motion.first_frame_number}; the motion's frame 0"
            " is the first frame in the file"
        )
    warnings = skeleton.warnings + motion.warnings
    if motion.frame_gaps:
        warnings.append(
            f"AMC frame numbers skip ahead {motion.frame_gaps} time(s); frames kept in file"
            " order without filling the gaps"
        )
    root = skeleton.root
    if root.position.any() or root.orientation.any():
        warnings.append(
            "ASF root has a non-zero pre-set position/orientation; applied as a fixed"
            " offset of the whole motion (readers of the format disagree here)"
        )

    positions, rotations = _compute_pose(skeleton, motion, tree)
    quaternions = matrices_to_quaternions(rotations)

    def rotation_axes(dof: list[str]) -> str:
        return "".join(d[1].upper() for d in dof if d in ROTATION_DOFS)

    rotation_orders = {"root": f"dof {rotation_axes(root.order) or '-'}, axis {root.axis_order}"}
    channel_layout = {"root": list(root.order)}
    for bone in skeleton.bones.values():
        rotation_orders[bone.name] = f"dof {rotation_axes(bone.dof) or '-'}, axis {bone.axis_order}"
        if bone.dof:
            channel_layout[bone.name] = list(bone.dof)
    sequences = [rotation_axes(root.order)] + [
        rotation_axes(b.dof) for b in skeleton.bones.values()
    ]

    report = IngestReport(
        format="asf_amc",
        file=amc_file,
        fps=frame_rate,
        n_frames=motion.n_frames,
        n_points=len(tree.names),
        source_units=source_units,
        scale_to_metres=scale,
        up_axis="Y",
        up_axis_source="format",
        rotation_orders=rotation_orders,
        mixed_rotation_orders=_rotation_sequences_conflict(sequences),
        channel_layout=channel_layout,
        missing_share={},
        assumptions=assumptions,
        warnings=warnings,
        extra={
            "asf_file": asf_file,
            "skeleton_name": skeleton.name,
            "asf_version": skeleton.version,
            "n_bones": len(skeleton.bones),
            "units": dict(skeleton.units),
            "length_multiplier": skeleton.length_multiplier,
            "asf_angle_unit": skeleton.angle_unit,
            "amc_angle_unit": motion.angle_unit,
            "fully_specified": motion.fully_specified,
            "first_frame_number": motion.first_frame_number,
            "end_sites": sum(tree.is_end_site),
        },
    )
    return Motion(
        positions=(positions * scale).astype(np.float32),
        orientations=quaternions.astype(np.float32),
        fps=frame_rate,
        names=tuple(tree.names),
        parents=tuple(tree.parents),
        is_end_site=np.array(tree.is_end_site, dtype=bool),
        metadata={"format": "asf_amc", "asf": asf_file, "skeleton": skeleton.name},
        report=report,
    )


__all__ = ["read_asf_amc", "parse_asf", "parse_amc"]

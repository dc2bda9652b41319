"""Acclaim AMC motion files: the values of every bone in every frame.

:func:`parse_amc` reads the text of an AMC for a parsed ASF skeleton into an
:class:`AmcMotion`: per bone, the values of its ``dof`` (root: its ``order``) as written,
in file units and the AMC's angle unit.

The AMC file (most of the data, ~140 000 lines for a CMU take) is parsed with one cheap
Python pass that splits each line into its bone name and the rest; each bone's values
are then converted at once by numpy's C parser (``np.loadtxt`` on the bone's lines).
Per-value Python only runs to locate an error.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from warnings import catch_warnings, simplefilter

import numpy as np

from buyofu.errors import MotionFormatError
from buyofu.readers.acclaim.asf import AsfSkeleton
from buyofu.readers.numbers import first_bad_token, is_number, parse_number, shown

# A gap in the frame numbers may at most add this many frames per frame in the file
# (beyond it the numbers are taken to be wrong rather than the capture to have gaps).
MAX_GAP_RATIO = 2.0


def _is_frame_number(token: str) -> bool:
    """An AMC frame number: ASCII digits, small enough for an int64."""
    return token.isascii() and token.isdigit() and len(token) <= 15


@dataclass
class AmcMotion:
    """Values per bone, each ``(n_frames, n_values)`` float64 as written (file units and
    the AMC's angle unit), in the bone's dof order (root: its ``order``); one row per
    frame in the file, whose number is ``frame_numbers[row]`` (strictly increasing, with
    gaps where frames were dropped)."""

    values: dict[str, np.ndarray]
    n_frames: int  # frames in the file
    angle_unit: str  # "deg" or "rad"
    angle_unit_source: str  # ":DEGREES"/":RADIANS" or "ASF"
    fully_specified: bool
    first_frame_number: int
    frame_gaps: int  # how many times a frame number skipped ahead
    samples_per_second: float | None
    frame_numbers: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    warnings: list[str] = field(default_factory=list)

    @property
    def span(self) -> int:
        """Frames from the first number to the last, gaps included.

        Returns
        -------
        int
            ``last - first + 1`` frame numbers; ``n_frames`` when no numbers are stored.
        """
        if not self.frame_numbers.size:
            return self.n_frames
        return int(self.frame_numbers[-1] - self.frame_numbers[0]) + 1

    @property
    def slots(self) -> np.ndarray:
        """``(n_frames,)`` the frame of the motion each file frame goes to (its number
        minus the first).

        Returns
        -------
        np.ndarray
            ``(n_frames,)`` int64 indices into ``0 .. span - 1``, strictly increasing.
        """
        if not self.frame_numbers.size:
            return np.arange(self.n_frames)
        return self.frame_numbers - self.frame_numbers[0]


def parse_amc(text: str, file: str, skeleton: AsfSkeleton) -> AmcMotion:
    """Parse the text of an AMC motion file for ``skeleton`` (see the module docstring).

    Parameters
    ----------
    text : str
        Whole text of the AMC file.
    file : str
        AMC file name the error messages name.
    skeleton : AsfSkeleton
        Parsed ASF whose bones (and root ``order``) say how many values each line holds.

    Returns
    -------
    AmcMotion
        Values per bone as written, one row per frame in the file; the angle unit is the
        AMC's ``:DEGREES``/``:RADIANS``, else the ASF's.

    Raises
    ------
    MotionFormatError
        For an empty file or one without frames, unknown bones, wrong value counts, bad or
        non-finite numbers, frame numbers not increasing or with too large a gap, a bone
        missing or repeated in a frame.
    """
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
            samples_per_second = parse_number(toks[1], file, start + 1, ":SAMPLES-PER-SECOND")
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
                what = f"values of bone {shown(toks[0])} before the first frame number"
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
        elif is_number(head):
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

    numbers = np.array(frame_numbers, dtype=np.int64)
    steps = np.diff(numbers)
    if (steps <= 0).any():
        k = int(np.argmax(steps <= 0)) + 1
        if steps[k - 1] == 0:
            message = (
                f"frame number {numbers[k]} is given twice (also at line {frame_lines[k - 1]});"
                " expected increasing numbers, each once"
            )
        else:
            message = (
                f"frame number {numbers[k]} after {numbers[k - 1]}; expected increasing numbers"
            )
        raise MotionFormatError(file, f"line {frame_lines[k]}", message)
    span = int(numbers[-1] - numbers[0]) + 1
    if span > MAX_GAP_RATIO * n_frames + 1000:
        k = int(np.argmax(steps)) + 1
        raise MotionFormatError(
            file,
            f"line {frame_lines[k]}",
            f"frame numbers jump from {numbers[k - 1]} to {numbers[k]}; too large a gap to"
            " fill (expected the frames of one take)",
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
                    f"frame {frame_numbers[0]} has no line for bone {shown(bone)}; a"
                    " :FULLY-SPECIFIED file gives every bone with dof in every frame",
                )
            values[bone] = np.zeros((n_frames, count))
            if count:
                notes.append(f"bone {shown(bone)} has no values in the AMC; held at 0")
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
        frame_numbers=numbers,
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
            f"bone {shown(bone)} appears twice in frame {frame_numbers[first_repeat]}",
        )
    k = first_missing
    truncated = " (the file ends inside this frame)" if k == n_frames - 1 else ""
    raise MotionFormatError(
        file,
        f"line {frame_lines[k]}",
        f"frame {frame_numbers[k]} has no line for bone {shown(bone)}{truncated}; expected one"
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
                    file, f"line {line}", f"bone {shown(bone)} has no dof in the ASF but has values"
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
            f"value {col + 1} of bone {shown(bone)} is {values[row, col]}; expected a finite number",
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
                f"bone {shown(bone)} has {len(toks)} values; the ASF gives it {count} dof",
            )
        k = first_bad_token(toks)
        if k is not None:
            return MotionFormatError(
                file,
                f"line {line}",
                f"value {k + 1} of bone {shown(bone)}: expected a number, got {shown(toks[k])}",
            )
    return MotionFormatError(
        file, f"line {lines_of_rows[0]}", f"values of {shown(bone)} unreadable"
    )


__all__ = ["AmcMotion", "parse_amc"]

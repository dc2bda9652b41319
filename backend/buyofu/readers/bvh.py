"""BVH (Biovision hierarchy) reader.

- Rotation order per joint, taken from the order of its rotation channels (files mix
  orders from joint to joint; the report flags it). Any joint may carry 3 or 6 channels
  (or any subset of the six); position channels are applied before rotations.
- End Sites become points (``is_end_site``) for drawing; they are never features.
- Several ROOTs are supported: each is its own tree in one motion.
- CRLF, tabs, scientific notation. ``Frame Time`` gives fps.
- The motion block, most of the file, is parsed vectorised: Apache Arrow's CSV reader
  for the plain one-space layout, numpy's C parser (``np.loadtxt``) for any other
  whitespace; per-line Python only runs to locate an error.
"""

from __future__ import annotations

import io
import mmap
import os
import re
from collections.abc import Callable, Collection
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from buyofu.errors import MotionFormatError
from buyofu.kinematics import (
    Z_UP_TO_Y_UP,
    Z_UP_TO_Y_UP_QUAT,
    chunk_bounds,
    euler_quaternions_sc,
    quat_apply_jm,
    quat_mul_jm,
)
from buyofu.motion import IngestReport, Motion
from buyofu.readers.numbers import (
    FPS_MAX,
    FPS_MIN,
    check_fps,
    first_bad_token,
    parse_number,
    shown,
)
from buyofu.readers.units import guess_units_from_extent, parse_up_axis, scale_for

VALID_CHANNELS = {
    "xposition": "Xposition",
    "yposition": "Yposition",
    "zposition": "Zposition",
    "xrotation": "Xrotation",
    "yrotation": "Yrotation",
    "zrotation": "Zrotation",
}

# Frames are converted in chunks so memory stays near the size of the parsed numbers
# (the same numbers at any chunk size: every step is per frame). Not a power of two: at
# 16384 frames every row of a chunk's (joints, 3 or 4, frames) float32 buffers starts a
# multiple of 64 KiB from the others, the rows an operation reads at once fall in the same
# cache sets, and the kinematics of the 10-minute take took 0.13-0.15 s instead of
# 0.10-0.11 s at 16000 or 16400 (bench/bench_core.py, 2026-12-22). 16000 frames (a
# joint's (4, frames) buffer is 250 KB) read faster than 8192 (more numpy calls) and
# than 36000 or 72000 (more memory, more page faults in a fresh process).
CHUNK_FRAMES = 16000


@dataclass
class BvhJoint:
    name: str
    parent: int
    offset: np.ndarray
    channels: list[str] = field(default_factory=list)
    end_site: bool = False
    line: int = 0

    @property
    def rotation_order(self) -> str:
        """The axes of the joint's rotation channels, in channel order.

        Returns
        -------
        str
            E.g. ``"ZXY"`` for ``Zrotation Xrotation Yrotation``; ``""`` without rotation
            channels.
        """
        return "".join(c[0] for c in self.channels if c.endswith("rotation"))


@dataclass
class BvhHierarchy:
    joints: list[BvhJoint]
    motion_line: int  # 1-based line of the first frame
    n_frames: int
    frame_time: float
    motion_offset: int  # byte offset of the first frame


class _Lines:
    """Tokenised lines of the hierarchy, with 1-based line numbers for messages."""

    def __init__(self, text: str, file: str) -> None:
        self.lines = text.split("\n")
        self.i = 0
        self.file = file

    def next_tokens(self) -> tuple[int, list[str]]:
        while self.i < len(self.lines):
            toks = self.lines[self.i].split()
            self.i += 1
            if toks:
                return self.i, toks
        raise MotionFormatError(self.file, f"line {self.i}", "unexpected end of file in HIERARCHY")


def parse_hierarchy(data: bytes | mmap.mmap, file: str) -> BvhHierarchy:
    """Parse everything up to the first frame. ``data`` is the whole file (bytes, or a
    read-only mmap: only its first pages are read here).

    Parameters
    ----------
    data : bytes or mmap.mmap
        The whole BVH file.
    file : str
        File name the error messages name.

    Returns
    -------
    BvhHierarchy
        Joints in file order (End Sites included), the declared frame count and
        ``Frame Time`` (seconds), and where the first frame starts (line and byte offset).

    Raises
    ------
    MotionFormatError
        For an empty or binary file, a malformed HIERARCHY (unbalanced braces, bad
        ``OFFSET`` or ``CHANNELS``, no ROOT), a missing ``MOTION``, ``Frames:`` or
        ``Frame Time:``, a frame count below 1 or a ``Frame Time`` outside 1e-4-1 s.
    """
    m = re.search(rb"^[ \t]*MOTION[ \t]*\r?$", data, flags=re.MULTILINE)
    if not data[:4096].strip() and not data[:].strip():  # the whole file only if its head is blank
        raise MotionFormatError(file, "", "empty file; expected a BVH starting with HIERARCHY")
    nul = data.find(b"\x00", 0, 4096)
    if nul >= 0:
        raise MotionFormatError(file, f"byte {nul}", "binary data: not a text file; expected a BVH")
    head_end = m.start() if m else len(data)
    try:
        # utf-8-sig: a byte order mark, as some Windows tools write, is not text
        head = data[:head_end].decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise MotionFormatError(
            file, f"byte {exc.start}", "not a text file; expected a BVH starting with HIERARCHY"
        ) from None
    lines = _Lines(head, file)
    ln, toks = lines.next_tokens()
    if toks[0].upper() != "HIERARCHY":
        raise MotionFormatError(file, f"line {ln}", f"expected HIERARCHY, got {toks[0][:40]!r}")
    joints: list[BvhJoint] = []
    stack: list[int] = []  # open joints
    pending: BvhJoint | None = None
    named: dict[str, int] = {}  # joint name: its line
    while True:
        if lines.i >= len(lines.lines) or not any(s.strip() for s in lines.lines[lines.i :]):
            break
        ln, toks = lines.next_tokens()
        key = toks[0].upper()
        if key in ("ROOT", "JOINT"):
            if key == "JOINT" and not stack:
                raise MotionFormatError(file, f"line {ln}", "JOINT outside any ROOT")
            if key == "ROOT" and stack:
                raise MotionFormatError(file, f"line {ln}", "ROOT inside another joint")
            name = " ".join(toks[1:]) or f"joint{len(joints)}"
            if name in named:
                raise MotionFormatError(
                    file,
                    f"line {ln}",
                    f"joint name {name!r} is used twice (first at line {named[name]}):"
                    " joints are told apart by name",
                )
            named[name] = ln
            pending = BvhJoint(name, stack[-1] if stack else -1, np.zeros(3), line=ln)
        elif key == "END":
            if not stack:
                raise MotionFormatError(file, f"line {ln}", "End Site outside any joint")
            parent = joints[stack[-1]]
            pending = BvhJoint(f"{parent.name}_end", stack[-1], np.zeros(3), end_site=True, line=ln)
        elif key == "{":
            if pending is None:
                raise MotionFormatError(file, f"line {ln}", "'{' without ROOT, JOINT or End Site")
            joints.append(pending)
            stack.append(len(joints) - 1)
            pending = None
        elif key == "}":
            if not stack:
                raise MotionFormatError(file, f"line {ln}", "unbalanced '}'")
            stack.pop()
        elif key == "OFFSET":
            if not stack:
                raise MotionFormatError(file, f"line {ln}", "OFFSET outside a joint")
            if len(toks) != 4:
                raise MotionFormatError(
                    file, f"line {ln}", f"OFFSET needs 3 numbers, got {len(toks) - 1}"
                )
            joints[stack[-1]].offset = np.array(
                [parse_number(t, file, ln, "OFFSET") for t in toks[1:]]
            )
        elif key == "CHANNELS":
            if not stack or joints[stack[-1]].end_site:
                raise MotionFormatError(file, f"line {ln}", "CHANNELS outside a joint")
            try:
                count = int(toks[1])
            except (IndexError, ValueError):
                raise MotionFormatError(file, f"line {ln}", "CHANNELS needs a count") from None
            names = toks[2:]
            if count != len(names) or not 1 <= count <= 6:
                raise MotionFormatError(
                    file, f"line {ln}", f"CHANNELS declares {count} channels but names {len(names)}"
                )
            chans = []
            for c in names:
                canon = VALID_CHANNELS.get(c.lower())
                if canon is None:
                    raise MotionFormatError(file, f"line {ln}", f"unknown channel {c[:40]!r}")
                chans.append(canon)
            if len(set(chans)) != len(chans):
                raise MotionFormatError(file, f"line {ln}", "a channel is listed twice")
            joints[stack[-1]].channels = chans
        else:
            raise MotionFormatError(file, f"line {ln}", f"unexpected {toks[0][:40]!r} in HIERARCHY")
    if stack:
        # the open joint that holds the missing '}' (a '}' lost inside it closed a child
        # in its place, so the innermost still open is as near as the file lets one say)
        inner = joints[stack[-1]]
        what = (
            f"the End Site of {joints[inner.parent].name!r}"
            if inner.end_site
            else f"joint {inner.name!r}"
        )
        raise MotionFormatError(
            file,
            f"line {lines.i}",
            f"HIERARCHY ends with {len(stack)} '}}' missing: the innermost block still open"
            f" is {what} (opened at line {inner.line})",
        )
    if not joints:
        raise MotionFormatError(file, "line 1", "HIERARCHY has no ROOT")
    if m is None:
        raise MotionFormatError(file, f"line {len(lines.lines)}", "no MOTION section")
    # MOTION header: the next two non-empty lines are Frames and Frame Time.
    line_no = data[: m.start()].count(b"\n") + 1  # the MOTION line (a slice: data may be an mmap)
    pos = data.find(b"\n", m.start())
    pos = len(data) if pos < 0 else pos + 1
    n_frames = None
    frame_time = None
    header_lines = 0
    while header_lines < 2 and pos < len(data):
        end = data.find(b"\n", pos)
        end = len(data) if end < 0 else end
        line_no += 1
        line = " ".join(data[pos:end].decode("utf-8", "replace").split())
        pos = end + 1
        if not line:
            continue
        header_lines += 1
        low = line.lower()
        if low.startswith("frames:"):
            try:
                n_frames = int(line.split(":", 1)[1])
            except ValueError:
                raise MotionFormatError(
                    file, f"line {line_no}", f"bad frame count {line[:40]!r}"
                ) from None
        elif low.startswith("frame time:"):
            frame_time = parse_number(line.split(":", 1)[1].strip(), file, line_no, "Frame Time")
        else:
            raise MotionFormatError(
                file, f"line {line_no}", f"expected 'Frames:' and 'Frame Time:', got {line[:40]!r}"
            )
    motion_line = line_no
    if n_frames is None or frame_time is None:
        raise MotionFormatError(
            file, f"line {motion_line}", "MOTION needs 'Frames:' and 'Frame Time:'"
        )
    if n_frames <= 0:
        raise MotionFormatError(
            file, f"line {motion_line - 1}", f"{n_frames} frames; a capture needs at least one"
        )
    if not 1 / FPS_MAX <= frame_time <= 1 / FPS_MIN:  # also NaN
        raise MotionFormatError(
            file,
            f"line {motion_line}",
            f"Frame Time must be a positive number of seconds from {1 / FPS_MAX:g} to"
            f" {1 / FPS_MIN:g} ({FPS_MIN:g} to {FPS_MAX:g} frames per second), got {frame_time}",
        )
    return BvhHierarchy(joints, motion_line + 1, n_frames, frame_time, min(pos, len(data)))


def _parse_motion_block(
    data: bytes | mmap.mmap,
    h: BvhHierarchy,
    file: str,
    source: str | None = None,
    columns: list[int] | None = None,
) -> tuple[np.ndarray, str, str | None]:
    """``(n_channels, n_frames)`` float32, channel-major, from the motion block, the
    name of the parser that read it (``"pyarrow"`` or ``"loadtxt"``), and a warning
    when the file holds more after the frames ``Frames:`` declares (they are not
    read; None when it holds nothing more). ``data`` is the
    whole file (bytes or a read-only mmap); ``source``, when given, is the path of the
    file ``data`` maps. ``columns`` (increasing channel indices), when given: only those
    channels, in that order, ``(len(columns), n_frames)``; Arrow then splits every row
    into its fields (a row of the wrong length is still refused) but converts only
    those to numbers, so a bad number in another channel goes unseen.

    The common layout (one space between numbers, nothing else on a line) goes through
    Arrow's CSV reader, which rounds each number straight to float32, on every core
    (``loadtxt`` rounds through float64, so a token with more than 8 significant digits
    can differ by one float32 step between the two).
    Anything else, or any error there, goes through numpy's ``loadtxt``, which takes any
    whitespace and whose failures are then located line by line.
    """
    n_channels = sum(len(j.channels) for j in h.joints)
    if n_channels == 0:
        raise MotionFormatError(file, "HIERARCHY", "no joint has CHANNELS")
    parser = "pyarrow"
    fast = _parse_fast(data, h, n_channels, source, columns)
    if fast is not None:
        values, rows_in_file = fast
        extra = rows_in_file - h.n_frames
        beyond = None
        if extra > 0:
            beyond = (
                f"the file holds {extra} more frame{'s' if extra > 1 else ''} after the"
                f" {h.n_frames} that 'Frames:' declares; they were not read"
            )
    else:
        parser = "loadtxt"
        body = data[h.motion_offset :]
        values = _parse_loadtxt(body, h, n_channels, file)
        if columns is not None:
            values = values[columns]
        beyond = _lines_beyond(body, h) if values.shape[1] >= h.n_frames else None
    n_rows = values.shape[1]
    if n_rows < h.n_frames:
        raise MotionFormatError(
            file,
            f"line {h.motion_line + n_rows}",
            f"'Frames: {h.n_frames}' declared but the file holds {n_rows} frames",
        )
    with np.errstate(over="ignore", invalid="ignore"):
        # a NaN or an inf makes the sum NaN or inf (and so may an overflow: then look):
        # one pass over the block, without a mask the size of the block
        total = values.sum()
    bad = np.zeros((0, 0), dtype=bool) if np.isfinite(total) else ~np.isfinite(values)
    if bad.any():
        row, col = (int(x) for x in np.argwhere(bad.T)[0])
        channel = col if columns is None else columns[col]
        raise MotionFormatError(
            file,
            f"line {h.motion_line + row}",
            f"value {channel + 1} of frame {row} is {values[col, row]}; expected a finite number",
        )
    return values, parser, beyond


def _lines_beyond(body: bytes | mmap.mmap, h: BvhHierarchy) -> str | None:
    """The warning for lines after the declared frames (``loadtxt`` stops reading there):
    None when only blank lines follow them. Slow path only (a line at a time)."""
    rows = 0
    first = None
    more = 0
    for k, raw in enumerate(io.BytesIO(body)):
        if not raw.strip():
            continue
        if rows < h.n_frames:
            rows += 1
            continue
        more += 1
        if first is None:
            first = h.motion_line + k
    if not more:
        return None
    return (
        f"the file holds {more} more line{'s' if more > 1 else ''} from line {first} on,"
        f" after the {h.n_frames}"
        " frames that 'Frames:' declares; they were not read"
    )


def _parse_fast(
    data: bytes | mmap.mmap,
    h: BvhHierarchy,
    n_channels: int,
    source: str | None = None,
    columns: list[int] | None = None,
) -> tuple[np.ndarray, int] | None:
    """The fast path (Apache Arrow's CSV reader): the block's first ``n_frames`` rows
    and how many rows it holds, or None when the block is not in the plain layout or
    anything in it is unexpected; the caller then reads it with ``loadtxt``.

    Arrow reads the motion block in place: a zero-copy view of the bytes or of the
    mapped file from the first frame on (the file is never copied into Python's
    memory), on every core. ``source`` (the mapped file's path) is not needed: it is
    kept so callers need not know which reader runs."""
    del source
    head = data[h.motion_offset : h.motion_offset + 4096]
    first = head.split(b"\n", 1)[0].rstrip(b"\r")
    if b"\t" in head or b"  " in head or not first or first[:1] == b" " or first[-1:] == b" ":
        return None
    try:
        import pyarrow as pa
        import pyarrow.csv as pa_csv
    except ImportError:  # pragma: no cover - a dependency; loadtxt still reads the file
        return None
    names = [str(i) for i in range(n_channels)]
    wanted = names if columns is None else [names[c] for c in columns]
    try:
        table = pa_csv.read_csv(
            pa.BufferReader(pa.py_buffer(data).slice(h.motion_offset)),
            read_options=pa_csv.ReadOptions(column_names=names, block_size=1 << 22),
            parse_options=pa_csv.ParseOptions(
                delimiter=" ", quote_char=False, double_quote=False, escape_char=False
            ),
            convert_options=pa_csv.ConvertOptions(
                column_types=dict.fromkeys(wanted, pa.float32()),
                include_columns=wanted,
                strings_can_be_null=False,
                quoted_strings_can_be_null=False,
            ),
        )
    except (pa.ArrowException, ValueError, OverflowError):
        return None
    values = _channel_major(table, h.n_frames)
    return None if values is None else (values, int(table.num_rows))


def _channel_major(table: Any, n_frames: int) -> np.ndarray | None:
    """The first ``n_frames`` rows of an Arrow table of float32 columns as one
    ``(n_channels, rows)`` float32 array, or None when a value is missing (a short row
    or an empty field: ``loadtxt`` then says where)."""
    n_rows = min(table.num_rows, n_frames)
    out = np.empty((table.num_columns, n_rows), dtype=np.float32)
    for i, column in enumerate(table.columns):
        if column.null_count:
            return None
        row = 0
        for chunk in column.chunks:
            if row >= n_rows:
                break
            values = chunk.to_numpy(zero_copy_only=True)[: n_rows - row]
            out[i, row : row + len(values)] = values
            row += len(values)
    return out


def _parse_loadtxt(body: bytes, h: BvhHierarchy, n_channels: int, file: str) -> np.ndarray:
    # Memory stays bounded by the file's real size, whatever 'Frames:' declares: a frame
    # needs at least two bytes per channel ("0 "), so no more rows can be in the file.
    possible_rows = len(body) // (2 * n_channels) + 1
    try:
        values = np.loadtxt(
            io.BytesIO(body),
            dtype=np.float64,
            ndmin=2,
            max_rows=min(h.n_frames, possible_rows),
            comments=None,
        )
    except ValueError as exc:
        raise _locate_motion_error(body, h, n_channels, file, str(exc)) from None
    if values.shape[0] and values.shape[1] != n_channels:
        raise MotionFormatError(
            file,
            f"line {h.motion_line}",
            f"frames have {values.shape[1]} values; the HIERARCHY declares {n_channels} channels",
        )
    with np.errstate(over="ignore"):  # beyond float32: inf, reported by the finiteness check
        return np.ascontiguousarray(values.T, dtype=np.float32)


def _locate_motion_error(
    body: bytes, h: BvhHierarchy, n_channels: int, file: str, msg: str
) -> MotionFormatError:
    """Find the first bad motion line (slow path, only on error)."""
    row = 0
    for k, raw in enumerate(io.BytesIO(body)):
        if row >= h.n_frames:
            break
        toks = raw.split()
        if not toks:
            continue
        line = f"line {h.motion_line + k}"
        if len(toks) != n_channels:
            return MotionFormatError(
                file, line, f"frame {row} has {len(toks)} values; expected {n_channels} channels"
            )
        c = first_bad_token(toks)
        if c is not None:
            return MotionFormatError(
                file,
                line,
                f"value {c + 1} of frame {row}: expected a number, got {shown(toks[c])}",
            )
        row += 1
    return MotionFormatError(file, f"line {h.motion_line}", f"motion data unreadable ({msg[:120]})")


def read_bvh(
    path: str | Path,
    *,
    units: str | None = None,
    up_axis: str | None = None,
    fps: float | None = None,
    name: str | None = None,
    points: Callable[[Motion], Collection[str]] | None = None,
) -> Motion:
    """Read a BVH file into a :class:`Motion` (metres, Y up).

    ``units`` names the unit of the file's numbers (BVH has none: guessed from the rest
    pose otherwise); ``up_axis`` (``"Y"``, the BVH convention, or ``"Z"``) the file's
    vertical axis, rotated into Y up; ``fps`` replaces the ``Frame Time`` rate.
    ``points`` (see :func:`parse_bvh`) limits the kinematics to the joints a caller needs.

    Parameters
    ----------
    path : str or Path
        BVH file to read (memory-mapped when possible).
    units : str, optional
        Length unit of the file's numbers; None guesses it from the rest pose's largest
        extent (:func:`~buyofu.readers.units.guess_units_from_extent`).
    up_axis : str, optional
        ``"Y"`` or ``"Z"``; None means Y.
    fps : float, optional
        Frame rate, frames per second; None takes ``1 / Frame Time``, snapped to a whole
        rate within 0.01 %.
    name : str, optional
        File name for messages and the report; default ``path``'s name.
    points : callable, optional
        As in :func:`parse_bvh`; None computes every joint.

    Returns
    -------
    Motion
        As :func:`parse_bvh` returns it.

    Raises
    ------
    MotionFormatError
        When the file cannot be read, or for any bad input (see :func:`parse_bvh`).
    """
    file = name or Path(path).name
    try:
        with open(path, "rb") as f:
            try:
                # mapped, not read: the hierarchy is parsed from the first pages and
                # Arrow reads the motion block from the mapping in place (an empty file or
                # one that cannot be mapped is read instead)
                mapped = mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ)
            except (OSError, ValueError):
                mapped = None
            if mapped is None:
                data = f.read()
    except OSError as exc:
        raise MotionFormatError(file, "", f"cannot read file ({exc.strerror})") from None
    if mapped is None:
        return parse_bvh(data, file, units=units, up_axis=up_axis, fps=fps, points=points)
    try:
        return _parse_bvh(
            mapped, file, os.fsdecode(path), units=units, up_axis=up_axis, fps=fps, points=points
        )
    finally:
        _close_map(mapped)


def _close_map(mapped: mmap.mmap) -> None:
    """Close the file's map, unless a view of it is still held: Arrow's read-ahead can
    release its view of the buffer a moment after ``read_csv`` returned (in the web
    process, 1 read in some 30 then failed with ``BufferError``). The view holds the
    map, so the map is unmapped, and its file closed, when that view is released."""
    try:
        mapped.close()
    except BufferError:
        pass


def parse_bvh(
    data: bytes,
    file: str,
    *,
    units: str | None = None,
    up_axis: str | None = None,
    fps: float | None = None,
    points: Callable[[Motion], Collection[str]] | None = None,
) -> Motion:
    """Parse BVH bytes (the whole file) into a :class:`Motion`; ``file`` names it in errors.

    ``points``, when given, is called once with the skeleton (a :class:`Motion` of every
    joint and End Site, with no frames) and returns the names of the joints the caller
    needs: only those and their ancestors go through the forward kinematics and are in
    the returned motion (in file order, parents remapped). Their positions and
    orientations are the same numbers as in a full read; the ingest report still
    describes the whole file. Only their channels are converted to numbers (every row is
    still split into its fields and its length checked), so a bad number in a channel
    of another joint is not seen; and the motion's arrays are views of joint-major
    buffers, not C-contiguous (a full read's are). ``buyofu segment`` uses it to skip
    fingers, toes and End Sites; the service and the viewer read every joint.

    Parameters
    ----------
    data : bytes
        The whole BVH file.
    file : str
        File name for messages and the report.
    units : str, optional
        Length unit of the file's numbers; None guesses it from the rest pose's largest
        extent (:func:`~buyofu.readers.units.guess_units_from_extent`).
    up_axis : str, optional
        ``"Y"`` or ``"Z"``; None means Y.
    fps : float, optional
        Frame rate, frames per second; None takes ``1 / Frame Time``, snapped to a whole
        rate within 0.01 %.
    points : callable, optional
        Called with the skeleton, returns joint names to keep; unknown names are ignored,
        and when none is known every joint is kept. None keeps every joint.

    Returns
    -------
    Motion
        ``Frames:`` frames at the file's (or the given) rate: positions ``(n_frames,
        n_points, 3)`` float32 metres, Y up; orientations ``(n_frames, n_points, 4)``
        float32 global quaternions (x, y, z, w) with w >= 0; with its
        :class:`~buyofu.motion.IngestReport` (format ``"bvh"``). Rows past ``Frames:``
        are ignored.

    Raises
    ------
    MotionFormatError
        For a bad hierarchy or header (:func:`parse_hierarchy`), a motion block with too
        few frames or rows of the wrong length, a value that is not a finite number, bad
        ``units``/``up_axis``/``fps``, or offsets and positions beyond the float32 range.
    """
    return _parse_bvh(data, file, None, units=units, up_axis=up_axis, fps=fps, points=points)


def _parse_bvh(
    data: bytes | mmap.mmap,
    file: str,
    source: str | None,
    *,
    units: str | None,
    up_axis: str | None,
    fps: float | None,
    points: Callable[[Motion], Collection[str]] | None,
) -> Motion:
    """:func:`parse_bvh` of the bytes or the mmap ``data``, of the file ``source`` if given."""
    up = "Y" if up_axis is None else parse_up_axis(up_axis, file)
    rate = None if fps is None else check_fps(fps, file)
    h = parse_hierarchy(data, file)
    joints = h.joints
    n_frames = h.n_frames
    n_joints = len(joints)
    keep = list(range(n_joints)) if points is None else _kept_joints(h, points)
    # Column index of every channel.
    col = 0
    rot_cols: list[list[int]] = []
    pos_cols: list[list[int | None]] = []
    for j in joints:
        rc: list[int] = []
        pc: list[int | None] = [None, None, None]
        for c in j.channels:
            if c.endswith("rotation"):
                rc.append(col)
            else:
                pc["XYZ".index(c[0])] = col
            col += 1
        rot_cols.append(rc)
        pos_cols.append(pc)
    n_channels = col
    # only the kept joints' channels are read as numbers: their rows in ``values``
    columns: list[int] | None = sorted(
        c for k in keep for c in [*rot_cols[k], *pos_cols[k]] if c is not None
    )
    if not columns or len(columns) == n_channels:
        columns = None  # every channel (or none: Arrow then reads all)
    values, parser, beyond = _parse_motion_block(data, h, file, source, columns)
    if columns is not None:
        row_in = {c: i for i, c in enumerate(columns)}
        kept = set(keep)
        rot_cols = [[row_in[c] for c in rc] if k in kept else [] for k, rc in enumerate(rot_cols)]
        pos_cols = [
            [None if c is None else row_in[c] for c in pc] if k in kept else [None, None, None]
            for k, pc in enumerate(pos_cols)
        ]
    parents = [j.parent for j in joints]
    offsets = np.array([j.offset for j in joints])
    with np.errstate(over="ignore"):  # beyond float32: inf, refused here
        offsets32 = offsets.astype(np.float32)
    too_large = ~np.isfinite(offsets32).all(axis=1)
    if too_large.any():
        j = joints[int(np.argmax(too_large))]
        raise MotionFormatError(
            file, f"line {j.line}", f"OFFSET of {j.name!r} is beyond the float32 range (3.4e38)"
        )
    slot = {k: i for i, k in enumerate(keep)}  # a kept joint's index in the motion

    # Units: BVH has none; guess from the rest pose's largest extent, unless given (the
    # extent along Y alone is the depth of a Z-up figure, 10 or 100 times too small).
    rest = np.zeros((n_joints, 3))  # the rest pose: offsets added along each chain
    for k, p in enumerate(parents):
        rest[k] = offsets[k] + (rest[p] if p >= 0 else 0.0)
    extents = np.ptp(rest, axis=0) if n_joints > 1 else np.zeros(3)
    widest = int(np.argmax(extents))
    assumptions: list[str] = []
    warnings: list[str] = [] if beyond is None else [beyond]
    if units is None:
        src_units = guess_units_from_extent(float(extents[widest]))
        assumptions.append(
            f"BVH has no unit; the rest pose's largest extent, {extents[widest]:.3g} along"
            f" {'XYZ'[widest]}, read as {src_units}"
        )
    else:
        src_units = units
    scale = scale_for(src_units, file)
    if up_axis is None:
        assumptions.append("BVH does not say which axis is up; Y up (the BVH convention)")
        if extents[2] > 2 * extents[1]:
            warnings.append(
                f"the rest pose is {extents[2] / max(extents[1], 1e-12):.3g} times longer"
                " along Z than along Y: if the file is Z up, give up_axis Z (--up Z)"
            )
    # A Z-up file: its roots are turned into Y up, and every joint rides on them.
    world = Z_UP_TO_Y_UP.astype(np.float32) if up == "Z" else None
    world_q = Z_UP_TO_Y_UP_QUAT.astype(np.float32)[:, None]
    world_q_inv = world_q * np.array([[-1.0], [-1.0], [-1.0], [1.0]], dtype=np.float32)

    n_kept = len(keep)
    # The kinematics run on joint-major buffers, (joints, 3 or 4, frames). A subset read
    # (for the segmentation, which takes each point's rows out once) computes every chunk
    # in place in buffers of the whole take and returns their transposed views: no
    # transposed copy. A full read (stored by the service) computes each chunk in a
    # buffer of its own and copies it into the frame-major, C-contiguous motion, so its
    # peak memory stays one take's arrays and a chunk. In the whole-take buffers a row
    # length that is a multiple of 1 KiB is padded: rows a multiple of 64 KiB apart fall
    # in the same cache sets (CHUNK_FRAMES's note).
    in_place = points is not None
    if in_place:
        stride = n_frames if (n_frames * 4) % 1024 else n_frames + 16
        pos_all = np.empty((n_kept, 3, stride), dtype=np.float32)[:, :, :n_frames]
        ori_all = np.empty((n_kept, 4, stride), dtype=np.float32)[:, :, :n_frames]
        positions, orientations = pos_all.transpose(2, 0, 1), ori_all.transpose(2, 0, 1)
    else:
        positions = np.empty((n_frames, n_kept, 3), dtype=np.float32)
        orientations = np.empty((n_frames, n_kept, 4), dtype=np.float32)
    # the kept joints' rotation channels, so their half-angle sines and cosines are
    # taken at once
    rot_rows = [c for k in keep for c in rot_cols[k]]
    row_of = {c: i for i, c in enumerate(rot_rows)}
    # Overflow (offsets and positions adding up beyond float32) is refused per chunk.
    with np.errstate(over="ignore", invalid="ignore"):
        for start, stop in _chunks(n_frames):
            # channel-major float32 (the stored Motion is float32, and float32 kinematics
            # halve the memory traffic: positions agree with bvhio to ~1e-6 relative)
            vt = values[:, start:stop]
            f = vt.shape[1]
            half = vt[rot_rows]
            half *= np.float32(np.pi / 360.0)
            sin_half, cos_half = np.sin(half), np.cos(half)
            if in_place:
                pos_jm, ori_jm = pos_all[:, :, start:stop], ori_all[:, :, start:stop]
            else:
                pos_jm = np.empty((n_kept, 3, f), dtype=np.float32)
                ori_jm = np.empty((n_kept, 4, f), dtype=np.float32)
            local_q = np.empty((4, f), dtype=np.float32)
            for s_k, k in enumerate(keep):
                j = joints[k]
                local_t: np.ndarray = offsets32[k]
                if any(c is not None for c in pos_cols[k]):
                    local_t = np.empty((3, f), dtype=np.float32)
                    for axis, pcol in enumerate(pos_cols[k]):
                        # A position channel replaces the offset on that axis (the common
                        # reading: root offsets are 0 and CMU/Mixamo agree).
                        local_t[axis] = offsets32[k][axis] if pcol is None else vt[pcol]
                # a joint's rotation rows are consecutive in rot_rows: slices, not copies
                r0 = row_of[rot_cols[k][0]] if rot_cols[k] else 0
                rows = slice(r0, r0 + len(rot_cols[k]))
                p = parents[k]
                if p < 0:
                    pos_jm[s_k] = local_t[:, None] if local_t.ndim == 1 else local_t
                    if rot_cols[k]:
                        euler_quaternions_sc(
                            sin_half[rows], cos_half[rows], j.rotation_order, out=ori_jm[s_k]
                        )
                    else:
                        ori_jm[s_k] = 0.0
                        ori_jm[s_k, 3] = 1.0
                    if world is not None:
                        pos_jm[s_k] = world @ pos_jm[s_k]
                        ori_jm[s_k] = quat_mul_jm(world_q, ori_jm[s_k].copy())
                    continue
                sp = slot[p]
                np.add(pos_jm[sp], quat_apply_jm(ori_jm[sp], local_t), out=pos_jm[s_k])
                if rot_cols[k]:
                    euler_quaternions_sc(sin_half[rows], cos_half[rows], j.rotation_order, local_q)
                    rot = quat_mul_jm(ori_jm[sp], local_q, out=ori_jm[s_k])
                    # renormalised at every level, so float32 rounding does not pile up
                    rot *= 1.0 / np.sqrt(np.einsum("cf,cf->f", rot, rot))
                else:
                    ori_jm[s_k] = ori_jm[sp]
            if world is not None:
                # W G W^T (kinematics.quaternions_to_y_up): the chain above gave W G, the
                # world turned; turning each body's own axes too makes the orientations
                # those of the same take written Y up (a twist about Y is the heading)
                for s_k in range(n_kept):
                    ori_jm[s_k] = quat_mul_jm(ori_jm[s_k].copy(), world_q_inv)
            pos_jm *= np.float32(scale)
            if not np.isfinite(pos_jm).all():
                _refuse_overflow(pos_jm, start, h, [joints[k] for k in keep], file)
            # stored orientations: w >= 0 (q and -q are the same rotation)
            np.negative(ori_jm, out=ori_jm, where=ori_jm[:, 3:4] < 0)
            if not in_place:  # into the frame-major Motion: one transposed copy
                positions[start:stop] = pos_jm.transpose(2, 0, 1)
                orientations[start:stop] = ori_jm.transpose(2, 0, 1)

    orders = {j.name: j.rotation_order for j in joints if j.rotation_order}
    distinct = sorted(set(orders.values()))
    roots = [j.name for j in joints if j.parent < 0]
    if len(roots) > 1:
        assumptions.append(f"{len(roots)} ROOTs ({', '.join(roots)}): each is its own tree")
    file_fps = _round_fps(1.0 / h.frame_time)
    fps = file_fps if rate is None else rate
    if rate is not None:
        assumptions.append(f"fps {rate:g} given; the file's Frame Time says {file_fps:g}")
    report = IngestReport(
        format="bvh",
        file=file,
        fps=fps,
        n_frames=n_frames,
        n_points=n_joints,
        source_units=src_units,
        scale_to_metres=scale,
        up_axis=up,
        up_axis_source="format" if up_axis is None else "override",
        rotation_orders=orders,
        mixed_rotation_orders=len(distinct) > 1,
        channel_layout={j.name: list(j.channels) for j in joints if j.channels},
        missing_share={},
        assumptions=assumptions,
        warnings=warnings,
        extra={
            "roots": roots,
            "n_channels": n_channels,
            "motion_parser": parser,
            "frame_time": h.frame_time,
            "distinct_rotation_orders": distinct,
            "end_sites": sum(1 for j in joints if j.end_site),
            "rest_extent": [float(e) for e in extents],
            "file_fps": file_fps,
        },
    )
    metadata: dict[str, Any] = {"format": "bvh"}
    if n_kept < n_joints:
        metadata["kinematics_joints"] = n_kept  # the others were not computed
    return Motion(
        positions=positions,
        orientations=orientations,
        fps=fps,
        names=tuple(joints[k].name for k in keep),
        parents=tuple(-1 if parents[k] < 0 else slot[parents[k]] for k in keep),
        is_end_site=np.array([joints[k].end_site for k in keep], dtype=bool),
        metadata=metadata,
        report=report,
    )


def _chunks(n_frames: int) -> list[tuple[int, int]]:
    """``[start, stop)`` of the chunks of :data:`CHUNK_FRAMES` frames
    (:func:`buyofu.kinematics.chunk_bounds`: a last chunk of one frame is joined to the
    one before it, so the numbers do not depend on the chunk size)."""
    return chunk_bounds(n_frames, CHUNK_FRAMES)


def _refuse_overflow(
    pos_jm: np.ndarray, start: int, h: BvhHierarchy, joints: list[BvhJoint], file: str
) -> None:
    """Offsets and positions that add up beyond float32 (every number was finite)."""
    joint, frame = (int(x) for x in np.argwhere(~np.isfinite(pos_jm).all(axis=1))[0])
    raise MotionFormatError(
        file,
        f"line {h.motion_line + start + frame}",
        f"frame {start + frame}: the position of {joints[joint].name!r} is beyond the float32"
        " range (3.4e38); its offsets and position channels add up to more",
    )


def skeleton(h: BvhHierarchy) -> Motion:
    """The joints and End Sites of a hierarchy as a :class:`Motion` with no frames (for
    choosing a part map before the frames are read).

    Parameters
    ----------
    h : BvhHierarchy
        Parsed hierarchy (:func:`parse_hierarchy`).

    Returns
    -------
    Motion
        ``(0, n_joints, 3)`` positions, every joint and End Site in file order; ``fps``
        is ``1 / Frame Time`` snapped to a whole rate as :func:`parse_bvh` does.
    """
    n = len(h.joints)
    return Motion(
        positions=np.zeros((0, n, 3), dtype=np.float32),
        fps=_round_fps(1.0 / h.frame_time),
        names=tuple(j.name for j in h.joints),
        parents=tuple(j.parent for j in h.joints),
        is_end_site=np.array([j.end_site for j in h.joints], dtype=bool),
        metadata={"format": "bvh"},
    )


def _kept_joints(h: BvhHierarchy, points: Callable[[Motion], Collection[str]]) -> list[int]:
    """Indices, in file order, of the joints ``points`` names and of their ancestors."""
    index: dict[str, int] = {}
    for i, j in enumerate(h.joints):
        index.setdefault(j.name, i)
    kept: set[int] = set()
    for name in points(skeleton(h)):
        k = index.get(name, -1)
        while k >= 0 and k not in kept:
            kept.add(k)
            k = h.joints[k].parent
    return sorted(kept) if kept else list(range(len(h.joints)))  # none named: read all


def _round_fps(fps: float) -> float:
    """``Frame Time: 0.00833333`` means 120 fps: snap to a whole rate within 0.01 %."""
    nearest = round(fps)
    if nearest > 0 and abs(fps - nearest) <= 1e-4 * nearest:
        return float(nearest)
    return fps

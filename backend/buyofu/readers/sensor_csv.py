"""Six-DOF sensor CSV reader (magnetic or inertial trackers: a position and three Euler
angles per sensor per frame). The convention is documented in
``docs/formats/sensor_csv.md``; in short::

    # fps: 30
    # units: cm            (m, cm, mm, in; default m)
    # angle: deg           (deg or rad; default deg)
    # euler_order: XYZ     (scipy letters: upper case intrinsic, lower case extrinsic)
    # up: Y                (Y or Z; default Y)
    frame,head.x,head.y,head.z,head.rx,head.ry,head.rz,right_hand.x,...
    0,1.2,160.3,4.5,0.0,12.5,-3.0,...

- ``frame`` and ``time`` (seconds) columns are optional; ``fps`` is required unless a
  ``time`` column gives it. A gap in ``frame`` numbers is filled with missing frames.
- ``<name>.x/.y/.z`` are required per sensor, ``<name>.rx/.ry/.rz`` optional (all three
  or none). ``rx`` is always the angle about X, whatever the order of application.
- An empty cell (or ``nan``) is a missing sample: NaN, counted in the report. A position
  with any of its three cells missing is missing as a whole.
- The data block is parsed vectorised by numpy's C parser (``np.loadtxt``); per-line
  Python only runs to locate an error.
"""

from __future__ import annotations

import difflib
import io
import re
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from buyofu.errors import MotionFormatError
from buyofu.kinematics import quaternions_to_y_up, to_y_up
from buyofu.motion import IngestReport, Motion
from buyofu.readers.marker_maps import role_parents
from buyofu.readers.numbers import check_fps
from buyofu.readers.units import UP_AXES, parse_up_axis, scale_for

HEADER_KEYS = ("fps", "units", "angle", "euler_order", "up")
AXES = ("x", "y", "z", "rx", "ry", "rz")
# A frame-number gap may at most add this many frames per data row (beyond it the
# frame column is taken to be wrong rather than the capture to have gaps).
MAX_GAP_RATIO = 2.0

_EMPTY_MID = re.compile(rb",[ \t]*(?=,|\r?$)", re.MULTILINE)
_EMPTY_FIRST = re.compile(rb"^[ \t]*(?=,)", re.MULTILINE)
_BLANK = re.compile(rb"^[ \t]+(?=\r?$)", re.MULTILINE)
_COMMENT = re.compile(rb"#[^\n]*")
_ANY_DATA = re.compile(rb"^[ \t]*[^#\s]", re.MULTILINE)


@dataclass
class _Column:
    index: int
    name: str  # as written
    sensor: str | None  # None for frame/time
    axis: str  # x, y, z, rx, ry, rz, frame, time


@dataclass
class _Header:
    keys: dict[str, str]
    key_lines: dict[str, int]
    other: dict[str, str]
    header_line: int  # 1-based line of the column row
    body_offset: int  # byte offset of the first line after the column row
    columns: list[_Column]
    n_trailing_empty: int


def _shown(text: str, limit: int = 40) -> str:
    """``text`` quoted for a message, cut to ``limit`` characters (a column row of
    numbers, or a whole line of garbage, is echoed only in part)."""
    return repr(text) if len(text) <= limit else repr(text[:limit]) + "..."


def _err(file: str, line: int | None, message: str, column: int | None = None) -> MotionFormatError:
    where = ""
    if line is not None:
        where = f"line {line}"
        if column is not None:
            where += f", column {column}"
    return MotionFormatError(file, where, message)


def _parse_header(data: bytes, file: str) -> _Header:
    keys: dict[str, str] = {}
    key_lines: dict[str, int] = {}
    other: dict[str, str] = {}
    pos = 0
    line_no = 0
    while pos < len(data):
        end = data.find(b"\n", pos)
        end = len(data) if end < 0 else end
        line_no += 1
        try:
            line = data[pos:end].decode("utf-8").strip()
        except UnicodeDecodeError as exc:
            raise MotionFormatError(
                file, f"line {line_no}", f"not UTF-8 text (byte {pos + exc.start + 1})"
            ) from None
        pos = end + 1
        if not line:
            continue
        if line.startswith("#"):
            text = line[1:].strip()
            if ":" in text:
                key, value = (s.strip() for s in text.split(":", 1))
                low = key.lower()
                if low in HEADER_KEYS:
                    if low in keys:
                        raise _err(file, line_no, f"header key {low!r} given twice")
                    keys[low] = value
                    key_lines[low] = line_no
                elif key:
                    other[key] = value
            continue
        columns, trailing = _parse_columns(line, file, line_no)
        return _Header(keys, key_lines, other, line_no, pos, columns, trailing)
    raise _err(
        file,
        line_no or None,
        "no header row; expected a line of column names such as"
        " 'frame,head.x,head.y,head.z,head.rx,head.ry,head.rz'",
    )


def _parse_columns(line: str, file: str, line_no: int) -> tuple[list[_Column], int]:
    if "," not in line:
        for sep, label in (("\t", "tabs"), (";", "semicolons")):
            if sep in line:
                raise _err(file, line_no, f"columns are separated by {label}; use commas")
    cells = [c.strip() for c in line.split(",")]
    trailing = 0
    while len(cells) > 1 and cells[-1] == "":
        cells.pop()
        trailing += 1
    try:
        float(cells[0])
    except ValueError:
        pass
    else:
        raise _err(
            file,
            line_no,
            "no header row: this line holds numbers; the first non-comment line must name"
            " the columns (frame,head.x,head.y,head.z,...)",
        )
    columns: list[_Column] = []
    seen: dict[str, int] = {}
    for i, cell in enumerate(cells):
        col = i + 1
        if not cell:
            raise _err(file, line_no, "empty column name", col)
        low = cell.lower()
        if low in ("frame", "time"):
            sensor, axis = None, low
        else:
            if "." not in cell:
                raise _err(
                    file,
                    line_no,
                    f"column {_shown(cell)}: expected 'frame', 'time' or '<sensor>.<axis>' with axis"
                    " x, y, z, rx, ry or rz",
                    col,
                )
            sensor, axis = cell.rsplit(".", 1)
            sensor, axis = sensor.strip(), axis.strip().lower()
            if not sensor or axis not in AXES:
                raise _err(
                    file,
                    line_no,
                    f"column {_shown(cell)}: expected '<sensor>.<axis>' with axis x, y, z, rx, ry or rz",
                    col,
                )
        key = f"{sensor}.{axis}" if sensor is not None else axis
        if key in seen:
            raise _err(file, line_no, f"column {_shown(cell)} repeats column {seen[key]}", col)
        seen[key] = col
        columns.append(_Column(i, cell, sensor, axis))
    sensors = list(dict.fromkeys(c.sensor for c in columns if c.sensor is not None))
    if not sensors:
        raise _err(file, line_no, "no sensor columns; expected '<sensor>.x,<sensor>.y,<sensor>.z'")
    for s in sensors:
        have = {c.axis for c in columns if c.sensor == s}
        missing = [a for a in ("x", "y", "z") if a not in have]
        if missing:
            raise _err(
                file,
                line_no,
                f"sensor {_shown(s)} lacks column(s) "
                + ", ".join(f"{s[:40]}.{a}" for a in missing),
            )
        rot = [a for a in ("rx", "ry", "rz") if a in have]
        if rot and len(rot) != 3:
            lack = [a for a in ("rx", "ry", "rz") if a not in have]
            raise _err(
                file,
                line_no,
                f"sensor {_shown(s)} has {', '.join(rot)} but not {', '.join(lack)};"
                " give all three angles or none",
            )
    return columns, trailing


def _data_lines(body: bytes, first_line: int) -> list[int]:
    """1-based file line of every data row of ``body`` (slow path, errors only)."""
    out = []
    for k, raw in enumerate(body.split(b"\n")):
        s = raw.strip()
        if s and not s.startswith(b"#"):
            out.append(first_line + k)
    return out


def _locate_error(
    body: bytes, first_line: int, n_cols: int, names: list[str], file: str, msg: str
) -> MotionFormatError:
    for k, raw in enumerate(body.split(b"\n")):
        text = raw.split(b"#", 1)[0].strip()
        if not text:
            continue
        line = first_line + k
        cells = text.split(b",")
        if len(cells) != n_cols:
            return _err(
                file, line, f"row has {len(cells)} values; the header names {n_cols} columns"
            )
        for c, cell in enumerate(cells):
            tok = cell.strip()
            if not tok:
                continue
            try:
                float(tok)
            except ValueError:
                shown = tok.decode("utf-8", "replace")[:40]
                col_name = names[c] if c < len(names) else "(unnamed)"
                return _err(file, line, f"{col_name}: expected a number, got {shown!r}", c + 1)
    return _err(file, first_line, f"data unreadable ({msg[:120]})")


def _parse_body(data: bytes, h: _Header, file: str) -> np.ndarray:
    body = data[h.body_offset :]
    first_line = h.header_line + 1
    names = [c.name for c in h.columns] + [""] * h.n_trailing_empty
    n_cols = len(names)
    clean = _BLANK.sub(b"", _COMMENT.sub(b"", body))
    if not _ANY_DATA.search(clean):
        raise _err(file, h.header_line, "no data rows after the header row")
    clean = _EMPTY_FIRST.sub(b"nan", _EMPTY_MID.sub(b",nan", clean))
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            values = np.loadtxt(
                io.BytesIO(clean), delimiter=",", comments=None, ndmin=2, dtype=np.float64
            )
    except ValueError as exc:
        raise _locate_error(body, first_line, n_cols, names, file, str(exc)) from None
    if values.shape[0] == 0:
        raise _err(file, h.header_line, "no data rows after the header row")
    if values.shape[1] != n_cols:
        line = _data_lines(body, first_line)[0]
        raise _err(
            file, line, f"rows have {values.shape[1]} values; the header names {n_cols} columns"
        )
    if h.n_trailing_empty:
        extra = values[:, len(h.columns) :]
        if np.isfinite(extra).any():
            row, c = (int(x) for x in np.argwhere(np.isfinite(extra))[0])
            line = _data_lines(body, first_line)[row]
            raise _err(file, line, "a value under an unnamed column", len(h.columns) + c + 1)
        values = values[:, : len(h.columns)]
    inf = np.isinf(values)
    if inf.any():
        row, c = (int(x) for x in np.argwhere(inf)[0])
        line = _data_lines(body, first_line)[row]
        raise _err(file, line, f"{names[c]}: expected a finite number, got {values[row, c]}", c + 1)
    return values


def _close_header_key(key: str) -> str | None:
    """The known header key ``key`` is a slip of: two neighbouring letters swapped (``fsp``,
    which difflib scores 0.67 against ``fps``) or close by difflib (``unit``, ``eular_order``)."""
    for known in HEADER_KEYS:
        if len(key) == len(known) and sorted(key) == sorted(known):
            diff = [i for i in range(len(key)) if key[i] != known[i]]
            if len(diff) == 2 and diff[1] == diff[0] + 1:
                return known
    close = difflib.get_close_matches(key, HEADER_KEYS, n=1, cutoff=0.75)
    return close[0] if close else None


def _header_float(h: _Header, key: str, file: str) -> float:
    text = h.keys[key]
    try:
        value = float(text)
    except ValueError:
        raise _err(
            file, h.key_lines[key], f"{key}: expected a number, got {_shown(text)}"
        ) from None
    if not (np.isfinite(value) and value > 0):
        raise _err(file, h.key_lines[key], f"{key}: expected a positive number, got {_shown(text)}")
    return value


def _euler_order(h: _Header, file: str) -> str:
    order = h.keys.get("euler_order", "XYZ").strip()
    ok = (
        len(order) == 3
        and sorted(order.upper()) == ["X", "Y", "Z"]
        and (order.isupper() or order.islower())
    )
    if not ok:
        raise _err(
            file,
            h.key_lines.get("euler_order"),
            f"euler_order: expected a permutation of XYZ (upper case: intrinsic, lower case:"
            f" extrinsic), got {_shown(order)}",
        )
    return order


def read_sensor_csv(
    path: str | Path,
    *,
    units: str | None = None,
    up_axis: str | None = None,
    fps: float | None = None,
    name: str | None = None,
) -> Motion:
    """Read a six-DOF sensor CSV into a :class:`Motion` (metres, Y up); ``units``,
    ``up_axis`` and ``fps`` override the header (and the time column).

    Parameters
    ----------
    path : str or Path
        Sensor CSV file to read (a UTF-8 byte-order mark is skipped).
    units : str, optional
        Unit of the position columns; None reads the ``units`` key (m when absent).
    up_axis : str, optional
        ``"Y"`` or ``"Z"``; None reads the ``up`` key (Y when absent).
    fps : float, optional
        Frame rate, frames per second; None reads the ``fps`` key, else the median step
        of the ``time`` column.
    name : str, optional
        File name for messages and the report; default ``path``'s name.

    Returns
    -------
    Motion
        One point per sensor, in column order; one frame per frame number from the first
        to the last (gaps NaN), else per data row. Positions ``(n_frames, n_sensors, 3)``
        float32 metres, Y up; orientations ``(n_frames, n_sensors, 4)`` float32
        quaternions (x, y, z, w), NaN for sensors without ``rx/ry/rz``; with its
        :class:`~buyofu.motion.IngestReport` (format ``"sensor_csv"``).

    Raises
    ------
    MotionFormatError
        When the file cannot be read, is empty or not UTF-8, for a header key given twice
        or with a bad value, a bad column row, a cell that is not a number, frame numbers
        or times that do not increase, too large a frame gap, bad ``units``/``up_axis``/
        ``fps``, or no frame rate at all.
    """
    file = name or Path(path).name
    rate = None if fps is None else check_fps(fps, file)
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise MotionFormatError(file, "", f"cannot read file ({exc.strerror})") from None
    if data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]
    if not data.strip():
        raise MotionFormatError(file, "", "empty file; expected a sensor CSV (see sensor_csv.md)")
    h = _parse_header(data, file)
    values = _parse_body(data, h, file)
    assumptions: list[str] = []
    report_warnings: list[str] = []
    for key in h.other:
        close = _close_header_key(key.lower())
        if close:
            report_warnings.append(f"header key {key!r} is not known; did you mean {close!r}?")

    # Units, angles, rotation order, up axis.
    if units is not None:
        src_units = units
        scale = scale_for(units, file, "units")
    elif "units" in h.keys:
        src_units = h.keys["units"]
        scale = scale_for(src_units, file, f"line {h.key_lines['units']}")
    else:
        src_units = "m"
        scale = 1.0
        assumptions.append("no 'units' key; metres (the format's default)")
    angle = h.keys.get("angle", "deg").strip().lower()
    if angle in ("degree", "degrees"):
        angle = "deg"
    if angle in ("radian", "radians"):
        angle = "rad"
    if angle not in ("deg", "rad"):
        raise _err(
            file, h.key_lines.get("angle"), f"angle: expected deg or rad, got {_shown(angle)}"
        )
    order = _euler_order(h, file)
    if "euler_order" not in h.keys:
        assumptions.append(
            "no 'euler_order' key; XYZ (intrinsic) assumed, the format's default. Ascension"
            " (MotionStar, Flock of Birds) and Polhemus angles are azimuth, elevation, roll:"
            " give 'euler_order: ZYX' with azimuth in rz, elevation in ry, roll in rx"
        )
    if up_axis is not None:
        up = parse_up_axis(up_axis, file)
        up_source = "override"
    elif "up" in h.keys:
        up = h.keys["up"].strip().upper().lstrip("+")
        up_source = "parameter"
        if up not in UP_AXES:
            raise _err(file, h.key_lines["up"], f"up: expected Y or Z, got {_shown(h.keys['up'])}")
    else:
        up, up_source = "Y", "assumed"
        assumptions.append("no 'up' key; Y up (the format's default)")

    cols = {(c.sensor, c.axis): c.index for c in h.columns}
    body_first = h.header_line + 1

    def row_line(row: int) -> int:
        return _data_lines(data[h.body_offset :], body_first)[row]

    # Frame numbers and times.
    n_rows = values.shape[0]
    rows = np.arange(n_rows)
    first_frame = 0
    inserted = 0
    frame_col = cols.get((None, "frame"))
    if frame_col is not None:
        frames = values[:, frame_col]
        bad = ~np.isfinite(frames) | (frames != np.round(frames))
        if bad.any():
            row = int(np.flatnonzero(bad)[0])
            raise _err(file, row_line(row), "frame: expected a whole number", frame_col + 1)
        step = np.diff(frames)
        if (step <= 0).any():
            row = int(np.flatnonzero(step <= 0)[0]) + 1
            raise _err(
                file,
                row_line(row),
                f"frame numbers must increase; {frames[row - 1]:.0f} is followed by"
                f" {frames[row]:.0f}",
                frame_col + 1,
            )
        first_frame = int(frames[0])
        span = int(frames[-1] - frames[0]) + 1
        if span > MAX_GAP_RATIO * n_rows + 1000:
            row = int(np.argmax(step)) + 1
            raise _err(
                file,
                row_line(row),
                f"frame numbers jump from {frames[row - 1]:.0f} to {frames[row]:.0f};"
                " too large a gap to fill",
                frame_col + 1,
            )
        rows = (frames - frames[0]).astype(np.int64)
        inserted = span - n_rows
        if inserted:
            report_warnings.append(
                f"{inserted} frame(s) absent from the frame numbers; filled as missing samples"
            )
    n_frames = int(rows[-1]) + 1

    fps_time: float | None = None
    time_col = cols.get((None, "time"))
    if time_col is not None:
        t = values[:, time_col]
        if not np.isfinite(t).all():
            row = int(np.flatnonzero(~np.isfinite(t))[0])
            raise _err(file, row_line(row), "time: a time is required on every row", time_col + 1)
        dt = np.diff(t)
        if (dt <= 0).any():
            row = int(np.flatnonzero(dt <= 0)[0]) + 1
            raise _err(
                file,
                row_line(row),
                f"time must increase; {t[row - 1]:g} is followed by {t[row]:g}",
                time_col + 1,
            )
        if dt.size:
            steps = dt / np.diff(rows)
            med = float(np.median(steps))
            fps_time = 1.0 / med
            if np.max(np.abs(steps - med)) > 0.25 * med:
                report_warnings.append(
                    f"time steps are irregular (median {med:.4g} s, from {steps.min():.4g}"
                    f" to {steps.max():.4g} s); frames are treated as evenly spaced"
                )
    if rate is not None:
        fps = rate
        assumptions.append(f"fps {rate:g} given (overrides the header and the time column)")
    elif "fps" in h.keys:
        fps = _header_float(h, "fps", file)
        check_fps(fps, file, f"line {h.key_lines['fps']}: fps")
        if fps_time is not None and abs(fps_time - fps) > 0.01 * fps:
            report_warnings.append(
                f"the time column gives {fps_time:.4g} fps, the header {fps:g}; used the header"
            )
    elif fps_time is not None:
        fps = check_fps(fps_time, file, "time column (its median step)")
        assumptions.append(f"fps {fps:.6g} from the time column (median step)")
    else:
        raise _err(
            file,
            h.header_line,
            "no frame rate: add a '# fps: 30' line before the header row, or a 'time' column"
            + (" with at least two rows" if time_col is not None else "")
            + next(  # the first slip of 'fps' only
                (
                    f" (the header's {k!r} is not known; did you mean 'fps'?)"
                    for k in h.other
                    if _close_header_key(k.lower()) == "fps"
                ),
                "",
            ),
        )

    # Sensors.
    sensors = list(dict.fromkeys(c.sensor for c in h.columns if c.sensor is not None))
    n_s = len(sensors)
    positions = np.full((n_frames, n_s, 3), np.nan)
    orientations = np.full((n_frames, n_s, 4), np.nan)
    partial_pos = 0
    partial_rot = 0
    layout: dict[str, list[str]] = {}
    orders: dict[str, str] = {}
    col_name = {c.index: c.name for c in h.columns}
    for s_i, s in enumerate(sensors):
        pc = [cols[(s, a)] for a in ("x", "y", "z")]
        p = values[:, pc]
        finite = np.isfinite(p)
        partial_pos += int((finite.any(axis=1) & ~finite.all(axis=1)).sum())
        p[~finite.all(axis=1)] = np.nan
        positions[rows, s_i] = p
        layout[s] = [col_name[c] for c in pc]
        if (s, "rx") in cols:
            by_axis = {a: cols[(s, "r" + a)] for a in "xyz"}
            rc = [by_axis[letter] for letter in order.lower()]
            ang = values[:, rc]
            ok = np.isfinite(ang).all(axis=1)
            partial_rot += int((np.isfinite(ang).any(axis=1) & ~ok).sum())
            q = np.full((n_rows, 4), np.nan)
            if ok.any():
                q[ok] = Rotation.from_euler(order, ang[ok], degrees=angle == "deg").as_quat()
            orientations[rows, s_i] = q
            layout[s] += [col_name[by_axis[a]] for a in "xyz"]
            orders[s] = order
    if partial_pos:
        report_warnings.append(
            f"{partial_pos} position sample(s) had only some of x, y, z; counted as missing"
        )
    if partial_rot:
        report_warnings.append(
            f"{partial_rot} orientation sample(s) had only some of rx, ry, rz; counted as missing"
        )
    positions = to_y_up(positions * scale, up)
    orientations = quaternions_to_y_up(orientations, up)
    missing = np.isnan(positions[..., 0]).mean(axis=0)
    rot_missing = {
        s: float(np.isnan(orientations[:, i, 3]).mean())
        for i, s in enumerate(sensors)
        if s in orders
    }
    header_info: dict[str, Any] = {k: h.keys[k] for k in h.keys}
    report = IngestReport(
        format="sensor_csv",
        file=file,
        fps=fps,
        n_frames=n_frames,
        n_points=n_s,
        source_units=src_units,
        scale_to_metres=scale,
        up_axis=up,
        up_axis_source=up_source,
        rotation_orders=orders,
        mixed_rotation_orders=False,
        channel_layout=layout,
        point_sources={s: list(v) for s, v in layout.items()},
        missing_share={s: float(m) for s, m in zip(sensors, missing, strict=True)},
        assumptions=assumptions,
        warnings=report_warnings,
        extra={
            "first_frame": first_frame,
            "n_rows": n_rows,
            "inserted_frames": inserted,
            "angle": angle,
            "euler_order": order,
            "euler_convention": "intrinsic" if order.isupper() else "extrinsic",
            "orientation_missing_share": rot_missing,
            "header": header_info,
            "metadata": dict(h.other),
            "has_frame_column": frame_col is not None,
            "has_time_column": time_col is not None,
            "fps_from_time": fps_time,
        },
    )
    return Motion(
        positions=positions.astype(np.float32),
        orientations=orientations.astype(np.float32),
        fps=fps,
        names=tuple(sensors),
        parents=role_parents(sensors),
        metadata={"format": "sensor_csv", "first_frame": first_frame, **dict(h.other)},
        report=report,
    )


# --- The shipped example -------------------------------------------------------------

EXAMPLE_SENSORS: tuple[str, ...] = (
    "head",
    "chest",
    "root",
    "right_shoulder",
    "right_elbow",
    "right_hand",
    "left_shoulder",
    "left_elbow",
    "left_hand",
    "right_hip",
    "right_knee",
    "right_foot",
    "left_hip",
    "left_knee",
    "left_foot",
)


def _ease(t: np.ndarray, start: float, end: float) -> np.ndarray:
    """Minimum-jerk 0 → 1 between ``start`` and ``end`` seconds."""
    u = np.clip((t - start) / (end - start), 0.0, 1.0)
    return u**3 * (10 - 15 * u + 6 * u**2)


def _bump(t: np.ndarray, a: float, b: float, c: float, d: float) -> np.ndarray:
    """0 → 1 over ``[a, b]``, hold, 1 → 0 over ``[c, d]``."""
    return _ease(t, a, b) - _ease(t, c, d)


def example_sensor_csv(seconds: float = 6.0, fps: float = 30.0, seed: int = 7) -> str:
    """A deterministic 15-sensor capture: standing, a right-arm forward reach and return,
    a left-arm sideways raise and lower, and a shallow knee bend. Centimetres, degrees,
    intrinsic XYZ Euler angles, Y up, the subject facing +Z (+X is their left).

    Parameters
    ----------
    seconds : float, optional
        Duration in seconds (the movements are timed between 1 and 5.8 s).
    fps : float, optional
        Frame rate of the rows and of the ``# fps`` header, frames per second.
    seed : int, optional
        Seed of the sensor noise (0.5 mm on positions, 0.1 degrees on angles).

    Returns
    -------
    str
        The CSV text: header comments, a ``frame`` column and six columns per sensor
        (:data:`EXAMPLE_SENSORS`), ``round(seconds * fps)`` rows, values to 2 decimals.
    """
    rng = np.random.default_rng(seed)
    n = int(round(seconds * fps))
    t = np.arange(n) / fps

    def rx(a: np.ndarray) -> Rotation:
        return Rotation.from_euler("X", np.asarray(a, dtype=np.float64)[:, None], degrees=True)

    def ry(a: np.ndarray) -> Rotation:
        return Rotation.from_euler("Y", np.asarray(a, dtype=np.float64)[:, None], degrees=True)

    def rz(a: np.ndarray) -> Rotation:
        return Rotation.from_euler("Z", np.asarray(a, dtype=np.float64)[:, None], degrees=True)

    # Joint angles (degrees) over time.
    reach = _bump(t, 1.0, 2.0, 2.6, 3.6)  # right arm forward
    raise_l = _bump(t, 3.2, 4.2, 4.6, 5.6)  # left arm sideways
    bend = _bump(t, 4.0, 4.7, 5.0, 5.8)  # both knees
    r_flex = 85 * reach
    r_elbow = 25 - 20 * reach
    l_abd = 90 * raise_l
    l_elbow = 15 - 5 * raise_l
    knee = 35 * bend
    # The pelvis drops by what the bent legs lose in height, so the feet stay put.
    drop = 84.0 * (1.0 - np.cos(np.radians(0.9 * knee)))
    yaw = 8 * np.sin(2 * np.pi * t / 6.0)  # slow trunk turn
    nod = 5 * np.sin(2 * np.pi * t / 2.5) * _bump(t, 0.3, 1.0, 5.0, 5.8)

    # Trunk.
    root = np.stack(
        [
            0.8 * np.sin(2 * np.pi * t / 3.0),
            100.0 - drop,
            0.5 * np.sin(2 * np.pi * t / 4.0),
        ],
        axis=1,
    )
    trunk = ry(yaw) * rx(12 * bend)  # lean forward while bending
    chest = root + trunk.apply([0.0, 35.0, 0.0])
    head_rot = trunk * rx(nod)
    head = chest + trunk.apply([0.0, 24.0, 2.0])

    def arm(side: float, flex: np.ndarray, abd: np.ndarray, elbow: np.ndarray) -> list[Any]:
        shoulder = chest + trunk.apply([side * 18.0, 12.0, 0.0])
        upper = trunk * rz(side * abd) * rx(-flex)
        elbow_p = shoulder + upper.apply([0.0, -30.0, 0.0])
        fore = upper * rx(-elbow)
        hand = elbow_p + fore.apply([0.0, -27.0, 0.0])
        return [(shoulder, trunk), (elbow_p, upper), (hand, fore)]

    def leg(side: float) -> list[Any]:
        pelvis = ry(yaw * 0.3)
        hip = root + pelvis.apply([side * 10.0, -6.0, 0.0])
        thigh = pelvis * rx(-knee * 0.9)
        knee_p = hip + thigh.apply([0.0, -42.0, 0.0])
        shin = thigh * rx(knee * 1.8)
        foot = knee_p + shin.apply([0.0, -42.0, 0.0])
        return [(hip, pelvis), (knee_p, thigh), (foot, pelvis)]

    # The subject's right is -X.
    right_arm = arm(-1.0, r_flex, np.zeros(n), r_elbow)
    left_arm = arm(+1.0, 5 * raise_l, l_abd, l_elbow)
    pelvis = ry(yaw * 0.3)
    samples: dict[str, tuple[np.ndarray, Rotation]] = {
        "head": (head, head_rot),
        "chest": (chest, trunk),
        "root": (root, pelvis),
        "right_shoulder": right_arm[0],
        "right_elbow": right_arm[1],
        "right_hand": right_arm[2],
        "left_shoulder": left_arm[0],
        "left_elbow": left_arm[1],
        "left_hand": left_arm[2],
    }
    for side, prefix in ((-1.0, "right"), (1.0, "left")):
        hip, knee_s, foot = leg(side)
        samples[f"{prefix}_hip"] = hip
        samples[f"{prefix}_knee"] = knee_s
        samples[f"{prefix}_foot"] = foot
    lines = [
        "# Buyo-fu Archive example: 15 six-DOF sensors (synthetic, deterministic)",
        "# generated by buyofu.readers.sensor_csv.example_sensor_csv()",
        "# subject: synthetic; right-arm reach 1-3.6 s, left-arm raise 3.2-5.6 s,"
        " knee bend 4-5.8 s",
        f"# fps: {fps:g}",
        "# units: cm",
        "# angle: deg",
        "# euler_order: XYZ",
        "# up: Y",
    ]
    header = ["frame"]
    cols: list[np.ndarray] = [np.arange(n, dtype=np.float64)[:, None]]
    for s in EXAMPLE_SENSORS:
        pos, rot = samples[s]
        pos = pos + rng.normal(0.0, 0.05, pos.shape)  # 0.5 mm sensor noise
        eul = rot.as_euler("XYZ", degrees=True) + rng.normal(0.0, 0.1, (n, 3))
        header += [f"{s}.{a}" for a in AXES]
        cols += [pos, eul]
    table = np.hstack(cols)
    lines.append(",".join(header))
    for row in table:
        lines.append(f"{int(row[0])}," + ",".join(f"{v:.2f}" for v in row[1:]))
    return "\n".join(lines) + "\n"


def write_example_sensor_csv(path: str | Path, **kwargs: Any) -> Path:
    """Write :func:`example_sensor_csv` to ``path`` (how the shipped example is made).

    Parameters
    ----------
    path : str or Path
        File to write (UTF-8; replaced if it exists).
    **kwargs : Any
        Passed to :func:`example_sensor_csv` (``seconds``, ``fps``, ``seed``).

    Returns
    -------
    Path
        ``path`` as a :class:`~pathlib.Path`.
    """
    out = Path(path)
    out.write_text(example_sensor_csv(**kwargs), encoding="utf-8")
    return out


__all__ = ["example_sensor_csv", "read_sensor_csv", "write_example_sensor_csv"]

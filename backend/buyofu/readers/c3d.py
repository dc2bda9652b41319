"""C3D reader (markers → body points), built on ezc3d.

- Reading is ezc3d's. Before handing a file to it, the 512-byte header and the
  parameter-section size are sanity-checked (ezc3d loops forever on some files cut inside
  the parameter section, and silently returns fewer frames for files cut inside the
  data); afterwards the frame count is checked against the header.
- ``POINT:UNITS`` (mm, cm, m) gives the scale to metres (absent: mm, said in the
  report); ``POINT:RATE`` the fps (the header rate when absent).
- A sample whose residual is negative (ezc3d's ``meta_points['residuals']``) is missing
  and becomes NaN, as does any non-finite coordinate.
- Markers become points through a marker map (:mod:`buyofu.readers.marker_maps`): the
  given one, else the first shipped default map that fits, else a map inferred from the
  labels (:mod:`buyofu.readers.marker_inference`), else (no label names a body part)
  every marker is its own point named by its label. ``metadata["unavailable_parts"]``
  says why the map gives a part no point; :func:`buyofu.segment.segment` adds it to the
  part's reason.
- A point's position is the centroid of its markers. In a frame where some of them are
  missing, it is the centroid of the ones present plus the offset from that subset's
  centroid to the full centroid, taken at the nearest frame (in time) where all of them
  were present and turned with the segment since (the rotation of the present markers
  from that frame to this one: least squares for three or more, the turn of their line
  for two, none for one), so the point does not jump when a marker drops out and follows
  the segment as it turns; with no full frame anywhere, the plain centroid of those
  present. A frame where all are missing is NaN.
- A point with three or more markers also gets an orientation from its first three
  (``m0, m1, m2``): ``x = m1 - m0``, ``z = x × (m2 - m0)``, ``y = z × x`` (normalised),
  computed in the file's frame and then rotated. NaN where any of the three is missing
  or they are (nearly) collinear (angle at ``m0`` under 1°, or coincident).
- Up axis: ``POINT:Y_SCREEN`` (``+Z`` means Z up, ``+Y`` Y up), else from
  ``POINT:X_SCREEN`` (``±Y`` across the screen: Z up; ``±Z``: Y up), else Z up assumed;
  ``up_axis=`` overrides. Data are rotated into Y up with :mod:`buyofu.kinematics`.
"""

from __future__ import annotations

import struct
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from buyofu.errors import MotionFormatError
from buyofu.kinematics import matrices_to_quaternions, quaternions_to_y_up, to_y_up
from buyofu.motion import IngestReport, Motion
from buyofu.readers.marker_inference import (
    InferredMap,
    infer_marker_map,
    missing_part_reasons,
)
from buyofu.readers.marker_maps import (
    MarkerMap,
    ResolvedMap,
    load_marker_map,
    match_default_map,
    resolve_map,
    role_parents,
)
from buyofu.readers.numbers import check_fps
from buyofu.readers.units import parse_up_axis, scale_for

# Markers closer than this (file units scaled to metres: 0.1 mm) count as coincident.
_COINCIDENT_M = 1e-4
# Sine of the smallest angle at m0 for which three markers define a frame.
_MIN_SINE = np.sin(np.radians(1.0))
_PROCESSORS = {84: "Intel", 85: "DEC", 86: "MIPS"}


@dataclass
class C3dMarkers:
    """Raw marker data of a C3D file, before any map, in the file's own units and axes."""

    labels: tuple[str, ...]
    positions: np.ndarray  # (n_frames, n_markers, 3) float64, file units, NaN = missing
    fps: float
    units: str  # POINT:UNITS as written ("" when absent)
    first_frame: int  # 0-based (ezc3d's header first_frame); the header stores it + 1
    x_screen: str | None = None
    y_screen: str | None = None
    warnings: list[str] = field(default_factory=list)

    @property
    def n_frames(self) -> int:
        """Frames of marker data read.

        Returns
        -------
        int
            ``positions.shape[0]``.
        """
        return int(self.positions.shape[0])


def _check_header(data: bytes, file: str) -> dict[str, Any]:
    """Sanity-check the header and the parameter-section size before ezc3d reads.

    Returns the header fields used later (frame count when the header knows it).
    """
    size = len(data)
    if size == 0:
        raise MotionFormatError(file, "", "empty file; expected a C3D file")
    if size < 512:
        raise MotionFormatError(
            file, f"byte {size}", f"file is {size} bytes; a C3D file has a 512-byte header"
        )
    if data[1] != 0x50:
        raise MotionFormatError(
            file, "byte 2", "not a C3D file (the header's key byte is not 0x50)"
        )
    param_block = data[0]
    if param_block < 2:
        raise MotionFormatError(
            file, "byte 1", f"not a C3D file (parameter section at block {param_block})"
        )
    p0 = (param_block - 1) * 512
    if size < p0 + 4:
        raise MotionFormatError(
            file, f"byte {size}", "file is truncated before its parameter section"
        )
    n_param_blocks = data[p0 + 2]
    processor = data[p0 + 3]
    if processor not in _PROCESSORS:
        raise MotionFormatError(
            file,
            f"byte {p0 + 4}",
            f"not a C3D file (unknown processor type {processor}; expected 84, 85 or 86)",
        )
    if processor == 86:
        raise MotionFormatError(
            file,
            f"byte {p0 + 4}",
            "big-endian (MIPS) C3D files are not supported; convert the file to Intel format",
        )
    if n_param_blocks == 0:
        raise MotionFormatError(file, f"byte {p0 + 3}", "C3D parameter section has no blocks")
    if size < p0 + 512 * n_param_blocks:
        raise MotionFormatError(
            file,
            f"byte {size}",
            f"file is truncated inside its parameter section ({n_param_blocks} blocks of 512"
            f" bytes from byte {p0}; the file has {size} bytes)",
        )
    endian = ">" if processor == 86 else "<"
    _check_parameters(data, p0, endian, file)
    n_points, n_analog, first, last = struct.unpack(endian + "4H", data[2:10])
    data_start = struct.unpack(endian + "H", data[16:18])[0]
    scale_bytes = data[12:16]
    # Sign of the scale factor: negative means float data. IEEE (Intel little-endian,
    # MIPS big-endian) or VAX (DEC: sign in the high bit of the second byte).
    sign_byte = {84: scale_bytes[3], 85: scale_bytes[1], 86: scale_bytes[0]}[processor]
    is_float = bool(sign_byte & 0x80)
    if last + 1 == first or (last == 0 and first <= 1):
        raise MotionFormatError(
            file, "header", f"the file has zero frames (the header's frames run {first}..{last})"
        )
    n_frames = last - first + 1 if last >= first else 0
    # The 16-bit last-frame word overflows on long takes; their frame count lives in
    # parameters, which ezc3d reads, so only shorter takes are checked against it.
    known = last < 65535
    if known and data_start >= 2 and n_frames > 0:
        word = 4 if is_float else 2
        frame_bytes = (4 * n_points + n_analog) * word
        expected = (data_start - 1) * 512 + n_frames * frame_bytes
        if size <= (data_start - 1) * 512:
            raise MotionFormatError(
                file,
                f"byte {size}",
                f"the file has zero frames: no data after the parameter section (the header"
                f" declares {n_frames})",
            )
        if size < expected:
            have = max(0, (size - (data_start - 1) * 512) // frame_bytes) if frame_bytes else 0
            raise MotionFormatError(
                file,
                f"byte {size}",
                f"file is truncated: the header declares {n_frames} frames ({expected} bytes)"
                f" but the file has {size} bytes (about {have} whole frames)",
            )
    return {"n_frames": n_frames if known else None, "first_frame_number": first}


def _check_parameters(data: bytes, p0: int, endian: str, file: str) -> None:
    """Walk the parameter records and check that each one is within the file.

    Only the structure is checked (name, type, dimensions, sizes, link to the next
    record), not the values: ezc3d reads them, but crashes on some malformed records
    (a dimension count past the C3D maximum of 7, and a text parameter without
    dimensions, which the fuzzer found).
    """
    size = len(data)
    i = p0 + 4
    for _ in range(100_000):
        if i + 2 > size:
            raise MotionFormatError(file, f"byte {i + 1}", "C3D parameter section is truncated")
        n_chars = abs(struct.unpack("b", data[i : i + 1])[0])
        group_id = struct.unpack("b", data[i + 1 : i + 2])[0]
        if n_chars == 0 or group_id == 0:
            return
        where = f"byte {i + 1}"
        link = i + 2 + n_chars
        if link + 2 > size:
            raise MotionFormatError(file, where, "C3D parameter record runs past the end of file")
        name = data[i + 2 : link].decode("latin-1")
        offset = struct.unpack(endian + "h", data[link : link + 2])[0]
        j = link + 2
        if group_id > 0:  # a parameter: type, dimensions, data
            if j + 2 > size:
                raise MotionFormatError(file, where, f"C3D parameter {name!r} is truncated")
            ptype = struct.unpack("b", data[j : j + 1])[0]
            n_dims = data[j + 1]
            if ptype not in (-1, 1, 2, 4):
                raise MotionFormatError(
                    file, where, f"C3D parameter {name!r} has an invalid type {ptype}"
                )
            if n_dims > 7:
                raise MotionFormatError(
                    file, where, f"C3D parameter {name!r} has {n_dims} dimensions (at most 7)"
                )
            if ptype == -1 and n_dims == 0:  # ezc3d crashes (a segfault) on these
                raise MotionFormatError(
                    file, where, f"C3D parameter {name!r} is text without dimensions"
                )
            dims = data[j + 2 : j + 2 + n_dims]
            count = int(np.prod(list(dims))) if n_dims else 1
            j = j + 2 + n_dims + abs(ptype) * count
        # The description: its length is a signed byte for ezc3d, which tries to read
        # about 4 GB for a negative one; the C3D format allows 0-127.
        if j + 1 > size:
            raise MotionFormatError(file, where, f"C3D parameter record {name!r} is truncated")
        desc_len = struct.unpack("b", data[j : j + 1])[0]
        if desc_len < 0:
            raise MotionFormatError(
                file, where, f"C3D parameter record {name!r} has an invalid description length"
            )
        end = j + 1 + desc_len
        if end > size:
            raise MotionFormatError(file, where, f"C3D parameter record {name!r} is truncated")
        if offset == 0:
            return
        nxt = link + offset
        if offset < 0 or nxt < end:
            raise MotionFormatError(
                file, where, f"C3D parameter record {name!r} overlaps the next one"
            )
        i = nxt
    raise MotionFormatError(file, f"byte {p0 + 1}", "C3D parameter section does not end")


def _param_value(params: Mapping[str, Any], group: str, name: str) -> Any:
    try:
        return params[group][name]["value"]
    except (KeyError, TypeError):
        return None


def _param_str(params: Mapping[str, Any], group: str, name: str) -> str | None:
    value = _param_value(params, group, name)
    if isinstance(value, list | tuple) and value:
        return str(value[0]).strip()
    if isinstance(value, str):
        return value.strip()
    return None


def _labels(params: Mapping[str, Any], n_markers: int, warns: list[str]) -> list[str]:
    labels: list[str] = []
    for key in ["LABELS"] + [f"LABELS{i}" for i in range(2, 100)]:
        value = _param_value(params, "POINT", key)
        if value is None:
            if key != "LABELS":
                break
            continue
        labels.extend(str(v).strip() for v in value)
    labels = labels[:n_markers]
    if len(labels) < n_markers:
        warns.append(f"POINT:LABELS names {len(labels)} of {n_markers} markers; others numbered")
        labels.extend("" for _ in range(n_markers - len(labels)))
    out: list[str] = []
    seen: dict[str, int] = {}
    for i, lab in enumerate(labels):
        base = lab or f"marker{i + 1}"
        if base in seen:
            seen[base] += 1
            new = f"{base}#{seen[base]}"
            warns.append(f"marker {i + 1}: label {base!r} repeats; named {new!r}")
            base = new
        else:
            seen[base] = 1
        out.append(base)
    return out


def read_c3d_markers(path: str | Path, *, name: str | None = None) -> C3dMarkers:
    """Every marker of a C3D file, in the file's units and axes, before any map.

    Parameters
    ----------
    path : str or Path
        C3D file to read.
    name : str, optional
        File name for messages; default ``path``'s name.

    Returns
    -------
    C3dMarkers
        Labels (blank ones numbered ``markerN``, repeats suffixed ``#2``...), positions
        ``(n_frames, n_markers, 3)`` float64 in file units with NaN where the residual is
        negative or a coordinate is not finite, and ``POINT:RATE`` (else the header rate)
        as ``fps``.

    Raises
    ------
    MotionFormatError
        When the file cannot be read, is not a (little-endian) C3D, is truncated or
        malformed, has no markers or no frames, or has no valid frame rate.
    """
    file = name or Path(path).name
    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        raise MotionFormatError(file, "", f"cannot read file ({exc.strerror})") from None
    header = _check_header(raw, file)
    import ezc3d

    warns: list[str] = []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            c = ezc3d.c3d(str(path))
            points = np.asarray(c["data"]["points"], dtype=np.float64)
            residuals = np.asarray(c["data"]["meta_points"]["residuals"], dtype=np.float64)
            params = c["parameters"]
            hdr = c["header"]["points"]
        except Exception as exc:  # ezc3d raises OSError/RuntimeError/ValueError...
            msg = str(exc).replace("\n", " ").strip() or type(exc).__name__
            msg = msg.removesuffix(": iostream error")
            msg = msg.replace(
                "The format is not standard. If you want to ignore this error, set"
                " ignoreBadFormatting to true",
                "its parameter section is malformed",
            )
            raise MotionFormatError(file, "", f"not a readable C3D file ({msg[:160]})") from None
    warns.extend(f"ezc3d: {w.message}" for w in caught)
    if points.ndim != 3 or points.shape[0] < 3:
        raise MotionFormatError(file, "POINT", f"unexpected point data shape {points.shape}")
    n_markers, n_frames = points.shape[1], points.shape[2]
    if n_markers == 0:
        raise MotionFormatError(file, "POINT:USED", "the file has no 3D markers")
    if n_frames == 0:
        raise MotionFormatError(file, "header", "the file has zero frames")
    if header["n_frames"] is not None and n_frames < header["n_frames"]:
        raise MotionFormatError(
            file,
            "data",
            f"file is truncated: the header declares {header['n_frames']} frames,"
            f" the data hold {n_frames}",
        )
    labels = _labels(params, n_markers, warns)
    pos = np.ascontiguousarray(points[:3].transpose(2, 1, 0))  # (F, M, 3)
    if residuals.shape == (1, n_markers, n_frames):
        pos[residuals[0].T < 0] = np.nan
    pos[~np.all(np.isfinite(pos), axis=2)] = np.nan
    rate = _param_value(params, "POINT", "RATE")
    fps = float(np.ravel(rate)[0]) if rate is not None and np.size(rate) else 0.0
    if not (np.isfinite(fps) and fps > 0):
        fps = float(hdr.get("frame_rate", 0.0))
        if not (np.isfinite(fps) and fps > 0):
            raise MotionFormatError(file, "POINT:RATE", "no valid frame rate in the file")
        warns.append(f"POINT:RATE absent or invalid; used the header rate {fps:g}")
    return C3dMarkers(
        labels=tuple(labels),
        positions=pos,
        fps=fps,
        units=_param_str(params, "POINT", "UNITS") or "",
        first_frame=int(hdr.get("first_frame", 0)),
        x_screen=_param_str(params, "POINT", "X_SCREEN"),
        y_screen=_param_str(params, "POINT", "Y_SCREEN"),
        warnings=warns,
    )


def _screen_axis(value: str | None) -> str:
    """``POINT:X_SCREEN``/``Y_SCREEN`` as an axis and sign, e.g. ``"+Z"`` (``""`` absent)."""
    text = (value or "").upper().replace(" ", "")
    if text in ("X", "Y", "Z"):
        text = "+" + text
    return text


def _up_axis(raw: C3dMarkers, up_axis: str | None, file: str) -> tuple[str, str, list[str]]:
    """The file's up axis and where it came from.

    ``POINT:Y_SCREEN`` is the axis drawn upwards (``+Z``: Z up, ``+Y``: Y up). Without a
    usable one, ``POINT:X_SCREEN`` (the axis drawn to the right) still rules one axis
    out: ``±Y`` across the screen leaves Z up, ``±Z`` leaves Y up.
    """
    notes: list[str] = []
    if up_axis is not None:
        return parse_up_axis(up_axis, file), "override", notes
    ys, xs = _screen_axis(raw.y_screen), _screen_axis(raw.x_screen)
    if ys in ("+Z", "+Y"):
        return ys[1], "parameter", notes
    if ys:
        notes.append(f"POINT:Y_SCREEN is {raw.y_screen!r}; only +Y and +Z are supported")
    if xs[1:] in ("Y", "Z"):
        up = "Z" if xs[1:] == "Y" else "Y"
        notes.append(f"POINT:X_SCREEN is {raw.x_screen!r} (across the screen), so {up} up")
        return up, "parameter", notes
    if ys:
        notes[-1] += ", so Z up is assumed (give up_axis= to override)"
    else:
        notes.append("no POINT:Y_SCREEN; Z up assumed (the C3D convention)")
    return "Z", "assumed", notes


def _subset_rotations(ref: np.ndarray, cur: np.ndarray) -> np.ndarray:
    """``(n, 3, 3)`` rotations taking the markers ``ref`` ``(n, k, 3)`` (a frame where all
    of a point's markers were seen) to ``cur`` (the same markers now), about their
    centroids.

    Three or more markers not on one line: the least-squares rotation (Kabsch). Two, or
    several on one line: the smallest rotation turning the line into its new direction
    (a spin about the line itself cannot be seen). One: none (the identity).
    """
    n, k, _ = ref.shape
    out = np.broadcast_to(np.eye(3), (n, 3, 3)).copy()
    if k < 2 or n == 0:
        return out
    a = ref - ref.mean(axis=1, keepdims=True)
    b = cur - cur.mean(axis=1, keepdims=True)
    planar = np.zeros(n, dtype=bool)
    if k >= 3:
        h = np.einsum("nki,nkj->nij", a, b)  # sum over markers of a b^T
        u, sv, vt = np.linalg.svd(h)
        planar = sv[:, 1] > 1e-6 * np.maximum(sv[:, 0], 1e-300)
        d = np.sign(np.linalg.det(np.matmul(vt.transpose(0, 2, 1), u.transpose(0, 2, 1))))
        d[d == 0] = 1.0
        fix = np.ones((n, 3))
        fix[:, 2] = d
        kabsch = np.matmul(vt.transpose(0, 2, 1) * fix[:, None, :], u.transpose(0, 2, 1))
        out[planar] = kabsch[planar]
    line = ~planar
    if line.any():
        # the line through the markers: from the first to the farthest from it
        far = np.argmax(np.linalg.norm(a[line] - a[line][:, :1], axis=2), axis=1)
        rows = np.arange(int(line.sum()))
        ua = a[line][rows, far] - a[line][:, 0]
        ub = b[line][rows, far] - b[line][:, 0]
        out[line] = _turn_between(ua, ub)
    return out


def _turn_between(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``(n, 3, 3)`` smallest rotations taking the directions ``u`` to ``v`` ``(n, 3)``."""
    n = u.shape[0]
    out = np.broadcast_to(np.eye(3), (n, 3, 3)).copy()
    nu, nv = np.linalg.norm(u, axis=1), np.linalg.norm(v, axis=1)
    ok = (nu > 0) & (nv > 0)
    if not ok.any():
        return out
    u, v = u[ok] / nu[ok, None], v[ok] / nv[ok, None]
    w = np.cross(u, v)
    c = np.einsum("ni,ni->n", u, v)
    wx = np.zeros((len(w), 3, 3))
    wx[:, 0, 1], wx[:, 0, 2], wx[:, 1, 2] = -w[:, 2], w[:, 1], -w[:, 0]
    wx[:, 1, 0], wx[:, 2, 0], wx[:, 2, 1] = w[:, 2], -w[:, 1], w[:, 0]
    opposite = c < -1.0 + 1e-9
    scale = np.where(opposite, 0.0, 1.0 / np.maximum(1.0 + c, 1e-9))
    rot = np.eye(3) + wx + np.matmul(wx, wx) * scale[:, None, None]
    if opposite.any():
        # half a turn about any axis across u
        seed = np.where(np.abs(u[opposite, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
        axis = np.cross(u[opposite], seed)
        axis /= np.linalg.norm(axis, axis=1, keepdims=True)
        rot[opposite] = 2.0 * np.einsum("ni,nj->nij", axis, axis) - np.eye(3)
    out[ok] = rot
    return out


def _centroids(pos: np.ndarray, cols: list[int]) -> tuple[np.ndarray, float]:
    """``(F, 3)`` centroid of markers ``cols`` with gap offsets; and the partial share.

    Where some markers are missing, the centroid is that of the ones present plus the
    offset from their centroid to the full one at the nearest frame where all were seen,
    turned with the segment: by the rotation that takes the present markers from that
    frame to this one (:func:`_subset_rotations`), so the offset is the segment's, not a
    fixed direction in the room.
    """
    sub = pos[:, cols, :]  # (F, k, 3)
    present = np.all(np.isfinite(sub), axis=2)  # (F, k)
    full = np.all(present, axis=1)
    out = np.full((pos.shape[0], 3), np.nan)
    if full.any():
        out[full] = sub[full].mean(axis=1)
    partial = present.any(axis=1) & ~full
    if not partial.any():
        return out, 0.0
    full_idx = np.flatnonzero(full)
    patterns, inverse = np.unique(present[partial], axis=0, return_inverse=True)
    partial_idx = np.flatnonzero(partial)
    for p, mask in enumerate(patterns):
        frames = partial_idx[np.ravel(inverse) == p]
        now = sub[frames][:, mask, :]
        subset_mean = now.mean(axis=1)
        if full_idx.size:
            # Nearest fully-observed frame to each gap frame.
            j = np.searchsorted(full_idx, frames).clip(1, full_idx.size) - 1
            k = np.minimum(j + 1, full_idx.size - 1)
            nearest = np.where(
                np.abs(full_idx[k] - frames) < np.abs(full_idx[j] - frames),
                full_idx[k],
                full_idx[j],
            )
            then = sub[nearest][:, mask, :]
            offset = out[nearest] - then.mean(axis=1)
            turn = _subset_rotations(then, now)
            out[frames] = subset_mean + np.einsum("nij,nj->ni", turn, offset)
        else:
            out[frames] = subset_mean
    return out, float(partial.mean())


def _orientations(pos: np.ndarray, cols: list[int], scale: float) -> np.ndarray:
    """``(F, 4)`` quaternions from the first three markers in ``cols`` (file frame)."""
    m0, m1, m2 = (pos[:, c, :] for c in cols[:3])
    x = m1 - m0
    v = m2 - m0
    z = np.cross(x, v)
    nx = np.linalg.norm(x, axis=1)
    nv = np.linalg.norm(v, axis=1)
    nz = np.linalg.norm(z, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        ok = (
            np.isfinite(nz)
            & (nx * scale > _COINCIDENT_M)
            & (nv * scale > _COINCIDENT_M)
            & (nz > _MIN_SINE * nx * nv)
        )
    out = np.full((pos.shape[0], 4), np.nan)
    if ok.any():
        xa = x[ok] / nx[ok, None]
        za = z[ok] / nz[ok, None]
        ya = np.cross(za, xa)
        mats = np.stack([xa, ya, za], axis=2)  # columns are the frame's axes
        out[ok] = matrices_to_quaternions(mats)
    return out


def _resolve(
    raw: C3dMarkers, markers: str | Path | Mapping[str, Any] | MarkerMap | None, file: str
) -> tuple[ResolvedMap | None, str, InferredMap | None]:
    if markers is None:
        shipped = match_default_map(raw.labels, file=file)
        if shipped is not None:
            return shipped, "default", None
        # No shipped map fits: read the labels (buyofu.readers.marker_inference).
        inferred = infer_marker_map(raw.labels)
        if not inferred.map.points:
            return None, "default", inferred
        return resolve_map(inferred.map, raw.labels, file=file, strict=True), "inferred", inferred
    m = markers if isinstance(markers, MarkerMap) else load_marker_map(markers)
    # A shipped map asked for by name is applied as leniently as when chosen by default,
    # but it must find some of its markers: a map that gives no point was the wrong one.
    strict = m.source != "default"
    resolved = resolve_map(m, raw.labels, file=file, strict=strict)
    if not resolved.indices:
        shown = ", ".join(repr(x) for x in raw.labels[:8])
        more = f" … ({len(raw.labels)} in all)" if len(raw.labels) > 8 else ""
        raise MotionFormatError(
            file,
            f"marker map {m.name!r}",
            f"none of its labels is in the file (the file's labels: {shown}{more});"
            " give the map that fits the file, or none to have one chosen or inferred",
        )
    return resolved, "given", None


def read_c3d(
    path: str | Path,
    *,
    markers: str | Path | Mapping[str, Any] | MarkerMap | None = None,
    units: str | None = None,
    up_axis: str | None = None,
    fps: float | None = None,
    name: str | None = None,
) -> Motion:
    """Read a C3D file into a :class:`Motion` (metres, Y up).

    ``markers``: a marker map (JSON path, parsed dict, :class:`MarkerMap`, or the name
    of a shipped map such as ``"plug_in_gait"``); None tries the shipped maps.
    ``units`` overrides ``POINT:UNITS``; ``up_axis`` (``"Y"``/``"Z"``) overrides
    ``POINT:Y_SCREEN``; ``fps`` overrides ``POINT:RATE``.

    Parameters
    ----------
    path : str or Path
        C3D file to read.
    markers : str, Path, Mapping, MarkerMap or None, optional
        Marker map (see above); every label a user map names must be in the file (a
        shipped map is applied leniently). None: the first shipped map that fits, else
        one inferred from the labels, else one point per marker.
    units : str, optional
        Unit of the marker coordinates; None reads ``POINT:UNITS`` (mm when absent).
    up_axis : str, optional
        ``"Y"`` or ``"Z"``; None reads ``POINT:Y_SCREEN``/``X_SCREEN`` (Z when neither
        says).
    fps : float, optional
        Frame rate, frames per second; None keeps the file's.
    name : str, optional
        File name for messages and the report; default ``path``'s name.

    Returns
    -------
    Motion
        One frame per C3D frame: positions ``(n_frames, n_points, 3)`` float32 metres, Y
        up, NaN where all of a point's markers are missing; orientations ``(n_frames,
        n_points, 4)`` float32 quaternions (x, y, z, w), NaN for points of fewer than three
        markers; with its :class:`~buyofu.motion.IngestReport` (format ``"c3d"``).

    Raises
    ------
    MotionFormatError
        For an unreadable or malformed file (:func:`read_c3d_markers`), a bad marker map
        or one naming labels the file lacks, or bad ``units``/``up_axis``/``fps``.
    """
    file = name or Path(path).name
    rate = None if fps is None else check_fps(fps, file)
    raw = read_c3d_markers(path, name=file)
    assumptions: list[str] = []
    if rate is not None:
        assumptions.append(f"fps {rate:g} given; the file's POINT:RATE says {raw.fps:g}")
        raw.fps = rate
    else:
        check_fps(raw.fps, file, "POINT:RATE")
    report_warnings = list(raw.warnings)
    if units is not None:
        src_units = units
        scale = scale_for(units, file, "units")
        if raw.units:
            try:
                differs = scale_for(raw.units, file, "POINT:UNITS") != scale
            except MotionFormatError:
                differs = True
            if differs:
                assumptions.append(
                    f"units {units!r} given; the file's POINT:UNITS says {raw.units!r}"
                )
    elif raw.units:
        src_units = raw.units
        scale = scale_for(raw.units, file, "POINT:UNITS")
    else:
        src_units = "mm"
        scale = 0.001
        assumptions.append("no POINT:UNITS; millimetres assumed (the C3D convention)")
    up, up_source, notes = _up_axis(raw, up_axis, file)
    assumptions.extend(notes)

    resolved, map_kind, inferred = _resolve(raw, markers, file)
    pos = raw.positions
    n_frames = raw.n_frames
    marker_missing = np.isnan(pos[..., 0]).mean(axis=0)
    partial_share: dict[str, float] = {}
    if resolved is None:
        names = list(raw.labels)
        point_cols = [[i] for i in range(len(names))]
        map_info: dict[str, Any] = {"name": None, "source": "none"}
        report_warnings.append(
            "no body-part marker map matched the labels and no label names a body part;"
            " every marker is its own point (give a marker map to get body points)"
        )
        if inferred is not None:
            map_info["inference"] = inferred.to_dict()
        unavailable_parts = inferred.unavailable_parts if inferred else {}
    else:
        names = list(resolved.indices)
        point_cols = [resolved.indices[n] for n in names]
        map_info = {**resolved.map.to_dict(), "source": map_kind}
        report_warnings.extend(resolved.warnings)
        if map_kind == "default":
            assumptions.append(
                f"marker map {resolved.map.name!r} chosen from the shipped maps"
                f" ({resolved.label_share:.0%} of its labels present)"
            )
        if inferred is not None:
            map_info["inference"] = inferred.to_dict()
            n_used = len(inferred.assigned_markers)  # a marker of two points counts once
            assumptions.append(
                f"no shipped marker map fits; the map was inferred from the labels ({n_used}"
                f" of {len(raw.labels)} markers assigned, {len(inferred.unused)} unused)"
            )
            unavailable_parts = inferred.unavailable_parts
        else:
            unavailable_parts = missing_part_reasons(list(resolved.indices), resolved.map.name)
        if resolved.dropped:
            report_warnings.append(
                "points without any of their markers in the file: " + ", ".join(resolved.dropped)
            )
        if resolved.absent:
            map_info["absent_labels"] = resolved.absent

    n_points = len(names)
    positions = np.empty((n_frames, n_points, 3))
    orientations = np.full((n_frames, n_points, 4), np.nan)
    with_orientation: list[str] = []
    for p, cols in enumerate(point_cols):
        if len(cols) == 1:
            positions[:, p] = pos[:, cols[0]]
        else:
            positions[:, p], share = _centroids(pos, cols)
            if share:
                partial_share[names[p]] = share
        if len(cols) >= 3:
            orientations[:, p] = _orientations(pos, cols, scale)
            if np.isfinite(orientations[:, p, 3]).any():
                with_orientation.append(names[p])
    positions = to_y_up(positions * scale, up)
    orientations = quaternions_to_y_up(orientations, up)

    missing = np.isnan(positions[..., 0]).mean(axis=0) if n_frames else np.zeros(n_points)
    point_sources = {
        n: [raw.labels[c] for c in cols] for n, cols in zip(names, point_cols, strict=True)
    }
    if partial_share:
        assumptions.append(
            "frames where some markers of a point are missing use the others, offset as at"
            " the nearest frame with all of them"
        )
    report = IngestReport(
        format="c3d",
        file=file,
        fps=raw.fps,
        n_frames=n_frames,
        n_points=n_points,
        source_units=src_units,
        scale_to_metres=scale,
        up_axis=up,
        up_axis_source=up_source,
        point_sources=point_sources,
        missing_share={n: float(s) for n, s in zip(names, missing, strict=True)},
        assumptions=assumptions,
        warnings=report_warnings,
        extra={
            "first_frame": raw.first_frame,
            "first_frame_number": raw.first_frame + 1,
            "labels": list(raw.labels),
            "n_markers": len(raw.labels),
            "marker_missing_share": {
                lab: float(s) for lab, s in zip(raw.labels, marker_missing, strict=True)
            },
            "partial_share": partial_share,
            "marker_map": map_info,
            "points_with_orientation": with_orientation,
            "point_units_param": raw.units or None,
            "x_screen": raw.x_screen,
            "y_screen": raw.y_screen,
        },
    )
    return Motion(
        positions=positions.astype(np.float32),
        orientations=orientations.astype(np.float32),
        fps=raw.fps,
        names=tuple(names),
        parents=role_parents(names),
        metadata={
            "format": "c3d",
            "first_frame": raw.first_frame,
            "labels": list(raw.labels),
            "marker_map": map_info.get("name"),
            # Part code -> why the marker map gives it no point (read by segment()).
            "unavailable_parts": unavailable_parts,
        },
        report=report,
    )


__all__ = ["C3dMarkers", "read_c3d", "read_c3d_markers"]

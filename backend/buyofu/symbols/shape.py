"""One primitive's shape: the features of its part, normalised for duration, size and heading.

:func:`describe` turns spans of a capture into :class:`PrimitiveShape` objects. For each
representative point of the part (``buyofu.body.PART_ROLES``: the hand for an arm, both
feet for the legs):

1. **Relative to the waist** (the paper's section 2.1, ``buyofu.features``): the point
   minus the waist origin, gaps bridged by :func:`buyofu.features.fill_missing`. For the
   legs the waist's *horizontal* position at the primitive's start is subtracted instead,
   so a step keeps its travel.
2. **Heading**: turned by the inverse of the waist's heading (its twist about the
   vertical, :func:`buyofu.features.heading_quaternions`), averaged over the primitive.
   The same figure facing another wall gives the same numbers. A capture whose waist has
   no orientation keeps the world heading (``PrimitiveShape.notes`` says so).
3. **Size**: divided by the performer's size (:func:`body_scale`: the length of an arm,
   shoulder to elbow to hand, medians over the take; else the torso, waist to head, or a
   leg; else the part's own reach), so a tall and a small performer's reach compare.
4. **Duration**: resampled to :data:`N_SAMPLES` samples equally spaced along the path's
   arc length (:data:`PARAMETRISATION` ``"arc"``) or along time (``"time"``). Arc length
   makes the shape independent of the speed profile within the primitive, so a slower or
   jerkier performance of the same path compares equal; ``docs/symbols.md`` compares the
   two.
5. **Rotation** (where the point has an orientation): the angle (radians) of the
   point's rotation relative to the waist since the primitive's first frame, at the same
   samples; a relative angle, so it does not depend on how a format defines rest frames.
6. **Tempo** (``tempo``, beside the series): the primitive's duration relative to the
   take's, ``log(duration / T)`` with ``T`` the upper quartile (:data:`TEMPO_QUANTILE`)
   of the durations of the spans described together (a capture's primitives of the
   part). A slower performer's take is slower throughout, so the relative duration does
   not change with the performer's speed, while a piece of a movement, or a pause, stays
   shorter than the whole movement. Similar-primitive lists use it
   (:func:`buyofu.symbols.similar.similar_distance`); the clustering does not.

The resulting ``series`` ``(N_SAMPLES, 4 * n_roles)`` holds ``x, y, z`` (body sizes) and
the weighted rotation per role; ``vector`` is its flattening (float32, fixed length per
part) for an approximate nearest-neighbour index, and the exact distance
(:mod:`buyofu.symbols.similar`) is the Euclidean distance between vectors with rotation
channels a primitive lacks left out.
"""

from __future__ import annotations

import json
import struct
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from buyofu.body import PART_ROLES, WAIST_ROLE, PartMap, auto_part_map
from buyofu.errors import ParameterError
from buyofu.features import (
    PartUnavailable,
    fill_missing,
    fill_quaternions,
    heading_quaternions,
    quat_apply_inverse,
    quat_inv,
    quat_mul,
)
from buyofu.motion import Motion

N_SAMPLES = 16
PARAMETRISATION = "time"
ROTATION_WEIGHT = 0.25  # body sizes per radian: a half turn of the hand ~ 0.8 arm lengths
CHANNELS_PER_ROLE = 4  # x, y, z, rotation
# Pieces of a primitive described as well (shares of its frames): a segmenter or an
# annotator may cut one movement in two, and a piece should still be near the whole.
WINDOWS: tuple[tuple[float, float], ...] = ((0.0, 0.5), (0.0, 2 / 3), (1 / 3, 1.0), (0.5, 1.0))
MAGIC = b"BFS1"
# The take's tempo: this percentile of its primitives' durations. The upper quartile, so
# that short pieces and pauses between movements do not pull it down (a median did).
TEMPO_QUANTILE = 75.0


@dataclass
class PrimitiveShape:
    """The normalised features of one primitive (``series``) and their fixed-length vector.

    ``series``: ``(n_samples, 4 * n_roles)`` float32; ``has_rotation``: per role, whether
    its rotation channel is real (False: zeros, left out of distances); ``duration_s``,
    ``scale`` (metres per body size) and ``notes`` say what was done.
    """

    part: str
    start: int
    end: int
    fps: float
    series: np.ndarray
    has_rotation: tuple[bool, ...]
    duration_s: float
    scale: float
    notes: list[str] = field(default_factory=list)
    windows: np.ndarray | None = None  # (len(WINDOWS), n_samples, 4 * n_roles) float32
    tempo: float | None = None  # log(duration / the take's tempo); None: not known

    @property
    def vector(self) -> np.ndarray:
        """``series`` flattened: float32 ``(n_samples * 4 * n_roles,)``.

        Returns
        -------
        np.ndarray
            The flat vector; a view of ``series`` when it is already contiguous float32.
        """
        return np.ascontiguousarray(self.series, dtype=np.float32).reshape(-1)

    @property
    def window_vectors(self) -> np.ndarray:
        """``vector`` of each of the :data:`WINDOWS` pieces, ``(n_windows, D)`` float32
        (none: ``(0, D)``); with ``vector``, what a partial match compares.

        Returns
        -------
        np.ndarray
            ``(len(windows), series.size)`` float32, one flattened window per row.
        """
        if self.windows is None:
            return np.zeros((0, self.series.size), dtype=np.float32)
        return np.ascontiguousarray(self.windows, dtype=np.float32).reshape(len(self.windows), -1)

    @property
    def n_roles(self) -> int:
        """The number of the part's representative points (``buyofu.body.PART_ROLES``).

        Returns
        -------
        int
            ``len(has_rotation)``: one entry per role, mapped or not.
        """
        return len(self.has_rotation)

    def channel_mask(self) -> np.ndarray:
        """Which of the ``4 * n_roles`` channels hold data.

        Returns
        -------
        np.ndarray
            ``(4 * n_roles,)`` bool: True for every ``x, y, z`` channel, and for a role's
            rotation channel when ``has_rotation`` says it is real.
        """
        mask = np.ones(CHANNELS_PER_ROLE * self.n_roles, dtype=bool)
        for r, has in enumerate(self.has_rotation):
            mask[CHANNELS_PER_ROLE * r + 3] = has
        return mask

    def to_bytes(self) -> bytes:
        """A compact, self-describing encoding: ``BFS1``, a JSON header's length (uint32
        little endian), the header, then ``series`` as little-endian float32.

        Returns
        -------
        bytes
            The record; ``windows``, when present, follow ``series`` in the same encoding.
        """
        header = {
            "part": self.part,
            "start": int(self.start),
            "end": int(self.end),
            "fps": float(self.fps),
            "shape": list(self.series.shape),
            "has_rotation": [bool(h) for h in self.has_rotation],
            "duration_s": float(self.duration_s),
            "scale": float(self.scale),
            "notes": list(self.notes),
            "windows": 0 if self.windows is None else len(self.windows),
            "tempo": None if self.tempo is None else float(self.tempo),
        }
        head = json.dumps(header, separators=(",", ":")).encode("utf-8")
        body = np.ascontiguousarray(self.series, dtype="<f4").tobytes()
        if self.windows is not None:
            body += np.ascontiguousarray(self.windows, dtype="<f4").tobytes()
        return MAGIC + struct.pack("<I", len(head)) + head + body

    @classmethod
    def from_bytes(cls, data: bytes) -> PrimitiveShape:
        """The inverse of :meth:`to_bytes`; ``ValueError`` for anything else.

        Parameters
        ----------
        data : bytes-like
            A whole record, as :meth:`to_bytes` writes it.

        Returns
        -------
        PrimitiveShape
            The shape, ``series`` and ``windows`` as float32.

        Raises
        ------
        ValueError
            Not a ``BFS1`` record, or a corrupt header or value count.
        """
        data = bytes(data)
        if len(data) < 8 or data[:4] != MAGIC:
            raise ValueError("not a primitive shape (BFS1) record")
        (n,) = struct.unpack("<I", data[4:8])
        try:
            h = json.loads(data[8 : 8 + n].decode("utf-8"))
            shape = tuple(int(x) for x in h["shape"])
            values = np.frombuffer(data[8 + n :], dtype="<f4").astype(np.float32)
            size = int(np.prod(shape))
            n_win = int(h.get("windows", 0))
            if len(values) != size * (1 + n_win):
                raise ValueError(f"{len(values)} values for {1 + n_win} series of {shape}")
            series = values[:size].reshape(shape)
            windows = values[size:].reshape((n_win, *shape)) if n_win else None
        except (ValueError, KeyError, TypeError, UnicodeDecodeError) as exc:
            raise ValueError(f"corrupt primitive shape record: {exc}") from None
        return cls(
            part=h["part"],
            start=h["start"],
            end=h["end"],
            fps=h["fps"],
            series=series,
            has_rotation=tuple(bool(x) for x in h["has_rotation"]),
            duration_s=h["duration_s"],
            scale=h["scale"],
            notes=list(h.get("notes", [])),
            windows=windows,
            tempo=None if h.get("tempo") is None else float(h["tempo"]),
        )


def _median_distance(motion: Motion, a: str, b: str) -> float:
    pa = motion.positions[:, motion.index(a), :].astype(np.float64)
    pb = motion.positions[:, motion.index(b), :].astype(np.float64)
    d = np.linalg.norm(pa - pb, axis=1)
    d = d[np.isfinite(d)]
    return float(np.median(d)) if d.size else float("nan")


SCALE_CHAINS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("right arm", ("right_shoulder", "right_elbow", "right_hand")),
    ("left arm", ("left_shoulder", "left_elbow", "left_hand")),
    ("torso", (WAIST_ROLE, "head")),
    ("right leg", ("right_hip", "right_knee", "right_foot")),
    ("left leg", ("left_hip", "left_knee", "left_foot")),
)


def body_scale(motion: Motion, part_map: PartMap, part: str) -> tuple[float, str]:
    """The performer's size in metres and what it was measured on.

    The first chain of :data:`SCALE_CHAINS` whose points are all mapped: the sum of the
    median lengths of its links over the take (a bone length, which the movement does
    not change). Without any: the 90th percentile distance of the part's points from the
    waist. Never below 1 cm.

    Parameters
    ----------
    motion : Motion
        The take (positions in metres).
    part_map : PartMap
        The roles of ``motion``'s points.
    part : str
        A key of ``buyofu.body.PART_ROLES``, whose points are measured when no chain is.

    Returns
    -------
    scale : float
        Metres; 1.0 when nothing measures more than 1 cm.
    what : str
        The chain's name (e.g. ``"right arm"``), ``"the part's reach"`` or ``"none (1 m)"``.
    """
    for name, chain in SCALE_CHAINS:
        if all(r in part_map.roles for r in chain):
            pts = [part_map.roles[r] for r in chain]
            if len(set(pts)) < len(pts):
                continue
            total = sum(_median_distance(motion, a, b) for a, b in zip(pts, pts[1:], strict=False))
            if np.isfinite(total) and total > 0.01:
                return float(total), name
    waist = part_map.roles.get(WAIST_ROLE)
    dists = []
    for role in PART_ROLES[part]:
        if role in part_map.roles and waist is not None:
            p = motion.positions[:, motion.index(part_map.roles[role]), :].astype(np.float64)
            w = motion.positions[:, motion.index(waist), :].astype(np.float64)
            d = np.linalg.norm(p - w, axis=1)
            dists.append(d[np.isfinite(d)])
    d = np.concatenate(dists) if dists else np.zeros(0)
    if d.size and np.percentile(d, 90) > 0.01:
        return float(np.percentile(d, 90)), "the part's reach"
    return 1.0, "none (1 m)"


def _resample(values: np.ndarray, at: np.ndarray, grid: np.ndarray) -> np.ndarray:
    return np.stack([np.interp(at, grid, values[:, k]) for k in range(values.shape[1])], axis=1)


def _sample_points(path: np.ndarray, n: int, parametrisation: str) -> np.ndarray:
    """Fractional frame positions (0 .. len-1) of ``n`` samples along ``path`` ``(m, 3)``."""
    m = len(path)
    if m == 1:
        return np.zeros(n)
    frames = np.arange(m, dtype=np.float64)
    if parametrisation == "arc":
        steps = np.linalg.norm(np.diff(path, axis=0), axis=1)
        arc = np.concatenate([[0.0], np.cumsum(steps)])
        if arc[-1] > 1e-9:
            # a little time mixed in keeps the parametrisation strictly increasing at rests
            arc = arc / arc[-1] + 1e-3 * frames / (m - 1)
            return np.interp(np.linspace(arc[0], arc[-1], n), arc, frames)
    return np.linspace(0.0, m - 1.0, n)


def _heading_of(q: np.ndarray) -> np.ndarray:
    """The mean heading (a unit quaternion about Y) of ``(m, 4)`` waist orientations."""
    tw = heading_quaternions(q)
    ok = np.isfinite(tw[:, 3])
    if not ok.any():
        return np.array([0.0, 0.0, 0.0, 1.0])
    tw = tw[ok]
    tw = np.where((tw @ tw[0])[:, None] < 0, -tw, tw)
    mean = tw.mean(axis=0)
    norm = np.linalg.norm(mean)
    return mean / norm if norm > 1e-9 else tw[0]


def describe(
    motion: Motion,
    part: str,
    spans: list[tuple[int, int]] | list[list[int]],
    part_map: PartMap | None = None,
    *,
    n_samples: int = N_SAMPLES,
    parametrisation: str = PARAMETRISATION,
    rotation_weight: float = ROTATION_WEIGHT,
    window_by: str = "time",
    tempo_spans: list[tuple[int, int]] | list[list[int]] | None = None,
) -> list[PrimitiveShape]:
    """The shapes of ``spans`` (``[start, end)`` frames at ``motion.fps``) of one part.

    Parameters
    ----------
    motion : Motion
        The take.
    part : str
        A key of ``buyofu.body.PART_ROLES`` (``"HD"``, ``"BD"``, ``"RAM"``, ``"LAM"``,
        ``"LG"``).
    spans : list of (int, int)
        ``[start, end)`` frames at ``motion.fps``, each inside the take.
    part_map : PartMap or None, optional
        The roles of ``motion``'s points; None: :func:`buyofu.body.auto_part_map`.
    n_samples : int, optional
        Samples per series (default :data:`N_SAMPLES`).
    parametrisation : {"arc", "time"}, optional
        How the samples are spaced (default :data:`PARAMETRISATION`).
    rotation_weight : float, optional
        Body sizes per radian of the rotation channels (default :data:`ROTATION_WEIGHT`).
    window_by : str, optional
        ``"arc"``: the :data:`WINDOWS` are shares of the path length of the part's first
        mapped point; otherwise (default ``"time"``) shares of the frames.
    tempo_spans : list of (int, int) or None, optional
        The take's primitives of the part that set its tempo (``T`` of
        ``PrimitiveShape.tempo``), when ``spans`` are only some of them (default:
        ``spans``).

    Returns
    -------
    list of PrimitiveShape
        One per span, in order, each with its ``windows`` and ``tempo``.

    Raises
    ------
    buyofu.features.PartUnavailable
        The part's points (or all their samples) are missing.
    buyofu.errors.ParameterError
        An unknown part or parametrisation, or a span outside the take.
    """
    if part not in PART_ROLES:
        raise ParameterError(f"unknown part {part!r}; parts are {', '.join(PART_ROLES)}")
    if parametrisation not in ("arc", "time"):
        raise ParameterError("parametrisation must be 'arc' or 'time'")
    pm = part_map if part_map is not None else auto_part_map(motion)
    roles = PART_ROLES[part]
    present = [r for r in roles if r in pm.roles]
    if not present:
        raise PartUnavailable(f"no joint or marker is mapped to {' or '.join(roles)}")
    n = motion.n_frames
    for s, e in spans:
        if not (0 <= s < e <= n):
            raise ParameterError(f"span [{s}, {e}) is outside the take's {n} frames")
    notes: list[str] = []
    scale, scale_what = body_scale(motion, pm, part)
    notes.append(f"size: {scale_what}, {scale:.3f} m")
    waist = pm.roles.get(WAIST_ROLE)
    if waist is not None:
        wi = motion.index(waist)
        waist_pos = fill_missing(motion.positions[:, wi, :]).values
        waist_q = None
        if motion.orientations is not None and np.isfinite(motion.orientations[:, wi, 3]).any():
            waist_q = fill_quaternions(motion.orientations[:, wi, :]).values
    else:
        waist_pos = np.zeros((n, 3))
        waist_q = None
        notes.append("no waist point: positions in the world frame")
    if waist_q is None:
        notes.append("the waist has no orientation: heading not normalised")
    points: list[tuple[np.ndarray, np.ndarray | None] | None] = []
    for role in roles:
        if role not in pm.roles:
            points.append(None)
            continue
        pi = motion.index(pm.roles[role])
        try:
            pos = fill_missing(motion.positions[:, pi, :]).values
        except PartUnavailable:
            raise PartUnavailable(f"{pm.roles[role]} ({role}) has no valid sample") from None
        q = None
        if motion.orientations is not None and np.isfinite(motion.orientations[:, pi, 3]).any():
            q = fill_quaternions(motion.orientations[:, pi, :]).values
        points.append((pos, q))

    def series_of(s: int, e: int) -> tuple[np.ndarray, tuple[bool, ...]]:
        heading = _heading_of(waist_q[s:e]) if waist_q is not None else None
        chans: list[np.ndarray] = []
        has_rot: list[bool] = []
        for pt in points:
            if pt is None:
                chans.append(np.zeros((n_samples, CHANNELS_PER_ROLE)))
                has_rot.append(False)
                continue
            pos, q = pt
            seg = pos[s:e].astype(np.float64)
            if part == "LG":
                origin = waist_pos[s].copy()
                origin[1] = 0.0
                rel = seg - origin[None, :]
            else:
                rel = seg - waist_pos[s:e]
            if heading is not None and np.isfinite(heading).all():
                rel = quat_apply_inverse(np.tile(heading, (len(rel), 1)), rel)
            rel = _interp_nan(rel) / scale
            at = _sample_points(rel, n_samples, parametrisation)
            grid = np.arange(len(rel), dtype=np.float64)
            xyz = _resample(rel, at, grid)
            rot = np.zeros(n_samples)
            real = False
            if q is not None and waist_q is not None:
                angle = _relative_angle(waist_q[s:e], q[s:e])
                if np.isfinite(angle).any():
                    angle = _interp_nan(angle[:, None])[:, 0]
                    rot = np.interp(at, grid, angle) * rotation_weight
                    real = True
            chans.append(np.column_stack([xyz, rot]))
            has_rot.append(real)
        return np.concatenate(chans, axis=1).astype(np.float32), tuple(has_rot)

    out = []
    ref = spans if tempo_spans is None else tempo_spans
    tempos = relative_tempo([int(e) - int(s) for s, e in spans], [int(e) - int(s) for s, e in ref])
    for (s, e), tempo in zip(spans, tempos, strict=True):
        s, e = int(s), int(e)
        series, has_rot = series_of(s, e)
        wins = []
        path = None
        if window_by == "arc":
            first = next(pt for pt in points if pt is not None)
            rel = first[0][s:e].astype(np.float64) - (waist_pos[s:e] if part != "LG" else 0.0)
            path = _interp_nan(rel)
        for a, b in window_spans(s, e, path):
            wins.append(series_of(a, b)[0])
        out.append(
            PrimitiveShape(
                part=part,
                start=s,
                end=e,
                fps=float(motion.fps),
                series=series,
                has_rotation=has_rot,
                duration_s=(e - s) / float(motion.fps),
                scale=scale,
                notes=list(notes),
                windows=np.stack(wins).astype(np.float32),
                tempo=float(tempo),
            )
        )
    return out


def relative_tempo(
    lengths: list[int] | np.ndarray, reference: list[int] | np.ndarray | None = None
) -> np.ndarray:
    """``log(length / T)`` of each span length, ``T`` the :data:`TEMPO_QUANTILE`
    percentile of the ``reference`` lengths (default: ``lengths``; one span alone: 0).
    The unit cancels, so frames do.

    Parameters
    ----------
    lengths : array_like of int
        Span lengths; a length below 1 counts as 1.
    reference : array_like of int or None, optional
        The lengths that set ``T`` (also at least 1 each); None or empty: ``lengths``.

    Returns
    -------
    np.ndarray
        ``(len(lengths),)`` float64 natural logarithms.
    """
    x = np.maximum(np.asarray(lengths, dtype=np.float64), 1.0)
    if x.size == 0:
        return np.zeros(0)
    ref = x if reference is None or len(reference) == 0 else np.asarray(reference, float)
    return np.log(x / np.percentile(np.maximum(ref, 1.0), TEMPO_QUANTILE))


def window_spans(start: int, end: int, path: np.ndarray | None = None) -> list[tuple[int, int]]:
    """The ``[start, end)`` frames of the :data:`WINDOWS` of a primitive (at least two
    frames each): shares of its frames, or with ``path`` (its ``(n, 3)`` positions) of
    its path's length.

    Parameters
    ----------
    start, end : int
        The primitive's ``[start, end)`` frames.
    path : np.ndarray or None, optional
        ``(end - start, 3)`` positions along the primitive (any unit: only shares of the
        length count); None, or a path that does not move: shares of the frames.

    Returns
    -------
    list of (int, int)
        One ``[start, end)`` per :data:`WINDOWS` entry, inside the primitive (the whole
        primitive when it has one frame).
    """
    n = end - start
    out = []
    cum = None
    if path is not None and n >= 2:
        steps = np.linalg.norm(np.diff(path, axis=0), axis=1)
        cum = np.concatenate([[0.0], np.cumsum(steps)])
        cum = cum / cum[-1] if cum[-1] > 1e-9 else None
    for f0, f1 in WINDOWS:
        if cum is not None:
            a = start + int(np.searchsorted(cum, f0, side="right")) - (1 if f0 > 0 else 0)
            b = start + int(np.searchsorted(cum, f1, side="left")) + 1
        else:
            a = start + int(round(f0 * n))
            b = start + int(round(f1 * n))
        a = min(a, end - 2) if n >= 2 else start
        b = max(b, a + 2) if n >= 2 else end
        out.append((max(start, a), min(end, b)))
    return out


def _interp_nan(x: np.ndarray) -> np.ndarray:
    """NaN rows of ``(m, k)`` filled linearly (held at the ends); all-NaN → zeros."""
    x = np.array(x, dtype=np.float64)
    ok = np.isfinite(x).all(axis=1)
    if ok.all():
        return x
    if not ok.any():
        return np.zeros_like(x)
    idx = np.arange(len(x))
    for k in range(x.shape[1]):
        x[~ok, k] = np.interp(idx[~ok], idx[ok], x[ok, k])
    return x


def _relative_angle(q_waist: np.ndarray, q_point: np.ndarray) -> np.ndarray:
    """Angle (radians) of the point's rotation relative to the waist since the first frame."""
    rel = quat_mul(quat_inv(q_waist), q_point)
    ok = np.isfinite(rel[:, 3])
    if not ok.any():
        return np.full(len(rel), np.nan)
    ref = rel[int(np.argmax(ok))]
    dot = np.abs(rel @ ref)
    return 2.0 * np.arccos(np.clip(dot, 0.0, 1.0))


def shape_params() -> dict[str, Any]:
    """The feature parameters, as stored with a suggestion.

    Returns
    -------
    dict
        ``n_samples``, ``parametrisation``, ``rotation_weight``, ``windows`` (lists) and
        ``tempo_quantile``: this module's constants.
    """
    return {
        "n_samples": N_SAMPLES,
        "parametrisation": PARAMETRISATION,
        "rotation_weight": ROTATION_WEIGHT,
        "windows": [list(w) for w in WINDOWS],
        "tempo_quantile": TEMPO_QUANTILE,
    }

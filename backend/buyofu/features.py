"""Features per body part, prepared the paper's way (section 2.1).

- Head, torso and arm points are taken relative to the waist origin, ``p(t) - w(t)``, so
  they do not depend on where the body is or how high (``body_frame`` also offers the
  full waist frame ``R_w(t)^T (p(t) - w(t))``, the heading only, or the world).
- Leg points are turned about the vertical axis through the waist so the body always
  faces front: ``w_h(t) + Y(t)^T (p(t) - w_h(t))`` with ``w_h`` the waist's horizontal
  position and ``Y(t)`` the waist's heading change since the reference frame. The
  translation of walking is kept (the legs carry the root).
- Speed (m/s) is the norm of the central-difference velocity of the prepared point.
- Rotation: ``Qw`` of the point's orientation relative to the waist (for legs: to the
  waist's heading) and to the same relative orientation at the reference frame (the
  first frame where both are known). Taken relative like this, the feature does not
  depend on how a format defines a joint's rest frame (a constant re-basing ``C`` only
  conjugates the relative rotation, which keeps its angle). Quaternion signs are made
  continuous along time, starting from ``+1`` at the reference frame, so ``Qw`` is
  ``cos(theta/2)`` of the rotation since the reference, continuous through theta = pi.

Missing samples (NaN): a gap of at most ``max_gap_s`` between two valid samples is
bridged (positions linearly, orientations by slerp after hemisphere alignment) and
flagged (``Feed.bridged``); a longer gap, and any gap at the start or end of the take,
is left undefined (``Feed.defined`` False, the feed NaN there): no speed is made up
there, and :func:`buyofu.segment.segment` runs the method on each defined piece alone.

Resampling to the analysis rate (:func:`resample_feed`) low-passes the prepared feed
first (:func:`antialias_kernel`: a zero-phase FIR, cut-off 12.5 Hz for 30 fps), so
jitter above the analysis Nyquist frequency does not fold into the speed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from buyofu.body import PART_ROLES, WAIST_ROLE, PartMap
from buyofu.motion import Motion


@dataclass
class Feed:
    """One representative point of a part, prepared for segmentation.

    ``positions``: ``(n_frames, 3)`` metres; ``speed``: ``(n_frames,)`` m/s;
    ``rotation``: ``(n_frames,)`` Qw, or None when the point has no orientation.
    ``defined``: ``(n_frames,)`` bool, False in a long gap or an edge gap of the point or
    of the waist it is taken relative to (the arrays are NaN there); ``bridged``:
    ``(n_frames,)`` bool, True where a short gap was filled. None means all True / all
    False (a feed built by hand).
    """

    role: str
    point: str
    positions: np.ndarray
    speed: np.ndarray
    rotation: np.ndarray | None
    missing_share: float
    notes: list[str]
    defined: np.ndarray | None = None
    bridged: np.ndarray | None = None
    source_defined: np.ndarray | None = None  # ``defined`` at the file's rate

    def defined_mask(self) -> np.ndarray:
        """Where the feed is defined, whether or not ``defined`` was given.

        Returns
        -------
        np.ndarray
            ``(n_frames,)`` bool: ``defined``, or all True when it is None.
        """
        n = self.positions.shape[0]
        return np.ones(n, dtype=bool) if self.defined is None else self.defined

    def bridged_mask(self) -> np.ndarray:
        """Where a short gap was filled, whether or not ``bridged`` was given.

        Returns
        -------
        np.ndarray
            ``(n_frames,)`` bool: ``bridged``, or all False when it is None.
        """
        n = self.positions.shape[0]
        return np.zeros(n, dtype=bool) if self.bridged is None else self.bridged


class PartUnavailable(Exception):
    """A part cannot be segmented from this capture; the message says why."""


MAX_GAP_S = 0.2
# A one-frame jump out and back faster than this (m/s) is a glitch of the capture (a
# marker swapped or misread for a frame), not movement: a hand or foot tops out at 10-20
# m/s in a strike or a kick, and turns round only by slowing down. The shared takes' fastest
# frame-to-frame point speed is 7.9 m/s (CMU 86_01); none has such a frame.
SPIKE_SPEED = 25.0
SPIKE_MIN_JUMP = 0.05  # metres: at very high rates a 25 m/s frame is within the jitter
# The same for orientations: a joint turned out and back in one frame faster than this
# (rad/s) is a glitch (an Euler solver's flip, a rigid body fitted to a swapped marker).
# The fastest human joint rotation measured, a pitcher's shoulder turning inwards, is about
# 120 rad/s (7,000 deg/s) at its peak, and it does not come back within a frame. At 30 fps
# a frame allows more than half a turn, so there no glitch can be told from movement.
SPIKE_TURN = 150.0
SPIKE_MIN_TURN = np.radians(30.0)  # at very high rates


@dataclass
class Bridged:
    """Samples of one point with their short gaps bridged (:func:`fill_missing`).

    ``values``: ``(n_frames, k)``, NaN where ``defined`` is False; ``bridged``: the rows
    filled; ``missing_share``: the share of rows missing in the file; ``long_gaps``:
    ``[start, end)`` rows of the gaps left undefined (longer than the limit, or at an end);
    ``spikes``: the rows taken out as one-frame spikes (:func:`spike_rows`) and bridged.
    """

    values: np.ndarray
    defined: np.ndarray
    bridged: np.ndarray
    missing_share: float
    long_gaps: list[tuple[int, int]]
    spikes: tuple[int, ...] = ()


def spike_rows(x: np.ndarray, fps: float) -> np.ndarray:
    """The rows of ``(n_frames, 3)`` positions (metres) that are one-frame spikes: the
    point lies farther from the midpoint of its two neighbours than it could go and come
    back in one frame at ``SPIKE_SPEED`` (and by more than ``SPIKE_MIN_JUMP``), and
    farther than the neighbours lie from each other, so it went out and came back.

    Parameters
    ----------
    x : np.ndarray
        ``(n_frames, 3)`` positions in metres; NaN rows are never spikes, nor their
        neighbours.
    fps : float
        Their rate, frames per second.

    Returns
    -------
    np.ndarray
        Sorted row indices (int), none at the first or last row.

    >>> x = np.zeros((5, 3)); x[:, 0] = [0.0, 0.01, 1.0, 0.03, 0.04]
    >>> spike_rows(x, 120.0).tolist(), spike_rows(x[[0, 1, 3, 4]], 120.0).tolist()
    ([2], [])
    """
    x = np.asarray(x, dtype=np.float64)
    if x.shape[0] < 3:
        return np.zeros(0, dtype=np.intp)
    a, b, c = x[:-2], x[1:-1], x[2:]
    off = b - 0.5 * (a + c)  # from the neighbours' midpoint
    across = c - a
    d_off = np.einsum("ij,ij->i", off, off)  # squared
    d_across = np.einsum("ij,ij->i", across, across)
    limit = max(SPIKE_SPEED / fps, SPIKE_MIN_JUMP) ** 2
    with np.errstate(invalid="ignore"):
        hit = (d_off > limit) & (d_off > d_across)
    return np.flatnonzero(hit) + 1


def take_out_spikes(x: np.ndarray, fps: float) -> tuple[np.ndarray, np.ndarray]:
    """``x`` with each one-frame spike (:func:`spike_rows`), then each glitch of two or
    three frames (:func:`glitch_starts`), replaced by interpolation between the samples on
    either side, whatever the longest gap bridged, and the rows replaced.

    Spikes two frames apart make the good frame between them look like one too (it lies
    far from both neighbours' midpoint); so a candidate is kept only if it also lies that
    far from the median of the five samples around it (per axis), which the good frame
    between two spikes does not.

    Parameters
    ----------
    x : np.ndarray
        ``(n_frames, 3)`` positions in metres.
    fps : float
        Their rate, frames per second.

    Returns
    -------
    tuple of np.ndarray
        The positions (``x`` itself when there is no spike, else a copy) and the sorted
        rows replaced.

    >>> x = np.zeros((7, 3)); x[:, 0] = [0.0, 0.01, 1.0, 0.03, 1.0, 0.05, 0.06]
    >>> y, rows = take_out_spikes(x, 120.0)
    >>> rows.tolist(), y[:, 0].round(2).tolist()
    ([2, 4], [0.0, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06])
    """
    x0 = x
    x = np.asarray(x, dtype=np.float64)
    # glitches of three, then two frames, found on the samples as they are (a one-frame
    # pass first would take one frame of an uneven glitch for a spike and bridge it
    # towards the other, left in place), bridged; then one-frame spikes on what is left
    runs = np.zeros(0, dtype=np.intp)
    y = x
    for length in (3, 2):
        starts = glitch_starts(y, fps, length)
        if starts.size:
            more = (starts[:, None] + np.arange(length)[None, :]).ravel()
            y = _bridge_rows(y, more)
            runs = np.concatenate((runs, more))
    rows = spike_rows(y, fps)
    if rows.size:
        n = y.shape[0]
        window = np.clip(rows[:, None] + np.arange(-2, 3)[None, :], 0, n - 1)  # edges repeat
        with np.errstate(invalid="ignore"):
            off = y[rows] - np.median(y[window], axis=1)
            far = np.einsum("ij,ij->i", off, off) > max(SPIKE_SPEED / fps, SPIKE_MIN_JUMP) ** 2
        rows = rows[far]
        y = _bridge_rows(y, rows)
    if runs.size:  # sorted, once each (np.union1d would import numpy.ma: ~10 ms a start)
        both = np.zeros(x.shape[0], dtype=bool)
        both[runs] = True
        both[rows] = True
        rows = np.flatnonzero(both)
    return (x0, rows) if not rows.size else (y, rows)


def _bridge_rows(x: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """``x`` with ``rows`` replaced by interpolation between the defined rows around."""
    if not rows.size:
        return x
    y = np.array(x, dtype=np.float64)
    keep = np.isfinite(x @ np.ones(x.shape[1]))
    keep[rows] = False
    good = np.flatnonzero(keep)
    for k in range(x.shape[1]):
        y[rows, k] = np.interp(rows, good, x[good, k])
    return y


def glitch_starts(x: np.ndarray, fps: float, length: int) -> np.ndarray:
    """The first rows of glitches of ``length`` frames in ``(n_frames, 3)`` positions: a
    run of samples that each lie farther from the chord between the samples before and
    after the run than ``SPIKE_SPEED`` allows in one frame (and than those two lie from
    each other), while the samples one further out on either side follow on from those
    two within that distance (so the run is out and back, between steady samples). A
    one-frame spike is :func:`spike_rows`'s; runs longer than three frames are left (the
    capture lost the point for longer: a gap of its own, not a glitch).

    Parameters
    ----------
    x : np.ndarray
        ``(n_frames, 3)`` positions in metres; NaN rows are never in a glitch, nor next
        to one.
    fps : float
        Their rate, frames per second.
    length : int
        Frames in the run, 2 or more.

    Returns
    -------
    np.ndarray
        Sorted first rows (int) of the runs found.

    >>> x = np.zeros((8, 3)); x[:, 0] = np.arange(8) * 0.01; x[[3, 4], 1] = 1.0
    >>> glitch_starts(x, 120.0, 2).tolist(), glitch_starts(x, 120.0, 3).tolist()
    ([3], [])
    """
    x = np.asarray(x, dtype=np.float64)
    n = x.shape[0]
    if n < length + 4:
        return np.zeros(0, dtype=np.intp)
    limit = max(SPIKE_SPEED / fps, SPIKE_MIN_JUMP) ** 2
    m = n - length - 3  # candidate first rows 2 .. n-length-2
    a, c = x[1 : 1 + m], x[2 + length : 2 + length + m]  # just before and after the run
    across = c - a
    d_across = np.einsum("ij,ij->i", across, across)
    with np.errstate(invalid="ignore"):
        # the point is back within what it could travel over the run at SPIKE_SPEED (a
        # loss of four frames split in two shifted halves is not two glitches)
        hit = d_across <= (length + 1) ** 2 * limit
        for i in range(length):
            off = x[2 + i : 2 + i + m] - (a + (i + 1) / (length + 1) * across)
            d_off = np.einsum("ij,ij->i", off, off)
            hit &= (d_off > limit) & (d_off > d_across)
        for outer, inner in ((x[:m], a), (x[3 + length : 3 + length + m], c)):
            step = outer - inner
            hit &= np.einsum("ij,ij->i", step, step) <= limit
    starts = np.flatnonzero(hit) + 2
    # overlapping candidates (one glitch seen from two starts): the first of each
    return starts[np.concatenate(([True], np.diff(starts) > length))] if starts.size else starts


def quaternion_spike_rows(q: np.ndarray, fps: float) -> np.ndarray:
    """The rows of ``(n_frames, 4)`` orientations that are one-frame spikes: the
    rotation lies farther than ``SPIKE_TURN / fps`` (and ``SPIKE_MIN_TURN``) from both of
    its neighbours, which lie nearer than that to each other (it turned out and came back),
    and from at least three of the four samples within two frames (so the good frame
    between two spikes two frames apart is not one). ``q`` and ``-q`` are one rotation:
    the angle between two is ``2 acos |q1 · q2|``.

    Parameters
    ----------
    q : np.ndarray
        ``(n_frames, 4)`` unit quaternions ``(x, y, z, w)``; NaN rows are never spikes,
        nor their neighbours.
    fps : float
        Their rate, frames per second.

    Returns
    -------
    np.ndarray
        Sorted row indices (int), none at the first or last row; none at all when the
        rate allows a turn of more than half a revolution a frame.

    >>> from scipy.spatial.transform import Rotation as R
    >>> q = R.from_euler("z", [[0], [1], [90], [3], [4], [5]], degrees=True).as_quat()
    >>> quaternion_spike_rows(q, 120.0).tolist(), quaternion_spike_rows(q, 30.0).tolist()
    ([2], [])
    """
    q = np.asarray(q, dtype=np.float64)
    n = q.shape[0]
    limit = max(SPIKE_TURN / fps, SPIKE_MIN_TURN)
    if n < 3 or limit >= np.pi:
        return np.zeros(0, dtype=np.intp)
    near = np.cos(limit / 2.0)  # |dot| above this: nearer than the limit

    def far(k: int) -> np.ndarray:  # (n - 4,) rows 2 .. n-3 against the row k frames on
        with np.errstate(invalid="ignore"):
            dot = np.abs(np.einsum("ij,ij->i", q[2 : n - 2], q[2 + k : n - 2 + k or None]))
            return dot < near

    def near_pair(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        with np.errstate(invalid="ignore"):
            return np.abs(np.einsum("ij,ij->i", a, b)) >= near

    # rows 1 .. n-2: out and back against the immediate neighbours
    with np.errstate(invalid="ignore"):
        d_prev = np.abs(np.einsum("ij,ij->i", q[1:-1], q[:-2])) < near
        d_next = np.abs(np.einsum("ij,ij->i", q[1:-1], q[2:])) < near
    hit = d_prev & d_next & near_pair(q[:-2], q[2:])
    # the five-sample check: far from at least three of the four around (all three
    # there are at the second and the last but one row)
    count = d_prev.astype(np.int8) + d_next
    if n >= 5:
        count[1:-1] += far(-2) + far(2)
    if n >= 4:
        with np.errstate(invalid="ignore"):
            count[0] += np.abs(q[1] @ q[3]) < near  # row 1 against row 3
            count[-1] += np.abs(q[-2] @ q[-4]) < near  # row n-2 against row n-4
    hit &= count >= 3
    return np.flatnonzero(hit) + 1


def take_out_quaternion_spikes(q: np.ndarray, fps: float) -> tuple[np.ndarray, np.ndarray]:
    """``q`` with each one-frame spike (:func:`quaternion_spike_rows`) replaced by slerp
    between the good samples on either side (in one hemisphere), and the rows replaced.

    Parameters
    ----------
    q : np.ndarray
        ``(n_frames, 4)`` unit quaternions ``(x, y, z, w)``.
    fps : float
        Their rate, frames per second.

    Returns
    -------
    tuple of np.ndarray
        The orientations (``q`` itself when there is no spike, else a float64 copy) and
        the sorted rows replaced.
    """
    rows = quaternion_spike_rows(q, fps)
    if not rows.size:
        return q, rows
    out = np.array(q, dtype=np.float64)
    keep = np.isfinite(out @ np.ones(4))
    keep[rows] = False
    good = np.flatnonzero(keep)
    after = np.searchsorted(good, rows)  # a spike has a defined row on each side
    i0, i1 = good[after - 1], good[after]
    out[rows] = slerp(out[i0], out[i1], (rows - i0) / (i1 - i0))  # in one hemisphere
    return out, rows


def defined_runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """``[start, end)`` of each run of True in a 1-d bool array.

    Parameters
    ----------
    mask : np.ndarray
        ``(n,)`` bool.

    Returns
    -------
    list of tuple of int
        ``(start, end)`` of each run, in order; empty when ``mask`` has no True.
    """
    d = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(d == 1).tolist(), np.flatnonzero(d == -1).tolist(), strict=True))


def _gaps(bad: np.ndarray, max_gap: float) -> tuple[np.ndarray, list[tuple[int, int]]]:
    """Rows to bridge (gaps of at most ``max_gap`` rows between valid rows) and the
    ``[start, end)`` of the gaps left open (longer ones, and those at either end)."""
    n = len(bad)
    short = np.zeros(n, dtype=bool)
    open_gaps: list[tuple[int, int]] = []
    for start, end in defined_runs(bad):
        if start == 0 or end == n or end - start > max_gap:
            open_gaps.append((start, end))
        else:
            short[start:end] = True
    return short, open_gaps


def fill_missing(x: np.ndarray, max_gap: float = np.inf) -> Bridged:
    """Linear interpolation along axis 0 of the NaN rows of ``(n_frames, k)`` in gaps of
    at most ``max_gap`` rows between valid rows; longer gaps and the rows before the
    first / after the last valid row stay NaN (undefined: holding the edge value would
    be a rest that did not happen). Raises :class:`PartUnavailable` when no row is valid.

    Parameters
    ----------
    x : np.ndarray
        ``(n_frames, k)`` samples; a row with a NaN or inf in any column is missing.
    max_gap : float, optional
        Longest gap bridged, in rows (frames at the samples' rate); default: no limit.

    Returns
    -------
    Bridged
        ``values`` float64 ``(n_frames, k)``, the missing rows outside bridged gaps NaN.

    Raises
    ------
    PartUnavailable
        When no row is valid.

    >>> b = fill_missing(np.array([[np.nan], [0.0], [np.nan], [2.0], [np.nan] * 1]), 1)
    >>> b.values[:, 0].tolist()[1:4], b.defined.tolist(), b.bridged.tolist()
    ([0.0, 1.0, 2.0], [False, True, True, True, False], [False, False, True, False, False])
    """
    x = np.asarray(x, dtype=np.float64)
    bad = ~np.isfinite(x @ np.ones(x.shape[1]))  # a NaN or inf in any column
    n = x.shape[0]
    if not bad.any():
        return Bridged(x, np.ones(n, dtype=bool), np.zeros(n, dtype=bool), 0.0, [])
    if bad.all():
        raise PartUnavailable("no valid sample")
    short, open_gaps = _gaps(bad, max_gap)
    out = x.copy()
    out[bad] = np.nan
    if short.any():
        good = np.flatnonzero(~bad)
        rows = np.flatnonzero(short)
        for k in range(x.shape[1]):
            out[rows, k] = np.interp(rows, good, x[good, k])
    return Bridged(out, ~bad | short, short, float(bad.mean()), open_gaps)


def slerp(q0: np.ndarray, q1: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Spherical linear interpolation of ``(n, 4)`` unit quaternions at ``u`` ``(n,)`` in
    [0, 1], along the shorter arc (``q1`` is taken in ``q0``'s hemisphere first).

    Parameters
    ----------
    q0, q1 : np.ndarray
        ``(n, 4)`` unit quaternions ``(x, y, z, w)``, the ends of each arc.
    u : np.ndarray
        ``(n,)`` position along each arc: 0 gives ``q0``, 1 gives ``q1`` (up to sign).

    Returns
    -------
    np.ndarray
        ``(n, 4)`` unit quaternions.
    """
    dot = np.einsum("ij,ij->i", q0, q1)
    q1 = np.where(dot[:, None] < 0, -q1, q1)
    dot = np.clip(np.abs(dot), -1.0, 1.0)
    theta = np.arccos(dot)
    small = theta < 1e-6
    sin = np.where(small, 1.0, np.sin(theta))
    a = np.where(small, 1.0 - u, np.sin((1.0 - u) * theta) / sin)
    b = np.where(small, u, np.sin(u * theta) / sin)
    out = a[:, None] * q0 + b[:, None] * q1
    return out / np.linalg.norm(out, axis=1, keepdims=True)


def fill_quaternions(q: np.ndarray, max_gap: float = np.inf, normalise: bool = True) -> Bridged:
    """:func:`fill_missing` for ``(n_frames, 4)`` unit quaternions: a short gap is filled
    by slerp between the valid samples on either side, after putting the later one in
    the earlier one's hemisphere (``q`` and ``-q`` are one rotation; interpolating the
    components of two opposite signs would pass near zero). Rows are normalised (without
    a gap, only if ``normalise``: :func:`resample_rows` normalises after filtering).

    Parameters
    ----------
    q : np.ndarray
        ``(n_frames, 4)`` quaternions ``(x, y, z, w)``; a row with any non-finite
        component is missing.
    max_gap : float, optional
        Longest gap bridged, in rows (frames at the samples' rate); default: no limit.
    normalise : bool, optional
        Normalise the rows when none is missing (default True).

    Returns
    -------
    Bridged
        ``values`` float64 ``(n_frames, 4)``, the missing rows outside bridged gaps NaN.

    Raises
    ------
    PartUnavailable
        When no row is valid.
    """
    q = np.asarray(q, dtype=np.float64)
    bad = ~np.isfinite(q @ np.ones(4))
    n = q.shape[0]
    if bad.all():
        raise PartUnavailable("no valid sample")
    if not bad.any():
        out = q / np.sqrt(np.einsum("ij,ij->i", q, q))[:, None] if normalise else q
        return Bridged(out, np.ones(n, dtype=bool), np.zeros(n, dtype=bool), 0.0, [])
    out = q / np.linalg.norm(np.where(bad[:, None], 1.0, q), axis=1, keepdims=True)
    out[bad] = np.nan
    short, open_gaps = _gaps(bad, max_gap)
    rows = np.flatnonzero(short)
    if rows.size:
        good = np.flatnonzero(~bad)
        after = np.searchsorted(good, rows)  # short gaps always have a valid row on each side
        i0, i1 = good[after - 1], good[after]
        u = (rows - i0) / (i1 - i0)
        out[rows] = slerp(out[i0], out[i1], u)
    return Bridged(out, ~bad | short, short, float(bad.mean()), open_gaps)


def speed_of(positions: np.ndarray, fps: float) -> np.ndarray:
    """``(n_frames, 3)`` metres → ``(n_frames,)`` speed in m/s (central differences,
    one-sided at the ends). NaN rows stay NaN; each run of finite rows is differentiated
    on its own, so no speed is taken across a gap.

    Parameters
    ----------
    positions : np.ndarray
        ``(n_frames, 3)`` positions in metres at ``fps``; NaN rows are missing.
    fps : float
        Frame rate of ``positions``, frames per second.

    Returns
    -------
    np.ndarray
        ``(n_frames,)`` speed in m/s, NaN where the row is; 0 for a defined row alone
        between gaps, or alone in a one-frame take.
    """
    n = positions.shape[0]
    ok = np.isfinite(positions @ np.ones(positions.shape[1]))
    if n < 2:
        return np.where(ok, 0.0, np.nan)
    if ok.all():
        return np.linalg.norm(np.gradient(positions, axis=0) * fps, axis=1)
    out = np.full(n, np.nan)
    for start, end in defined_runs(ok):
        if end - start == 1:
            out[start] = 0.0
        else:
            vel = np.gradient(positions[start:end], axis=0) * fps
            out[start:end] = np.linalg.norm(vel, axis=1)
    return out


def continuous_quaternions(q: np.ndarray) -> np.ndarray:
    """Flip signs of ``(n, 4)`` quaternions so consecutive ones lie in one hemisphere.

    Parameters
    ----------
    q : np.ndarray
        ``(n, 4)`` quaternions ``(x, y, z, w)``; the first keeps its sign. The sign is not
        followed across a NaN row (the row after one keeps its own).

    Returns
    -------
    np.ndarray
        ``(n, 4)`` float64 copy, the same rotations.
    """
    q = np.array(q, dtype=np.float64)
    if len(q) < 2:
        return q
    flips = np.einsum("ij,ij->i", q[1:], q[:-1]) < 0
    if not flips.any():
        return q
    odd = np.logical_xor.accumulate(np.concatenate([[False], flips]))
    q[odd] *= -1.0
    return q


def heading_quaternions(q_waist: np.ndarray) -> np.ndarray:
    """Twist about the vertical (Y) axis of ``(n, 4)`` (x, y, z, w) orientations.

    Parameters
    ----------
    q_waist : np.ndarray
        ``(n, 4)`` unit quaternions ``(x, y, z, w)`` in the Y-up world; NaN rows missing.

    Returns
    -------
    np.ndarray
        ``(n, 4)`` unit quaternions about Y (only ``y`` and ``w`` nonzero); the identity
        where the twist is undefined (a 180 degree swing), NaN where the input is.
    """
    twist = np.zeros_like(q_waist)
    twist[:, 1] = q_waist[:, 1]
    twist[:, 3] = q_waist[:, 3]
    norm = np.linalg.norm(twist, axis=1)
    norm[norm < 1e-12] = 1.0  # a 180 degree swing: heading undefined, take none
    twist /= norm[:, None]
    twist[np.linalg.norm(twist, axis=1) < 1e-12] = (0.0, 0.0, 0.0, 1.0)
    return twist


def _orientation(
    motion: Motion, index: int, max_gap: float, normalise: bool = True
) -> Bridged | None:
    if motion.orientations is None:
        return None
    q = motion.orientations[:, index, :]
    if not np.isfinite(q[:, 3]).any():
        return None
    # a one-frame spike is replaced by slerp between its neighbours and counted as a
    # bridged sample (whatever max_gap: a spike is not a gap of the file's)
    clean, spikes = take_out_quaternion_spikes(q, motion.fps)
    out = fill_quaternions(clean, max_gap, normalise)
    if spikes.size:
        out.bridged = out.bridged.copy()
        out.bridged[spikes] = True
        out.spikes = tuple(spikes.tolist())
    return out


def quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of ``(..., 4)`` quaternions ``(x, y, z, w)``: rotation ``a`` after ``b``.

    Parameters
    ----------
    a, b : np.ndarray
        ``(..., 4)`` quaternions, broadcast against each other.

    Returns
    -------
    np.ndarray
        ``(..., 4)`` product ``a ⊗ b``.
    """
    ax, ay, az, aw = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    bx, by, bz, bw = b[..., 0], b[..., 1], b[..., 2], b[..., 3]
    return np.stack(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ],
        axis=-1,
    )


def quat_inv(q: np.ndarray) -> np.ndarray:
    """Inverse of unit quaternions (the conjugate).

    Parameters
    ----------
    q : np.ndarray
        ``(..., 4)`` unit quaternions ``(x, y, z, w)``.

    Returns
    -------
    np.ndarray
        ``(..., 4)`` float64 copy with ``x, y, z`` negated.
    """
    out = np.array(q, dtype=np.float64)
    out[..., :3] *= -1.0
    return out


def quat_apply_inverse(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate ``(n, 3)`` vectors by the inverse of ``(n, 4)`` unit quaternions.

    Parameters
    ----------
    q : np.ndarray
        ``(n, 4)`` unit quaternions ``(x, y, z, w)``.
    v : np.ndarray
        ``(n, 3)`` vectors (any unit).

    Returns
    -------
    np.ndarray
        ``(n, 3)``, ``R(q[i])^T v[i]`` for each row; NaN where either input is.
    """
    u = -q[:, :3]
    w = q[:, 3:4]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def _relative_feature(q_ref_frame: np.ndarray, q_point: np.ndarray) -> np.ndarray:
    """Qw of ``q_ref_frame^-1 q_point`` relative to its value at the first defined frame,
    sign-continuous; NaN where either input is.

    Only the scalar part of ``rel_0^-1 rel_t`` is needed: for unit quaternions it is the
    4-d dot product ``rel_0 . rel_t``; and left-multiplying by the constant ``rel_0^-1``
    keeps the dot products of consecutive samples, so the signs are made continuous on
    ``rel`` itself. Across an undefined gap the sign cannot be followed: each defined
    piece after the first starts with Qw >= 0 (the shorter way from the reference).
    """
    rel = quat_mul(quat_inv(q_ref_frame), q_point)
    ok = np.isfinite(rel[:, 3])
    if not ok.any():
        return np.full(len(rel), np.nan)
    ref = rel[int(np.argmax(ok))]
    if len(rel) > 1:
        flips = np.concatenate([[False], np.einsum("ij,ij->i", rel[1:], rel[:-1]) < 0])
        sign = np.where(np.logical_xor.accumulate(flips), -1.0, 1.0)
    else:
        sign = np.ones(len(rel))
    w = sign * (rel @ ref)
    for start, end in defined_runs(ok):
        if w[start] < 0:
            w[start:end] *= -1.0
    return w


def heading_change(q_waist: np.ndarray) -> np.ndarray:
    """The waist's rotation about the vertical since its first defined frame, ``(n, 4)``.

    Parameters
    ----------
    q_waist : np.ndarray
        ``(n, 4)`` waist orientations ``(x, y, z, w)`` in the Y-up world; NaN rows missing.

    Returns
    -------
    np.ndarray
        ``(n, 4)`` unit quaternions about Y (:func:`heading_quaternions` relative to its
        value at the first defined frame, the identity there); NaN where the input is.
    """
    head_q = heading_quaternions(q_waist)
    ok = np.isfinite(head_q[:, 3])
    first = int(np.argmax(ok)) if ok.any() else 0
    return quat_mul(quat_inv(head_q[first])[None, :], head_q)


BODY_FRAMES = ("waist_origin", "waist", "waist_heading", "world")


def _gap_notes(name: str, what: str, b: Bridged, fps: float, max_gap: float) -> list[str]:
    notes = []
    if b.spikes:
        mask = np.zeros(len(b.defined), dtype=bool)
        mask[list(b.spikes)] = True
        # orientations are checked a frame at a time: neighbouring rows are two spikes
        runs = [(r, r + 1) for r in b.spikes] if what == "orientation" else defined_runs(mask)
        how = (
            f"turned out and back faster than {SPIKE_TURN:g} rad/s"
            if what == "orientation"
            else f"out and back faster than {SPIKE_SPEED:g} m/s"
        )
        for kind, chosen in (
            ("one-frame spike(s)", [r for r in runs if r[1] - r[0] == 1]),
            ("glitch(es) of two or three frames", [r for r in runs if r[1] - r[0] > 1]),
        ):
            if not chosen:
                continue
            at = ", ".join([f"{r0 / fps:.2f}" for r0, _ in chosen[:5]] + ["…"] * (len(chosen) > 5))
            notes.append(
                f"{name}: {len(chosen)} {kind} in its {what} ({how}) taken out"
                f" and bridged, at {at} s"
            )
    gaps = b.bridged
    if b.spikes:  # said above; a gap of the file's own is counted below
        gaps = gaps.copy()
        gaps[list(b.spikes)] = False
    n_short = len(defined_runs(gaps))
    if n_short:
        notes.append(
            f"{name}: {n_short} gap(s) in its {what} of at most {max_gap / fps:.3g} s bridged"
            " (boundaries there are listed in filled_boundaries)"
        )
    for start, end in b.long_gaps:
        where = "at the start" if start == 0 else "at the end" if end == len(b.defined) else ""
        notes.append(
            f"{name}: {what} missing {where or 'for'} {(end - start) / fps:.3g} s"
            f" ({start / fps:.3f} to {end / fps:.3f} s): not bridged, no boundary there"
        )
    return notes


def prepare_part(
    motion: Motion,
    part_map: PartMap,
    part: str,
    body_frame: str = "waist_origin",
    *,
    max_gap_s: float = MAX_GAP_S,
    cache: dict[tuple[str, int], Any] | None = None,
    analysis_fps: float = 0.0,
) -> list[Feed]:
    """The feeds of one part: one per representative role the capture has.

    ``body_frame`` says how head, torso and arm points are taken relative to the waist:
    ``"waist_origin"`` (default, the paper's "waist position as the origin"): the point
    minus the waist, so it depends neither on where the body is nor how high;
    ``"waist"``: also turned into the waist's orientation (so it does not depend on which
    way the body faces either; on marker data the waist's tilt comes from a few markers
    on the back and moves the arms with the trunk); ``"waist_heading"``: origin, turned
    by the waist's heading (rotation about the vertical) only; ``"world"``: no transform.
    Legs always use the heading (the paper's "facing front").
    ``max_gap_s``: gaps up to this long (seconds) are bridged, longer ones left undefined
    (:func:`fill_missing`). Raises :class:`PartUnavailable` when the part's points are
    missing.

    ``cache``: a dict shared by the calls for the parts of one motion, so the waist (and
    any point two parts share) is filled once; never reuse it for another motion or
    another ``max_gap_s`` or ``analysis_fps``.

    ``analysis_fps`` (0: the file's rate): the rate of the feeds. Each input point is
    bridged at the file's rate, low-passed and resampled (:func:`resample_rows`: the
    capture resampled to that rate with an anti-alias filter), and the features are
    computed at the analysis rate; ``Feed.source_defined`` keeps the file-rate mask.

    Parameters
    ----------
    motion : Motion
        The capture, at its file rate ``motion.fps``.
    part_map : PartMap
        Which point plays each role (the part's roles and the waist, ``root``).
    part : str
        A key of ``PART_ROLES``: ``"HD"``, ``"BD"``, ``"RAM"``, ``"LAM"`` or ``"LG"``.
    body_frame : str, optional
        One of ``BODY_FRAMES`` (above); unused for ``"LG"``.
    max_gap_s : float, optional
        Longest gap bridged, seconds (default ``MAX_GAP_S``, 0.2 s).
    cache : dict, optional
        Shared between the parts of one motion (above); None for a private one.
    analysis_fps : float, optional
        Rate of the feeds, frames per second; 0 (default) or ``motion.fps``: no resampling.

    Returns
    -------
    list of Feed
        One per role of ``PART_ROLES[part]`` that ``part_map`` maps, in that order, each
        sampled at the analysis rate (speed in m/s at that rate).

    Raises
    ------
    PartUnavailable
        When no point is mapped to the part's roles, or a mapped point (or the waist) has
        no valid sample.
    ValueError
        When ``body_frame`` is not one of ``BODY_FRAMES``.
    """
    memo: dict[tuple[str, int], Any] = {} if cache is None else cache
    src_fps = motion.fps
    max_gap = max_gap_s * src_fps
    rate = analysis_fps if analysis_fps > 0 else src_fps
    resampled = abs(rate - src_fps) > 1e-9

    def at_rate(b: Bridged, quaternion: bool) -> Bridged:
        if not resampled:
            return b
        values, defined, bridged = resample_rows(
            b.values, b.defined, b.bridged, src_fps, rate, quaternion=quaternion
        )
        return Bridged(values, defined, bridged, b.missing_share, b.long_gaps)

    def position_pair(index: int) -> tuple[Bridged, Bridged]:
        key = ("position", index)
        if key not in memo:
            # a one-frame spike is replaced by its neighbours' midpoint and counted as a
            # bridged sample (whatever max_gap: a spike is not a gap of the file's)
            clean, spikes = take_out_spikes(motion.positions[:, index, :], src_fps)
            native = fill_missing(clean, max_gap)
            if spikes.size:
                native.bridged = native.bridged.copy()
                native.bridged[spikes] = True
                native.spikes = tuple(spikes.tolist())
            memo[key] = (native, at_rate(native, False))
        return memo[key]

    def orientation_pair(index: int) -> tuple[Bridged, Bridged] | None:
        key = ("orientation", index)
        if key not in memo:
            native = _orientation(motion, index, max_gap, normalise=not resampled)
            memo[key] = None if native is None else (native, at_rate(native, True))
        return memo[key]

    def position(index: int) -> Bridged:
        return position_pair(index)[1]

    def orientation(index: int) -> Bridged | None:
        pair = orientation_pair(index)
        return None if pair is None else pair[1]

    def native(b: Bridged) -> Bridged:  # the file-rate version of an input, for notes
        for pair in memo.values():
            if isinstance(pair, tuple) and len(pair) == 2 and pair[1] is b:
                return pair[0]
        return b

    def heading(kind: str, waist_q: np.ndarray) -> np.ndarray:  # of the one waist
        key = (f"heading {kind}", -1)
        if key not in memo:
            memo[key] = heading_quaternions(waist_q) if kind == "twist" else heading_change(waist_q)
        return memo[key]

    if body_frame not in BODY_FRAMES:
        raise ValueError(f"body_frame must be one of {BODY_FRAMES}")
    roles = PART_ROLES[part]
    present = [r for r in roles if r in part_map.roles]
    if not present:
        wanted = " or ".join(roles)
        raise PartUnavailable(f"no joint or marker is mapped to {wanted}")
    fps = src_fps  # for the notes (file frames and seconds)
    waist_name = part_map.roles.get(WAIST_ROLE)
    waist_pos = waist_q = None
    waist_b: list[Bridged] = []
    notes: list[str] = []
    if waist_name is not None:
        wi = motion.index(waist_name)
        try:
            wp = position(wi)
        except PartUnavailable:
            raise PartUnavailable(f"the waist {waist_name} has no valid sample") from None
        wq = orientation(wi)
        waist_pos = wp.values
        waist_b.append(wp)
        notes += _gap_notes(waist_name, "position", native(wp), fps, max_gap)
        if wq is None:
            notes.append(
                "the waist has no orientation: positions are relative to the waist origin only"
            )
        else:
            waist_q = wq.values
            waist_b.append(wq)
            notes += _gap_notes(waist_name, "orientation", native(wq), fps, max_gap)
    else:
        notes.append("no waist point: positions are taken in the world frame")
    feeds = []
    for role in present:
        name = part_map.roles[role]
        pi = motion.index(name)
        try:
            pb = position(pi)
        except PartUnavailable:
            raise PartUnavailable(f"{name} ({role}) has no valid sample") from None
        qb = orientation(pi)
        pos = pb.values
        q_point = None if qb is None else qb.values
        used = [pb] + ([] if qb is None else [qb])
        if part == "LG":
            if waist_pos is not None and waist_q is not None:
                hub = waist_pos.copy()
                hub[:, 1] = 0.0
                prepared = hub + quat_apply_inverse(heading("change", waist_q), pos - hub)
                used += waist_b
            else:
                prepared = pos
            if q_point is not None:
                frame_q = (
                    heading("twist", waist_q)
                    if waist_q is not None
                    else np.tile([0.0, 0.0, 0.0, 1.0], (len(pos), 1))
                )
                rotation = _relative_feature(frame_q, q_point)
            else:
                rotation = None
        else:
            if waist_pos is not None and body_frame != "world":
                rel = pos - waist_pos
                if waist_q is not None and body_frame == "waist":
                    rel = quat_apply_inverse(waist_q, rel)
                elif waist_q is not None and body_frame == "waist_heading":
                    rel = quat_apply_inverse(heading("change", waist_q), rel)
                prepared = rel
                used += waist_b[:1] if body_frame == "waist_origin" else waist_b
            else:
                prepared = pos
            if q_point is not None:
                frame_q = (
                    waist_q if waist_q is not None else np.tile([0.0, 0.0, 0.0, 1.0], (len(pos), 1))
                )
                rotation = _relative_feature(frame_q, q_point)
                if waist_q is not None:
                    used += waist_b[1:]
            else:
                rotation = None
        point_notes = list(notes) + _gap_notes(name, "position", native(pb), fps, max_gap)
        if qb is not None:
            point_notes += _gap_notes(name, "orientation", native(qb), fps, max_gap)
        if rotation is None:
            point_notes.append(f"{name} has no orientation: no rotation feature (case 4)")
        defined = np.logical_and.reduce([b.defined for b in used])
        bridged = np.logical_or.reduce([b.bridged for b in used]) & defined
        source_defined = np.logical_and.reduce([native(b).defined for b in used])
        if not defined.all():
            prepared = np.where(defined[:, None], prepared, np.nan)
            if rotation is not None:
                rotation = np.where(defined, rotation, np.nan)
        feeds.append(
            Feed(
                role=role,
                point=name,
                positions=prepared,
                speed=speed_of(prepared, rate),
                rotation=rotation,
                missing_share=pb.missing_share,
                notes=point_notes,
                defined=defined,
                bridged=bridged,
                source_defined=source_defined,
            )
        )
    return feeds


def analysis_times(n_frames: int, fps: float, analysis_fps: float) -> np.ndarray:
    """Positions (in native frames, float) of the analysis-rate samples of a take.

    Parameters
    ----------
    n_frames : int
        Length of the take at ``fps``.
    fps : float
        The take's (native) frame rate, frames per second.
    analysis_fps : float
        The analysis rate, frames per second (> 0).

    Returns
    -------
    np.ndarray
        ``(n_out,)`` float, ``0, r, 2r, ...`` with ``r = fps / analysis_fps``, up to the
        last native frame ``n_frames - 1``.
    """
    n_out = int(np.floor((n_frames - 1) * analysis_fps / fps)) + 1
    return np.arange(n_out) * (fps / analysis_fps)


# The anti-alias low-pass, in shares of the analysis Nyquist frequency (analysis_fps / 2):
# flat up to PASS_EDGE (10 Hz at 30 fps, above the 6-10 Hz of voluntary human movement),
# 47-53 dB down, depending on the ratio of the rates (docs/algorithm.md), from the Nyquist
# frequency (15 Hz) up, so what is above it cannot fold back into the band; the cut-off
# (-6 dB) is midway.
ANTIALIAS_PASS_EDGE = 2.0 / 3.0
ANTIALIAS_STOP_EDGE = 1.0
HAMMING_WIDTH = 3.3  # a Hamming-windowed sinc of N taps has a transition ~3.3 / N cycles/sample


def antialias_kernel(fps: float, analysis_fps: float) -> np.ndarray:
    """The FIR low-pass applied at ``fps`` before resampling to ``analysis_fps``.

    A Hamming-windowed sinc, odd length, symmetric (so applied centred it is zero-phase),
    unit gain at 0 Hz. Cut-off ``(ANTIALIAS_PASS_EDGE + 1) / 2`` of the analysis Nyquist
    frequency (12.5 Hz for 30 fps), transition from ``ANTIALIAS_PASS_EDGE`` (10 Hz) to
    the Nyquist frequency (15 Hz); the length grows with ``fps / analysis_fps`` (81 taps,
    0.67 s, at 120 → 30 fps).

    Parameters
    ----------
    fps : float
        The rate the kernel is applied at (the file's), frames per second.
    analysis_fps : float
        The lower rate resampled to, frames per second; it sets the band edges.

    Returns
    -------
    np.ndarray
        ``(n_taps,)`` float64, odd length, symmetric, summing to 1.

    >>> k = antialias_kernel(120.0, 30.0)
    >>> len(k), round(float(k.sum()), 12)
    (81, 1.0)
    """
    nyquist = analysis_fps / 2.0
    f_pass, f_stop = ANTIALIAS_PASS_EDGE * nyquist, ANTIALIAS_STOP_EDGE * nyquist
    cutoff = (f_pass + f_stop) / 2.0 / fps  # cycles per native sample
    n_taps = int(np.ceil(HAMMING_WIDTH * fps / (f_stop - f_pass)))
    n_taps += 1 - n_taps % 2
    m = np.arange(n_taps) - (n_taps - 1) / 2.0
    kernel = 2.0 * cutoff * np.sinc(2.0 * cutoff * m) * np.hamming(n_taps)
    return kernel / kernel.sum()


def lowpass(x: np.ndarray, kernel: np.ndarray, step: int = 1, start: int = 0) -> np.ndarray:
    """``x`` ``(n,)`` or ``(n, k)`` filtered along axis 0 by a symmetric FIR ``kernel``,
    zero-phase (centred), kept at every ``step``-th sample from ``start`` (the filter is
    only evaluated there). The ends are extended by odd reflection about the
    first and last samples (``2 x[0] - x[i]``, scipy's ``filtfilt`` default): no step at
    the ends, and a take that starts or ends moving keeps its value and slope there. The
    end samples themselves are kept as they are, so their own jitter is not filtered
    (it fades over half the kernel). Fitting a line or a parabola to the ends instead
    was tried: on the DFKI takes, which start with the hand accelerating, it left a
    step at the start and so a boundary there in most takes.

    Parameters
    ----------
    x : np.ndarray
        ``(n,)`` or ``(n, k)`` samples, finite (filter one defined run at a time).
    kernel : np.ndarray
        Odd-length symmetric FIR taps, e.g. :func:`antialias_kernel`.
    step : int, optional
        Keep every ``step``-th sample (default 1: all).
    start : int, optional
        Index of the first sample kept (default 0).

    Returns
    -------
    np.ndarray
        ``x[start::step]``'s shape, filtered; unfiltered when ``n < 2`` or the kernel
        has one tap.

    >>> x = np.linspace(0.0, 1.0, 200)
    >>> bool(np.allclose(lowpass(x, antialias_kernel(120.0, 30.0)), x))  # a ramp passes
    True
    """
    x = np.asarray(x, dtype=np.float64)
    flat = x.reshape(x.shape[0], -1)
    n = flat.shape[0]
    half = len(kernel) // 2
    if n < 2 or half == 0:
        return x[start::step].copy()
    # reflect as far as the take allows, then hold (takes shorter than the kernel)
    idx = np.arange(1, half + 1)
    head = 2.0 * flat[0] - flat[np.minimum(idx, n - 1)][::-1]
    tail = 2.0 * flat[-1] - flat[np.maximum(n - 1 - idx, 0)]
    padded = np.concatenate([head, flat, tail])
    if step == 1 and start == 0:
        out = np.stack(
            [np.convolve(padded[:, k], kernel, mode="valid") for k in range(flat.shape[1])], axis=1
        )
    else:
        windows = np.lib.stride_tricks.sliding_window_view(padded, len(kernel), axis=0)
        windows = windows[start::step]
        out = windows @ kernel  # (n_out, k): the kernel is symmetric, so no flip is needed
    return out.reshape((out.shape[0], *x.shape[1:]))


def resample_rows(
    values: np.ndarray,
    defined: np.ndarray,
    bridged: np.ndarray,
    fps: float,
    analysis_fps: float,
    quaternion: bool = False,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(n, k)`` samples at ``fps`` → ``(values, defined, bridged)`` at ``analysis_fps``:
    low-passed (:func:`antialias_kernel`) when that is a lower rate, then decimated when
    ``fps`` is a whole multiple of it, otherwise linearly interpolated at
    :func:`analysis_times`. Without the low-pass, jitter above the analysis Nyquist
    frequency (15 Hz at 30 fps) would fold into the band and read as slow movement.

    Each defined run is filtered and resampled on its own; analysis samples outside
    every run are NaN and not defined. An analysis sample is ``bridged`` when a bridged
    frame lies within half an analysis frame of it. ``quaternion``: the rows are unit
    quaternions, put in one hemisphere along each run before filtering (``q`` and
    ``-q`` are one rotation) and normalised after: for the small spread of orientations
    within one kernel this is the chordal mean of the rotations, weighted.

    Parameters
    ----------
    values : np.ndarray
        ``(n, k)`` samples at ``fps``; only the rows in ``defined`` are read.
    defined : np.ndarray
        ``(n,)`` bool, the usable rows.
    bridged : np.ndarray
        ``(n,)`` bool, the rows filled in a short gap.
    fps : float
        Rate of ``values``, frames per second.
    analysis_fps : float
        The rate resampled to, frames per second (> 0).
    quaternion : bool, optional
        The rows are ``(x, y, z, w)`` quaternions (default False).

    Returns
    -------
    values : np.ndarray
        ``(n_out, k)`` float64 at ``analysis_fps`` (``n_out = len(analysis_times(n, ...))``),
        NaN where not defined.
    defined : np.ndarray
        ``(n_out,)`` bool.
    bridged : np.ndarray
        ``(n_out,)`` bool, defined samples near a bridged frame.
    """
    values = np.asarray(values, dtype=np.float64)
    flat = values.reshape(values.shape[0], -1)
    n = flat.shape[0]
    ratio = fps / analysis_fps
    whole = abs(ratio - round(ratio)) < 1e-9 and round(ratio) >= 1
    step = int(round(ratio))
    kernel = antialias_kernel(fps, analysis_fps) if fps > analysis_fps else None
    t = analysis_times(n, fps, analysis_fps)
    out = np.full((len(t), flat.shape[1]), np.nan)
    for a, b in defined_runs(defined):
        j0 = int(np.ceil(a / ratio - 1e-9))
        j1 = int(np.floor((b - 1) / ratio + 1e-9)) + 1
        if j1 <= j0:
            continue
        x = continuous_quaternions(flat[a:b]) if quaternion else flat[a:b]
        if whole:
            off = j0 * step - a
            out[j0:j1] = x[off::step] if kernel is None else lowpass(x, kernel, step, off)
        else:
            smooth = x if kernel is None else lowpass(x, kernel)
            frames = np.arange(b - a)
            for k in range(flat.shape[1]):
                out[j0:j1, k] = np.interp(t[j0:j1] - a, frames, smooth[:, k])
    if quaternion:
        out /= np.sqrt(np.einsum("ij,ij->i", out, out))[:, None]
    ok = np.isfinite(out[:, 0])
    near_bridged = np.zeros(len(t), dtype=bool)
    if bridged.any():
        counts = np.concatenate([[0], np.cumsum(bridged, dtype=np.int64)])
        lo = np.clip(np.ceil(t - ratio / 2 - 1e-9).astype(int), 0, n)
        hi = np.clip(np.floor(t + ratio / 2 + 1e-9).astype(int) + 1, 0, n)
        near_bridged = (counts[hi] - counts[lo] > 0) & ok
    return out.reshape((len(t), *values.shape[1:])), ok, near_bridged


def resample_feed(feed: Feed, fps: float, analysis_fps: float) -> Feed:
    """A feed prepared at ``fps`` taken to ``analysis_fps`` by :func:`resample_rows`
    (positions and Qw low-passed, then decimated or interpolated); speed recomputed.
    :func:`buyofu.segment.segment` resamples the inputs instead (``prepare_part``'s
    ``analysis_fps``), which is cheaper and, for positions taken relative to the waist
    origin or in the world, the same.

    Parameters
    ----------
    feed : Feed
        A feed prepared at ``fps`` (e.g. :func:`prepare_part` without ``analysis_fps``).
    fps : float
        The feed's rate, frames per second.
    analysis_fps : float
        The rate resampled to, frames per second; 0 (or below) or ``fps``: none.

    Returns
    -------
    Feed
        At ``analysis_fps`` (``source_defined``: the input's ``defined``, at ``fps``), or
        ``feed`` itself when no resampling is asked for.
    """
    if analysis_fps <= 0 or abs(analysis_fps - fps) < 1e-9:
        return feed
    defined, bridged = feed.defined_mask(), feed.bridged_mask()
    pos, ok, bridged_out = resample_rows(feed.positions, defined, bridged, fps, analysis_fps)
    rot = None
    if feed.rotation is not None:
        rot = resample_rows(feed.rotation[:, None], defined, bridged, fps, analysis_fps)[0][:, 0]
    return Feed(
        role=feed.role,
        point=feed.point,
        positions=pos,
        speed=speed_of(pos, analysis_fps),
        rotation=rot,
        missing_share=feed.missing_share,
        notes=feed.notes,
        defined=ok,
        bridged=bridged_out,
        source_defined=defined,
    )

"""Method ``yukawa2004``: Yukawa, Obara & Tamamoto, IPSJ Journal 2004, section 3.

1. Speed → Haar step function: by default the paper's reference 6 reading, Haar
   compression (:func:`buyofu.wavelet.haar_shrink`); or block means at one level
   (:func:`buyofu.wavelet.haar_step`).
2. Procedure 1 (:func:`speed_candidates`): jumps of the step function larger than
   ``thr_v``; every negative jump directly followed by a positive one gives a case-1
   candidate at the negative jump and a case-2 candidate at the positive one, or, when
   they are closer than ``thr_d``, one case-3 candidate at their floored mean.
3. Procedure 2 (:func:`rotation_extrema`): the macroscopic extrema of the rotation
   feature Qw: local extrema whose swing to the neighbouring kept extrema is at least
   ``thr_r`` (a zigzag / hysteresis scan), case 4.
4. Procedure 3 (:func:`buyofu.segment.base.merge_close`): the union of both lists,
   sorted; consecutive candidates closer than ``thr_d`` are replaced by their floored
   mean.

Every reading of the paper made here is listed in ``docs/algorithm.md``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from buyofu.errors import ParameterError
from buyofu.features import BODY_FRAMES, Feed
from buyofu.segment.base import Candidate, Params, PartOutput, merge_and_finish
from buyofu.segment.result import FeedCurves
from buyofu.wavelet import haar_shrink, haar_step, level_for, noise_threshold

LOCALISE = ("curve", "speed", "printed")


@dataclass(frozen=True)
class Yukawa2004Params(Params):
    thr_v: float = 0.02
    thr_r: float = 0.05
    thr_d_s: float = 10 / 30
    step_mode: str = "shrink"
    step_block_s: float = 4 / 30
    shrink_coarsest_s: float = 16 / 30
    shrink_scale: float = 1.0
    speed_range: str = "raw"
    analysis_fps: float = 30.0
    body_frame: str = "waist_origin"
    localise: str = "curve"

    DOC: ClassVar[dict[str, str]] = {
        "thr_v": "speed-jump threshold, a share of (max - min) of the step speed (paper: 2 %)",
        "thr_r": "rotation swing threshold, a share of (max - min) of Qw (paper: 5 %)",
        "thr_d_s": "merge distance in seconds (paper: 5/10/15 frames at 30 fps; default 10)",
        "step_mode": "how the Haar step function is made: 'shrink' (keep the detail"
        " coefficients above the universal threshold: steps adapt to the speed) or 'blocks'"
        " (drop every detail below one level: block means)",
        "step_block_s": "'blocks': the block length in seconds (2**level frames; 4 frames at 30 fps)",
        "shrink_coarsest_s": "'shrink': the coarsest Haar block in seconds (16 frames at 30 fps)",
        "shrink_scale": "'shrink': multiple of the universal threshold sigma * sqrt(2 ln n)",
        "speed_range": "'step' or 'raw': which speed curve's range thr_v is a share of",
        "body_frame": "how head, torso and arm points are taken relative to the waist:"
        " waist_origin (the paper's waist origin), waist (origin + orientation),"
        " waist_heading (origin + heading), world",
        "localise": "where candidates sit: 'curve' (case 1/2 where the speed itself reaches or"
        " leaves the constant step level within thr_v; case 4 where the rotation arrives"
        " within its universal threshold, capped at thr_r, of its extreme value), 'speed'"
        " (cases 1/2 only), or 'printed' (the"
        " step's jump index and the extreme frame, as the paper prints them)",
        "analysis_fps": "rate the procedures run at (the paper's 30 fps); 0 runs at the file's rate",
    }

    def validate(self) -> None:
        if not 0 <= self.thr_v < 1:
            raise ParameterError(f"thr_v must be a share in [0, 1), got {self.thr_v}")
        if not 0 <= self.thr_r < 1:
            raise ParameterError(f"thr_r must be a share in [0, 1), got {self.thr_r}")
        if not 0 <= self.thr_d_s <= 10:
            raise ParameterError(f"thr_d_s must be between 0 and 10 seconds, got {self.thr_d_s}")
        if not 0 < self.step_block_s <= 5:
            raise ParameterError(f"step_block_s must be in (0, 5] seconds, got {self.step_block_s}")
        if not (self.analysis_fps == 0 or 5 <= self.analysis_fps <= 1000):
            raise ParameterError(f"analysis_fps must be 0 or in [5, 1000], got {self.analysis_fps}")
        if self.body_frame not in BODY_FRAMES:
            raise ParameterError(
                f"body_frame must be one of {', '.join(BODY_FRAMES)}, got {self.body_frame!r}"
            )
        if self.step_mode not in ("shrink", "blocks"):
            raise ParameterError(f"step_mode must be 'shrink' or 'blocks', got {self.step_mode!r}")
        if not 0 < self.shrink_coarsest_s <= 60:
            raise ParameterError(
                f"shrink_coarsest_s must be in (0, 60] seconds, got {self.shrink_coarsest_s}"
            )
        if not 0 <= self.shrink_scale <= 100:
            raise ParameterError(f"shrink_scale must be in [0, 100], got {self.shrink_scale}")
        if self.localise not in LOCALISE:
            raise ParameterError(
                f"localise must be one of {', '.join(LOCALISE)}, got {self.localise!r}"
            )
        if self.speed_range not in ("step", "raw"):
            raise ParameterError(f"speed_range must be 'step' or 'raw', got {self.speed_range!r}")

    def min_primitive_s(self) -> float:
        """``thr_d_s``: procedure 3 merges candidates closer than it, so no two boundaries
        of one part are nearer (10 frames at 30 fps = 1/3 s by default).

        Returns
        -------
        float
            Seconds: ``max(thr_d_s, 1 / analysis_fps)`` (``thr_d_s`` when
            ``analysis_fps`` is 0).
        """
        return max(self.thr_d_s, super().min_primitive_s())


def speed_candidates(
    step: np.ndarray,
    thr_v_abs: float,
    thr_d_frames: float,
    speed: np.ndarray | None = None,
) -> list[Candidate]:
    """Procedure 1 on a step-approximated speed ``(n,)``; cases 1, 2 and 3.

    ``a_n = v[n+1] - v[n]`` is recorded where ``|a_n| > thr_v_abs``. Consecutive
    recorded jumps ``(a_i, a_j)`` with ``a_i < 0 < a_j`` (deceleration, then
    acceleration) give ``i`` (case 1) and ``j`` (case 2); if ``j - i < thr_d`` they are
    one case-3 candidate ``floor((i + j) / 2)``.

    With ``speed`` (the speed the step function approximates), each case-1 and case-2
    frame is localised on it (:func:`localise`) before the case-3 test.

    Parameters
    ----------
    step : np.ndarray
        ``(n,)`` Haar step function of the speed, m/s.
    thr_v_abs : float
        Jump threshold in m/s (``thr_v`` times the speed range).
    thr_d_frames : float
        Case-3 distance in frames of ``step``; a pair strictly closer merges.
    speed : np.ndarray, optional
        ``(n,)`` speed in m/s to localise on; default the jump indices are kept.

    Returns
    -------
    list of Candidate
        One per case-1, case-2 or case-3 frame, pair by pair, without sources.
    """
    first, second = _speed_pairs(step, thr_v_abs, speed)
    frames, cases = _pair_candidates(first, second, thr_d_frames)
    return [Candidate(f, {c}) for f, c in zip(frames, cases, strict=True)]


def _speed_pairs(
    step: np.ndarray, thr_v_abs: float, speed: np.ndarray | None
) -> tuple[np.ndarray, np.ndarray]:
    """The frames ``(i, j)`` of every deceleration → acceleration pair of recorded
    jumps (procedure 1), localised on ``speed`` when given."""
    jumps = np.diff(step)
    idx = np.flatnonzero(np.abs(jumps) > thr_v_abs)
    if idx.size < 2:
        return np.zeros(0, dtype=np.intp), np.zeros(0, dtype=np.intp)
    a = jumps[idx]
    pair = np.flatnonzero((a[:-1] < 0) & (a[1:] > 0))
    n = step.shape[0]
    first, second = idx[pair], idx[pair + 1]
    if speed is not None and pair.size:
        lo = np.where(pair > 0, idx[pair - 1] + 1, 0)
        hi = np.where(pair + 2 < idx.size, idx[np.minimum(pair + 2, idx.size - 1)], n - 1)
        if np.isnan(speed).any():  # argmax and the searches below differ on NaN
            moved = [
                localise(speed, step, int(i), int(j), int(a0), int(b0), thr_v_abs)
                for i, j, a0, b0 in zip(first, second, lo, hi, strict=True)
            ]
            first = np.array([m[0] for m in moved], dtype=np.intp)
            second = np.array([m[1] for m in moved], dtype=np.intp)
        else:
            first, second = localise_pairs(speed, step, first, second, lo, hi, thr_v_abs)
    return first, second


def _pair_candidates(
    first: np.ndarray, second: np.ndarray, thr_d_frames: float
) -> tuple[list[int], list[int]]:
    """Each pair in order: one case-3 frame ``floor((i + j) / 2)`` when ``j - i <
    thr_d``, otherwise ``i`` (case 1) and ``j`` (case 2). Frames and cases, as lists."""
    close = (second - first) < thr_d_frames
    frames = np.stack([np.where(close, (first + second) // 2, first), second], axis=1)
    cases = np.stack([np.where(close, 3, 1), np.full(first.shape, 2)], axis=1)
    keep = np.stack([np.ones(first.shape, dtype=bool), ~close], axis=1)
    return frames[keep].tolist(), cases[keep].tolist()


def localise_pairs(
    speed: np.ndarray,
    step: np.ndarray,
    i: np.ndarray,
    j: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    thr_v_abs: float,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`localise` of many pairs of one curve at once: the same frames, for a
    ``speed`` without NaN (``np.argmax`` takes NaN as the maximum; the callers use the
    loop then). ``i``, ``j``, ``lo`` and ``hi`` hold one entry per pair; the spans
    searched may overlap. A long take has thousands of pairs, and one loop step per
    pair costs more than the whole of this.

    Parameters
    ----------
    speed : np.ndarray
        ``(n,)`` speed in m/s, without NaN.
    step : np.ndarray
        ``(n,)`` its Haar step function, m/s.
    i, j : np.ndarray
        Frames of each pair's negative and positive jump.
    lo, hi : np.ndarray
        Each pair's search bounds: the frame after the previous recorded jump (or 0)
        and the next recorded jump (or ``n - 1``).
    thr_v_abs : float
        Jump threshold in m/s, the margin above each constant level.

    Returns
    -------
    i, j : np.ndarray
        The localised frames, one per pair.
    """
    peak_1 = _span_argmax(speed, lo, i)
    reach = _span_find(speed, peak_1, j, step[i + 1] + thr_v_abs, last=False)
    peak_2 = _span_argmax(speed, j, hi)
    left = _span_find(speed, i, peak_2, step[j] + thr_v_abs, last=True)
    i2 = np.where(reach >= 0, reach, i)
    j2 = np.where(left >= 0, left, j)
    crossed = j2 < i2
    return np.where(crossed, i, i2), np.where(crossed, j, j2)


def _spans(start: np.ndarray, end: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The frames ``start[k] .. end[k]`` (inclusive, non-empty) of every span, one after
    the other: ``(frames, span of each, offset of each span's first frame)``."""
    lengths = end - start + 1
    offsets = np.concatenate([[0], np.cumsum(lengths)[:-1]]).astype(np.intp)
    span = np.repeat(np.arange(lengths.size), lengths)
    frames = start[span] + (np.arange(span.size) - offsets[span])
    return frames, span, offsets


def _span_argmax(x: np.ndarray, start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """``start[k] + np.argmax(x[start[k] : end[k] + 1])`` for every span (``x`` without
    NaN): the first frame of each span's maximum."""
    frames, span, offsets = _spans(start, end)
    values = x[frames]
    top = np.maximum.reduceat(values, offsets)
    at_top = np.flatnonzero(values == top[span])
    return frames[at_top[np.searchsorted(at_top, offsets)]]


def _span_find(
    x: np.ndarray, start: np.ndarray, end: np.ndarray, level: np.ndarray, *, last: bool
) -> np.ndarray:
    """The first (``last``: the last) frame of each span where ``x <= level[k]``, or -1
    where there is none (``np.flatnonzero(x[start[k] : end[k] + 1] <= level[k])``)."""
    frames, span, offsets = _spans(start, end)
    hits = np.flatnonzero(x[frames] <= level[span])
    if not hits.size:
        return np.full(start.shape, -1, dtype=np.intp)
    ends = offsets + (end - start + 1)  # one past each span, in ``frames``
    if last:
        k = np.searchsorted(hits, ends) - 1
        ok = (k >= 0) & (hits[np.maximum(k, 0)] >= offsets)
    else:
        k = np.searchsorted(hits, offsets)
        ok = (k < hits.size) & (hits[np.minimum(k, hits.size - 1)] < ends)
    return np.where(ok, frames[hits[np.clip(k, 0, hits.size - 1)]], -1)


def localise(
    speed: np.ndarray, step: np.ndarray, i: int, j: int, lo: int, hi: int, thr_v_abs: float
) -> tuple[int, int]:
    """Place a deceleration → constant → acceleration pair on the speed itself.

    The step function's jumps sit on the dyadic Haar grid, so a jump can be up to a
    block away from where the speed actually changes. With ``level1`` the constant
    level after jump ``i`` and ``level2`` the one before jump ``j``, "at the level" means
    at most ``level + thr_v`` (the paper's own "no change" margin; no new threshold):

    - case 1 (deceleration → constant): the deceleration runs from the speed's peak
      between the previous recorded jump ``lo`` and ``i`` down to the level; the
      candidate is the first frame after that peak at ``level1`` (it may lie after ``i``
      when the speed lags the grid);
    - case 2 (constant → acceleration), mirrored: the last frame at ``level2`` before
      the speed's peak between ``j`` and the next recorded jump ``hi``.

    The peak bounds the search, so a candidate never moves across the movement before
    or after it. Where the speed does not reach the level, the jump index is kept.

    Parameters
    ----------
    speed : np.ndarray
        ``(n,)`` speed in m/s.
    step : np.ndarray
        ``(n,)`` its Haar step function, m/s.
    i, j : int
        Frames of the negative and the positive jump.
    lo, hi : int
        Search bounds before ``i`` and after ``j``.
    thr_v_abs : float
        Jump threshold in m/s, the margin above each constant level.

    Returns
    -------
    i, j : int
        The localised frames; the jump indices when the two would cross.
    """
    peak_1 = lo + int(np.argmax(speed[lo : i + 1]))
    reach = np.flatnonzero(speed[peak_1 : j + 1] <= step[i + 1] + thr_v_abs)
    i2 = peak_1 + int(reach[0]) if reach.size else i
    peak_2 = j + int(np.argmax(speed[j : hi + 1]))
    left = np.flatnonzero(speed[i : peak_2 + 1] <= step[j] + thr_v_abs)
    j2 = i + int(left[-1]) if left.size else j
    if j2 < i2:
        return i, j
    return i2, j2


def local_extrema(r: np.ndarray) -> np.ndarray:
    """Indices of strict local extrema of ``(n,)``: sign changes of the difference.

    Plateaus count once, at their first frame.

    Parameters
    ----------
    r : np.ndarray
        ``(n,)`` curve.

    Returns
    -------
    np.ndarray
        Increasing indices, maxima and minima together.
    """
    d = np.sign(np.diff(r))
    nz = np.flatnonzero(d != 0)
    if nz.size < 2:
        return np.zeros(0, dtype=np.int64)
    s = d[nz]
    change = np.flatnonzero(s[1:] != s[:-1])
    # the extremum sits after the last step of the earlier run
    return nz[change] + 1


def rotation_extrema(r: np.ndarray, thr_r_abs: float) -> np.ndarray:
    """Procedure 2: macroscopic extrema of the rotation feature ``(n,)``.

    The paper finds every local extremum, then removes those whose max-min swing is
    under ``thr_r``; its two printed conditions overlap, so we implement the stated
    intent as a zigzag scan: an extremum is kept when the curve moves away from it by
    at least ``thr_r_abs`` before the next kept extremum of the other kind, and it is
    the most extreme value in that stretch. Consecutive kept extrema alternate max/min
    and differ by at least ``thr_r_abs``; the first and last frames are never extrema.

    Parameters
    ----------
    r : np.ndarray
        ``(n,)`` rotation feature Qw.
    thr_r_abs : float
        Swing threshold in the units of Qw (``thr_r`` times its range).

    Returns
    -------
    np.ndarray
        Increasing frame indices of the kept extrema.
    """
    ext = local_extrema(r)
    if ext.size == 0:
        return ext
    n = r.shape[0]
    # Scan the extrema plus both ends, tracking the running high and low.
    points = np.concatenate([[0], ext, [n - 1]])
    vals = r[points]
    if vals.dtype == np.float64:
        # Python floats: the same float64 comparisons and sums as numpy's float64
        # scalars, several times cheaper per step (thousands of extrema on a long take);
        # other dtypes keep numpy's own arithmetic (float32 sums round differently)
        vals = vals.tolist()
    kept: list[int] = []
    trend = 0  # +1 rising towards a max, -1 falling towards a min, 0 unknown
    hi_i = lo_i = 0
    # A new high or low must beat the current one by a noise-level margin, so on a
    # plateau (a held pose) the extremum stays at the plateau's first frame, where the
    # movement ended, instead of wandering with rounding noise.
    eps = 0.01 * thr_r_abs
    for k in range(1, len(points)):
        v = vals[k]
        if trend >= 0 and v > vals[hi_i] + eps:
            hi_i = k
        if trend <= 0 and v < vals[lo_i] - eps:
            lo_i = k
        if trend == 0:
            if vals[hi_i] - v >= thr_r_abs and hi_i != 0:
                kept.append(hi_i)
                trend, lo_i = -1, k
            elif v - vals[lo_i] >= thr_r_abs and lo_i != 0:
                kept.append(lo_i)
                trend, hi_i = 1, k
            elif vals[hi_i] - v >= thr_r_abs:  # fell from the start: heading to a min
                trend, lo_i = -1, k
            elif v - vals[lo_i] >= thr_r_abs:
                trend, hi_i = 1, k
        elif trend > 0:
            if vals[hi_i] - v >= thr_r_abs:
                kept.append(hi_i)
                trend, lo_i = -1, k
        else:
            if v - vals[lo_i] >= thr_r_abs:
                kept.append(lo_i)
                trend, hi_i = 1, k
    idx = points[kept]
    return idx[(idx > 0) & (idx < n - 1)]


def arrival_at_extrema(r: np.ndarray, extrema: np.ndarray, margin: float) -> np.ndarray:
    """Move each macroscopic extremum of ``r`` to where the curve arrives at it.

    Near a held pose the rotation feature is almost flat, and the frame of its most
    extreme value wanders over the plateau with small fluctuations. Changes that small are
    not macroscopic, so the extremum is placed at the first frame from which ``r`` stays
    within ``margin`` of the extreme value up to it: the moment the rotation stops
    changing. :class:`Yukawa2004` passes the feature's universal threshold
    (:func:`buyofu.wavelet.noise_threshold`, the rule its Haar shrink drops details by),
    capped at ``thr_r``. On a curve that is still most of the time that threshold is
    zero and the extremum stays put; on a hand that is always moving it reflects the
    typical frame-to-frame change (about 0.6 thr_r on the DFKI takes). The search never
    goes back past the previous kept extremum (or the first frame); when the curve is
    within the margin all the way back there, the extremum stays put.

    Parameters
    ----------
    r : np.ndarray
        ``(n,)`` rotation feature Qw.
    extrema : np.ndarray
        Increasing frame indices of the kept extrema (:func:`rotation_extrema`).
    margin : float
        How close to the extreme value counts as arrived, in the units of ``r``.

    Returns
    -------
    np.ndarray
        ``(len(extrema),)`` int64 frames, each at or before its extremum.

    >>> r = np.array([0.0, 1.0, 2.0, 2.9, 2.95, 3.0, 2.98, 2.0, 1.0])
    >>> arrival_at_extrema(r, np.array([5]), 0.2).tolist()
    [3]
    """
    out = np.array(extrema, dtype=np.int64, copy=True)
    if out.size and out.min() >= 0 and (out.size < 2 or bool((np.diff(out) >= 0).all())):
        # all at once: span k is prev .. e (the previous extremum, or frame 0, to this
        # one); the last frame in it farther than ``margin`` from r[e], plus one
        before = np.concatenate([[0], out[:-1]])
        frames, span, offsets = _spans(before, out)
        far = np.flatnonzero(np.abs(r[frames] - r[out][span]) > margin)
        if far.size:
            k = np.searchsorted(far, offsets + (out - before + 1)) - 1
            kk = np.maximum(k, 0)
            moved = (k >= 0) & (far[kk] >= offsets)
            out = np.where(moved, frames[far[kk]] + 1, out)
        return out
    prev = 0
    for k, e in enumerate(out.tolist()):
        far = np.flatnonzero(np.abs(r[prev : e + 1] - r[e]) > margin)
        # no frame that far back to the previous extremum (or the start): where it
        # arrived cannot be told, so the extremum stays where it is
        out[k] = prev + int(far[-1]) + 1 if far.size else e
        prev = e
    return out


class Yukawa2004:
    name = "yukawa2004"
    version = "1.1"  # 1.1: localise = "curve" by default
    summary = (
        "the 2004 paper, faithful: Haar step speed (cases 1-3) + macroscopic Qw extrema"
        " (case 4), merged within thr_d"
    )
    params_type = Yukawa2004Params

    def run_part(
        self, part: str, feeds: list[Feed], fps: float, params: Yukawa2004Params
    ) -> PartOutput:
        """Procedures 1-3 on one part (see the module docstring).

        Parameters
        ----------
        part : str
            The part code (not used: every part is treated alike).
        feeds : list of Feed
            The part's points, all of the same length, at ``fps``.
        fps : float
            The analysis rate, frames per second (``thr_d_s`` and the Haar level are
            converted at it).
        params : Yukawa2004Params
            The method's parameters.

        Returns
        -------
        PartOutput
            Boundaries in analysis frames with cases 1-4 and the feeds behind each; the
            thresholds ``thr_d_frames``, ``haar_level`` and per feed point
            ``thr_v_abs[point]`` (m/s), ``thr_r_abs[point]`` and, with ``localise =
            "curve"``, ``arrival_margin[point]``; and each feed's curves.
        """
        thr_d = params.thr_d_s * fps
        if params.step_mode == "blocks":
            level = level_for(params.step_block_s, fps)
        else:
            level = level_for(params.shrink_coarsest_s, fps)
        # every feed's candidates, in order (procedure 1's, then procedure 2's), as
        # frames, case bits and the feed's point: merge_and_finish is procedure 3
        # (merge_close) and the output convention (finish) on them
        frames: list[int] = []
        case_bits: list[int] = []
        points: list[str] = []
        curves: list[FeedCurves] = []
        thresholds: dict[str, float] = {"thr_d_frames": thr_d, "haar_level": level}
        for feed in feeds:
            if params.step_mode == "blocks":
                step = haar_step(feed.speed, level)
            else:
                step = haar_shrink(feed.speed, level, params.shrink_scale)
            ref = step if params.speed_range == "step" else feed.speed
            thr_v_abs = params.thr_v * float(np.ptp(ref)) if ref.size else 0.0
            found, cases = _pair_candidates(
                *_speed_pairs(
                    step,
                    thr_v_abs,
                    feed.speed if params.localise in ("curve", "speed") else None,
                ),
                thr_d,
            )
            case_bits += [1 << (c - 1) for c in cases]
            thresholds[f"thr_v_abs[{feed.point}]"] = thr_v_abs
            if feed.rotation is not None and feed.rotation.size:
                thr_r_abs = params.thr_r * float(np.ptp(feed.rotation))
                thresholds[f"thr_r_abs[{feed.point}]"] = thr_r_abs
                extrema = rotation_extrema(feed.rotation, thr_r_abs)
                if params.localise == "curve":
                    margin = min(thr_r_abs, noise_threshold(feed.rotation))
                    thresholds[f"arrival_margin[{feed.point}]"] = margin
                    extrema = arrival_at_extrema(feed.rotation, extrema, margin)
                found += extrema.tolist()
                case_bits += [1 << 3] * extrema.size
            frames += found
            points += [feed.point] * len(found)
            curves.append(FeedCurves(feed.role, feed.point, feed.speed, step, feed.rotation))
        n_frames = feeds[0].speed.shape[0]
        boundaries, cases_out, sources = merge_and_finish(
            frames, case_bits, points, thr_d, n_frames
        )
        return PartOutput(boundaries, cases_out, sources, thresholds, curves)

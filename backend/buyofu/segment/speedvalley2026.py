"""Method ``speedvalley2026``: movements are humps of hand speed, boundaries sit in the valleys.

Built on the paper's features (the prepared point positions of each :class:`Feed`) and on
the future work it names (other features, less over-detection):

0. Frame (``body_frame = "auto"``, the default): head, torso and arm points are taken in
   the world frame when the waist stays in one place (its horizontal 5-95 percentile box
   has a diagonal under ``TRAVEL_M`` = 0.5 m: a seated or standing task, where the trunk
   leaning into a reach is part of the reach), and relative to the waist origin (the
   paper's reading) when the waist travels (a dancer crossing the floor: in the world
   frame the hand's speed would carry the walk, and every step would make a valley).
   Legs always use the paper's heading frame. The frame used is in each part's notes.
1. Speed: the norm of the derivative-of-Gaussian velocity of the prepared positions
   (``smooth_s`` is the Gaussian's sigma), i.e. a smoothed speed without the marker
   jitter spikes of the raw central difference. A part with several feeds (LG: both
   feet) uses the norm of the stacked velocities, ``sqrt(v_1^2 + v_2^2)``: the part is
   at rest only when every one of its points is.
2. Scales of the take: ``scale`` = the 95th percentile of that speed (a typical movement
   speed; not the range, so one outlier does not move every threshold), and the take's
   own jitter ``noise_sd(t)``: 1.4826 × the median absolute deviation of the second
   difference of the raw (central-difference) speed, divided by sqrt(6), over a window
   of ``NOISE_WINDOW_S`` = 2 s around ``t`` (the standard deviation white noise on the
   speed would have), times the share of such noise the Gaussian keeps
   (:func:`smoothing_gain`, the ratio of the two derivative kernels' norms, 0.29 at the
   defaults), so it is the jitter left in the smoothed speed. Robust: a movement's few
   large second differences do not move a median. Local: a jittery stretch of a take
   raises it there only.
3. Movements: peaks of the speed (padded with zero speed so a take that starts or ends
   moving has a movement there) with height ≥ ``rest_level`` × scale and prominence
   ≥ max(``move_prom`` × scale, ``noise_k`` × noise_sd at the peak). The second term
   suppresses the minima that are within the noise: where the speed jitters, a bump
   must stand out from the jitter measured there to count as a movement, so a jittery
   slow stretch gives no comb of boundaries (a few of its highest bumps can remain).
   The jitter is estimated as if white at the analysis rate: a slow wobble is
   underestimated. Prominence is scipy's definition, computed here with numpy (no scipy
   import: the command line starts fast).
4. Each valley between two consecutive movements gives either
   - one boundary at the speed minimum (case 5), when the hand does not rest there, or
   - two boundaries (case 6 at the end of the movement before, i.e. rest onset; case 7
     at the start of the movement after, i.e. rest offset) when the valley is a rest:
     its minimum is under ``rest_level`` × scale and the hand stays within
     ``edge_share`` of each movement's height above the rest floor for at least
     ``min_rest_s``. The rest floor is the median speed of the valley's frames under
     ``rest_level`` × scale; the movement ends at the first frame after its peak where
     the speed is at most ``floor + edge_share × (peak - floor)``, and the next one
     starts at the last such frame before its peak (the motor-control convention of
     "onset at a few percent of peak velocity", made relative to the noise floor).
5. Rest at either end of the take gives a case 7 (first movement starts) or case 6
   (last movement ends) boundary.

The rotation feature Qw is not used (it is still returned in the curves).

Cases (beyond the paper's 1-4): **5** speed minimum between two movements without rest,
**6** rest onset (a movement ends and the point rests), **7** rest offset (a movement
starts from rest).

Defaults: every parameter (``body_frame`` and ``noise_k`` included) is chosen by
``bench/tune_speedvalley2026.py`` inside leave-one-run-out folds over the nine DFKI runs
(one subject, one task), and so is the rule that picks them: each fold, on its 8 runs
only, first chooses how wide an optimum to prefer (the grid criterion averaged over each
point's one-step neighbours 0, 1 or 2 times: the radius whose own leave-one-run-out over
the 8 scores best), then picks the grid point with that radius, over the 8 runs as
recorded and with 2 mm of added jitter (they are clean: without it no run could choose
``noise_k``), and scores the held-out run with it. The shipped defaults are what the
same steps pick on all nine. ``noise_k``'s grid starts at 6 by design (at 4 a synthetic
jittery stretch still gets a comb). ``TRAVEL_M`` and ``NOISE_WINDOW_S`` are not tuned
(the DFKI waist never travels, so the data cannot choose them); their reasons are
above. The held-out figures, the fold choices, the sensitivity table and the changes
offered to the folds and not kept are in ``docs/accuracy.md``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from buyofu.body import WAIST_ROLE, PartMap
from buyofu.errors import ParameterError
from buyofu.features import BODY_FRAMES, Feed
from buyofu.motion import Motion
from buyofu.segment.base import Candidate, Params, PartOutput, finish
from buyofu.segment.result import FeedCurves

CASE_MINIMUM = 5
CASE_REST_ONSET = 6
CASE_REST_OFFSET = 7
SCALE_PERCENTILE = 95.0
NOISE_WINDOW_S = 2.0
TRAVEL_M = 0.5
FRAMES = ("auto", *BODY_FRAMES)
# 1.4826 × MAD is the standard deviation of normal noise; a second difference of white
# noise has sqrt(1 + 4 + 1) times its deviation.
_MAD_TO_SD = 1.4826 / np.sqrt(6.0)


@dataclass(frozen=True)
class SpeedValley2026Params(Params):
    smooth_s: float = 0.05
    move_prom: float = 0.10
    rest_level: float = 0.12
    edge_share: float = 0.06
    min_rest_s: float = 0.4
    noise_k: float = 8.0
    analysis_fps: float = 30.0
    body_frame: str = "auto"

    DOC: ClassVar[dict[str, str]] = {
        "smooth_s": "sigma (s) of the Gaussian the positions are smoothed with before the speed"
        " is taken (default 0.05 s = 1.5 frames at 30 fps: removes marker jitter, keeps the"
        " valleys sharp; 0 = raw central differences)",
        "move_prom": "a movement is a speed peak with prominence >= this share of the take's"
        " speed scale (95th percentile of speed); default 0.10: small wobbles inside one"
        " movement are not movements",
        "rest_level": "a valley is a rest candidate when its minimum is under this share of the"
        " speed scale; movements must also reach it (default 0.12)",
        "edge_share": "a movement starts / ends where the speed is within this share of the"
        " movement's height above the rest floor (default 0.06, the motor-control 'a few"
        " percent of peak velocity' onset rule)",
        "min_rest_s": "a valley shorter than this (s) at rest gives one boundary at its minimum"
        " instead of two rest edges (default 0.4 s)",
        "noise_k": "a movement's prominence must also be at least this many times the jitter"
        " of the smoothed speed around it (robust deviation of the raw speed's second"
        " difference over 2 s, times what the smoothing keeps of it); suppresses the comb of"
        " minima where the speed jitters (default 8; 0 = off)",
        "analysis_fps": "rate the procedure runs at (default 30 fps like yukawa2004); 0 runs at"
        " the file's rate; all times are in seconds either way",
        "body_frame": "how head, torso and arm points are taken: auto (default: world when the"
        " waist stays within 0.5 m, as in a seated task; waist_origin when it travels, as a"
        " dancer does), world, waist_origin (the paper's), waist_heading, waist",
    }

    def validate(self) -> None:
        if not 0 <= self.smooth_s <= 1:
            raise ParameterError(f"smooth_s must be in [0, 1] seconds, got {self.smooth_s}")
        if not 0 < self.move_prom < 1:
            raise ParameterError(f"move_prom must be a share in (0, 1), got {self.move_prom}")
        if not 0 < self.rest_level < 1:
            raise ParameterError(f"rest_level must be a share in (0, 1), got {self.rest_level}")
        if not 0 <= self.edge_share < 1:
            raise ParameterError(f"edge_share must be a share in [0, 1), got {self.edge_share}")
        if not 0 <= self.min_rest_s <= 10:
            raise ParameterError(
                f"min_rest_s must be between 0 and 10 seconds, got {self.min_rest_s}"
            )
        if not 0 <= self.noise_k <= 1000:
            raise ParameterError(f"noise_k must be in [0, 1000], got {self.noise_k}")
        if not (self.analysis_fps == 0 or 5 <= self.analysis_fps <= 1000):
            raise ParameterError(f"analysis_fps must be 0 or in [5, 1000], got {self.analysis_fps}")
        if self.body_frame not in FRAMES:
            raise ParameterError(
                f"body_frame must be one of {', '.join(FRAMES)}, got {self.body_frame!r}"
            )

    def min_primitive_s(self) -> float:
        """Two smoothing sigmas (0.1 s by default), and at least one analysis frame: speed
        humps nearer than 2 × ``smooth_s`` merge into one under the Gaussian, so the method
        cannot put two boundaries closer than that on purpose.

        Returns
        -------
        float
            Seconds: ``max(2 * smooth_s, 1 / analysis_fps)`` (``2 * smooth_s`` when
            ``analysis_fps`` is 0).
        """
        return max(2 * self.smooth_s, super().min_primitive_s())


# ---------------------------------------------------------------------------
# Step 0: the frame


def waist_travel(motion: Motion, part_map: PartMap) -> float | None:
    """Metres: diagonal of the waist's horizontal 5-95 percentile box (None: no waist).

    Parameters
    ----------
    motion : Motion
        The capture (positions in metres, Y up: the box is over X and Z).
    part_map : PartMap
        Gives the waist point (role ``WAIST_ROLE``).

    Returns
    -------
    float or None
        The diagonal in metres, over the frames where the waist is defined; None when
        the map has no waist or fewer than 2 such frames.
    """
    name = part_map.roles.get(WAIST_ROLE)
    if name is None:
        return None
    xz = np.asarray(motion.positions[:, motion.index(name), :], dtype=np.float64)[:, [0, 2]]
    xz = xz[np.all(np.isfinite(xz), axis=1)]
    if xz.shape[0] < 2:
        return None
    box = np.percentile(xz, 95, axis=0) - np.percentile(xz, 5, axis=0)
    return float(np.hypot(box[0], box[1]))


def frame_for(
    motion: Motion, part_map: PartMap, part: str, body_frame: str
) -> tuple[str, str | None]:
    """The ``body_frame`` to prepare ``part`` in, and a note saying why (``auto`` only).

    Parameters
    ----------
    motion : Motion
        The capture.
    part_map : PartMap
        The part map (its waist decides ``auto``).
    part : str
        The part code; ``LG`` always gets ``waist_origin`` under ``auto``.
    body_frame : str
        The parameter: ``auto`` or one of ``BODY_FRAMES``, which is returned as it is.

    Returns
    -------
    frame : str
        The frame for :func:`buyofu.features.prepare_part`.
    note : str or None
        For ``auto`` on a part other than ``LG``: the frame chosen and why (the
        waist's travel); None otherwise.
    """
    if body_frame != "auto":
        return body_frame, None
    if part == "LG":
        return "waist_origin", None  # legs: always the heading frame (features.prepare_part)
    travel = waist_travel(motion, part_map)
    if travel is None:
        return "world", "body frame auto: no waist point, world frame"
    if travel > TRAVEL_M:
        return "waist_origin", (
            f"body frame auto: waist_origin (the waist travels {travel:.2f} m > {TRAVEL_M} m)"
        )
    return "world", f"body frame auto: world (the waist stays within {travel:.2f} m)"


# ---------------------------------------------------------------------------
# Steps 1-3: speed, noise, peaks (numpy only)


def _dog_kernel(fps: float, smooth_s: float) -> np.ndarray | None:
    """Derivative-of-Gaussian kernel (per frame) for np.convolve; None: no smoothing."""
    sigma = smooth_s * fps
    if sigma <= 0:
        return None
    r = int(4.0 * sigma + 0.5)
    x = np.arange(-r, r + 1, dtype=np.float64)
    phi = np.exp(-0.5 * (x / sigma) ** 2)
    phi /= phi.sum()
    return np.asarray(-x / sigma**2 * phi)  # d/dx of the Gaussian; np.convolve flips it


def smoothing_gain(fps: float, smooth_s: float) -> float:
    """How much white noise on the positions the smoothing keeps, relative to the raw
    central difference: the ratio of the two kernels' norms (1 without smoothing).

    Parameters
    ----------
    fps : float
        Frame rate of the positions, frames per second.
    smooth_s : float
        Gaussian sigma in seconds; 0 means no smoothing.

    Returns
    -------
    float
        The ratio (about 0.29 at 30 fps and the default 0.05 s); 1.0 when ``smooth_s *
        fps`` is not positive.
    """
    kernel = _dog_kernel(fps, smooth_s)
    if kernel is None:
        return 1.0
    return float(np.sqrt(np.sum(kernel**2) / 0.5))


def smoothed_velocity(positions: np.ndarray, fps: float, smooth_s: float) -> np.ndarray:
    """``(n, 3)`` metres → ``(n, 3)`` m/s: derivative of a Gaussian of sigma ``smooth_s``.

    The same numbers as ``scipy.ndimage.gaussian_filter1d(order=1, mode="nearest")``
    (kernel truncated at 4 sigma, edges repeated), without importing scipy.

    Parameters
    ----------
    positions : np.ndarray
        ``(n, 3)`` positions in metres at ``fps``; NaN spreads over the kernel's width.
    fps : float
        Frame rate of ``positions``, frames per second.
    smooth_s : float
        Gaussian sigma in seconds; 0 gives the central difference (``np.gradient``).

    Returns
    -------
    np.ndarray
        ``(n, 3)`` velocity in m/s; zeros when ``n < 2``.
    """
    positions = np.asarray(positions, dtype=np.float64)
    if positions.shape[0] < 2:
        return np.zeros_like(positions)
    kernel = _dog_kernel(fps, smooth_s)
    if kernel is None:
        return np.gradient(positions, axis=0) * fps
    r = kernel.size // 2
    padded = np.pad(positions, ((r, r), (0, 0)), mode="edge")
    out = np.empty_like(positions)
    for k in range(positions.shape[1]):
        out[:, k] = np.convolve(padded[:, k], kernel, mode="valid")
    return out * fps


def local_maxima(x: np.ndarray) -> np.ndarray:
    """Indices of the local maxima of ``(n,)``; a flat top gives its middle sample.

    Parameters
    ----------
    x : np.ndarray
        ``(n,)`` curve.

    Returns
    -------
    np.ndarray
        Increasing int64 indices; the first and last samples are never maxima.
    """
    d = np.diff(x)
    nz = np.flatnonzero(d)
    if nz.size < 2:
        return np.zeros(0, dtype=np.int64)
    up = d[nz] > 0
    k = np.flatnonzero(up[:-1] & ~up[1:])
    return ((nz[k] + 1 + nz[k + 1]) // 2).astype(np.int64)


def prominences(x: np.ndarray, peaks: np.ndarray) -> np.ndarray:
    """Topographic prominence of each peak (scipy.signal.peak_prominences' definition).

    The base on each side is the lowest point between the peak and the nearest strictly
    higher peak on that side (or the end of the curve); the prominence is the peak's
    height above the higher of its two bases. A monotone stack: O(n + number of peaks).

    Parameters
    ----------
    x : np.ndarray
        ``(n,)`` curve.
    peaks : np.ndarray
        ``(k,)`` increasing indices of peaks of ``x`` (as :func:`local_maxima` gives).

    Returns
    -------
    np.ndarray
        ``(k,)`` prominences, in the units of ``x``.
    """
    k = peaks.size
    if k == 0:
        return np.zeros(0)
    h = x[peaks]
    # gaps[j]: the lowest point between peak j-1 and peak j (gaps[0], gaps[k]: the ends)
    gaps = np.minimum.reduceat(x, np.concatenate([[0], peaks]))
    left = np.empty(k)
    right = np.empty(k)
    stack: list[tuple[float, float]] = []  # (height, lowest point since the one below)
    for j in range(k):
        cur = gaps[j]
        while stack and stack[-1][0] <= h[j]:
            cur = min(cur, stack.pop()[1])
        left[j] = cur
        stack.append((h[j], cur))
    stack = []
    for j in range(k - 1, -1, -1):
        cur = gaps[j + 1]
        while stack and stack[-1][0] <= h[j]:
            cur = min(cur, stack.pop()[1])
        right[j] = cur
        stack.append((h[j], cur))
    return np.asarray(h - np.maximum(left, right))


def local_noise(raw_speed: np.ndarray, fps: float, at: np.ndarray) -> np.ndarray:
    """Jitter of ``raw_speed`` (m/s, standard deviation) around each frame of ``at``.

    1.4826 × MAD / sqrt(6) of the speed's second difference over ``NOISE_WINDOW_S``.

    Parameters
    ----------
    raw_speed : np.ndarray
        ``(n,)`` unsmoothed speed in m/s at ``fps``.
    fps : float
        Frame rate of ``raw_speed``, frames per second (sets the window in frames).
    at : np.ndarray
        Frame indices into ``raw_speed`` to measure at.

    Returns
    -------
    np.ndarray
        ``(len(at),)`` jitter in m/s; zeros when ``n < 3``.
    """
    n = raw_speed.shape[0]
    if n < 3 or at.size == 0:
        return np.zeros(at.size)
    hp = raw_speed[2:] - 2.0 * raw_speed[1:-1] + raw_speed[:-2]  # hp[i] sits at frame i + 1
    w = min(max(int(round(NOISE_WINDOW_S * fps)) | 1, 3), hp.size | 1)
    half = w // 2
    padded = np.pad(hp, (half, half), mode="reflect" if hp.size > half else "edge")
    windows = np.lib.stride_tricks.sliding_window_view(padded, w)
    rows = windows[np.clip(at - 1, 0, hp.size - 1)]
    med = np.median(rows, axis=1, keepdims=True)
    return np.asarray(np.median(np.abs(rows - med), axis=1) * _MAD_TO_SD)


@dataclass
class PeakTable:
    """Every local maximum of one speed curve with what the thresholds need.

    Depends only on the curve, not on the share parameters, so the tuner computes it
    once per curve. The peaks are found on the curve padded with a zero at each end (so a
    take that starts or ends moving has a movement there), and given as frames of the take
    itself (the padded index - 1, clipped to the take).
    """

    speed: np.ndarray  # (n,) smoothed speed, m/s
    scale: float  # 95th percentile of speed
    noise_sd: float  # the take's median jitter, m/s
    peaks: np.ndarray  # (k,) indices into the unpadded curve
    heights: np.ndarray
    prominence: np.ndarray
    noise_at: np.ndarray  # (k,) local jitter at each peak


def peak_table(
    speed: np.ndarray, raw_speed: np.ndarray, fps: float, gain: float = 1.0
) -> PeakTable:
    """Step 2 and the curve-only half of step 3 on one speed curve ``(n,)``.

    The jitter is measured on ``raw_speed`` and multiplied by ``gain`` (what the
    smoothing keeps of it, :func:`smoothing_gain`), so it is the jitter of ``speed``.

    Parameters
    ----------
    speed : np.ndarray
        ``(n,)`` smoothed speed in m/s at ``fps``.
    raw_speed : np.ndarray
        ``(n,)`` unsmoothed speed in m/s, the jitter is measured on.
    fps : float
        Frame rate of both curves, frames per second.
    gain : float
        Factor applied to the measured jitter (default 1: none).

    Returns
    -------
    PeakTable
        The scale, the take's median jitter (sampled once a second) and every local
        maximum of ``speed`` with its height, prominence and local jitter.
    """
    v = np.asarray(speed, dtype=np.float64)
    n = v.shape[0]
    scale = float(np.percentile(v, SCALE_PERCENTILE)) if n else 0.0
    padded = np.concatenate([[0.0], v, [0.0]])
    pk = local_maxima(padded)
    prom = prominences(padded, pk)
    frames = np.clip(pk - 1, 0, max(n - 1, 0))
    raw = np.asarray(raw_speed, dtype=np.float64)
    noise_at = gain * local_noise(raw, fps, frames)
    every = gain * local_noise(raw, fps, np.arange(0, n, max(1, int(fps))))
    return PeakTable(
        v,
        scale,
        float(np.median(every)) if every.size else 0.0,
        frames,
        padded[pk],
        prom,
        noise_at,
    )


# ---------------------------------------------------------------------------
# Steps 3-5: movements and valleys


def _rest_floor(v: np.ndarray, lo: int, hi: int, m: int, rest_abs: float) -> float:
    seg = v[lo : hi + 1]
    low = seg[seg < rest_abs]
    return float(np.median(low)) if low.size else float(v[m])


def movements(table: PeakTable, params: SpeedValley2026Params) -> np.ndarray:
    """Step 3: the frames of the speed peaks that are movements.

    Parameters
    ----------
    table : PeakTable
        The curve's peaks (:func:`peak_table`).
    params : SpeedValley2026Params
        Its ``rest_level``, ``move_prom`` and ``noise_k`` are used.

    Returns
    -------
    np.ndarray
        Increasing frame indices into the speed curve.
    """
    rest_abs = params.rest_level * table.scale
    need = np.maximum(params.move_prom * table.scale, params.noise_k * table.noise_at)
    keep = (table.heights >= rest_abs) & (table.prominence >= need)
    return np.asarray(table.peaks[keep])


def valley_boundaries(
    v: np.ndarray,
    fps: float,
    params: SpeedValley2026Params,
    raw_speed: np.ndarray | None = None,
    table: PeakTable | None = None,
) -> tuple[list[Candidate], dict[str, float]]:
    """Steps 2-5 on one speed curve ``(n,)``: the candidates (cases 5, 6, 7) and thresholds.

    ``raw_speed``: the unsmoothed speed the jitter is measured on (default ``v`` itself,
    taken as it is); ``table``: :func:`peak_table` computed beforehand.

    Parameters
    ----------
    v : np.ndarray
        ``(n,)`` smoothed speed in m/s at ``fps``.
    fps : float
        Frame rate of ``v``, frames per second.
    params : SpeedValley2026Params
        The method's parameters (``smooth_s`` only sets the jitter gain).
    raw_speed : np.ndarray, optional
        ``(n,)`` unsmoothed speed in m/s; its jitter is scaled by
        :func:`smoothing_gain`. Ignored when ``table`` is given.
    table : PeakTable, optional
        Computed from ``v`` beforehand; default computed here.

    Returns
    -------
    candidates : list of Candidate
        Frames of ``v`` with case 5, 6 or 7, in valley order, without sources and not
        yet in the output convention (:func:`buyofu.segment.base.finish`); empty when
        ``n < 3``, the speed scale is about 0, or there is no movement.
    thresholds : dict
        ``speed_scale``, ``rest_abs``, ``prom_abs``, ``noise_sd`` and
        ``noise_prom_abs``, in m/s.
    """
    v = np.asarray(v, dtype=np.float64)
    n = v.shape[0]
    if table is None:
        gain = 1.0 if raw_speed is None else smoothing_gain(fps, params.smooth_s)
        table = peak_table(v, v if raw_speed is None else raw_speed, fps, gain)
    scale = table.scale
    rest_abs = params.rest_level * scale
    thresholds = {
        "speed_scale": scale,
        "rest_abs": rest_abs,
        "prom_abs": params.move_prom * scale,
        "noise_sd": table.noise_sd,
        "noise_prom_abs": params.noise_k * table.noise_sd,
    }
    if n < 3 or not scale > 1e-9:
        return [], thresholds
    peaks = movements(table, params)
    min_rest = params.min_rest_s * fps
    f = params.edge_share
    out: list[Candidate] = []
    if peaks.size == 0:
        return out, thresholds
    # rest before the first movement: it starts from rest (case 7)
    a = int(peaks[0])
    m = int(np.argmin(v[: a + 1]))
    if v[m] < rest_abs and m < a:
        floor = _rest_floor(v, 0, a, m, rest_abs)
        idx = np.flatnonzero(v[m : a + 1] <= floor + f * (v[a] - floor))
        if idx.size:
            out.append(Candidate(m + int(idx[-1]), {CASE_REST_OFFSET}))
    for a, b in zip(peaks[:-1].tolist(), peaks[1:].tolist(), strict=True):
        m = a + int(np.argmin(v[a : b + 1]))
        floor = _rest_floor(v, a, b, m, rest_abs)
        on = a + int(np.flatnonzero(v[a : m + 1] <= floor + f * (v[a] - floor)).min(initial=m - a))
        off_idx = np.flatnonzero(v[m : b + 1] <= floor + f * (v[b] - floor))
        off = m + (int(off_idx[-1]) if off_idx.size else 0)
        if v[m] < rest_abs and off - on >= min_rest:
            out.append(Candidate(on, {CASE_REST_ONSET}))
            out.append(Candidate(off, {CASE_REST_OFFSET}))
        else:
            out.append(Candidate(m, {CASE_MINIMUM}))
    # rest after the last movement: it ends in rest (case 6)
    b = int(peaks[-1])
    m = b + int(np.argmin(v[b:]))
    if v[m] < rest_abs and m > b:
        floor = _rest_floor(v, b, n - 1, m, rest_abs)
        idx = np.flatnonzero(v[b : m + 1] <= floor + f * (v[b] - floor))
        if idx.size:
            out.append(Candidate(b + int(idx[0]), {CASE_REST_ONSET}))
    return out, thresholds


def part_speeds(
    feeds: list[Feed], fps: float, smooth_s: float
) -> tuple[np.ndarray, np.ndarray, list[FeedCurves]]:
    """Step 1 for a part: smoothed speed, raw speed (both ``(n,)``) and the curves.

    Parameters
    ----------
    feeds : list of Feed
        The part's points, at ``fps``; several are combined as the root sum of squares.
    fps : float
        Frame rate of the feeds, frames per second.
    smooth_s : float
        Gaussian sigma in seconds (:func:`smoothed_velocity`).

    Returns
    -------
    speed : np.ndarray
        ``(n,)`` smoothed speed in m/s; empty without feeds.
    raw_speed : np.ndarray
        ``(n,)`` the feeds' own speeds combined the same way, m/s; empty without feeds.
    curves : list of FeedCurves
        One per feed; ``speed_step`` and ``extra["smoothed_speed"]`` hold its smoothed
        speed.
    """
    curves: list[FeedCurves] = []
    sq = None
    raw_sq = None
    for feed in feeds:
        own = np.linalg.norm(smoothed_velocity(feed.positions, fps, smooth_s), axis=1)
        sq = own**2 if sq is None else sq + own**2
        raw_sq = feed.speed**2 if raw_sq is None else raw_sq + feed.speed**2
        curves.append(
            FeedCurves(
                feed.role, feed.point, feed.speed, own, feed.rotation, {"smoothed_speed": own}
            )
        )
    if sq is None or raw_sq is None:
        return np.zeros(0), np.zeros(0), curves
    return np.sqrt(sq), np.sqrt(raw_sq), curves


class SpeedValley2026:
    name = "speedvalley2026"
    version = "2.0"
    summary = (
        "smoothed speed, movements = speed humps standing out of the take's jitter; each"
        " valley gives its minimum (case 5) or, at rest, the rest onset and offset (cases 6, 7)"
    )
    params_type = SpeedValley2026Params

    def body_frame_for(
        self, motion: Motion, part_map: PartMap, part: str, params: SpeedValley2026Params
    ) -> tuple[str, str | None]:
        """Step 0 (``segment()`` asks before preparing the part's feeds).

        Parameters
        ----------
        motion : Motion
            The capture.
        part_map : PartMap
            The part map in use.
        part : str
            The part code.
        params : SpeedValley2026Params
            Its ``body_frame`` is used.

        Returns
        -------
        frame : str
            The body frame to prepare the part in.
        note : str or None
            Why, for ``body_frame = "auto"`` (:func:`frame_for`).
        """
        return frame_for(motion, part_map, part, params.body_frame)

    def run_part(
        self, part: str, feeds: list[Feed], fps: float, params: SpeedValley2026Params
    ) -> PartOutput:
        """Steps 1-5 on one part (see the module docstring).

        Parameters
        ----------
        part : str
            The part code (not used: every part is treated alike).
        feeds : list of Feed
            The part's points, all of the same length, at ``fps``.
        fps : float
            The analysis rate, frames per second.
        params : SpeedValley2026Params
            The method's parameters.

        Returns
        -------
        PartOutput
            Boundaries in analysis frames with cases 5-7 (each attributed to every feed
            point), the :func:`valley_boundaries` thresholds and the curves; no
            boundaries for fewer than 2 frames.
        """
        speed, raw, curves = part_speeds(feeds, fps, params.smooth_s)
        n_frames = feeds[0].positions.shape[0] if feeds else 0
        if n_frames < 2:
            return PartOutput([], [], [], {}, curves)
        found, thresholds = valley_boundaries(speed, fps, params, raw_speed=raw)
        points = [f.point for f in feeds]
        for c in found:
            c.sources = {p: set(c.cases) for p in points}
        boundaries, cases, sources = finish(found, n_frames)
        return PartOutput(boundaries, cases, sources, thresholds, curves)

"""Method ``speedvalley2026``: movements are humps of hand speed, boundaries sit in the valleys.

Built on the paper's features (the prepared point positions of each :class:`Feed`) and on
the future work it names (other features, less over-detection):

1. Speed: the norm of the derivative-of-Gaussian velocity of the prepared positions
   (``smooth_s`` is the Gaussian's sigma), i.e. a smoothed speed without the marker
   jitter spikes of the raw central difference. A part with several feeds (LG: both
   feet) uses the norm of the stacked velocities, ``sqrt(v_1^2 + v_2^2)``: the part is
   at rest only when every one of its points is.
2. Robust scale of the take: ``scale`` = the 95th percentile of that speed (a typical
   movement speed; not the range, so one outlier does not move every threshold).
3. Movements: peaks of the speed with prominence ≥ ``move_prom`` × scale and height ≥
   ``rest_level`` × scale (``scipy.signal.find_peaks``; the take is padded with zero
   speed so a take that starts or ends moving has a movement there).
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

Defaults were chosen by leave-one-run-out cross-validation on the DFKI recordings
(``bench/tune_speedvalley2026.py``); every fold picked the same values except one
(``move_prom`` 0.05 in one fold), and neighbouring values score nearly as well.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from scipy.ndimage import gaussian_filter1d
from scipy.signal import find_peaks

from buyofu.errors import ParameterError
from buyofu.features import BODY_FRAMES, Feed
from buyofu.segment.base import Candidate, Params, PartOutput, finish
from buyofu.segment.result import FeedCurves

CASE_MINIMUM = 5
CASE_REST_ONSET = 6
CASE_REST_OFFSET = 7
SCALE_PERCENTILE = 95.0


@dataclass(frozen=True)
class SpeedValley2026Params(Params):
    smooth_s: float = 0.05
    move_prom: float = 0.10
    rest_level: float = 0.12
    edge_share: float = 0.06
    min_rest_s: float = 0.4
    analysis_fps: float = 30.0
    body_frame: str = "world"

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
        "analysis_fps": "rate the procedure runs at (default 30 fps like yukawa2004); 0 runs at"
        " the file's rate; all times are in seconds either way",
        "body_frame": "how head, torso and arm points are taken: world (default: chosen on the"
        " DFKI data, where the trunk moves while the hand reaches), waist_heading, waist (the"
        " paper's), waist_origin",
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
        if not (self.analysis_fps == 0 or 5 <= self.analysis_fps <= 1000):
            raise ParameterError(f"analysis_fps must be 0 or in [5, 1000], got {self.analysis_fps}")
        if self.body_frame not in BODY_FRAMES:
            raise ParameterError(
                f"body_frame must be one of {', '.join(BODY_FRAMES)}, got {self.body_frame!r}"
            )


def smoothed_velocity(positions: np.ndarray, fps: float, smooth_s: float) -> np.ndarray:
    """``(n, 3)`` metres → ``(n, 3)`` m/s: derivative of a Gaussian of sigma ``smooth_s``."""
    if positions.shape[0] < 2:
        return np.zeros_like(positions, dtype=np.float64)
    sigma = smooth_s * fps
    if sigma <= 0:
        return np.gradient(positions, axis=0) * fps
    return gaussian_filter1d(positions, sigma, axis=0, order=1, mode="nearest") * fps


def _rest_floor(v: np.ndarray, lo: int, hi: int, m: int, rest_abs: float) -> float:
    seg = v[lo : hi + 1]
    low = seg[seg < rest_abs]
    return float(np.median(low)) if low.size else float(v[m])


def valley_boundaries(
    v: np.ndarray,
    fps: float,
    params: SpeedValley2026Params,
) -> tuple[list[Candidate], dict[str, float]]:
    """Steps 2-5 on one speed curve ``(n,)``: the candidates (cases 5, 6, 7) and thresholds."""
    n = v.shape[0]
    scale = float(np.percentile(v, SCALE_PERCENTILE)) if n else 0.0
    rest_abs = params.rest_level * scale
    thresholds = {"speed_scale": scale, "rest_abs": rest_abs, "prom_abs": params.move_prom * scale}
    if n < 3 or not scale > 1e-9:
        return [], thresholds
    padded = np.concatenate([[0.0], v, [0.0]])
    peaks, _ = find_peaks(padded, prominence=params.move_prom * scale, height=rest_abs)
    peaks = np.clip(peaks - 1, 0, n - 1)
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


class SpeedValley2026:
    name = "speedvalley2026"
    version = "1.0"
    summary = (
        "smoothed speed, movements = prominent speed humps; each valley gives its minimum"
        " (case 5) or, at rest, the rest onset and offset (cases 6, 7)"
    )
    params_type = SpeedValley2026Params

    def run_part(
        self, part: str, feeds: list[Feed], fps: float, params: SpeedValley2026Params
    ) -> PartOutput:
        curves: list[FeedCurves] = []
        sq = None
        for feed in feeds:
            vel = smoothed_velocity(feed.positions, fps, params.smooth_s)
            own = np.linalg.norm(vel, axis=1)
            sq = own**2 if sq is None else sq + own**2
            curves.append(
                FeedCurves(
                    feed.role, feed.point, feed.speed, own, feed.rotation, {"smoothed_speed": own}
                )
            )
        n_frames = feeds[0].positions.shape[0] if feeds else 0
        if sq is None or n_frames < 2:
            return PartOutput([], [], [], {}, curves)
        speed = np.sqrt(sq)
        found, thresholds = valley_boundaries(speed, fps, params)
        points = [f.point for f in feeds]
        for c in found:
            c.sources = {p: set(c.cases) for p in points}
        boundaries, cases, sources = finish(found, n_frames)
        return PartOutput(boundaries, cases, sources, thresholds, curves)

"""speedvalley2026: known curves, planted boundaries, jitter, frames, conventions, parameters,
the nested cross-validation, DFKI held-out."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from buyofu.body import auto_part_map
from buyofu.errors import ParameterError
from buyofu.metrics import score
from buyofu.motion import Motion
from buyofu.segment import METHODS, register, segment
from buyofu.segment.speedvalley2026 import (
    SpeedValley2026,
    SpeedValley2026Params,
    frame_for,
    local_maxima,
    prominences,
    smoothed_velocity,
    valley_boundaries,
)
from buyofu.synthetic import demo_motion

if "speedvalley2026" not in METHODS:
    register(SpeedValley2026())

NAME = "speedvalley2026"
SHARED = Path(__file__).resolve().parents[2].parent / "shared" / "data"


def _hump(n: int, start: int, length: int, height: float) -> np.ndarray:
    t = np.arange(n, dtype=float)
    tau = np.clip((t - start) / length, 0, 1)
    return height * 30 * tau**2 * (1 - tau) ** 2


def test_a_rest_gives_two_edges_and_a_dip_gives_its_minimum():
    n = 300
    # movement 20-80, rest 80-140, movement 140-200 running straight into 200-260
    v = _hump(n, 20, 60, 1.0) + _hump(n, 140, 60, 1.0) + _hump(n, 195, 65, 1.0) + 0.01
    found, thr = valley_boundaries(v, 30.0, SpeedValley2026Params())
    got = [(c.frame, sorted(c.cases)) for c in found]
    cases = [c for _, c in got]
    assert cases == [[7], [6], [7], [5], [6]], got
    frames = [f for f, _ in got]
    assert abs(frames[0] - 20) <= 6 and abs(frames[1] - 80) <= 6 and abs(frames[2] - 140) <= 6
    assert 190 <= frames[3] <= 205
    assert thr["speed_scale"] > 0


def test_a_still_take_has_no_boundary():
    found, _ = valley_boundaries(np.zeros(100), 30.0, SpeedValley2026Params())
    assert found == []


@pytest.mark.parametrize("fps", [30, 25, 120])
@pytest.mark.parametrize("part", ["HD", "BD", "RAM", "LAM", "LG"])
def test_planted_boundaries_of_a_moving_part_are_found(part, fps):
    motion, truth = demo_motion(seconds=40, fps=fps, seed=3, moving=(part,))
    res = segment(motion, method=NAME, parts=[part])
    det = res.parts[part].boundaries
    s = score(det, truth[part], fps=fps, n_frames=motion.n_frames, tolerance=10)
    s5 = score(det, truth[part], fps=fps, n_frames=motion.n_frames, tolerance=5)
    assert s.n_c >= 20
    assert s.c_n >= 95.0, (part, fps, s)
    assert s.precision >= 0.95, (part, fps, s)
    assert s5.f1 >= 0.9, (part, fps, s5)


def test_all_parts_moving_torso_and_legs_still_found():
    # Arms and head also inherit the torso's boundaries in the synthetic truth; a torso
    # movement during an arm movement makes no valley of hand speed, so only BD and LG
    # (their own boundaries only) are held to the strict figures here.
    motion, truth = demo_motion(seconds=40, fps=30, seed=1)
    res = segment(motion, method=NAME)
    for part in ("BD", "LG"):
        s = score(res.parts[part].boundaries, truth[part], fps=30, n_frames=motion.n_frames)
        assert s.c_n >= 90.0 and s.precision >= 0.95, (part, s)
    for part in ("HD", "RAM", "LAM"):
        s = score(res.parts[part].boundaries, truth[part], fps=30, n_frames=motion.n_frames)
        assert s.precision >= 0.9, (part, s)


def test_output_convention():
    motion, _ = demo_motion(seconds=20, fps=60, seed=2)
    res = segment(motion, method=NAME)
    assert res.method == NAME
    for part, pr in res.parts.items():
        assert pr.available, part
        b = pr.boundaries
        assert b == sorted(set(b))
        assert all(1 <= x <= motion.n_frames - 1 for x in b)
        assert len(pr.cases) == len(b) and all(pr.cases)
        assert all(set(c) <= {5, 6, 7} for c in pr.cases)
        assert len(pr.primitives) == len(b) + 1


def test_runs_at_the_file_rate_too():
    motion, truth = demo_motion(seconds=30, fps=60, seed=4, moving=("RAM",))
    res = segment(motion, method=NAME, params={"analysis_fps": 0}, parts=["RAM"])
    s = score(res.parts["RAM"].boundaries, truth["RAM"], fps=60, n_frames=motion.n_frames)
    assert s.c_n >= 95.0 and s.precision >= 0.95


@pytest.mark.parametrize(
    "params, word",
    [
        ({"edge_share": 1.5}, "edge_share"),
        ({"move_prom": 0}, "move_prom"),
        ({"rest_level": -0.1}, "rest_level"),
        ({"min_rest_s": 20}, "min_rest_s"),
        ({"smooth_s": -1}, "smooth_s"),
        ({"analysis_fps": 2}, "analysis_fps"),
        ({"body_frame": "pelvis"}, "body_frame"),
        ({"noise_k": -1}, "noise_k"),
        ({"edge_share": "a lot"}, "edge_share"),
        ({"thr_v": 0.1}, "thr_v"),
    ],
)
def test_bad_parameters_are_named(params, word):
    with pytest.raises(ParameterError, match=word):
        SpeedValley2026Params.from_dict(params)


def test_every_parameter_is_documented():
    p = SpeedValley2026Params()
    assert set(p.to_dict()) == set(SpeedValley2026Params.DOC)


# ---------------------------------------------------------------------------
# DFKI, held out: the tuner's nested leave-one-run-out over a small grid


@pytest.fixture(scope="module")
def dfki_runs():
    if not (SHARED / "dfki").is_dir():
        pytest.skip(f"shared development data not found at {SHARED}")
    from bench.accuracy import read_recording, shared_recordings
    from bench.tune_speedvalley2026 import Run

    recs = [r for r in shared_recordings(SHARED) if r.dataset == "dfki"]
    return [Run(r.name, read_recording(r), list(r.truth.boundaries), r.truth.fps) for r in recs]


def test_dfki_held_out_accuracy(dfki_runs):
    from bench.tune_speedvalley2026 import (
        AUGMENT_JITTER_M,
        grid_counts,
        held_out,
        nested_cv,
        with_jitter,
    )

    grid = {
        "smooth_s": [0.05],
        "move_prom": [0.05, 0.10, 0.15],
        "rest_level": [0.09, 0.12, 0.15],
        "edge_share": [0.04, 0.06, 0.08],
        "min_rest_s": [0.3, 0.4, 0.5],
        "noise_k": [12.0, 8.0],
        "body_frame": ["auto", "waist_origin"],
    }
    aug = with_jitter(AUGMENT_JITTER_M, seed=1)
    jittered = [dataclasses.replace(r, motion=aug(r)[0]) for r in dfki_runs]
    counts = [grid_counts(dfki_runs, grid), grid_counts(jittered, grid)]
    picks = nested_cv(dfki_runs, counts, grid)
    held = held_out(dfki_runs, picks)
    s5, s10 = held[5.0], held[10.0]
    # this small grid reached F1 0.921 / 0.831 (the full grid's figures are in
    # docs/accuracy.md); asserted with a small margin
    assert s10.f1 >= 0.91, s10
    assert s5.f1 >= 0.82, s5
    assert s10.c_n >= 97.0, s10
    assert 0.9 <= s10.ratio <= 1.1, s10
    # the frame is picked inside the folds too: on a seated task the world frame wins
    assert {p["body_frame"] for p in picks} == {"auto"}


# ---------------------------------------------------------------------------
# numpy in place of scipy: the same numbers, and no scipy import


def test_peaks_and_prominences_match_scipy():
    from scipy.signal import find_peaks, peak_prominences

    rng = np.random.default_rng(7)
    for trial in range(200):
        n = int(rng.integers(3, 300))
        # rounded random walks: many peaks, and flat tops (plateaus) too
        x = np.round(rng.normal(size=n).cumsum() * (2 if trial % 2 else 50))
        expected, _ = find_peaks(x)
        got = local_maxima(x)
        assert np.array_equal(got, expected), trial
        if expected.size:
            np.testing.assert_allclose(prominences(x, got), peak_prominences(x, expected)[0])


@pytest.mark.parametrize("smooth_s", [1 / 30, 0.05, 0.1])
def test_smoothed_velocity_matches_scipy(smooth_s):
    from scipy.ndimage import gaussian_filter1d

    p = np.random.default_rng(3).normal(size=(120, 3)).cumsum(axis=0)
    expected = gaussian_filter1d(p, smooth_s * 30, axis=0, order=1, mode="nearest") * 30
    np.testing.assert_allclose(smoothed_velocity(p, 30.0, smooth_s), expected, atol=1e-12)


def test_segmenting_imports_no_scipy():
    import subprocess
    import sys

    code = (
        "import sys; from buyofu.segment import segment; from buyofu.synthetic import demo_motion;"
        " m, _ = demo_motion(seconds=5, seed=1); segment(m, method='speedvalley2026');"
        " print(sorted(k for k in sys.modules if k.startswith(('scipy.signal', 'scipy.ndimage'))))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout


# ---------------------------------------------------------------------------
# Synthetic takes: a jittery slow stretch, a travelling body

BODY = ("root", "thorax", "head", "rhand", "lhand", "rfoot", "lfoot")
OFFSETS = np.array(
    [[0, 1.0, 0], [0, 1.4, 0], [0, 1.7, 0], [-0.3, 1.1, 0.2], [0.3, 1.1, 0.2], [-0.1, 0.1, 0],
     [0.1, 0.1, 0]]
)  # fmt: skip


def _reach(t: np.ndarray, start: float, length: float, dist: float) -> np.ndarray:
    """Minimum-jerk displacement (m) of ``dist`` over ``length`` seconds from ``start``."""
    tau = np.clip((t - start) / length, 0.0, 1.0)
    return dist * (10 * tau**3 - 15 * tau**4 + 6 * tau**5)


def _motion(root: np.ndarray, hand: np.ndarray, fps: float) -> Motion:
    """Every point rides on the root; the right hand adds ``hand`` (both ``(n, 3)`` m)."""
    pos = root[:, None, :] + OFFSETS[None, :, :]
    pos[:, BODY.index("rhand"), :] += hand
    return Motion(pos, fps, BODY, (-1, 0, 1, 1, 1, 0, 0))


JITTER_M = 0.012


def _jittery_take(fps: float = 120.0) -> tuple[Motion, list[float], tuple[float, float]]:
    """Reaches out and back with rests, a 12 s slow stretch whose hand jitters, reaches.

    Returns the motion, the planted boundary times (s) of the reaches, and the stretch.
    """
    t = np.arange(int(40 * fps)) / fps
    x = np.zeros_like(t)
    planted = []
    for k, start in enumerate([1.0, 3.0, 5.0, 7.0]):  # out, back, out, back
        x += _reach(t, start, 1.0, 0.4 * (1 if k % 2 == 0 else -1))
        planted += [start, start + 1.0]
    slow = (10.0, 22.0)
    x += np.clip(t - slow[0], 0, slow[1] - slow[0]) * 0.1  # 0.1 m/s for 12 s
    for k, start in enumerate([25.0, 27.0, 29.0, 31.0]):
        x += _reach(t, start, 1.0, 0.4 * (1 if k % 2 == 0 else -1))
        planted += [start, start + 1.0]
    hand = np.zeros((t.size, 3))
    hand[:, 0] = x
    inside = (t >= slow[0]) & (t < slow[1])
    # 12 mm of white jitter at 120 fps: the anti-alias filter keeps what lies under
    # 12.5 Hz, about half of it; only the method can tell that from movement
    rng = np.random.default_rng(11)
    hand[inside] += rng.normal(0.0, JITTER_M, (int(inside.sum()), 3))
    return _motion(np.zeros((t.size, 3)), hand, fps), planted, slow


def _inside(bounds: list[int], fps: float, span: tuple[float, float], margin: float) -> int:
    return sum(1 for b in bounds if span[0] + margin < b / fps < span[1] - margin)


def test_no_comb_of_boundaries_where_the_speed_jitters():
    motion, planted, slow = _jittery_take()
    fps = motion.fps
    comb = segment(motion, method=NAME, parts=["RAM"], params={"noise_k": 0})
    res = segment(motion, method=NAME, parts=["RAM"])
    # without the noise term the jitter makes a comb (so the take shows the problem) ...
    assert _inside(comb.parts["RAM"].boundaries, fps, slow, 1.0) >= 10
    # ... with the defaults the minima within the noise are suppressed (the few highest
    # bumps of a 10 s stretch of noise can still stand out: their bases are its lowest dips)
    det = res.parts["RAM"].boundaries
    assert _inside(det, fps, slow, 1.0) <= 3, [round(b / fps, 2) for b in det]
    truth = [int(round(s * fps)) for s in planted]
    s = score(det, truth, fps=fps, n_frames=motion.n_frames, tolerance=5)
    assert s.recall >= 0.9, s
    assert res.parts["RAM"].thresholds["noise_sd"] > 0


def _walking_take(fps: float = 120.0, travel: bool = True) -> tuple[Motion, list[float]]:
    """The body walks 8 m (speed 0.8 +- 0.4 m/s, 2 strides/s) while the right hand makes
    four reaches relative to the body; the planted boundaries (s) are the reaches'."""
    t = np.arange(int(14 * fps)) / fps
    root = np.zeros((t.size, 3))
    if travel:
        walking = (t > 1.0) & (t < 13.0)
        speed = np.where(walking, 0.8 + 0.4 * np.sin(2 * np.pi * 2.0 * t), 0.0)
        root[:, 0] = np.cumsum(speed) / fps
    hand = np.zeros((t.size, 3))
    planted = []
    for k, start in enumerate([2.0, 4.5, 7.0, 9.5]):
        hand[:, 2] += _reach(t, start, 1.0, 0.4 * (1 if k % 2 == 0 else -1))
        planted += [start, start + 1.0]
    return _motion(root, hand, fps), planted


def test_the_frame_follows_the_waist_per_part():

    walking, _ = _walking_take()
    still, _ = _walking_take(travel=False)
    pm = auto_part_map(walking)
    for part in ("HD", "BD", "RAM", "LAM"):
        frame, note = frame_for(walking, pm, part, "auto")
        assert frame == "waist_origin" and note and "travels" in note, (part, note)
        frame, note = frame_for(still, pm, part, "auto")
        assert frame == "world" and note and "stays" in note, (part, note)
    # an explicit frame is taken as given; legs always use the heading frame
    assert frame_for(walking, pm, "RAM", "world") == ("world", None)
    assert frame_for(walking, pm, "LG", "auto")[1] is None


def test_a_walking_dancer_arm_is_cut_at_its_own_movements():
    motion, planted = _walking_take()
    fps = motion.fps
    truth = [int(round(s * fps)) for s in planted]
    auto = segment(motion, method=NAME, parts=["RAM"])
    world = segment(motion, method=NAME, parts=["RAM"], params={"body_frame": "world"})
    s_auto = score(auto.parts["RAM"].boundaries, truth, fps=fps, n_frames=motion.n_frames)
    s_world = score(world.parts["RAM"].boundaries, truth, fps=fps, n_frames=motion.n_frames)
    assert any("waist_origin" in n for n in auto.parts["RAM"].notes)
    assert s_auto.recall >= 0.85 and s_auto.precision >= 0.85, s_auto
    # in the world frame every stride makes a valley of hand speed
    assert s_world.n_d >= 2 * s_auto.n_d, (s_world, s_auto)


# ---------------------------------------------------------------------------
# The nested cross-validation of bench/tune_speedvalley2026.py, on made-up counts


def _counts(f1: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Counts giving F1 = ``f1[point..., run]`` at every tolerance (10 true, 10 found)."""
    matched = np.repeat((f1 * 10)[..., None], 3, axis=-1)
    ten = np.full_like(matched, 10.0)
    return matched, ten, ten.copy()


def test_nested_cv_never_picks_with_the_held_out_run():
    from bench.tune_speedvalley2026 import nested_cv

    grid = {"a": [1.0, 2.0, 3.0], "body_frame": ["auto"]}
    # run 0 likes a = 3; runs 1 and 2 like a = 1 a little
    f1 = np.array([[[0.5, 0.8, 0.8]], [[0.5, 0.7, 0.7]], [[1.0, 0.6, 0.6]]])
    runs = [None, None, None]
    picks = nested_cv(runs, [_counts(f1)], grid, flat=False)  # type: ignore[arg-type]
    # fold 0 sees runs 1, 2 only: a = 1 (with run 0 too it would be a = 3);
    # folds 1 and 2 see run 0 and one other: (1.0 + 0.6) / 2 > (0.5 + 0.8) / 2, a = 3
    assert [p["a"] for p in picks] == [1.0, 3.0, 3.0]


def test_the_pick_prefers_a_flat_optimum_to_a_sharp_one():
    from bench.tune_speedvalley2026 import pick

    grid = {"a": [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0], "body_frame": ["auto", "world"]}
    scores = np.array([0.3, 0.95, 0.3, 0.85, 0.9, 0.85, 0.5])  # a spike at 2, a plateau at 4-6
    f1 = np.broadcast_to(scores[:, None, None], (7, 2, 4)).copy()
    f1[:, 1, :] -= 0.1  # the second frame is worse everywhere
    counts = [_counts(f1)]
    assert pick(counts, grid, [0, 1, 2, 3], flat=False) == {"a": 2.0, "body_frame": "auto"}
    assert pick(counts, grid, [0, 1, 2, 3]) == {"a": 5.0, "body_frame": "auto"}


def test_the_pick_rule_is_chosen_by_its_own_leave_one_out():
    from bench.tune_speedvalley2026 import choose_radius, inner_held_out

    grid = {"a": [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0], "body_frame": ["auto"]}
    # a spike at a = 2 that three runs of four have and one lacks, a plateau at 4-6
    f1 = np.full((7, 1, 4), 0.3)
    f1[3:6] = 0.85
    f1[1, 0, :3] = 1.0
    f1[1, 0, 3] = 0.0
    counts = [_counts(f1)]
    train = [0, 1, 2, 3]
    # the plain maximum, picked without run 3, takes the spike and scores 0 on run 3;
    # the one-step average takes the plateau whichever run is left out
    sharp = inner_held_out(counts, grid, train, 0)
    flat = inner_held_out(counts, grid, train, 1)
    assert flat == pytest.approx(2 * 0.85)
    assert sharp == pytest.approx(2 * (3 * 0.85 + 0.0) / 4)
    assert choose_radius(counts, grid, train) == 1  # radius 2 ties with 1: the smaller


def test_the_held_out_run_takes_no_part_in_choosing_the_rule():
    from bench.tune_speedvalley2026 import nested_cv_rule

    grid = {"a": [1.0, 2.0, 3.0, 4.0, 5.0], "b": [1.0, 2.0, 3.0], "body_frame": ["auto"]}
    rng = np.random.default_rng(3)
    f1 = rng.uniform(0.5, 1.0, (5, 3, 1, 5))
    runs = [None] * 5
    picks, radii = nested_cv_rule(runs, [_counts(f1)], grid)  # type: ignore[arg-type]
    for k in range(5):
        other = f1.copy()
        other[..., k] = rng.uniform(0.0, 1.0, other[..., k].shape)  # a different run k
        p2, r2 = nested_cv_rule(runs, [_counts(other)], grid)  # type: ignore[arg-type]
        assert (p2[k], r2[k]) == (picks[k], radii[k])

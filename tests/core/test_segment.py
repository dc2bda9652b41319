"""The yukawa2004 procedures on known curves, and on synthetic takes with planted boundaries."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from buyofu.errors import ParameterError
from buyofu.metrics import score
from buyofu.segment import segment
from buyofu.segment.base import Candidate, merge_close
from buyofu.segment.yukawa2004 import (
    Yukawa2004Params,
    arrival_at_extrema,
    local_extrema,
    rotation_extrema,
    speed_candidates,
)
from buyofu.synthetic import demo_motion, generate, to_motion
from buyofu.wavelet import haar_step, level_for, noise_threshold


def test_haar_step_is_the_block_mean():
    x = np.arange(10, dtype=float)
    step = haar_step(x, 2)
    np.testing.assert_allclose(step[:4], 1.5)
    np.testing.assert_allclose(step[4:8], 5.5)
    assert step.shape == x.shape


def test_haar_level_is_chosen_in_seconds():
    assert level_for(4 / 30, 30) == 2
    assert level_for(4 / 30, 120) == 4
    assert level_for(4 / 30, 60) == 3


def test_procedure_1_finds_cases_1_2_and_3():
    # rest, move, slow down to a constant, speed up again far later, then a quick dip
    v = np.array([0, 0, 5, 5, 1, 1, 1, 1, 1, 1, 1, 1, 6, 6, 2, 7, 7], dtype=float)
    found = speed_candidates(v, thr_v_abs=0.5, thr_d_frames=3)
    got = [(c.frame, sorted(c.cases)) for c in found]
    # 3 -> 4 decelerates, 11 -> 12 accelerates: cases 1 and 2, far apart
    assert (3, [1]) in got and (11, [2]) in got
    # 13 -> 14 decelerates and 14 -> 15 accelerates at once: one case 3 at floor((13+14)/2)
    assert (13, [3]) in got


def test_localise_moves_cases_1_and_2_to_where_the_speed_changes():
    # A ramp down to rest whose tail the Haar grid put into the rest's block: the step
    # jumps at frame 7, but the speed only reaches the rest level (within thr_v) at 11.
    # It leaves the rest at 21, one block before the step's jump at 23.
    speed = np.array(
        [4, 4, 4, 4, 3.5, 3, 2.5, 2, 1.5, 1, 0.5, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0.5, 1.5, 3, 4],
        dtype=float,
    )
    step = np.concatenate([np.full(8, 3.0), np.full(16, 0.3), np.full(2, 3.5)])
    assert speed.shape == step.shape
    at_jumps = speed_candidates(step, thr_v_abs=0.4, thr_d_frames=3)
    assert [(c.frame, sorted(c.cases)) for c in at_jumps] == [(7, [1]), (23, [2])]
    localised = speed_candidates(step, thr_v_abs=0.4, thr_d_frames=3, speed=speed)
    # first frame at or under 0.3 + 0.4 after the previous jump: 10 (0.5); last frame
    # still at or under it before the next jump: 22 (0.5)
    assert [(c.frame, sorted(c.cases)) for c in localised] == [(10, [1]), (22, [2])]


def test_localise_never_crosses_the_movement_next_to_the_pair():
    # rest, a movement whose rise the grid put at frame 7 (the speed only rises at 10),
    # its end at the jump 23, a rest, the next movement from the jump at 31
    speed = np.array(
        [0] * 10 + [1, 3, 4, 4, 4, 4, 4, 4, 4, 4, 4, 3, 1] + [0] * 9 + [1, 3] + [4] * 6
    )
    step = np.concatenate([np.full(8, 0.1), np.full(16, 3.6), np.full(8, 0.2), np.full(8, 3.5)])
    printed = speed_candidates(step, thr_v_abs=0.4, thr_d_frames=3)
    assert [(c.frame, sorted(c.cases)) for c in printed] == [(23, [1]), (31, [2])]
    localised = speed_candidates(step, thr_v_abs=0.4, thr_d_frames=3, speed=speed.astype(float))
    # the deceleration ends at 23 (not at 8, where the rest before the movement ends),
    # the next acceleration starts after 31
    assert [(c.frame, sorted(c.cases)) for c in localised] == [(23, [1]), (31, [2])]
    # mirrored in time (jumps at 7 and 15): the speed reaches the rest at 8 and leaves it
    # after 16; case 2 must not move on past the next movement (to the rest at 30..39)
    rev = speed[::-1].astype(float)
    got = speed_candidates(step[::-1], thr_v_abs=0.4, thr_d_frames=3, speed=rev)
    assert [(c.frame, sorted(c.cases)) for c in got] == [(8, [1]), (16, [2])]


def test_localise_printed_keeps_the_papers_frames():
    motion, _ = demo_motion(seconds=20, fps=30, seed=3)
    printed = segment(motion, parts=["RAM"], params={"localise": "printed"}).parts["RAM"]
    result = segment(motion, parts=["RAM"])
    assert result.params["localise"] == "curve"
    curve = result.parts["RAM"]
    assert printed.boundaries != curve.boundaries  # the default localises on the curves
    with pytest.raises(ParameterError, match="localise"):
        segment(motion, parts=["RAM"], params={"localise": "nearest"})


def test_rotation_extrema_move_to_where_the_rotation_arrives():
    # a turn to a held pose whose noisy plateau peaks late, then a turn back
    rng = np.random.default_rng(0)
    r = np.concatenate([np.linspace(0.0, 1.0, 20), 1.0 + 0.01 * rng.standard_normal(30)])
    r = np.concatenate([r, np.linspace(1.0, 0.0, 20)])
    kept = rotation_extrema(r, thr_r_abs=0.05)
    assert len(kept) == 1 and 20 <= kept[0] < 50  # somewhere on the plateau
    arrived = arrival_at_extrema(r, kept, margin=0.05)
    # the ramp reaches 1 - 0.05 at frame 19 * 0.95 = 18.05, so the first frame within is 19
    assert arrived.tolist() == [19]
    # the method's margin is the feature's universal threshold (capped at thr_r): on a
    # curve that is still most of the time it is nothing, and the extremum stays put
    clean = np.concatenate([np.linspace(0, 1, 20), np.full(60, 1.0), np.linspace(1, 0, 20)])
    assert noise_threshold(clean) == 0.0
    kept = rotation_extrema(clean, thr_r_abs=0.05)
    assert arrival_at_extrema(clean, kept, noise_threshold(clean)).tolist() == kept.tolist()
    # a curve that never left the margin since the first frame: nothing to move to
    flat_start = np.concatenate([np.full(10, 1.0), [1.01, 1.0], np.linspace(1.0, 0.0, 10)])
    kept = rotation_extrema(flat_start, thr_r_abs=0.05)
    assert arrival_at_extrema(flat_start, kept, 0.05).tolist() == kept.tolist()


def test_procedure_2_keeps_only_macroscopic_extrema():
    t = np.linspace(0, 4 * np.pi, 400)
    r = np.sin(t) + 0.01 * np.sin(40 * t)  # big swings with ripple
    ext = local_extrema(r)
    assert len(ext) > 20
    kept = rotation_extrema(r, thr_r_abs=0.1)
    assert len(kept) == 4  # two maxima and two minima
    np.testing.assert_allclose(
        t[kept], [np.pi / 2, 3 * np.pi / 2, 5 * np.pi / 2, 7 * np.pi / 2], atol=0.1
    )


def test_procedure_3_merges_close_candidates_to_their_floored_mean():
    cands = [Candidate(10, {1}), Candidate(13, {4}), Candidate(40, {2})]
    merged = merge_close(cands, thr_d_frames=5)
    assert [(c.frame, sorted(c.cases)) for c in merged] == [(11, [1, 4]), (40, [2])]


@pytest.mark.parametrize(
    ("fps", "moving"),
    [(30, ("HD", "RAM", "LAM", "LG")), (60, ("BD", "LG")), (120, ("HD", "RAM", "LAM", "LG"))],
)
def test_it_finds_the_planted_boundaries(fps, moving):
    motion, truth = demo_motion(seconds=60, fps=fps, seed=11, moving=moving)
    result = segment(motion, parts=list(moving))
    for part, pr in result.parts.items():
        assert pr.available, part
        # The paper's procedure 1 needs a deceleration before a case-1/2 pair, so the very
        # first onset from rest at the start of a take is its known blind spot.
        planted = truth[part][1:]
        s = score(pr.boundaries, planted, fps=fps, n_frames=motion.n_frames, tolerance=10)
        # the paper's method, by design, also moves some boundaries by a block or two when
        # a speed dip and a rotation extremum merge; 85 % within 1/3 s is its measured floor
        assert s.c_n >= 85.0, (part, s)
        assert s.e_n <= 5.0, (part, s)


def test_results_follow_the_output_convention():
    motion, _ = demo_motion(seconds=20, fps=30, seed=2)
    result = segment(motion)
    for pr in result.parts.values():
        b = pr.boundaries
        assert b == sorted(set(b)) and all(1 <= x < motion.n_frames for x in b)
        assert len(pr.cases) == len(b) and all(set(c) <= {1, 2, 3, 4} and c for c in pr.cases)
        assert pr.primitives[0][0] == 0 and pr.primitives[-1][1] == motion.n_frames
        assert [p[0] for p in pr.primitives[1:]] == b
        assert len(pr.curves[0].speed) == motion.n_frames


def test_legs_are_fed_by_both_feet():
    motion, _ = demo_motion(seconds=10, fps=30, seed=4)
    result = segment(motion, parts=["LG"])
    assert [c.point for c in result.parts["LG"].curves] == ["rfoot", "lfoot"]


def test_unknown_parameters_and_parts_are_refused():
    motion, _ = demo_motion(seconds=5, fps=30, seed=1)
    with pytest.raises(ParameterError, match="unknown parameter"):
        segment(motion, params={"thr_x": 1})
    with pytest.raises(ParameterError, match="must be a number"):
        segment(motion, params={"thr_v": "high"})
    with pytest.raises(ParameterError, match="unknown body part"):
        segment(motion, parts=["ARM"])
    with pytest.raises(ParameterError, match="unknown method"):
        segment(motion, method="magic")


def test_a_part_the_capture_lacks_is_unavailable_with_the_reason():
    take = generate(seconds=5, fps=30, seed=0)
    motion = to_motion(take)
    names = list(motion.names)
    names[names.index("head")] = "cranium"
    names[names.index("upperneck")] = "neckbone"
    motion.names = tuple(names)
    result = segment(motion)
    assert not result.parts["HD"].available
    assert "head" in result.parts["HD"].reason
    with pytest.raises(ParameterError, match="HD"):
        segment(motion, parts=["HD"], strict_parts=True)


def test_the_wavelet_median_is_numpys_median():
    # wavelet._median avoids np.median's import of numpy.ma at start-up; same number.
    from buyofu.wavelet import _median

    rng = np.random.default_rng(3)
    for n in (1, 2, 3, 4, 5, 64, 101, 1000):
        for _ in range(20):
            x = np.abs(rng.standard_normal(n)) * rng.uniform(0.0, 10.0)
            assert _median(x) == float(np.median(x))
    x = np.array([1.0, np.nan, 0.0])
    assert np.isnan(_median(x)) and np.isnan(np.median(x))


@pytest.mark.parametrize("thr_d_frames", [5, 10, 20])
def test_no_two_boundaries_are_nearer_than_the_methods_minimum(thr_d_frames):
    motion, _ = demo_motion(seconds=30, fps=30, seed=5)
    params = Yukawa2004Params(thr_d_s=thr_d_frames / 30)
    assert params.min_primitive_s() == pytest.approx(thr_d_frames / 30)
    result = segment(motion, params={"thr_d_s": thr_d_frames / 30})
    gaps = [b - a for pr in result.parts.values() for a, b in itertools.pairwise(pr.boundaries)]
    assert gaps and min(gaps) >= thr_d_frames


def test_changed_names_the_parameters_that_differ_from_the_defaults():
    assert Yukawa2004Params().changed() == {}
    assert Yukawa2004Params(thr_d_s=0.5, localise="speed").changed() == {
        "thr_d_s": 0.5,
        "localise": "speed",
    }


# Procedures 1 and 2 localise thousands of candidates on a long take; they do it for all
# candidates of a curve at once. These are the loops they replaced (one step per
# candidate, as written before), and the vectorised code must give the same frames.


def _speed_candidates_loop(step, thr_v_abs, thr_d_frames, speed):
    from buyofu.segment.yukawa2004 import localise

    jumps = np.diff(step)
    idx = np.flatnonzero(np.abs(jumps) > thr_v_abs)
    if idx.size < 2:
        return []
    a = jumps[idx]
    pair = np.flatnonzero((a[:-1] < 0) & (a[1:] > 0))
    out = []
    n = step.shape[0]
    for p in pair.tolist():
        ii, jj = int(idx[p]), int(idx[p + 1])
        if speed is not None:
            lo = int(idx[p - 1]) + 1 if p > 0 else 0
            hi = int(idx[p + 2]) if p + 2 < idx.size else n - 1
            ii, jj = localise(speed, step, ii, jj, lo, hi, thr_v_abs)
        if jj - ii < thr_d_frames:
            out.append(((ii + jj) // 2, [3]))
        else:
            out += [(ii, [1]), (jj, [2])]
    return out


def _arrival_loop(r, extrema, margin):
    out = np.array(extrema, dtype=np.int64, copy=True)
    prev = 0
    for k, e in enumerate(out.tolist()):
        far = np.flatnonzero(np.abs(r[prev : e + 1] - r[e]) > margin)
        out[k] = prev + int(far[-1]) + 1 if far.size else e
        prev = e
    return out


def _curves(seed: int, n: int):
    """A speed-like curve (rests, humps, plateaus, exact ties, jitter) and its Haar step."""
    from buyofu.wavelet import haar_shrink

    rng = np.random.default_rng(seed)
    t = np.arange(n)
    speed = np.abs(np.sin(t / rng.uniform(3, 30)) * rng.uniform(0.2, 2.0))
    speed += rng.uniform(0, 0.05) * rng.standard_normal(n)
    speed[rng.random(n) < 0.1] = 0.0  # ties at rest
    speed = np.round(np.abs(speed), int(rng.integers(1, 4)))  # more ties, flat maxima
    if seed % 3 == 0:
        speed = speed.astype(np.float32)  # the comparisons' dtype rules must match too
    return speed, haar_shrink(speed, int(rng.integers(1, 5)))


@pytest.mark.parametrize("seed", range(40))
def test_vectorised_procedure_1_is_the_loop(seed):
    rng = np.random.default_rng(1000 + seed)
    speed, step = _curves(seed, int(rng.integers(5, 3000)))
    for share in (0.0, 0.01, 0.02, 0.1, 0.5):
        thr_v = share * float(np.ptp(step))
        for thr_d in (0, 3, 10.0, 10 / 3):
            for sp in (speed, None):
                got = [(c.frame, sorted(c.cases)) for c in speed_candidates(step, thr_v, thr_d, sp)]
                assert got == _speed_candidates_loop(step, thr_v, thr_d, sp)


def test_vectorised_procedure_1_is_the_loop_with_nan():
    speed, step = _curves(4, 2000)
    speed = speed.copy()
    speed[[5, 400, 401, 1500]] = np.nan
    thr_v = 0.02 * float(np.nanmax(step) - np.nanmin(step))
    got = [(c.frame, sorted(c.cases)) for c in speed_candidates(step, thr_v, 10, speed)]
    assert got == _speed_candidates_loop(step, thr_v, 10, speed)


@pytest.mark.parametrize("seed", range(40))
def test_vectorised_arrival_is_the_loop(seed):
    rng = np.random.default_rng(2000 + seed)
    n = int(rng.integers(3, 3000))
    r = np.cumsum(rng.standard_normal(n)) * 0.01
    r[rng.random(n) < 0.2] = r[0]  # plateaus and ties
    if seed % 4 == 0:
        r = r.astype(np.float32)
    if seed % 5 == 0:
        r[rng.integers(0, n, 3)] = np.nan
    thr = 0.05 * float(np.nanmax(r) - np.nanmin(r))
    kept = rotation_extrema(r, thr)
    cases = [
        kept,
        np.sort(rng.integers(0, n, int(rng.integers(0, 30)))),  # repeats
        rng.integers(0, n, 10),  # unsorted: the loop's own reading of it
        np.array([], dtype=np.int64),
    ]
    for ext in cases:
        for margin in (0.0, thr / 2, thr, -1.0):
            got = arrival_at_extrema(r, ext, margin)
            assert got.tolist() == _arrival_loop(r, ext, margin).tolist()


@pytest.mark.parametrize("seed", range(60))
def test_merge_and_finish_is_finish_of_merge_close(seed):
    # yukawa2004 merges its candidates as plain ints (merge_and_finish): the same
    # boundaries, cases and sources (with their order) as the Candidate functions.
    from buyofu.segment.base import finish, merge_and_finish

    rng = np.random.default_rng(3000 + seed)
    n = int(rng.integers(0, 400))
    n_frames = int(rng.choice([0, 1, 2, 50, 1000]))
    frames = rng.integers(-5, max(n_frames, 1) + 5, n).tolist()
    cases = rng.integers(1, 8, n).tolist()
    points = rng.choice(["rhand", "lfoot", "rfoot"], n).tolist()
    thr_d = float(rng.choice([0.0, 1.0, 3.5, 10.0, 10 / 3]))
    cands = [Candidate(f, {c}, {p: {c}}) for f, c, p in zip(frames, cases, points, strict=True)]
    want = finish(merge_close(cands, thr_d), n_frames)
    got = merge_and_finish(frames, [1 << (c - 1) for c in cases], points, thr_d, n_frames)
    assert got == want
    assert [list(s) for s in got[2]] == [list(s) for s in want[2]]  # the sources' key order


def _rotation_extrema_numpy_scalars(r, thr_r_abs):
    # procedure 2 as written before: the scan on numpy scalars
    ext = local_extrema(r)
    if ext.size == 0:
        return ext
    n = r.shape[0]
    points = np.concatenate([[0], ext, [n - 1]])
    vals = r[points]
    kept = []
    trend = 0
    hi_i = lo_i = 0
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
            elif vals[hi_i] - v >= thr_r_abs:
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


@pytest.mark.parametrize("seed", range(30))
def test_procedure_2_on_python_floats_is_the_scan_on_numpy_scalars(seed):
    rng = np.random.default_rng(4000 + seed)
    n = int(rng.integers(2, 5000))
    r = np.cumsum(rng.standard_normal(n)) * 0.01
    r[rng.random(n) < 0.2] = r[0]
    if seed % 3 == 0:
        r = np.round(r, 3)  # sums landing exactly on a threshold
    if seed % 5 == 0:
        r[rng.integers(0, n, 3)] = np.nan
    for dtype in (np.float64, np.float32):
        x = r.astype(dtype)
        for share in (0.0, 0.01, 0.05, 0.3):
            thr = share * float(np.nanmax(x) - np.nanmin(x))
            assert (
                rotation_extrema(x, thr).tolist()
                == _rotation_extrema_numpy_scalars(x, thr).tolist()
            )


@pytest.mark.parametrize("method", ["yukawa2004", "speedvalley2026"])
def test_a_take_under_half_a_second_says_so_beside_its_boundaries(method):
    # a 0.2 s take came back "0 boundaries, 1 primitive" with nothing to say why
    short = segment(to_motion(generate(seconds=0.2, fps=60, seed=3)), method=method)
    for part in ("RAM", "LG"):
        notes = short.parts[part].notes
        assert any("the take is 0.20 s long, under 0.5 s: too short" in n for n in notes), notes
        # segmented whole, and its pieces say so (they were empty)
        assert short.parts[part].pieces == [[0, short.n_frames]], short.parts[part].pieces
    long = segment(to_motion(generate(seconds=2, fps=60, seed=3)), method=method)
    assert not any("too short" in n for pr in long.parts.values() for n in pr.notes)

"""The paper's metrics and P/R/F1, exactly as shared/data/README.md defines them."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from buyofu.errors import MotionFormatError
from buyofu.metrics import evenly_spaced, load_truth, match_one_to_one, pooled, score


def test_c_n_and_e_n_follow_the_paper():
    # 30 fps: manual 100, 200, 300; detected 103, 190, 330
    s = score([103, 190, 330], [100, 200, 300], fps=30, n_frames=1000, tolerance=10)
    assert s.n_c == 3 and s.n_d == 3
    assert s.c_n == pytest.approx(200 / 3)  # 100 and 200 found, 300 not
    assert s.e_n == pytest.approx((3 + 10 + 30) / 3)
    assert (
        s.matched == 2 and s.precision == pytest.approx(2 / 3) and s.recall == pytest.approx(2 / 3)
    )


def test_scoring_happens_in_30_fps_frames():
    # at 120 fps, 40 frames apart is 10 frames at 30 fps: inside a tolerance of 10
    s = score([440], [400], fps=120, n_frames=4000, tolerance=10)
    assert s.c_n == 100.0 and s.e_n == pytest.approx(10.0)
    s = score([441], [400], fps=120, n_frames=4000, tolerance=10)
    assert s.c_n == 0.0


def test_detections_near_either_end_are_dropped():
    s = score([5, 500, 995], [500], fps=30, n_frames=1001, tolerance=10)
    assert s.n_d == 1 and s.precision == 1.0


def test_matching_is_one_to_one():
    # two detections near one manual boundary: one match, one false positive
    s = score([100, 102], [101], fps=30, n_frames=1000, tolerance=10)
    assert s.matched == 1 and s.precision == 0.5 and s.recall == 1.0
    assert s.c_n == 100.0  # C_n counts coverage, not pairs
    assert match_one_to_one([10, 20], [15], tol=5) == [(0, 0)]


def test_the_chance_floor_spreads_boundaries_evenly():
    assert evenly_spaced(3, 400) == [100, 200, 300]


def test_pooling_adds_counts():
    a = score([100], [100], fps=30, n_frames=1000)
    b = score([300], [100, 500], fps=30, n_frames=1000)
    p = pooled([a, b])
    assert p.n_c == 3 and p.n_d == 2 and p.matched == 1
    assert p.c_n == pytest.approx(100 / 3)


def test_truth_files_are_checked(tmp_path, shared_data):
    t = load_truth(shared_data / "dfki" / "subject1_run1.truth.json")
    assert t.fps == 60.0 and t.boundaries[0] == 44 and len(t.labels) == len(t.boundaries) + 1
    bad = tmp_path / "x.truth.json"
    for data, where in [
        ({"fps": 30, "n_frames": 10}, "boundaries"),
        ({"fps": -1, "n_frames": 10, "boundaries": []}, "fps"),
        ({"fps": 30, "n_frames": 10, "boundaries": [5, 3]}, "boundaries"),
        ({"fps": 30, "n_frames": 10, "boundaries": [12]}, "boundaries"),
        ({"fps": 30, "n_frames": 10, "boundaries": [5], "labels": ["a"]}, "labels"),
    ]:
        bad.write_text(json.dumps(data))
        with pytest.raises(MotionFormatError) as info:
            load_truth(bad)
        assert info.value.where == where
    bad.write_text("{nope")
    with pytest.raises(MotionFormatError, match="invalid JSON"):
        load_truth(bad)


def test_a_trimmed_recording_keeps_its_truth_in_truth_frames():
    from buyofu.evaluation import Recording, trimmed
    from buyofu.metrics import Truth
    from buyofu.synthetic import demo_motion

    motion, _ = demo_motion(seconds=10, fps=30, seed=1)  # 300 frames at 30 fps
    truth = Truth(fps=120.0, n_frames=1200, boundaries=[200, 600, 1000])  # the same 10 s
    rec = Recording("x", "take", truth, {}, "RAM")
    cut_rec, cut = trimmed(rec, motion, 10)  # 10 frames at 30 fps = 40 at 120 fps
    assert cut.n_frames == 290
    assert cut_rec.truth.n_frames == 1160
    assert cut_rec.truth.boundaries == [160, 560, 960]
    cut_rec, _ = trimmed(rec, motion, 60)  # 240 truth frames: the first boundary goes
    assert cut_rec.truth.boundaries == [360, 760]


def test_the_mean_offset_comes_from_the_nearest_pairs_not_the_first_in_the_window():
    # before: the detection 10 frames early was paired with 100, not the exact one
    s = score([90, 100, 200], [100, 250], fps=30.0, n_frames=400, tolerance=15.0)
    assert (s.matched, s.mean_offset) == (1, 0.0)
    # a chain: taking the first in each window would pair 20 with 14 (-6), 32 with 30
    s = score([14, 21, 30], [20, 32], fps=30.0, n_frames=400, tolerance=7.0)
    assert s.matched == 2 and s.mean_offset == pytest.approx(-0.5)  # 21-20, 30-32


@settings(max_examples=300, deadline=None)
@given(
    st.lists(st.integers(0, 200), max_size=12),
    st.lists(st.integers(0, 200), max_size=25),
    st.integers(1, 25),
)
def test_matching_is_maximum_and_then_as_near_as_an_assignment_solver_finds(man, det, tol):
    from scipy.optimize import linear_sum_assignment

    m = np.sort(np.array(man, dtype=float))
    d = np.sort(np.array(det, dtype=float))
    pairs = match_one_to_one(m, d, float(tol))
    assert len({i for i, _ in pairs}) == len({j for _, j in pairs}) == len(pairs)
    assert all(abs(d[j] - m[i]) <= tol for i, j in pairs)
    if not len(m) or not len(d):
        assert pairs == []
        return
    dist = np.abs(m[:, None] - d[None, :])
    big = 1e6
    cost = np.where(dist <= tol, dist - big, 0.0)  # a pair first, then its distance
    rows, cols = linear_sum_assignment(cost)
    best = [(r, c) for r, c in zip(rows, cols, strict=True) if dist[r, c] <= tol]
    assert len(pairs) == len(best)
    assert sum(dist[i, j] for i, j in pairs) == pytest.approx(sum(dist[r, c] for r, c in best))

"""The paper's metrics and P/R/F1, exactly as shared/data/README.md defines them."""

from __future__ import annotations

import json

import pytest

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

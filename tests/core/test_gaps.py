"""Gaps of missing samples: short ones bridged (and flagged), long ones split the feed."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from buyofu.body import auto_part_map
from buyofu.features import fill_missing, fill_quaternions, prepare_part
from buyofu.motion import Motion
from buyofu.segment import segment
from buyofu.synthetic import generate, to_motion

FPS = 120


def with_gaps(motion: Motion, point: str, gaps: list[tuple[float, float]]) -> Motion:
    """``motion`` with ``point``'s position and orientation missing in each (start, end) s."""
    pos = motion.positions.copy()
    ori = None if motion.orientations is None else motion.orientations.copy()
    i = motion.index(point)
    for start, end in gaps:
        sl = slice(int(start * motion.fps), int(end * motion.fps))
        pos[sl, i] = np.nan
        if ori is not None:
            ori[sl, i] = np.nan
    return Motion(pos, motion.fps, motion.names, motion.parents, ori, motion.is_end_site)


@pytest.fixture(scope="module")
def take():
    return generate(seconds=30, fps=FPS, seed=4)


def test_no_boundary_is_made_inside_a_long_gap(take):
    # 3 s without the right hand, across several planted movements. Bridged, the gap
    # was a straight line at constant speed, and its end a case-2 boundary (frame 1796).
    gappy = with_gaps(to_motion(take), "rhand", [(12.0, 15.0)])
    ram = segment(gappy, parts=["RAM"]).parts["RAM"]
    assert not [b for b in ram.boundaries if 12 * FPS <= b <= 15 * FPS]
    assert ram.pieces == [[0, 12 * FPS], [15 * FPS, take.n_frames]]
    assert any("missing for 3 s" in n for n in ram.notes)
    # the curves say the feed is undefined there: null in the JSON, not a made-up speed
    out = json.loads(json.dumps(segment(gappy, parts=["RAM"]).to_dict(curves=True)))
    speed = out["parts"]["RAM"]["curves"][0]["speed"]
    assert all(v is None for v in speed[12 * 30 : 15 * 30])
    assert all(v is not None for v in speed[: 12 * 30])
    # both pieces are segmented: the boundaries before and after the gap are there
    assert [b for b in ram.boundaries if b < 12 * FPS] and [
        b for b in ram.boundaries if b > 15 * FPS
    ]


def test_a_gap_at_the_start_is_not_held_as_a_rest(take):
    gappy = with_gaps(to_motion(take), "rhand", [(0.0, 2.0)])
    feed = prepare_part(gappy, auto_part_map(gappy), "RAM")[0]
    assert not feed.defined_mask()[: 2 * FPS].any() and feed.defined_mask()[2 * FPS :].all()
    assert np.isnan(feed.speed[: 2 * FPS]).all()  # the old fill held it: speed 0, a rest
    ram = segment(gappy, parts=["RAM"]).parts["RAM"]
    assert ram.pieces == [[2 * FPS, take.n_frames]]
    assert min(ram.boundaries) > 2 * FPS


def test_a_short_gap_is_bridged_and_boundaries_in_it_are_flagged(take):
    motion = to_motion(take)
    full = segment(motion, parts=["RAM"]).parts["RAM"]
    b = full.boundaries[5]
    gappy = with_gaps(motion, "rhand", [((b - 6) / FPS, (b + 6) / FPS)])  # 0.1 s
    ram = segment(gappy, parts=["RAM"]).parts["RAM"]
    assert ram.pieces == [[0, take.n_frames]]
    near = [x for x in ram.boundaries if abs(x - b) <= 6]
    assert near and set(near) <= set(ram.filled_boundaries)
    assert set(ram.filled_boundaries) <= set(ram.boundaries)
    assert all(abs(x - b) <= 6 + FPS // 30 for x in ram.filled_boundaries)
    assert full.filled_boundaries == []
    d = segment(gappy, parts=["RAM"]).to_dict()["parts"]["RAM"]
    assert d["filled_boundaries"] == ram.filled_boundaries and d["boundaries"] == ram.boundaries


def test_max_gap_s_decides_what_is_bridged(take):
    gappy = with_gaps(to_motion(take), "rhand", [(10.0, 10.5)])
    bridged = segment(gappy, parts=["RAM"], params={"max_gap_s": 1.0}).parts["RAM"]
    split = segment(gappy, parts=["RAM"]).parts["RAM"]  # default 0.2 s
    assert bridged.pieces == [[0, take.n_frames]]
    assert split.pieces == [[0, 10 * FPS], [int(10.5 * FPS), take.n_frames]]


def test_fill_missing_bridges_short_gaps_only():
    x = np.arange(20.0)[:, None] * np.ones(3)
    x[[0, 5, 6, 12, 13, 14, 15, 19]] = np.nan
    b = fill_missing(x, max_gap=2)
    assert b.defined.tolist() == [i not in (0, 12, 13, 14, 15, 19) for i in range(20)]
    assert b.bridged.tolist() == [i in (5, 6) for i in range(20)]
    np.testing.assert_allclose(b.values[5:7, 0], [5.0, 6.0])
    assert np.isnan(b.values[[0, 12, 19]]).all()
    assert b.long_gaps == [(0, 1), (12, 16), (19, 20)]
    assert b.missing_share == pytest.approx(8 / 20)


def test_a_short_quaternion_gap_is_filled_on_the_great_arc_in_one_hemisphere():
    rng = np.random.default_rng(0)
    angles = np.linspace(0.0, 2.5, 40)  # rad, about a fixed axis
    q = Rotation.from_rotvec(
        angles[:, None] * np.array([[0.3, 0.9, 0.3]]) / np.linalg.norm([0.3, 0.9, 0.3])
    ).as_quat()
    q *= rng.choice([-1.0, 1.0], size=(40, 1))  # a format's signs: arbitrary per frame
    q[10] = np.abs(q[10]) * np.sign(q[10, 3])  # the sample before the gap, w > 0
    q[19] = -q[19] * np.sign(q[19] @ q[10])  # the one after, in the other hemisphere
    gap = list(range(11, 19))
    q_in = q.copy()
    q_in[gap] = np.nan
    b = fill_quaternions(q_in, max_gap=10)
    filled = b.values[gap]
    np.testing.assert_allclose(np.linalg.norm(filled, axis=1), 1.0, atol=1e-12)
    # on the great arc from q[10] to q[19] (taken in q[10]'s hemisphere), evenly spaced
    q0, q1 = q[10], -q[19]
    theta = np.arccos(np.clip(q0 @ q1, -1, 1))
    a0 = np.arccos(np.clip(filled @ q0, -1, 1))
    a1 = np.arccos(np.clip(filled @ q1, -1, 1))
    np.testing.assert_allclose(a0 + a1, theta, atol=1e-9)
    np.testing.assert_allclose(a0, theta * np.arange(1, 9) / 9, atol=1e-9)
    # sign-consistent: each filled sample in the hemisphere of the one before
    chain = np.vstack([q0, filled, q1])
    assert (np.einsum("ij,ij->i", chain[1:], chain[:-1]) > 0).all()
    # the rotations are those of the motion (the angle grows linearly here)
    truth = Rotation.from_quat(q[gap])
    assert (Rotation.from_quat(filled) * truth.inv()).magnitude().max() < 1e-9
    assert b.bridged[gap].all()


def test_speed_is_nan_where_a_position_is_missing_even_in_a_one_frame_take():
    from buyofu.features import speed_of

    assert np.isnan(speed_of(np.full((1, 3), np.nan), 30.0)).all()  # it said 0: a rest
    assert speed_of(np.zeros((1, 3)), 30.0).tolist() == [0.0]
    x = np.array([[0.0, 0, 0], [np.nan, 0, 0], [1.0, 0, 0], [2.0, 0, 0]])
    assert np.isnan(speed_of(x, 30.0)[1]) and speed_of(x, 30.0)[0] == 0.0


def assert_taken_out(clean: Motion, spiky: Motion, method: str, note: str) -> None:
    """The glitched take segments as the clean one, its right arm's notes say ``note``,
    and it is not counted as a gap of the file's."""
    a, b = segment(clean, method=method), segment(spiky, method=method)
    assert b.parts["RAM"].boundaries == a.parts["RAM"].boundaries
    assert note in b.parts["RAM"].notes, b.parts["RAM"].notes
    assert not any("gap(s)" in n for n in b.parts["RAM"].notes)  # not counted as the file's
    assert not any("spike" in n for n in a.parts["RAM"].notes)


@pytest.mark.parametrize("method", ["yukawa2004", "speedvalley2026"])
def test_one_frame_spikes_are_taken_out_bridged_and_said(method):
    # A marker misread for one frame (3 m up, 1 m aside) moved yukawa2004's boundaries all
    # along the take (its thresholds are shares of the speed's range) and gave
    # speedvalley2026 two more, without a word.
    clean = to_motion(generate(seconds=20, fps=120, seed=1))
    spiky = to_motion(generate(seconds=20, fps=120, seed=1))
    j = spiky.index("rhand")
    spiky.positions[1200, j, 1] += 3.0
    spiky.positions[1500, j, 0] -= 1.0
    assert_taken_out(
        clean,
        spiky,
        method,
        "rhand: 2 one-frame spike(s) in its position (out and back faster than 25 m/s)"
        " taken out and bridged, at 10.00, 12.50 s",
    )
    pm = auto_part_map(spiky)
    (feed,) = prepare_part(spiky, pm, "RAM")
    assert feed.missing_share == 0.0  # the file misses nothing
    for k in range(7):  # more than five: the first five times, then an ellipsis
        spiky.positions[200 + 100 * k, j, 2] += 1.0
    (feed,) = prepare_part(spiky, pm, "RAM")
    assert (
        "rhand: 9 one-frame spike(s) in its position (out and back faster than 25 m/s) taken"
        " out and bridged, at 1.67, 2.50, 3.33, 4.17, 5.00, … s"
    ) in feed.notes


def test_spikes_are_bridged_whatever_the_longest_gap_and_two_apart_are_two():
    spiky = to_motion(generate(seconds=20, fps=120, seed=1))
    j = spiky.index("rhand")
    spiky.positions[[1200, 1202], j, 1] += 3.0  # two spikes, one good frame between
    res = segment(spiky, params={"max_gap_s": 0.0})
    ram = res.parts["RAM"]
    # taken out and bridged, not a gap left open that splits the take (max_gap_s 0)
    assert ram.pieces == [[0, spiky.n_frames]], ram.pieces
    assert not any("not bridged" in n for n in ram.notes), ram.notes
    assert any("2 one-frame spike(s)" in n and "10.00, 10.02 s" in n for n in ram.notes)


@pytest.mark.parametrize("method", ["yukawa2004", "speedvalley2026"])
def test_glitches_of_two_and_three_frames_are_taken_out_bridged_and_said(method):
    # a marker swapped for two or three frames (0.8 m away): the one-frame check missed it
    clean = to_motion(generate(seconds=20, fps=120, seed=1))
    spiky = to_motion(generate(seconds=20, fps=120, seed=1))
    j = spiky.index("rhand")
    spiky.positions[1200:1202, j, 1] += 0.8
    spiky.positions[1500:1503, j, 0] -= 0.8
    spiky.positions[1800, j, 2] += 0.8  # and a one-frame spike, said on its own
    a, b = segment(clean, method=method), segment(spiky, method=method)
    assert b.parts["RAM"].boundaries == a.parts["RAM"].boundaries
    notes = b.parts["RAM"].notes
    assert (
        "rhand: 2 glitch(es) of two or three frames in its position (out and back faster than"
        " 25 m/s) taken out and bridged, at 10.00, 12.50 s"
    ) in notes, notes
    assert any(n.startswith("rhand: 1 one-frame spike(s) in its position") for n in notes)
    assert not any("gap(s)" in n for n in notes)


def test_a_fast_movement_or_a_longer_loss_is_no_glitch():
    from buyofu.features import glitch_starts, take_out_spikes

    t = np.arange(240) / 120.0
    x = np.zeros((240, 3))
    x[:, 0] = 15.0 * t  # 15 m/s one way, then a reversal that slows to turn
    x[120:, 0] = x[119, 0] - 15.0 * (t[120:] - t[119])
    x[:, 0] = np.convolve(np.pad(x[:, 0], 3, mode="edge"), np.ones(7) / 7, "valid")
    assert glitch_starts(x, 120.0, 2).tolist() == glitch_starts(x, 120.0, 3).tolist() == []
    y = x.copy()
    y[50:54, 1] += 0.8  # four frames away: a loss of the point, not a glitch
    assert take_out_spikes(y, 120.0)[1].tolist() == []
    y[50:54, 1] -= 0.8
    y[[50, 51, 52, 53]] = np.nan  # missing rows are never in a glitch, nor beside one
    y[54:56, 1] += 0.8
    assert glitch_starts(y, 120.0, 2).tolist() == []
    w = x.copy()
    w[50:54, 1] += [1.0, 1.0, -1.0, -1.0]  # a loss in two shifted halves: not two glitches
    assert take_out_spikes(w, 120.0)[1].tolist() == []
    slow = np.zeros((60, 3))
    slow[:, 0] = 0.01 * np.arange(60)  # 1.2 m/s
    u = slow.copy()
    u[30:32, 1] += [0.8, 0.25]  # an uneven glitch: both frames, not one spike and a half
    fixed_u, rows_u = take_out_spikes(u, 120.0)
    assert rows_u.tolist() == [30, 31]
    np.testing.assert_allclose(fixed_u, slow, atol=1e-9)
    z = x.copy()
    z[100:103, 2] += 0.8  # at 15 m/s: farther out than the run's chord is long
    fixed, rows = take_out_spikes(z, 120.0)
    assert rows.tolist() == [100, 101, 102]
    np.testing.assert_allclose(fixed[100:103], x[100:103], atol=0.01)


def _turned(q: np.ndarray, degrees: float, axis: str = "x") -> np.ndarray:
    return (Rotation.from_euler(axis, degrees, degrees=True) * Rotation.from_quat(q)).as_quat()


@pytest.mark.parametrize("method", ["yukawa2004", "speedvalley2026"])
def test_one_frame_orientation_spikes_are_taken_out_bridged_and_said(method):
    # A joint's rotation flipped for one frame (an Euler solver's flip; here 120 and 150
    # degrees) is a rotation extremum of the hand's Qw: it moved or added boundaries
    clean = to_motion(generate(seconds=20, fps=120, seed=1))
    spiky = to_motion(generate(seconds=20, fps=120, seed=1))
    j = spiky.index("rhand")
    spiky.orientations[1200, j] = _turned(spiky.orientations[1200, j], 120.0)
    spiky.orientations[1500, j] = _turned(spiky.orientations[1500, j], -150.0, "z")
    assert_taken_out(
        clean,
        spiky,
        method,
        "rhand: 2 one-frame spike(s) in its orientation (turned out and back faster than"
        " 150 rad/s) taken out and bridged, at 10.00, 12.50 s",
    )


def test_orientation_spikes_two_apart_are_two_and_a_fast_turn_is_none():
    from buyofu.features import quaternion_spike_rows, take_out_quaternion_spikes

    t = np.arange(240) / 120.0
    # 100 rad/s about one axis (a pitcher's shoulder): fast, but not out and back
    turn = Rotation.from_rotvec(np.outer(100.0 * t, [0.0, 1.0, 0.0])).as_quat()
    assert quaternion_spike_rows(turn, 120.0).tolist() == []
    slow = Rotation.from_rotvec(np.outer(2.0 * t, [0.0, 0.0, 1.0])).as_quat()
    assert quaternion_spike_rows(slow, 120.0).tolist() == []
    spiky = slow.copy()
    spiky[[100, 102]] = _turned(slow[[100, 102]], 170.0)  # one good frame between
    spiky[150] = -_turned(slow[150], 90.0, "y")  # the sign of a quaternion does not count
    assert quaternion_spike_rows(spiky, 120.0).tolist() == [100, 102, 150]
    fixed, rows = take_out_quaternion_spikes(spiky, 120.0)
    assert rows.tolist() == [100, 102, 150]
    err = (Rotation.from_quat(fixed) * Rotation.from_quat(slow).inv()).magnitude()
    assert err.max() < 1e-6  # slerp between the good neighbours: the slow turn's own
    assert quaternion_spike_rows(spiky[::4], 30.0).tolist() == []  # no telling at 30 fps
    spiky[99] = np.nan  # a missing neighbour: never a spike
    assert quaternion_spike_rows(spiky, 120.0).tolist() == [102, 150]


def test_fast_movement_is_not_a_spike():
    from buyofu.features import spike_rows

    t = np.arange(240) / 120.0
    x = np.zeros((240, 3))
    x[:, 0] = 15.0 * t  # 15 m/s one way: fast, but not out and back
    x[120:, 0] = x[119, 0] - 15.0 * (t[120:] - t[119])  # a reversal that slows to turn
    x[:, 0] = np.convolve(np.pad(x[:, 0], 3, mode="edge"), np.ones(7) / 7, "valid")
    assert spike_rows(x, 120.0).tolist() == []
    x[60, 2] = np.nan  # missing rows are never spikes, nor their neighbours
    assert spike_rows(x, 120.0).tolist() == []
    x[100, 1] += 0.3  # 0.3 m away for one frame at 120 fps: 36 m/s out and back
    assert spike_rows(x, 120.0).tolist() == [100]
    assert spike_rows(x[::4], 30.0).tolist() == []  # at 30 fps, 0.3 m a frame is 9 m/s

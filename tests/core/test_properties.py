"""Invariants of the features and boundaries (hypothesis property tests)."""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from buyofu.motion import Motion
from buyofu.readers.bvh import parse_bvh
from buyofu.segment import segment
from buyofu.synthetic import SKELETON, SyntheticTake, bvh_text, generate, to_motion

SETTINGS = settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
seeds = st.integers(min_value=0, max_value=10_000)


def boundaries(motion: Motion) -> dict[str, list[int]]:
    return {p: r.boundaries for p, r in segment(motion).parts.items()}


def assert_same_boundaries(a: dict[str, list[int]], b: dict[str, list[int]]) -> None:
    """Equal up to float32 rounding: positions are stored as float32, so a value that
    sits on a threshold may cross it in one copy and not the other, and two candidates
    exactly thr_d apart may merge in one copy (to their mean) and not in the other. Every
    boundary of one must have a partner in the other within thr_d / 2 (5 frames at
    30 fps), but for at most 5 % of them (at least one)."""
    for part in a:
        x, y = np.asarray(a[part], dtype=float), np.asarray(b[part], dtype=float)
        allowed = max(1, int(0.05 * max(len(x), len(y))))
        assert abs(len(x) - len(y)) <= allowed, part
        for u, v in ((x, y), (y, x)):
            if len(u) and len(v):
                far = np.abs(u[:, None] - v[None, :]).min(axis=1) > 5
                assert far.sum() <= allowed, (part, u[far])


@SETTINGS
@given(seed=seeds)
def test_a_120_fps_take_gives_the_boundaries_of_the_same_take_resampled_to_30(seed):
    take = generate(seconds=20, fps=120, seed=seed)
    resampled = SyntheticTake(30.0, take.channels[::4])
    fast, slow = boundaries(to_motion(take)), boundaries(to_motion(resampled))
    for part in fast:
        a = np.asarray(fast[part]) * 30 / 120
        b = np.asarray(slow[part], dtype=float)
        assert len(a) == len(b), part
        assert np.all(np.abs(a - b) <= 1.0), part  # within one 30 fps frame


@SETTINGS
@given(seed=seeds)
def test_centimetres_and_metres_give_the_same_boundaries(seed):
    take = generate(seconds=15, fps=30, seed=seed)
    in_cm = to_motion(take)
    text = bvh_text(take).decode()
    # the same file written in metres: every offset and position channel / 100
    metres = take.channels.copy()
    metres[:, :3] /= 100.0
    head = text.split("MOTION")[0]
    scaled_head = "\n".join(
        " ".join(
            [ln.split("OFFSET")[0] + "OFFSET", *(f"{float(v) / 100:.8f}" for v in ln.split()[1:])]
        )
        if ln.strip().startswith("OFFSET")
        else ln
        for ln in head.split("\n")
    )
    body = "\n".join(" ".join(f"{v:.8f}" for v in row) for row in metres)
    data = f"{scaled_head}MOTION\nFrames: {take.n_frames}\nFrame Time: {1 / take.fps:.8f}\n{body}\n"
    in_m = parse_bvh(data.encode(), "metres.bvh")  # units detected from the height
    assert in_m.report.source_units == "m" and in_cm.report.source_units == "cm"
    np.testing.assert_allclose(in_m.positions, in_cm.positions, atol=5e-6)
    assert_same_boundaries(boundaries(in_m), boundaries(in_cm))


@SETTINGS
@given(
    seed=seeds,
    yaw=st.floats(min_value=-180, max_value=180),
    shift=st.tuples(*[st.floats(min_value=-5, max_value=5)] * 3),
)
def test_a_rigid_motion_of_the_whole_body_changes_nothing(seed, yaw, shift):
    motion = to_motion(generate(seconds=15, fps=30, seed=seed))
    turn = Rotation.from_euler("y", yaw, degrees=True)
    moved_pos = turn.apply(motion.positions.reshape(-1, 3).astype(np.float64)) + np.array(shift)
    moved_q = (turn * Rotation.from_quat(motion.orientations.reshape(-1, 4))).as_quat()
    moved = Motion(
        positions=moved_pos.reshape(motion.positions.shape),
        orientations=moved_q.reshape(motion.orientations.shape),
        fps=motion.fps,
        names=motion.names,
        parents=motion.parents,
        is_end_site=motion.is_end_site,
    )
    assert_same_boundaries(boundaries(motion), boundaries(moved))


@SETTINGS
@given(seed=seeds, order=st.sampled_from(["XYZ", "YXZ", "ZXY", "YZX", "XZY"]))
def test_equivalent_rotation_orders_give_the_same_motion(seed, order):
    take = generate(seconds=10, fps=30, seed=seed)
    text = bvh_text(take).decode()
    n = take.n_frames
    angles = take.channels[:, 3:].reshape(n, len(SKELETON), 3)  # Z Y X degrees
    converted = np.empty_like(angles)
    for j in range(len(SKELETON)):
        converted[:, j] = Rotation.from_euler("ZYX", angles[:, j], degrees=True).as_euler(
            order, degrees=True
        )
    channels = "CHANNELS 3 " + " ".join(f"{a}rotation" for a in order)
    root_channels = "CHANNELS 6 Xposition Yposition Zposition " + " ".join(
        f"{a}rotation" for a in order
    )
    head = text.split("MOTION")[0]
    head = head.replace(
        "CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation", root_channels
    )
    head = head.replace("CHANNELS 3 Zrotation Yrotation Xrotation", channels)
    rows = np.concatenate([take.channels[:, :3], converted.reshape(n, -1)], axis=1)
    body = "\n".join(" ".join(f"{v:.6f}" for v in row) for row in rows)
    data = f"{head}MOTION\nFrames: {n}\nFrame Time: {1 / take.fps:.8f}\n{body}\n"
    other = parse_bvh(data.encode(), "reordered.bvh", units="cm")
    original = to_motion(take)
    np.testing.assert_allclose(other.positions, original.positions, atol=1e-4)
    assert_same_boundaries(boundaries(original), boundaries(other))

"""Generating a notation's motion (buyofu.notation.generate): docs/scores.md's steps.

Continuity at a join is stated as (docs/scores.md): over the join and the blend window
after it, every joint's local-rotation step is at most the largest step inside the placed
clips plus 1.5 · π / B radians (B: the blend in frames; the smoothstep's steepest slope
times the largest possible difference), the root's step at most the largest inside the
clips plus 1.5 · 0.5 m / B; and the step at the join itself under 0.25 rad and 5 cm. A
one-frame blend on a join jumps (the test after it), so the bound is not vacuous.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from buyofu.notation.generate import (
    Clip,
    NotationError,
    Placement,
    generate,
    local_rotations,
)
from buyofu.synthetic import demo_motion

FPS = 30.0


@pytest.fixture(scope="module")
def take():
    return demo_motion(seconds=20, fps=FPS, seed=3)[0]


def angle_steps(local: np.ndarray) -> np.ndarray:
    """(n - 1, J) radians between consecutive local rotations."""
    a = Rotation.from_quat(local[:-1].reshape(-1, 4))
    b = Rotation.from_quat(local[1:].reshape(-1, 4))
    return (a.inv() * b).magnitude().reshape(local.shape[0] - 1, local.shape[1])


def test_it_reproduces_a_clip_placed_unstretched_on_every_lane(take):
    clip = Clip(take, 60, 180, "x")
    g = generate([Placement(p, 0, 120, clip) for p in ("LG", "BD", "HD", "RAM", "LAM")], FPS)
    src = take.positions[60:180].astype(float)
    out = g.motion.positions.astype(float)
    # the same motion, moved so its root starts at the horizontal origin
    shift = src[0, 0] - out[0, 0]
    assert np.abs(shift[1]) < 1e-5
    assert np.abs(src - shift - out).max() < 1e-4


def test_it_rebases_the_legs_so_each_clip_starts_where_the_previous_ended(take):
    a, b = Clip(take, 0, 90, "a"), Clip(take, 300, 420, "b")
    g = generate([Placement("LG", 0, 90, a), Placement("LG", 90, 120, b)], FPS)
    root = g.motion.positions[:, 0].astype(float)
    assert np.allclose(root[0, [0, 2]], 0.0, atol=1e-6)
    # the second clip's first frame is the first clip's last frame, horizontally
    assert np.allclose(root[90, [0, 2]], root[89, [0, 2]], atol=1e-6)
    # and from then on it moves as its own clip does
    src = take.positions[300:420, 0].astype(float)
    assert np.allclose(
        root[90:, [0, 2]] - root[90, [0, 2]], src[:, [0, 2]] - src[0, [0, 2]], atol=1e-4
    )


def joins_within_tolerance(take, blend_s: float) -> tuple[bool, float, float]:
    clips = [Clip(take, 0, 90, "a"), Clip(take, 250, 340, "b"), Clip(take, 480, 570, "c")]
    pl = [Placement("LG", 0, 90, clips[0]), Placement("LG", 90, 90, clips[1])]
    pl += [Placement("RAM", 0, 90, clips[2]), Placement("RAM", 90, 90, clips[0])]
    g = generate(pl, FPS, blend_s=blend_s)
    local = local_rotations(g.motion).astype(float)
    steps = angle_steps(local)
    pos_steps = np.linalg.norm(np.diff(g.motion.positions[:, 0].astype(float), axis=0), axis=1)
    inside_rot = max(
        angle_steps(local_rotations(c.motion.frames(c.start_frame, c.end_frame))).max()
        for c in clips
    )
    inside_pos = max(
        np.linalg.norm(
            np.diff(c.motion.positions[c.start_frame : c.end_frame, 0], axis=0), axis=1
        ).max()
        for c in clips
    )
    n_b = max(1, round(blend_s * FPS))
    ok = True
    worst_rot = worst_pos = 0.0
    for _part, frame in g.joins:
        # the jump a plain cut would make: last frame of the previous clip vs first of this one
        delta = float(steps[frame - 1].max())
        worst_rot = max(worst_rot, delta)
        worst_pos = max(worst_pos, float(pos_steps[frame - 1]))
        window = steps[frame - 1 : frame + n_b].max()
        ok &= bool(window <= inside_rot + 1.5 * np.pi / n_b + 1e-6)
        pwin = pos_steps[frame - 1 : frame + n_b].max()
        ok &= bool(
            pwin <= inside_pos + 1.5 * 0.5 / n_b + 1e-6
        )  # 0.5 m: far above any height change
    return ok and worst_rot <= inside_rot + 1.5 * np.pi / n_b, worst_rot, worst_pos


def test_it_is_continuous_at_symbol_joins(take):
    ok, worst_rot, worst_pos = joins_within_tolerance(take, blend_s=0.25)
    assert ok, (worst_rot, worst_pos)
    # the join itself: no larger than an ordinary frame step plus the blend's share
    assert worst_rot < 0.25 and worst_pos < 0.05


def test_a_plain_cut_would_jump_at_the_joins(take):
    # with a blend of one frame the difference is applied at once: the join jumps
    g = generate(
        [
            Placement("RAM", 0, 90, Clip(take, 480, 570, "c")),
            Placement("RAM", 90, 90, Clip(take, 0, 90, "a")),
        ],
        FPS,
        blend_s=0.0,
    )
    steps = angle_steps(local_rotations(g.motion).astype(float))
    frame = g.joins[0][1]
    assert steps[frame].max() > 3 * np.median(steps.max(axis=1))


def test_a_gap_is_filled_by_slerp_and_linear_interpolation(take):
    a, b = Clip(take, 0, 60, "a"), Clip(take, 300, 360, "b")
    g = generate([Placement("LG", 0, 60, a), Placement("LG", 90, 60, b)], FPS)
    assert g.gaps == [("LG", 60, 90)]
    root = g.motion.positions[:, 0].astype(float)
    # linear: equal steps of the root across the gap
    steps = np.diff(root[59:91], axis=0)
    assert np.allclose(steps, steps[0], atol=1e-5)
    # slerp: equal angular steps for every joint across the gap
    ang = angle_steps(local_rotations(g.motion).astype(float))[59:90]
    assert np.allclose(ang, ang[:1], atol=1e-4)


def test_stretching_resamples_in_time(take):
    clip = Clip(take, 100, 160, "s")  # 60 frames
    g = generate([Placement("LG", 0, 120, clip)], FPS)  # twice as long
    assert g.motion.n_frames == 120
    src = take.positions[100:160, 0].astype(float)
    out = g.motion.positions[:, 0].astype(float)
    assert np.allclose(out[0, 1], src[0, 1], atol=1e-6)
    assert np.allclose(out[-1, 1], src[-1, 1], atol=1e-6)
    # the middle output frame is the source at time 29.5 (halfway between 29 and 30)
    k = 59
    u = k * 59 / 119
    expect = np.interp(u, np.arange(60), src[:, 1])
    assert abs(out[k, 1] - expect) < 1e-6


def test_it_refuses_a_clip_without_joint_rotations(take):
    from buyofu.motion import Motion

    markers = Motion(take.positions, FPS, take.names, take.parents)
    with pytest.raises(NotationError, match="without joint rotations"):
        generate([Placement("RAM", 0, 30, Clip(markers, 0, 30, "RAM-7"))], FPS)


def test_it_refuses_overlapping_clips_on_a_lane(take):
    c = Clip(take, 0, 60, "a")
    with pytest.raises(NotationError, match="before a ends"):
        generate(
            [Placement("RAM", 0, 60, c), Placement("RAM", 30, 60, Clip(take, 0, 60, "b"))], FPS
        )


def test_an_output_length_is_honoured_or_refused_by_name(take):
    pl = [
        Placement("LG", 0, 60, Clip(take, 0, 60, "a")),
        Placement("LG", 60, 60, Clip(take, 60, 120, "b")),
    ]
    assert generate(pl, FPS, n_frames=90).motion.n_frames == 90  # b is cut
    for n in (0, -5):  # 0 was taken as "no length given"
        with pytest.raises(NotationError, match="n_frames must be at least 1"):
            generate(pl, FPS, n_frames=n)
    with pytest.raises(NotationError, match="b starts at frame 60, at or after the end"):
        generate(pl, FPS, n_frames=40)  # it was a numpy shape mismatch


def test_two_real_takes_compose_and_the_bvh_reads_back_to_the_same_joints(tmp_path):
    """CMU 86_01 lends the legs, 13_29 the right arm (their skeletons share names, not
    bone lengths: the legs take's offsets are used); the BVH of the result reads back
    with the project's reader (and bvhio, when installed) to the generated positions."""
    from buyofu.readers.bvh import parse_bvh, read_bvh
    from buyofu.writers.bvh import bvh_text
    from tests.core.conftest import needs_shared

    a = read_bvh(needs_shared("cmu", "86_01.bvh")).frames(0, None, 4)  # 30 fps
    b = read_bvh(needs_shared("cmu", "13_29.bvh")).frames(0, None, 4)
    pl = [
        Placement("LG", 0, 60, Clip(a, 30, 90, "86_01 legs")),
        Placement("LG", 60, 45, Clip(a, 300, 360, "86_01 legs, later")),  # stretched 60 → 45
        Placement("RAM", 10, 80, Clip(b, 100, 160, "13_29 arm")),  # stretched 60 → 80
    ]
    g = generate(pl, FPS)
    assert g.motion.n_frames == 105 and g.joins == [("LG", 60)]
    text = bvh_text(g.motion, units="cm")
    back = parse_bvh(text.encode("ascii"), "composed.bvh", units="cm")
    assert np.abs(back.positions - g.motion.positions).max() < 1e-4
    bvhio = pytest.importorskip("bvhio")
    path = tmp_path / "composed.bvh"
    path.write_text(text)
    root = bvhio.readAsHierarchy(str(path))
    for f in (0, 60, 104):
        root.loadPose(f)
        for joint, _, _ in root.layout():
            k = g.motion.index(joint.Name)
            theirs = np.array(joint.PositionWorld, dtype=np.float64) / 100.0
            assert np.abs(theirs - g.motion.positions[f, k]).max() < 1e-4, (f, joint.Name)

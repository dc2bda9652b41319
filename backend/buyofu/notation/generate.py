"""A notation (舞踊譜) → one motion, the way the authors' Buyo-fu editor composes it.

A notation has one lane per body part; each lane holds placed clips (a symbol's example
primitive, or a single primitive), each with a start and a length in frames of the
notation's rate. The generated motion (docs/scores.md, "Generating the motion"):

1. **Skeleton.** The *base* skeleton is that of the first clip on the legs lane (else the
   first clip placed): its joint names, parents and bone offsets. Offsets are measured on
   the base clip's first frame (``R_parent⁻¹ · (p_joint − p_parent)``), which for a BVH is
   the file's OFFSET in metres.
2. **Local rotations.** Every clip's global orientations become rotations relative to the
   parent joint (``R_parent⁻¹ · R_joint``); a part takes the local rotations of *its*
   joints (``PartMap.membership`` of the base skeleton) from its own lane. Because a
   part's top joint is rotated relative to its parent in another part (the shared
   segment: the chest for the arms and the head, the waist for the torso), forward
   kinematics attaches it to the body wherever that part goes.
3. **Legs carry the root.** The root's rotation and position come from the legs lane.
   Each legs clip's horizontal (X, Z) translation is shifted so it starts where the
   previous legs clip ended (the first starts at the horizontal origin); height (Y) is
   the clip's own.
4. **Stretching** resamples a clip in time: ``length`` output frames at source times
   ``k · (n − 1) / (length − 1)``; rotations by ``scipy.spatial.transform.Slerp``, the
   root's position by linear interpolation.
5. **Gaps** between two clips of a lane: the root's position linearly interpolated, joint
   rotations slerped from the last frame before to the first frame after. Before a
   lane's first clip and after its last, the pose is held. A lane with no clip leaves its
   joints at the rest pose (identity local rotations, the BVH's OFFSET pose).
6. **Joins** of two clips that touch (no gap): the second clip starts from the first
   one's last pose, and the difference fades out over ``blend_s`` seconds (smoothstep):
   ``q(t) = slerp(1, Δ, w(t)) · q_clip(t)``, ``Δ = q_prev_end · q_next_start⁻¹``, and the
   same for the root's height. So the motion is continuous at every join (the test says
   within what).

The output has global orientations (scalar-last quaternions, like every reader) for every
joint, so it can be drawn, analysed and written as BVH.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from buyofu.body import PARTS, PartMap, auto_part_map
from buyofu.motion import Motion

DEFAULT_BLEND_S = 0.25  # the fade of a join's difference (step 6)


class NotationError(ValueError):
    """A notation that cannot generate a motion; the message is safe to show a user."""


@dataclass
class Clip:
    """Frames ``[start_frame, end_frame)`` of ``motion``: a symbol's example primitive.

    ``label`` names it in error messages (the symbol's code, or the primitive's id).
    """

    motion: Motion
    start_frame: int
    end_frame: int
    label: str = ""
    part_map: PartMap | None = None


@dataclass
class Placement:
    """A clip placed on ``part``'s lane at output frames ``[start, start + length)``."""

    part: str
    start: int
    length: int
    clip: Clip


@dataclass
class Generated:
    """The generated motion and what was decided on the way."""

    motion: Motion
    joins: list[tuple[str, int]] = field(default_factory=list)  # (part, first frame after)
    gaps: list[tuple[str, int, int]] = field(default_factory=list)  # (part, start, end)


def check_clip(clip: Clip) -> None:
    """Refuse a clip without joint rotations (a marker-only capture such as C3D).

    Parameters
    ----------
    clip : Clip
        The clip to check.

    Raises
    ------
    NotationError
        A point other than an End Site has no orientation, or the clip's frames are not
        inside its capture.
    """
    m = clip.motion
    if m.orientations is None or not bool(np.all(m.has_orientation | m.is_end_site)):
        raise NotationError(
            f"{clip.label or 'a clip'}: its example comes from a capture without joint rotations"
            " (marker-only, such as C3D); a notation needs joint rotations to generate motion"
        )
    if not (0 <= clip.start_frame < clip.end_frame <= m.n_frames):
        raise NotationError(
            f"{clip.label or 'a clip'}: frames {clip.start_frame}..{clip.end_frame} are outside"
            f" its capture's {m.n_frames} frames"
        )


def local_rotations(motion: Motion) -> np.ndarray:
    """``(n_frames, n_points, 4)`` rotations relative to the parent (the root's: global),
    scalar-last, from a motion's global orientations.

    Parameters
    ----------
    motion : Motion
        A motion with ``orientations`` (asserted): global, scalar-last.

    Returns
    -------
    np.ndarray
        ``(n_frames, n_points, 4)`` float64 quaternions ``(x, y, z, w)``.
    """
    assert motion.orientations is not None
    q = motion.orientations.astype(np.float64)
    out = q.copy()
    for j, p in enumerate(motion.parents):
        if p >= 0:
            out[:, j] = (Rotation.from_quat(q[:, p]).inv() * Rotation.from_quat(q[:, j])).as_quat()
    return out


def bone_offsets(motion: Motion, frame: int = 0) -> np.ndarray:
    """``(n_points, 3)`` metres: each joint's offset in its parent's frame (root: 0).

    Parameters
    ----------
    motion : Motion
        A motion with ``orientations`` (asserted).
    frame : int, optional
        The frame measured (default the first).

    Returns
    -------
    np.ndarray
        ``(n_points, 3)`` float64, metres.
    """
    assert motion.orientations is not None
    pos = motion.positions[frame].astype(np.float64)
    ori = motion.orientations[frame].astype(np.float64)
    out = np.zeros((motion.n_points, 3))
    for j, p in enumerate(motion.parents):
        if p >= 0:
            out[j] = Rotation.from_quat(ori[p]).inv().apply(pos[j] - pos[p])
    return out


def forward(
    parents: tuple[int, ...], offsets: np.ndarray, root_pos: np.ndarray, local: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Positions ``(n, J, 3)`` and global orientations ``(n, J, 4)`` from local rotations
    ``(n, J, 4)``, bone offsets ``(J, 3)`` and the root's position ``(n, 3)``.

    Parameters
    ----------
    parents : tuple of int
        Each joint's parent, -1 for a root; a parent must come before its children.
    offsets : np.ndarray
        ``(J, 3)`` metres, each joint's offset in its parent's frame (a root's is unused).
    root_pos : np.ndarray
        ``(n, 3)`` metres, the position of every root joint.
    local : np.ndarray
        ``(n, J, 4)`` rotations relative to the parent, scalar-last (a root's: global).

    Returns
    -------
    positions : np.ndarray
        ``(n, J, 3)`` float64, metres.
    orientations : np.ndarray
        ``(n, J, 4)`` float64 global quaternions ``(x, y, z, w)``, ``w >= 0``.
    """
    n, n_j = local.shape[:2]
    pos = np.zeros((n, n_j, 3))
    glob = np.zeros((n, n_j, 4))
    rots: list[Rotation] = []
    for j, p in enumerate(parents):
        r_local = Rotation.from_quat(local[:, j])
        if p < 0:
            r = r_local
            pos[:, j] = root_pos
        else:
            r = rots[p] * r_local
            pos[:, j] = pos[:, p] + rots[p].apply(offsets[j])
        rots.append(r)
        glob[:, j] = r.as_quat()
    np.negative(glob, out=glob, where=glob[..., 3:4] < 0)  # w >= 0, as the readers store
    return pos, glob


def resample(clip: Clip, length: int, names: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
    """The clip stretched to ``length`` frames: local rotations ``(length, J, 4)`` for the
    base skeleton's joints ``names`` (NaN for a joint the clip lacks) and the root's
    position ``(length, 3)``.

    Parameters
    ----------
    clip : Clip
        The clip; its motion must have orientations.
    length : int
        Output frames (>= 1); source times ``k · (n − 1) / (length − 1)``.
    names : tuple of str
        The base skeleton's joint names, matched by name with the clip's.

    Returns
    -------
    local : np.ndarray
        ``(length, len(names), 4)`` float64 scalar-last local rotations, NaN for a joint
        the clip lacks.
    root_pos : np.ndarray
        ``(length, 3)`` float64, the clip's root position in metres.
    """
    m = clip.motion
    seg = m.frames(clip.start_frame, clip.end_frame)
    local = local_rotations(seg)
    n = seg.n_frames
    u = np.linspace(0.0, n - 1.0, length) if length > 1 else np.zeros(1)
    keys = np.arange(n, dtype=float)
    out = np.full((length, len(names), 4), np.nan)
    index = {name: i for i, name in enumerate(seg.names)}
    for j, name in enumerate(names):
        k = index.get(name)
        if k is None:
            continue
        if n == 1:
            out[:, j] = local[0, k]
        else:
            out[:, j] = Slerp(keys, Rotation.from_quat(local[:, k]))(u).as_quat()
    root = seg.parents.index(-1)
    p = seg.positions[:, root].astype(np.float64)
    root_pos = np.stack([np.interp(u, keys, p[:, a]) for a in range(3)], axis=1)
    return out, root_pos


def _smoothstep_fade(n: int) -> np.ndarray:
    """Weights from 1 (at the join) down to 0 over ``n`` frames, zero slope at both ends."""
    if n <= 0:
        return np.zeros(0)
    x = np.arange(n) / n
    return 1.0 - (3 * x**2 - 2 * x**3)


def _slerp_pair(a: np.ndarray, b: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Per joint, rotations from ``a`` (J, 4) to ``b`` (J, 4) at weights ``w`` (n,) → (n, J, 4)."""
    out = np.empty((len(w), a.shape[0], 4))
    for j in range(a.shape[0]):
        s = Slerp([0.0, 1.0], Rotation.from_quat(np.stack([a[j], b[j]])))
        out[:, j] = s(np.clip(w, 0.0, 1.0)).as_quat()
    return out


def generate(
    placements: list[Placement],
    fps: float,
    *,
    blend_s: float = DEFAULT_BLEND_S,
    n_frames: int | None = None,
) -> Generated:
    """Generate the notation's motion at ``fps`` (steps 1-6 of the module docstring).

    Parameters
    ----------
    placements : list of Placement
        Clips on lanes; two clips of one lane may not overlap.
    fps : float
        The notation's rate: starts and lengths are frames of it.
    blend_s : float
        Seconds over which a join's difference fades (step 6).
    n_frames : int, optional
        The output length, at least 1 (clips running past it are cut); default the end of
        the last placement.

    Returns
    -------
    Generated
        The motion (``fps``, the base skeleton, global orientations; its bone offsets in
        ``metadata["offsets"]``) and every lane's joins and gaps, in output frames.

    Raises
    ------
    NotationError
        No placement, an unknown part, a negative start or a length below 1, overlapping
        clips on a lane, a clip without joint rotations or outside its capture's frames,
        a clip lacking a joint of its part that the base skeleton has, an ``n_frames``
        below 1 or a clip starting at or after it.
    """
    if not placements:
        raise NotationError("the notation has no placed symbol to generate motion from")
    for pl in placements:
        if pl.part not in PARTS:
            raise NotationError(f"unknown part {pl.part!r}; expected one of {', '.join(PARTS)}")
        if pl.start < 0 or pl.length < 1:
            raise NotationError(f"{pl.clip.label}: start must be >= 0 and length >= 1")
        check_clip(pl.clip)
    lanes = {
        part: sorted((p for p in placements if p.part == part), key=lambda p: p.start)
        for part in PARTS
    }
    for part, lane in lanes.items():
        for a, b in zip(lane, lane[1:], strict=False):
            if b.start < a.start + a.length:
                raise NotationError(
                    f"{part}: {b.clip.label} starts at frame {b.start}, before {a.clip.label}"
                    f" ends (frame {a.start + a.length})"
                )
    base_clip = (lanes["LG"] or sorted(placements, key=lambda p: p.start))[0].clip
    base = base_clip.motion
    names, parents = base.names, base.parents
    offsets = bone_offsets(base, base_clip.start_frame)
    pmap = base_clip.part_map or auto_part_map(base)
    root = parents.index(-1)
    joint_part = {j: pmap.membership.get(name, "BD") for j, name in enumerate(names)}
    joint_part[root] = "LG"
    total = max(p.start + p.length for p in placements) if n_frames is None else n_frames
    if total < 1:
        raise NotationError(f"n_frames must be at least 1, got {total}")
    late = [p for p in placements if p.start >= total]
    if late:
        raise NotationError(
            f"{late[0].clip.label} starts at frame {late[0].start}, at or after the end of the"
            f" output ({total} frames)"
        )
    local = np.zeros((total, len(names), 4))
    local[..., 3] = 1.0  # rest pose where no lane says otherwise
    root_pos = np.zeros((total, 3))
    root_pos[:, 1] = base.positions[base_clip.start_frame, root, 1]
    blend = max(1, round(blend_s * fps))
    out = Generated(motion=base)  # replaced below

    for part, lane in lanes.items():
        if not lane:
            continue
        joints = [j for j in range(len(names)) if joint_part[j] == part]
        prev_end_rot: np.ndarray | None = None
        prev_end_pos: np.ndarray | None = None
        prev_end = 0
        for i, pl in enumerate(lane):
            rots, rpos = resample(pl.clip, pl.length, names)
            missing = [names[j] for j in joints if np.isnan(rots[0, j, 0])]
            if missing:
                raise NotationError(
                    f"{pl.clip.label}: its capture has no joint {missing[0]!r} of part {part}"
                    " in the notation's skeleton (the first legs clip's)"
                )
            rots = rots[:, joints]
            if part == "LG":  # step 3: re-base the horizontal translation
                start_xz = np.zeros(2) if prev_end_pos is None else prev_end_pos[[0, 2]]
                rpos[:, [0, 2]] += start_xz - rpos[0, [0, 2]]
            s, e = pl.start, min(pl.start + pl.length, total)
            if prev_end_rot is not None and s == prev_end:  # step 6: a join
                n_b = min(blend, e - s)
                w = _smoothstep_fade(n_b)
                delta = Rotation.from_quat(prev_end_rot) * Rotation.from_quat(rots[0]).inv()
                for j in range(len(joints)):
                    corr = Slerp([0.0, 1.0], Rotation.concatenate([Rotation.identity(), delta[j]]))
                    rots[:n_b, j] = (corr(w) * Rotation.from_quat(rots[:n_b, j])).as_quat()
                if part == "LG" and prev_end_pos is not None:
                    rpos[:n_b, 1] += w * (prev_end_pos[1] - rpos[0, 1])
                out.joins.append((part, s))
            elif prev_end_rot is not None and s > prev_end:  # step 5: a gap
                g = s - prev_end
                w = np.arange(1, g + 1) / (g + 1)
                local[prev_end:s, joints] = _slerp_pair(prev_end_rot, rots[0], w)
                if part == "LG" and prev_end_pos is not None:
                    root_pos[prev_end:s] = prev_end_pos + w[:, None] * (rpos[0] - prev_end_pos)
                out.gaps.append((part, prev_end, s))
            elif i == 0 and s > 0:  # before the lane's first clip: hold
                local[:s, joints] = rots[0]
                if part == "LG":
                    root_pos[:s] = rpos[0]
            local[s:e, joints] = rots[: e - s]
            if part == "LG":
                root_pos[s:e] = rpos[: e - s]
            prev_end_rot, prev_end = local[e - 1, joints].copy(), e
            prev_end_pos = root_pos[e - 1].copy() if part == "LG" else None
        if prev_end < total and prev_end_rot is not None:  # after the last: hold
            local[prev_end:, joints] = prev_end_rot
            if part == "LG" and prev_end_pos is not None:
                root_pos[prev_end:] = prev_end_pos

    pos, glob = forward(parents, offsets, root_pos, local)
    motion = Motion(
        positions=pos,
        orientations=glob,
        fps=fps,
        names=names,
        parents=parents,
        is_end_site=base.is_end_site,
        metadata={"format": "notation", "offsets": offsets.tolist()},
    )
    out.motion = motion
    return out

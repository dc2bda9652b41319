"""Features per body part, prepared the paper's way (section 2.1).

- Head, torso and arm points are taken relative to the waist origin, ``p(t) - w(t)``, so
  they do not depend on where the body is or how high (``body_frame`` also offers the
  full waist frame ``R_w(t)^T (p(t) - w(t))``, the heading only, or the world).
- Leg points are turned about the vertical axis through the waist so the body always
  faces front: ``w_h(t) + Y(t)^T (p(t) - w_h(t))`` with ``w_h`` the waist's horizontal
  position and ``Y(t)`` the waist's heading change since the reference frame. The
  translation of walking is kept (the legs carry the root).
- Speed (m/s) is the norm of the central-difference velocity of the prepared point.
- Rotation: ``Qw`` of the point's orientation relative to the waist (for legs: to the
  waist's heading) and to the same relative orientation at the reference frame (the
  first frame where both are known). Taken relative like this, the feature does not
  depend on how a format defines a joint's rest frame (a constant re-basing ``C`` only
  conjugates the relative rotation, which keeps its angle). Quaternion signs are made
  continuous along time, starting from ``+1`` at the reference frame, so ``Qw`` is
  ``cos(theta/2)`` of the rotation since the reference, continuous through theta = pi.

Missing samples (NaN) are filled by linear interpolation along time before
differentiating; the share filled is returned with the feed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from buyofu.body import PART_ROLES, WAIST_ROLE, PartMap
from buyofu.motion import Motion


@dataclass
class Feed:
    """One representative point of a part, prepared for segmentation.

    ``positions``: ``(n_frames, 3)`` metres; ``speed``: ``(n_frames,)`` m/s;
    ``rotation``: ``(n_frames,)`` Qw, or None when the point has no orientation.
    """

    role: str
    point: str
    positions: np.ndarray
    speed: np.ndarray
    rotation: np.ndarray | None
    missing_share: float
    notes: list[str]


class PartUnavailable(Exception):
    """A part cannot be segmented from this capture; the message says why."""


def fill_missing(x: np.ndarray) -> tuple[np.ndarray, float]:
    """Linear interpolation of NaN rows along axis 0; ``(filled, share of rows filled)``.

    ``x``: ``(n_frames, k)``. Rows before the first / after the last valid row take the
    nearest valid value. Raises :class:`PartUnavailable` when no row is valid.
    """
    x = np.asarray(x, dtype=np.float64)
    bad = ~np.all(np.isfinite(x), axis=1)
    if not bad.any():
        return x, 0.0
    if bad.all():
        raise PartUnavailable("no valid sample")
    good = np.flatnonzero(~bad)
    t = np.arange(x.shape[0])
    out = np.empty_like(x)
    for k in range(x.shape[1]):
        out[:, k] = np.interp(t, good, x[good, k])
    return out, float(bad.mean())


def speed_of(positions: np.ndarray, fps: float) -> np.ndarray:
    """``(n_frames, 3)`` metres → ``(n_frames,)`` speed in m/s (central differences)."""
    if positions.shape[0] < 2:
        return np.zeros(positions.shape[0])
    vel = np.gradient(positions, axis=0) * fps
    return np.linalg.norm(vel, axis=1)


def continuous_quaternions(q: np.ndarray) -> np.ndarray:
    """Flip signs of ``(n, 4)`` quaternions so consecutive ones lie in one hemisphere."""
    q = np.array(q, dtype=np.float64)
    if len(q) < 2:
        return q
    dots = np.einsum("ij,ij->i", q[1:], q[:-1])
    flips = np.concatenate([[False], dots < 0])
    sign = np.where(np.cumsum(flips) % 2 == 1, -1.0, 1.0)
    return q * sign[:, None]


def heading_quaternions(q_waist: np.ndarray) -> np.ndarray:
    """Twist about the vertical (Y) axis of ``(n, 4)`` (x, y, z, w) orientations."""
    twist = np.zeros_like(q_waist)
    twist[:, 1] = q_waist[:, 1]
    twist[:, 3] = q_waist[:, 3]
    norm = np.linalg.norm(twist, axis=1)
    norm[norm < 1e-12] = 1.0  # a 180 degree swing: heading undefined, take none
    twist /= norm[:, None]
    twist[np.linalg.norm(twist, axis=1) < 1e-12] = (0.0, 0.0, 0.0, 1.0)
    return twist


def _orientation(motion: Motion, index: int) -> tuple[np.ndarray | None, float]:
    if motion.orientations is None:
        return None, 1.0
    q = motion.orientations[:, index, :]
    if not np.isfinite(q).any():
        return None, 1.0
    filled, share = fill_missing(q)
    filled /= np.linalg.norm(filled, axis=1, keepdims=True)
    return filled, share


def quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of ``(..., 4)`` quaternions ``(x, y, z, w)``: rotation ``a`` after ``b``."""
    ax, ay, az, aw = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    bx, by, bz, bw = b[..., 0], b[..., 1], b[..., 2], b[..., 3]
    return np.stack(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ],
        axis=-1,
    )


def quat_inv(q: np.ndarray) -> np.ndarray:
    """Inverse of unit quaternions (the conjugate)."""
    out = np.array(q, dtype=np.float64)
    out[..., :3] *= -1.0
    return out


def quat_apply_inverse(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate ``(n, 3)`` vectors by the inverse of ``(n, 4)`` unit quaternions."""
    u = -q[:, :3]
    w = q[:, 3:4]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def _relative_feature(q_ref_frame: np.ndarray, q_point: np.ndarray) -> np.ndarray:
    """Qw of ``q_ref_frame^-1 q_point`` relative to its value at frame 0, sign-continuous."""
    rel = quat_mul(quat_inv(q_ref_frame), q_point)
    rel = quat_mul(quat_inv(rel[0])[None, :], rel)
    quat = continuous_quaternions(rel)
    w = quat[:, 3]
    return w if w[0] >= 0 else -w


def heading_change(q_waist: np.ndarray) -> np.ndarray:
    """The waist's rotation about the vertical since frame 0, ``(n, 4)``."""
    head_q = heading_quaternions(q_waist)
    return quat_mul(quat_inv(head_q[0])[None, :], head_q)


BODY_FRAMES = ("waist_origin", "waist", "waist_heading", "world")


def prepare_part(
    motion: Motion, part_map: PartMap, part: str, body_frame: str = "waist_origin"
) -> list[Feed]:
    """The feeds of one part: one per representative role the capture has.

    ``body_frame`` says how head, torso and arm points are taken relative to the waist:
    ``"waist_origin"`` (default, the paper's "waist position as the origin"): the point
    minus the waist, so it depends neither on where the body is nor how high;
    ``"waist"``: also turned into the waist's orientation (so it does not depend on which
    way the body faces either; on marker data the waist's tilt comes from a few markers
    on the back and moves the arms with the trunk); ``"waist_heading"``: origin, turned
    by the waist's heading (rotation about the vertical) only; ``"world"``: no transform. Legs always use the heading (the paper's "facing front").
    Raises :class:`PartUnavailable` when the part's points are missing.
    """
    if body_frame not in BODY_FRAMES:
        raise ValueError(f"body_frame must be one of {BODY_FRAMES}")
    roles = PART_ROLES[part]
    present = [r for r in roles if r in part_map.roles]
    if not present:
        wanted = " or ".join(roles)
        raise PartUnavailable(f"no joint or marker is mapped to {wanted}")
    fps = motion.fps
    waist_name = part_map.roles.get(WAIST_ROLE)
    waist_pos = waist_q = None
    notes: list[str] = []
    if waist_name is not None:
        wi = motion.index(waist_name)
        waist_pos, _ = fill_missing(motion.positions[:, wi, :])
        waist_q, _ = _orientation(motion, wi)
        if waist_q is None:
            notes.append(
                "the waist has no orientation: positions are relative to the waist origin only"
            )
    else:
        notes.append("no waist point: positions are taken in the world frame")
    feeds = []
    for role in present:
        name = part_map.roles[role]
        pi = motion.index(name)
        try:
            pos, share = fill_missing(motion.positions[:, pi, :])
        except PartUnavailable:
            raise PartUnavailable(f"{name} ({role}) has no valid sample") from None
        q_point, _ = _orientation(motion, pi)
        if part == "LG":
            if waist_pos is not None and waist_q is not None:
                hub = waist_pos.copy()
                hub[:, 1] = 0.0
                prepared = hub + quat_apply_inverse(heading_change(waist_q), pos - hub)
            else:
                prepared = pos
            if q_point is not None:
                frame_q = (
                    heading_quaternions(waist_q)
                    if waist_q is not None
                    else np.tile([0.0, 0.0, 0.0, 1.0], (len(pos), 1))
                )
                rotation = _relative_feature(frame_q, q_point)
            else:
                rotation = None
        else:
            if waist_pos is not None and body_frame != "world":
                rel = pos - waist_pos
                if waist_q is not None and body_frame == "waist":
                    rel = quat_apply_inverse(waist_q, rel)
                elif waist_q is not None and body_frame == "waist_heading":
                    rel = quat_apply_inverse(heading_change(waist_q), rel)
                prepared = rel
            else:
                prepared = pos
            if q_point is not None:
                frame_q = (
                    waist_q if waist_q is not None else np.tile([0.0, 0.0, 0.0, 1.0], (len(pos), 1))
                )
                rotation = _relative_feature(frame_q, q_point)
            else:
                rotation = None
        point_notes = list(notes)
        if rotation is None:
            point_notes.append(f"{name} has no orientation: no rotation feature (case 4)")
        feeds.append(
            Feed(
                role=role,
                point=name,
                positions=prepared,
                speed=speed_of(prepared, fps),
                rotation=rotation,
                missing_share=share,
                notes=point_notes,
            )
        )
    return feeds


def analysis_times(n_frames: int, fps: float, analysis_fps: float) -> np.ndarray:
    """Positions (in native frames, float) of the analysis-rate samples of a take."""
    n_out = int(np.floor((n_frames - 1) * analysis_fps / fps)) + 1
    return np.arange(n_out) * (fps / analysis_fps)


def resample_feed(feed: Feed, fps: float, analysis_fps: float) -> Feed:
    """The feed at ``analysis_fps``: decimated when ``fps`` is a whole multiple of it
    (exactly what resampling the capture to that rate gives), otherwise linearly
    interpolated. Speed is recomputed at the new rate.
    """
    if analysis_fps <= 0 or abs(analysis_fps - fps) < 1e-9:
        return feed
    n = feed.positions.shape[0]
    ratio = fps / analysis_fps
    if abs(ratio - round(ratio)) < 1e-9 and round(ratio) >= 1:
        step = int(round(ratio))
        pos = feed.positions[::step]
        rot = None if feed.rotation is None else feed.rotation[::step]
    else:
        t = analysis_times(n, fps, analysis_fps)
        frames = np.arange(n)
        pos = np.stack([np.interp(t, frames, feed.positions[:, k]) for k in range(3)], axis=1)
        rot = None if feed.rotation is None else np.interp(t, frames, feed.rotation)
    return Feed(
        role=feed.role,
        point=feed.point,
        positions=pos,
        speed=speed_of(pos, analysis_fps),
        rotation=rot,
        missing_share=feed.missing_share,
        notes=feed.notes,
    )

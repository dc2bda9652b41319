"""Synthetic captures whose answer is known (the product's demo capture too).

A 31-joint skeleton with CMU/ASF joint names performs, on each body part
independently, a sequence of primitives: minimum-jerk movements of that part's joint
angles, separated by rests. The planted boundaries of a part are the onset and the end
of each movement (where a new primitive, a movement or a rest, begins); head and arms
also inherit the torso's, since their points ride on it. The motion is
written as BVH text (centimetres, ``Zrotation Yrotation Xrotation``), so it goes
through the same reader as a real file.

>>> take = generate(seconds=10, fps=30, seed=0)
>>> take.channels.shape[1]
96
"""

from __future__ import annotations

import io
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from buyofu.body import PARTS
from buyofu.motion import Motion

# name, parent, offset (cm). 31 joints, like the CMU ASF skeletons.
SKELETON: list[tuple[str, str | None, tuple[float, float, float]]] = [
    ("root", None, (0.0, 0.0, 0.0)),
    ("lhipjoint", "root", (0.0, 0.0, 0.0)),
    ("lfemur", "lhipjoint", (8.5, -8.0, 0.0)),
    ("ltibia", "lfemur", (0.0, -42.0, 0.0)),
    ("lfoot", "ltibia", (0.0, -42.0, 0.0)),
    ("ltoes", "lfoot", (0.0, -6.0, 12.0)),
    ("rhipjoint", "root", (0.0, 0.0, 0.0)),
    ("rfemur", "rhipjoint", (-8.5, -8.0, 0.0)),
    ("rtibia", "rfemur", (0.0, -42.0, 0.0)),
    ("rfoot", "rtibia", (0.0, -42.0, 0.0)),
    ("rtoes", "rfoot", (0.0, -6.0, 12.0)),
    ("lowerback", "root", (0.0, 2.0, 0.0)),
    ("upperback", "lowerback", (0.0, 12.0, 0.0)),
    ("thorax", "upperback", (0.0, 12.0, 0.0)),
    ("lowerneck", "thorax", (0.0, 12.0, 0.0)),
    ("upperneck", "lowerneck", (0.0, 6.0, 0.0)),
    ("head", "upperneck", (0.0, 6.0, 0.0)),
    ("lclavicle", "lowerneck", (0.0, 0.0, 0.0)),
    ("lhumerus", "lclavicle", (17.0, -2.0, 0.0)),
    ("lradius", "lhumerus", (28.0, 0.0, 0.0)),
    ("lwrist", "lradius", (24.0, 0.0, 0.0)),
    ("lhand", "lwrist", (2.0, 0.0, 0.0)),
    ("lfingers", "lhand", (6.0, 0.0, 0.0)),
    ("lthumb", "lhand", (2.0, 0.0, 3.0)),
    ("rclavicle", "lowerneck", (0.0, 0.0, 0.0)),
    ("rhumerus", "rclavicle", (-17.0, -2.0, 0.0)),
    ("rradius", "rhumerus", (-28.0, 0.0, 0.0)),
    ("rwrist", "rradius", (-24.0, 0.0, 0.0)),
    ("rhand", "rwrist", (-2.0, 0.0, 0.0)),
    ("rfingers", "rhand", (-6.0, 0.0, 0.0)),
    ("rthumb", "rhand", (-2.0, 0.0, 3.0)),
]
JOINT_INDEX = {name: i for i, (name, _, _) in enumerate(SKELETON)}

# Joints each part moves (channel order Z, Y, X), with the amplitude range in degrees.
# One joint per arm, so a movement is one hump of hand speed (two joints turning at once
# can dip the hand's speed mid-movement, which is a boundary by the paper's case 3).
PART_JOINTS: dict[str, list[tuple[str, float]]] = {
    "HD": [("lowerneck", 30.0), ("upperneck", 30.0)],
    "BD": [("lowerback", 15.0), ("thorax", 12.0)],
    "RAM": [("rhumerus", 70.0)],
    "LAM": [("lhumerus", 70.0)],
    "LG": [("rfemur", 45.0), ("rtibia", 50.0), ("lfemur", 45.0), ("ltibia", 50.0)],
}


@dataclass
class SyntheticTake:
    fps: float
    channels: np.ndarray  # (n_frames, 96): root position cm, then ZYX degrees per joint
    boundaries: dict[str, list[int]] = field(default_factory=dict)

    @property
    def n_frames(self) -> int:
        """The take's length.

        Returns
        -------
        int
            The number of rows of ``channels``.
        """
        return int(self.channels.shape[0])


def min_jerk(tau: np.ndarray) -> np.ndarray:
    """Minimum-jerk profile 0 → 1 on tau in [0, 1].

    Parameters
    ----------
    tau : np.ndarray
        Normalised time; clipped to [0, 1], so the profile holds 0 before and 1 after.

    Returns
    -------
    np.ndarray
        ``10 τ³ − 15 τ⁴ + 6 τ⁵``, the shape of ``tau``.
    """
    t = np.clip(tau, 0.0, 1.0)
    return t**3 * (10 - 15 * t + 6 * t**2)


def _schedule(rng: np.random.Generator, total: float) -> list[tuple[float, float]]:
    """Movements (start, end) in seconds with rests between them."""
    out = []
    t = rng.uniform(0.5, 1.2)
    while True:
        dur = rng.uniform(0.6, 1.4)
        if t + dur > total - 0.6:
            break
        out.append((t, t + dur))
        t += dur + rng.uniform(0.5, 1.2)
    return out


def generate(
    seconds: float = 60.0,
    fps: float = 30.0,
    seed: int = 0,
    noise_deg: float = 0.0,
    moving: tuple[str, ...] = PARTS,
    jitter_deg: float = 0.0,
    jitter_hz: tuple[float, float] = (20.0, 28.0),
) -> SyntheticTake:
    """A take of ``seconds`` at ``fps``; ``boundaries[part]`` are the planted frames.

    The same ``seed`` gives the same motion at any ``fps`` (times are in seconds).
    ``noise_deg``: white noise on every joint angle. ``jitter_deg``: on every joint
    angle, a sinusoid of that amplitude at a random frequency in ``jitter_hz`` (below
    ``fps / 2``) and phase, the vibration of a marker or a sensor strap; it is drawn
    from its own generator, so the motion itself is that of the take without jitter.

    Parameters
    ----------
    seconds : float, optional
        Duration; the take has ``round(seconds * fps)`` frames.
    fps : float, optional
        Frames per second.
    seed : int, optional
        Seed of the random schedule, targets and noise.
    noise_deg : float, optional
        Standard deviation of the Gaussian noise, degrees (0: none).
    moving : tuple of str, optional
        The parts that move (default all of ``buyofu.body.PARTS``); the others hold the
        base pose and have no planted boundaries of their own.
    jitter_deg : float, optional
        Amplitude of the jitter, degrees (0: none).
    jitter_hz : (float, float), optional
        The range of the jitter's frequencies, Hz.

    Returns
    -------
    SyntheticTake
        ``channels`` ``(n_frames, 96)`` (root position in cm, then Z, Y, X degrees per
        joint) and ``boundaries`` per part in frames at ``fps``.

    Raises
    ------
    ValueError
        With ``jitter_deg``, a ``jitter_hz`` not inside ``(0, fps / 2)``.
    """
    rng = np.random.default_rng(seed)
    n = int(round(seconds * fps))
    t = np.arange(n) / fps
    angles = np.zeros((n, len(SKELETON), 3))  # Z, Y, X degrees
    # A relaxed base pose: arms down.
    angles[:, JOINT_INDEX["rhumerus"], 0] = 70.0
    angles[:, JOINT_INDEX["lhumerus"], 0] = -70.0
    bounds: dict[str, list[int]] = {}
    for part in PARTS:
        joints = PART_JOINTS[part]
        pose = np.zeros((len(joints), 3))
        frames: list[int] = []
        schedule = _schedule(rng, seconds)
        if part not in moving:
            schedule = []
        for start, end in schedule:
            # every movement is substantial: each channel swings to the other side
            amp = np.array([[a * 0.6, a * 0.4, a] for _, a in joints])
            side = np.where(
                pose > 0, -1.0, np.where(pose < 0, 1.0, rng.choice([-1.0, 1.0], pose.shape))
            )
            target = side * amp * rng.uniform(0.5, 1.0, pose.shape)
            if part == "LG":
                target[2:] = 0.0 if rng.random() < 0.5 else target[2:]
                target[:2] = 0.0 if np.any(target[2:]) else target[:2]
                target[:, :2] *= 0.2
                target[:, 2] = -np.abs(target[:, 2]) * np.array([1, -1, 1, -1])  # knee bends
            # angle(t) = pose_0 + sum_k delta_k * s_k(t); s_k is 0 before, 1 after movement k
            s = min_jerk((t - start) / (end - start))[:, None]
            for k, (name, _) in enumerate(joints):
                angles[:, JOINT_INDEX[name], :] += s * (target[k] - pose[k])[None, :]
            pose = target
            frames += [int(round(start * fps)), int(round(end * fps))]
        bounds[part] = sorted(set(f for f in frames if 0 < f < n))
    # Head and arms ride on the torso: their points (taken relative to the waist) start
    # a new primitive whenever the torso does too.
    own = dict(bounds)
    for part in ("HD", "RAM", "LAM"):
        merged: list[int] = []
        for f in sorted(set(own[part]) | set(own["BD"])):
            if merged and f - merged[-1] < 0.1 * fps:
                continue
            merged.append(f)
        bounds[part] = merged
    root_pos = np.zeros((n, 3))
    root_pos[:, 1] = 92.0
    if noise_deg:
        angles += rng.normal(0.0, noise_deg, angles.shape)
    if jitter_deg:
        lo, hi = jitter_hz
        if not 0 < lo <= hi < fps / 2:
            raise ValueError(f"jitter_hz must lie in (0, fps / 2 = {fps / 2}), got {jitter_hz}")
        shaker = np.random.default_rng([seed, 1])
        freq = shaker.uniform(lo, hi, angles.shape[1:])
        phase = shaker.uniform(0.0, 2 * np.pi, angles.shape[1:])
        angles += jitter_deg * np.sin(2 * np.pi * freq[None] * t[:, None, None] + phase[None])
    channels = np.concatenate([root_pos, angles.reshape(n, -1)], axis=1)
    return SyntheticTake(float(fps), channels, bounds)


def bvh_text(take: SyntheticTake, decimals: int = 4, scale: float = 1.0) -> bytes:
    """The take as a BVH file (bytes); ``scale`` multiplies the lengths of a larger or
    smaller performer: the joints' offsets and the root's position (the End Sites keep
    their 3 cm, which no segmentation feed uses).

    Parameters
    ----------
    take : SyntheticTake
        The take.
    decimals : int, optional
        Decimals of the motion values written (default 4).
    scale : float, optional
        Factor on the lengths (default 1: the skeleton's centimetres).

    Returns
    -------
    bytes
        ASCII BVH text in centimetres, one frame per row at ``take.fps``.
    """
    lines = ["HIERARCHY"]
    children: dict[str | None, list[int]] = {}
    for i, (_, parent, _) in enumerate(SKELETON):
        children.setdefault(parent, []).append(i)

    def emit(i: int, depth: int) -> None:
        name, parent, off = SKELETON[i]
        pad = "  " * depth
        lines.append(f"{pad}{'ROOT' if parent is None else 'JOINT'} {name}")
        lines.append(pad + "{")
        lines.append(
            f"{pad}  OFFSET {off[0] * scale:.6f} {off[1] * scale:.6f} {off[2] * scale:.6f}"
        )
        if parent is None:
            lines.append(
                f"{pad}  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation"
            )
        else:
            lines.append(f"{pad}  CHANNELS 3 Zrotation Yrotation Xrotation")
        kids = children.get(name, [])
        for k in kids:
            emit(k, depth + 1)
        if not kids:
            lines.append(f"{pad}  End Site")
            lines.append(pad + "  {")
            lines.append(f"{pad}    OFFSET 0.000000 -3.000000 0.000000")
            lines.append(pad + "  }")
        lines.append(pad + "}")

    emit(0, 0)
    lines.append("MOTION")
    lines.append(f"Frames: {take.n_frames}")
    lines.append(f"Frame Time: {1.0 / take.fps:.8f}")
    buf = io.StringIO()
    buf.write("\n".join(lines) + "\n")
    channels = take.channels
    if scale != 1.0:
        channels = channels.copy()
        channels[:, :3] *= scale
    np.savetxt(buf, channels, fmt=f"%.{decimals}f", delimiter=" ")
    return buf.getvalue().encode("ascii")


def to_motion(take: SyntheticTake) -> Motion:
    """The take through the BVH reader, as a real file would go.

    Parameters
    ----------
    take : SyntheticTake
        The take.

    Returns
    -------
    Motion
        Positions in metres, global orientations, at ``take.fps``.
    """
    from buyofu.readers.bvh import parse_bvh

    return parse_bvh(bvh_text(take), "synthetic.bvh", units="cm")


def demo_motion(
    seconds: float = 30.0, fps: float = 30.0, seed: int = 0, moving: tuple[str, ...] = PARTS
) -> tuple[Motion, dict[str, list[int]]]:
    """A synthetic :class:`Motion` and its planted boundaries per part.

    Parameters
    ----------
    seconds, fps : float, optional
        Duration (default 30 s) and frames per second, as for :func:`generate`.
    seed : int, optional
        As for :func:`generate`.
    moving : tuple of str, optional
        The parts that move, as for :func:`generate`.

    Returns
    -------
    motion : Motion
        The take read back from BVH (metres).
    boundaries : dict of str to list of int
        Per part, the planted boundary frames at ``fps``.
    """
    take = generate(seconds, fps, seed, moving=moving)
    return to_motion(take), take.boundaries


# Right-arm figures for repeated-motion takes: (Z, Y, X) degrees added to the right
# humerus (and the elbow's X) at the height of a go-and-return movement.
FIGURES: dict[str, tuple[tuple[float, float, float], float]] = {
    "raise_side": ((-75.0, 0.0, 0.0), 0.0),
    "raise_front": ((0.0, 0.0, -85.0), -30.0),
    "sweep_up": ((-40.0, 60.0, -45.0), -60.0),
}


def repeated_take(sequence: list[str], **kw: Any) -> tuple[Motion, list[tuple[int, int]]]:
    """:func:`repeated_bvh` read back: the :class:`Motion` and the figures' spans.

    Parameters
    ----------
    sequence : list of str
        Names of :data:`FIGURES`, in order.
    **kw : Any
        Keyword arguments of :func:`repeated_bvh`.

    Returns
    -------
    motion : Motion
        The take (metres).
    spans : list of (int, int)
        Each figure's ``[start, end)`` frames.
    """
    from buyofu.readers.bvh import parse_bvh

    text, spans = repeated_bvh(sequence, **kw)
    return parse_bvh(text, "repeated.bvh", units="cm"), spans


def repeated_bvh(
    sequence: list[str],
    *,
    fps: float = 60.0,
    seed: int = 0,
    heading_deg: float = 0.0,
    offset_cm: tuple[float, float, float] = (0.0, 0.0, 0.0),
    scale: float = 1.0,
    stretch: float = 1.0,
    amplitude_jitter: float = 0.08,
) -> tuple[bytes, list[tuple[int, int]]]:
    """A BVH take whose right arm performs the :data:`FIGURES` named in ``sequence``, one
    go-and-return movement each (about 1 s, times ``stretch``), with rests between them;
    returns the file's text and each figure's ``[start, end)`` frames.

    The whole performer can face another way (``heading_deg``, about the vertical), stand
    elsewhere (``offset_cm``), be larger (``scale``: every length) and move slower
    (``stretch``): the same figures, for testing what symbols must not depend on.

    Parameters
    ----------
    sequence : list of str
        Names of :data:`FIGURES`, in order.
    fps : float, optional
        Frames per second.
    seed : int, optional
        Seed of the durations, rests and amplitudes.
    heading_deg : float, optional
        The root's rotation about the vertical, degrees.
    offset_cm : (float, float, float), optional
        Added to the root's position, centimetres (before ``scale``, which multiplies it too).
    scale : float, optional
        Factor on every length.
    stretch : float, optional
        Factor on each figure's duration (the rests do not change).
    amplitude_jitter : float, optional
        Each figure's amplitude is multiplied by a uniform ``1 ± amplitude_jitter``.

    Returns
    -------
    text : bytes
        The BVH file, centimetres.
    spans : list of (int, int)
        Each figure's ``[start, end)`` frames at ``fps``.
    """
    rng = np.random.default_rng(seed)
    plan = []
    t = 0.6
    for name in sequence:
        dur = rng.uniform(0.85, 1.15) * stretch
        plan.append((name, t, t + dur, 1.0 + rng.uniform(-amplitude_jitter, amplitude_jitter)))
        t += dur + rng.uniform(0.4, 0.7)
    n = int(round((t + 0.4) * fps))
    time = np.arange(n) / fps
    angles = np.zeros((n, len(SKELETON), 3))
    angles[:, JOINT_INDEX["rhumerus"], 0] = 70.0
    angles[:, JOINT_INDEX["lhumerus"], 0] = -70.0
    angles[:, 0, 1] = heading_deg
    spans = []
    for name, start, end, amp in plan:
        delta, elbow = FIGURES[name]
        tau = (time - start) / (end - start)
        hump = np.where(tau < 0.5, min_jerk(2 * tau), min_jerk(2 - 2 * tau)) * (tau > 0) * (tau < 1)
        angles[:, JOINT_INDEX["rhumerus"], :] += amp * hump[:, None] * np.array(delta)[None, :]
        angles[:, JOINT_INDEX["rradius"], 2] += amp * hump * elbow
        spans.append((int(round(start * fps)), int(round(end * fps))))
    root = np.tile(np.array([0.0, 92.0, 0.0]) + np.array(offset_cm), (n, 1))
    channels = np.concatenate([root, angles.reshape(n, -1)], axis=1)
    return bvh_text(SyntheticTake(float(fps), channels, {}), scale=scale), spans

"""Write a :class:`~buyofu.motion.Motion` with joint rotations as a BVH file.

Every point becomes a BVH joint (``ROOT`` for a point without a parent, ``End Site`` for
an end site), in the Motion's own tree. The skeleton and the motion come from the
Motion's global positions and orientations, which every rotation-bearing reader (BVH,
ASF/AMC) gives *parent-rigid*: a point's position relative to its parent, in the
parent's orientation, does not change over the take. So

- a joint's ``OFFSET`` is that relative position (its median over the frames written),
- its local rotation is ``inverse(parent orientation) · own orientation``, written as
  Euler angles in degrees in ``order`` (``"ZXY"``: the channels ``Zrotation Xrotation
  Yrotation``, CMU's order; intrinsic, as the BVH reader reads them),
- a root gets ``Xposition Yposition Zposition`` from its positions.

Positions are written in ``units`` (centimetres by default), Y up, as the Motion holds
them. Reading the file back with :func:`buyofu.readers.read_motion` (or ``bvhio``)
gives the same joint positions to within the written precision, which the tests check.

Why by hand and not with a library: the format is a few lines of text and the BVH
writers on PyPI (``bvhio`` among them) build their own joint objects from their own
hierarchy type; converting a Motion into those costs more code than these lines, and
the core would carry their dependencies at run time.

A Motion without orientations (a marker-only C3D or a sensor CSV without them) has no
joint rotations to write: :func:`bvh_refusal` says why, and :func:`write_bvh` raises
``ValueError`` with that reason.
"""

from __future__ import annotations

import io
import re
from collections.abc import Iterable
from pathlib import Path
from typing import TextIO

import numpy as np
from scipy.spatial.transform import Rotation

from buyofu.motion import Motion

UNIT_SCALE = {"m": 1.0, "cm": 100.0, "mm": 1000.0, "in": 1.0 / 0.0254}
ORDERS = {"ZXY", "ZYX", "XYZ", "XZY", "YXZ", "YZX"}


def bvh_refusal(motion: Motion) -> str | None:
    """Why ``motion`` cannot be written as BVH, or None if it can.

    Parameters
    ----------
    motion : Motion
        The capture.

    Returns
    -------
    str or None
        The reason (no orientations or no points, or the first five joints, end sites
        aside, without a rotation in any frame); None if it can be written.
    """
    if motion.orientations is None or motion.n_points == 0:
        return "it has no joint rotations (a marker-only capture): BVH needs a skeleton"
    joints = [p for p in range(motion.n_points) if not _is_end(motion, p)]
    have = ~np.isnan(motion.orientations[:, joints, 3])
    if not have.any(axis=0).all():
        missing = [motion.names[joints[k]] for k in np.flatnonzero(~have.any(axis=0))]
        return f"the points {', '.join(missing[:5])} have no rotation"
    return None


def _is_end(motion: Motion, p: int) -> bool:
    return bool(motion.is_end_site is not None and motion.is_end_site[p])


def _names(names: Iterable[str]) -> list[str]:
    """BVH names: no white space or braces; unique (a suffix where two would clash)."""
    out: list[str] = []
    seen: set[str] = set()
    for name in names:
        base = re.sub(r"[\s{}]+", "_", name.strip()) or "joint"
        n, k = base, 2
        while n in seen:
            n, k = f"{base}_{k}", k + 1
        seen.add(n)
        out.append(n)
    return out


def bvh_text(
    motion: Motion,
    *,
    frames: slice | None = None,
    units: str = "cm",
    order: str = "ZXY",
    decimals: int = 5,
) -> str:
    """The BVH document of ``motion`` (the frames ``frames`` selects: a step decimates,
    and the frame time follows it).

    Parameters
    ----------
    motion : Motion
        The capture, with orientations for every joint (:func:`bvh_refusal`).
    frames : slice, optional
        The frames written (default all).
    units, order : str
        Length unit and Euler order, as for :func:`write_bvh`.
    decimals : int
        Digits after the point for every number written.

    Returns
    -------
    str
        The file's text.

    Raises
    ------
    ValueError
        As :func:`write_bvh`.
    """
    buf = io.StringIO()
    write_bvh(motion, buf, frames=frames, units=units, order=order, decimals=decimals)
    return buf.getvalue()


def write_bvh(
    motion: Motion,
    out: str | Path | TextIO,
    *,
    frames: slice | None = None,
    units: str = "cm",
    order: str = "ZXY",
    decimals: int = 5,
) -> None:
    """Write ``motion`` as BVH to a path or a text stream.

    Parameters
    ----------
    motion : Motion
        The capture, with orientations for every joint (:func:`bvh_refusal`).
    out : str, Path or text stream
        A path (written as UTF-8, replacing the file) or a stream written to.
    frames : slice, optional
        The frames written (default all); its step sets the frame time,
        ``step / motion.fps`` seconds.
    units : str
        Length unit of the offsets and root positions: ``m``, ``cm`` (default), ``mm``
        or ``in``.
    order : str
        Euler order of the rotation channels, e.g. ``ZXY`` (default, CMU's).
    decimals : int
        Digits after the point for every number written.

    Raises
    ------
    ValueError
        If the motion has no joint rotations (:func:`bvh_refusal`), the selected frames
        are empty or hold missing samples, or ``units``/``order`` are unknown.
    """
    if units not in UNIT_SCALE:
        raise ValueError(f"units must be one of {', '.join(UNIT_SCALE)}, not {units!r}")
    if order not in ORDERS:
        raise ValueError(f"order must be one of {', '.join(sorted(ORDERS))}, not {order!r}")
    reason = bvh_refusal(motion)
    if reason:
        raise ValueError(f"cannot write BVH: {reason}")
    sel = frames or slice(None)
    pos = motion.positions[sel].astype(np.float64)
    assert motion.orientations is not None
    ori = motion.orientations[sel].astype(np.float64)
    n_frames = pos.shape[0]
    if n_frames == 0:
        raise ValueError("cannot write BVH: no frames selected")
    step = sel.step or 1
    joints = [p for p in range(motion.n_points) if not _is_end(motion, p)]
    if np.isnan(pos).any() or np.isnan(ori[:, joints]).any():
        holes = np.isnan(pos).any(axis=(1, 2)) | np.isnan(ori[:, joints]).any(axis=(1, 2))
        bad = int(np.flatnonzero(holes)[0])
        raise ValueError(
            f"cannot write BVH: frame {bad} of the selection has missing samples"
            " (bridge or cut the gaps first)"
        )
    scale = UNIT_SCALE[units]
    parents = list(motion.parents)
    children: dict[int, list[int]] = {p: [] for p in range(-1, motion.n_points)}
    for p, q in enumerate(parents):
        children[q].append(p)
    names = _names(motion.names)

    glob = [Rotation.from_quat(ori[:, p]) if p in joints else None for p in range(motion.n_points)]
    offsets = np.zeros((motion.n_points, 3))
    for p, q in enumerate(parents):
        if q < 0:
            continue
        g = glob[q]
        assert g is not None
        rel = g.inv().apply(pos[:, p] - pos[:, q])
        offsets[p] = np.median(rel, axis=0) * scale
    offsets[np.abs(offsets) < 0.5 * 10.0**-decimals] = 0.0  # no "-0.00000"
    # channels: a root has positions and rotations, a joint rotations, an end site none
    columns: list[np.ndarray] = []
    fmt = f"{{:.{decimals}f}}"

    lines: list[str] = ["HIERARCHY"]
    rot_channels = " ".join(f"{a}rotation" for a in order)

    def emit(p: int, depth: int) -> None:
        pad = "  " * depth
        q = parents[p]
        if _is_end(motion, p):
            lines.append(f"{pad}End Site")
            lines.append(f"{pad}{{")
            lines.append(f"{pad}  OFFSET " + " ".join(fmt.format(v) for v in offsets[p]))
            lines.append(f"{pad}}}")
            return
        head = "ROOT" if q < 0 else "JOINT"
        lines.append(f"{pad}{head} {names[p]}")
        lines.append(f"{pad}{{")
        lines.append(f"{pad}  OFFSET " + " ".join(fmt.format(v) for v in offsets[p]))
        g = glob[p]
        assert g is not None
        local = g if q < 0 else glob[q].inv() * g  # type: ignore[union-attr]
        euler = local.as_euler(order, degrees=True)
        if q < 0:
            lines.append(f"{pad}  CHANNELS 6 Xposition Yposition Zposition {rot_channels}")
            columns.append(pos[:, p] * scale)
        else:
            lines.append(f"{pad}  CHANNELS 3 {rot_channels}")
        columns.append(euler)
        kids = children[p]
        if not kids:
            lines.append(f"{pad}  End Site")
            lines.append(f"{pad}  {{")
            lines.append(f"{pad}    OFFSET " + " ".join(fmt.format(0.0) for _ in range(3)))
            lines.append(f"{pad}  }}")
        for c in kids:
            emit(c, depth + 1)
        lines.append(f"{pad}}}")

    for r in children[-1]:
        if _is_end(motion, r):
            continue  # an end site without a parent has nothing to hang on
        emit(r, 0)
    lines.append("MOTION")
    lines.append(f"Frames: {n_frames}")
    lines.append(f"Frame Time: {step / motion.fps:.8f}")
    table = np.concatenate(columns, axis=1)
    table[np.abs(table) < 0.5 * 10.0**-decimals] = 0.0  # no "-0.00000"
    body = io.StringIO()
    np.savetxt(body, table, fmt=f"%.{decimals}f", delimiter=" ")
    text = "\n".join(lines) + "\n" + body.getvalue()
    if isinstance(out, (str, Path)):
        Path(out).write_text(text, encoding="utf-8")
    else:
        out.write(text)

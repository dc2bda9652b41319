"""Forward kinematics shared by the skeleton readers (BVH, ASF/AMC).

Shapes: ``F`` frames, ``J`` joints. Rotations are 3x3 matrices acting on column vectors;
a joint's global rotation is ``parent_global @ local``. All arithmetic in float64; the
caller stores the result as float32 in a :class:`~buyofu.motion.Motion`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.spatial.transform import Rotation

AXES = "XYZ"


def euler_matrices(angles_deg: np.ndarray, order: str) -> np.ndarray:
    """``(F, 3)`` angles in degrees, listed in ``order`` (e.g. ``"ZYX"``) → ``(F, 3, 3)``.

    Intrinsic rotations in the listed order, ``R = R_order[0] @ R_order[1] @ R_order[2]``:
    the BVH and Acclaim convention.
    """
    angles = np.asarray(angles_deg, dtype=np.float64)
    if angles.shape[0] == 0:
        return np.zeros((0, 3, 3))
    return Rotation.from_euler(order.upper(), angles, degrees=True).as_matrix()


def forward_kinematics(
    parents: Sequence[int],
    offsets: np.ndarray,
    local_rotations: np.ndarray,
    translations: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Global positions and rotations of a joint tree.

    ``parents``: parent index per joint, -1 for a root; a parent precedes its children.
    ``offsets``: ``(J, 3)`` joint offset from its parent in the parent's frame.
    ``local_rotations``: ``(F, J, 3, 3)``. ``translations``: ``(F, J, 3)`` extra local
    translation (BVH position channels), added to the offset, or None.
    Returns ``(positions (F, J, 3), rotations (F, J, 3, 3))`` in the file's units.
    """
    n_frames, n_joints = local_rotations.shape[:2]
    positions = np.empty((n_frames, n_joints, 3))
    rotations = np.empty((n_frames, n_joints, 3, 3))
    for j, p in enumerate(parents):
        local_t = np.broadcast_to(offsets[j], (n_frames, 3))
        if translations is not None:
            local_t = local_t + translations[:, j, :]
        if p < 0:
            positions[:, j] = local_t
            rotations[:, j] = local_rotations[:, j]
        else:
            positions[:, j] = positions[:, p] + np.einsum("fij,fj->fi", rotations[:, p], local_t)
            rotations[:, j] = np.matmul(rotations[:, p], local_rotations[:, j])
    return positions, rotations


def matrices_to_quaternions(matrices: np.ndarray) -> np.ndarray:
    """``(..., 3, 3)`` rotation matrices → ``(..., 4)`` quaternions ``(x, y, z, w)``."""
    shape = matrices.shape[:-2]
    flat = matrices.reshape(-1, 3, 3)
    if flat.shape[0] == 0:
        return np.zeros((*shape, 4))
    return Rotation.from_matrix(flat).as_quat().reshape(*shape, 4)


# Rotating Z-up data into the Y-up world: (x, y, z) -> (x, z, -y), a proper rotation.
Z_UP_TO_Y_UP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])


def to_y_up(positions: np.ndarray, up_axis: str) -> np.ndarray:
    """Rotate ``(..., 3)`` positions from a ``"Z"``- or ``"Y"``-up world into Y up."""
    if up_axis.upper() == "Y":
        return positions
    if up_axis.upper() == "Z":
        return positions @ Z_UP_TO_Y_UP.T
    raise ValueError(f"unknown up axis {up_axis!r}")


def quaternions_to_y_up(quats: np.ndarray, up_axis: str) -> np.ndarray:
    """Express ``(..., 4)`` global orientations (x, y, z, w) in the Y-up world."""
    if up_axis.upper() == "Y":
        return quats
    flat = quats.reshape(-1, 4)
    ok = np.all(np.isfinite(flat), axis=1)
    out = np.full_like(flat, np.nan, dtype=np.float64)
    if ok.any():
        world = Rotation.from_matrix(Z_UP_TO_Y_UP)
        out[ok] = (world * Rotation.from_quat(flat[ok])).as_quat()
    return out.reshape(quats.shape)

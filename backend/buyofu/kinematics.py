"""Rotation maths and forward kinematics shared by the readers (BVH, ASF/AMC, C3D, CSV).

Shapes: ``F`` frames, ``J`` joints. The matrix kernels (the ASF/AMC reader's) use 3x3
matrices acting on column vectors, a joint's global rotation being ``parent_global @
local``, in float64. The joint-major quaternion kernels at the end (the BVH reader's)
keep the input's dtype, float32 there. Either way the caller stores float32 in a
:class:`~buyofu.motion.Motion`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

AXES = "XYZ"


def _times_elementary(r: np.ndarray | None, axis: str, angle_rad: np.ndarray) -> np.ndarray:
    """``r @ R_axis(angle)`` for stacks ``(F, 3, 3)`` (``r`` None means identity).

    Right-multiplying by an elementary rotation only mixes two columns, so this is a few
    vectorised multiply-adds instead of a stack of 3x3 matrix products.
    """
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    i, j = {"X": (1, 2), "Y": (2, 0), "Z": (0, 1)}[axis]
    if r is None:
        r = np.zeros((angle_rad.shape[0], 3, 3))
        r[:, 0, 0] = r[:, 1, 1] = r[:, 2, 2] = 1.0
    out = r.copy()
    ci, cj = r[:, :, i], r[:, :, j]
    out[:, :, i] = ci * c[:, None] + cj * s[:, None]
    out[:, :, j] = cj * c[:, None] - ci * s[:, None]
    return out


def euler_matrices(angles_deg: np.ndarray, order: str) -> np.ndarray:
    """``(F, 3)`` angles in degrees, listed in ``order`` (e.g. ``"ZYX"``) → ``(F, 3, 3)``.

    Intrinsic rotations in the listed order, ``R = R_order[0] @ R_order[1] @ R_order[2]``:
    the BVH and Acclaim convention (equal to scipy's ``from_euler(order.upper())``).

    Parameters
    ----------
    angles_deg : np.ndarray
        ``(F, len(order))`` angles in degrees, column ``k`` about axis ``order[k]``.
    order : str
        One to three letters of ``XYZ``, either case.

    Returns
    -------
    np.ndarray
        ``(F, 3, 3)`` float64 rotation matrices.
    """
    angles = np.radians(np.asarray(angles_deg, dtype=np.float64))
    if angles.shape[0] == 0:
        return np.zeros((0, 3, 3))
    r = None
    for k, axis in enumerate(order.upper()):
        r = _times_elementary(r, axis, angles[:, k])
    assert r is not None
    return r


def fixed_axis_matrices(angles_deg: np.ndarray, axes: str) -> np.ndarray:
    """``(F, k)`` angles in degrees about the fixed axes ``axes`` (e.g. ``"XZ"``), applied
    in the listed order → ``(F, 3, 3)``: ``R = R_axes[-1] @ ... @ R_axes[0]``.

    The Acclaim (ASF/AMC) convention for ``dof`` and ``axis``: rotations about fixed
    (world) axes, first listed applied first, which is :func:`euler_matrices` with the
    order and the angles reversed.

    Parameters
    ----------
    angles_deg : np.ndarray
        ``(F, len(axes))`` angles in degrees, column ``k`` about axis ``axes[k]``.
    axes : str
        Up to three letters of ``XYZ``; empty gives identities.

    Returns
    -------
    np.ndarray
        ``(F, 3, 3)`` float64 rotation matrices.

    >>> r = fixed_axis_matrices(np.array([[90.0, 90.0]]), "XZ")[0]
    >>> (np.round(r @ [0.0, 1.0, 0.0], 6) + 0.0).tolist()  # Y turned about X to Z, Z stays
    [0.0, 0.0, 1.0]
    """
    angles = np.asarray(angles_deg, dtype=np.float64)
    n_frames = angles.shape[0]
    if not axes:
        return np.broadcast_to(np.eye(3), (n_frames, 3, 3)).copy()
    return euler_matrices(angles[:, ::-1], axes[::-1])


def axis_frame(angles_xyz_deg: np.ndarray, order: str) -> np.ndarray:
    """The ``(3, 3)`` frame of an Acclaim ``axis A B C ORDER`` line: the angles are
    listed X, Y, Z and applied about fixed axes in ``ORDER`` (``axis a b c XYZ`` is
    ``Rz(c) Ry(b) Rx(a)``).

    Parameters
    ----------
    angles_xyz_deg : np.ndarray
        ``(3,)`` angles in degrees about X, Y and Z, in that order whatever ``order`` is.
    order : str
        The order the rotations are applied in, e.g. ``"XYZ"`` (either case).

    Returns
    -------
    np.ndarray
        ``(3, 3)`` float64 rotation matrix.
    """
    angles = np.asarray(angles_xyz_deg, dtype=np.float64)
    listed = [AXES.index(a) for a in order.upper()]
    return fixed_axis_matrices(angles[None, listed], order.upper())[0]


def matmul33(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``(F, 3, 3) @ (F, 3, 3)`` as 27 vectorised multiply-adds (faster than np.matmul
    on stacks of small matrices).

    Parameters
    ----------
    a, b : np.ndarray
        ``(F, 3, 3)`` stacks of matrices.

    Returns
    -------
    np.ndarray
        ``(F, 3, 3)`` float64, ``a[f] @ b[f]`` for each frame.
    """
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    for i in range(3):
        a0, a1, a2 = a[:, i, 0:1], a[:, i, 1:2], a[:, i, 2:3]
        out[:, i, :] = a0 * b[:, 0, :] + a1 * b[:, 1, :] + a2 * b[:, 2, :]
    return out


def apply33(a: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``(F, 3, 3) @ (F, 3)`` (or ``(3,)``) → ``(F, 3)``.

    Parameters
    ----------
    a : np.ndarray
        ``(F, 3, 3)`` matrices.
    v : np.ndarray
        ``(F, 3)`` vectors, one per frame, or one ``(3,)`` vector for all frames.

    Returns
    -------
    np.ndarray
        ``(F, 3)``, ``a[f] @ v[f]`` for each frame.
    """
    v = np.broadcast_to(v, (a.shape[0], 3))
    return a[:, :, 0] * v[:, 0:1] + a[:, :, 1] * v[:, 1:2] + a[:, :, 2] * v[:, 2:3]


def chunk_bounds(n_frames: int, size: int) -> list[tuple[int, int]]:
    """``[start, stop)`` of chunks of ``size`` frames, a last chunk of one frame joined to
    the one before it.

    numpy computes some of the kinematics of a one-element array (a one-frame chunk) by
    another path, which can differ in the last bit; so every frame of a take of more
    than one frame goes the same way, and the numbers do not depend on the chunk size.

    Parameters
    ----------
    n_frames : int
        Frames in the take.
    size : int
        Frames per chunk (at least 1).

    Returns
    -------
    list of tuple of int
        ``(start, stop)`` of each chunk, in order, covering ``range(n_frames)``.

    >>> chunk_bounds(5, 2), chunk_bounds(4, 2), chunk_bounds(0, 2)
    ([(0, 2), (2, 5)], [(0, 2), (2, 4)], [])
    """
    bounds = [*range(0, n_frames, size), n_frames]
    if len(bounds) > 2 and bounds[-1] - bounds[-2] == 1:
        del bounds[-2]
    return [(a, b) for a, b in zip(bounds, bounds[1:], strict=False) if b > a]


def forward_kinematics(
    parents: Sequence[int],
    offsets: np.ndarray,
    local_rotations: np.ndarray,
    translations: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Global positions and rotations of a joint tree.

    Parameters
    ----------
    parents : sequence of int
        Parent index per joint, -1 for a root; a parent precedes its children.
    offsets : np.ndarray
        ``(J, 3)`` joint offset from its parent in the parent's frame, in the file's units.
    local_rotations : np.ndarray
        ``(F, J, 3, 3)`` rotation of each joint relative to its parent.
    translations : np.ndarray, optional
        ``(F, J, 3)`` extra local translation (BVH position channels), added to the
        offset; None for none.

    Returns
    -------
    positions : np.ndarray
        ``(F, J, 3)`` float64 global positions, in the file's units.
    rotations : np.ndarray
        ``(F, J, 3, 3)`` float64 global rotations.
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
            positions[:, j] = positions[:, p] + apply33(rotations[:, p], local_t)
            rotations[:, j] = matmul33(rotations[:, p], local_rotations[:, j])
    return positions, rotations


def matrices_to_quaternions(matrices: np.ndarray) -> np.ndarray:
    """``(..., 3, 3)`` rotation matrices → ``(..., 4)`` unit quaternions ``(x, y, z, w)``.

    Shepperd's method, vectorised (the algorithm scipy uses), with ``w >= 0``.

    Parameters
    ----------
    matrices : np.ndarray
        ``(..., 3, 3)`` rotation matrices.

    Returns
    -------
    np.ndarray
        ``(..., 4)`` float64 unit quaternions ``(x, y, z, w)``, ``w >= 0``.
    """
    shape = matrices.shape[:-2]
    m = matrices.reshape(-1, 3, 3)
    n = m.shape[0]
    q = np.empty((n, 4))
    if n == 0:
        return q.reshape(*shape, 4)
    diag = np.stack([m[:, 0, 0], m[:, 1, 1], m[:, 2, 2]], axis=1)
    tr = diag.sum(axis=1)
    choice = np.argmax(np.concatenate([diag, tr[:, None]], axis=1), axis=1)
    w_case = choice == 3
    if w_case.any():
        mm = m[w_case]
        q[w_case, 0] = mm[:, 2, 1] - mm[:, 1, 2]
        q[w_case, 1] = mm[:, 0, 2] - mm[:, 2, 0]
        q[w_case, 2] = mm[:, 1, 0] - mm[:, 0, 1]
        q[w_case, 3] = 1.0 + tr[w_case]
    for i in range(3):
        sel = choice == i
        if not sel.any():
            continue
        j, k = (i + 1) % 3, (i + 2) % 3
        mm = m[sel]
        q[sel, i] = 1.0 - tr[sel] + 2.0 * mm[:, i, i]
        q[sel, j] = mm[:, j, i] + mm[:, i, j]
        q[sel, k] = mm[:, k, i] + mm[:, i, k]
        q[sel, 3] = mm[:, k, j] - mm[:, j, k]
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    q[q[:, 3] < 0] *= -1.0
    return q.reshape(*shape, 4)


# Rotating Z-up data into the Y-up world: (x, y, z) -> (x, z, -y), a proper rotation
# (-90 degrees about X), and the same rotation as a quaternion (x, y, z, w).
Z_UP_TO_Y_UP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])
Z_UP_TO_Y_UP_QUAT = np.array([-np.sqrt(0.5), 0.0, 0.0, np.sqrt(0.5)])


def to_y_up(positions: np.ndarray, up_axis: str) -> np.ndarray:
    """Rotate ``(..., 3)`` positions from a ``"Z"``- or ``"Y"``-up world into Y up.

    Parameters
    ----------
    positions : np.ndarray
        ``(..., 3)`` positions in the file's world.
    up_axis : str
        The file's up axis, ``"Y"`` or ``"Z"`` (either case).

    Returns
    -------
    np.ndarray
        ``(..., 3)`` positions, Y up; ``positions`` itself (not a copy) when already Y up.

    Raises
    ------
    ValueError
        For an up axis other than Y or Z.
    """
    if up_axis.upper() == "Y":
        return positions
    if up_axis.upper() == "Z":
        return positions @ Z_UP_TO_Y_UP.T
    raise ValueError(f"unknown up axis {up_axis!r}")


def quaternions_to_y_up(quats: np.ndarray, up_axis: str) -> np.ndarray:
    """Express ``(..., 4)`` global orientations (x, y, z, w) in the Y-up world.

    For frames measured in the world (a C3D segment built from its markers, a sensor's
    own axes): ``G`` becomes ``W G`` (``W`` = :data:`Z_UP_TO_Y_UP`), the frame a Y-up
    recording of the same markers or sensors gives; its axes keep their meaning (a
    hand's x axis still points from one marker to the other). A skeleton's joint
    rotations are another matter: their rest frames are the file's own axes, so the BVH
    and ASF/AMC readers turn them as ``W G W^T`` (the same take written Y up).

    Parameters
    ----------
    quats : np.ndarray
        ``(..., 4)`` global orientations in the file's world; a row with any NaN is missing.
    up_axis : str
        The file's up axis, ``"Y"`` or ``"Z"`` (either case).

    Returns
    -------
    np.ndarray
        ``(..., 4)`` orientations in the Y-up world, float64, NaN rows where the input
        had a non-finite component; ``quats`` itself (not a copy) when already Y up.

    Raises
    ------
    ValueError
        For an up axis other than Y or Z.
    """
    if up_axis.upper() == "Y":
        return quats
    if up_axis.upper() != "Z":
        raise ValueError(f"unknown up axis {up_axis!r}")
    flat = quats.reshape(-1, 4)
    ok = np.all(np.isfinite(flat), axis=1)
    out = np.full_like(flat, np.nan, dtype=np.float64)
    if ok.any():
        from scipy.spatial.transform import Rotation  # here: SciPy costs every BVH read ~0.1 s

        world = Rotation.from_matrix(Z_UP_TO_Y_UP)
        out[ok] = (world * Rotation.from_quat(flat[ok])).as_quat()
    return out.reshape(quats.shape)


# ---------------------------------------------------------------------------
# Joint-major quaternion kernels: the BVH reader's kinematics. A joint's rotation is a
# ``(4, F)`` quaternion ``(x, y, z, w)``; composing two costs 16 products per frame
# against 27 for matrices, and the stored orientations come out directly, with no
# matrix-to-quaternion conversion.

_AXIS_INDEX = {"X": 0, "Y": 1, "Z": 2}


def quat_mul_jm(a: np.ndarray, b: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """Hamilton product ``a ⊗ b`` of ``(4, F)`` quaternions (rotation ``b``, then ``a``
    in the parent's frame: ``R(a ⊗ b) = R(a) @ R(b)``); ``out`` must not be ``a`` or ``b``.

    Parameters
    ----------
    a, b : np.ndarray
        ``(4, F)`` quaternions ``(x, y, z, w)`` (broadcast against each other).
    out : np.ndarray, optional
        ``(4, F)`` array to write the product into; None allocates one.

    Returns
    -------
    np.ndarray
        ``(4, F)`` product: ``out`` when given, else a new ``np.result_type(a, b)`` array.
    """
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    if out is None:
        out = np.empty(np.broadcast_shapes(a.shape, b.shape), dtype=np.result_type(a, b))
    out[0] = aw * bx + ax * bw + ay * bz - az * by
    out[1] = aw * by - ax * bz + ay * bw + az * bx
    out[2] = aw * bz + ax * by - ay * bx + az * bw
    out[3] = aw * bw - ax * bx - ay * by - az * bz
    return out


def euler_quaternions_jm(angles_deg: np.ndarray, order: str) -> np.ndarray:
    """``(3, F)`` channel-major angles in degrees, listed in ``order`` → ``(4, F)``.

    Intrinsic rotations in the listed order, the same rotation as
    :func:`euler_matrices`: ``q = q_order[0] ⊗ q_order[1] ⊗ q_order[2]``, each an
    elementary ``(sin(θ/2) e_axis, cos(θ/2))``.

    Parameters
    ----------
    angles_deg : np.ndarray
        ``(len(order), F)`` angles in degrees, row ``k`` about axis ``order[k]``; float32
        stays float32, other dtypes are taken as float64.
    order : str
        One to three letters of ``XYZ``, either case.

    Returns
    -------
    np.ndarray
        ``(4, F)`` unit quaternions ``(x, y, z, w)``, in the angles' float dtype.

    >>> q = euler_quaternions_jm(np.array([[90.0], [0.0], [0.0]]), "ZYX")
    >>> np.round(q[:, 0], 6).tolist()  # 90 degrees about Z
    [0.0, 0.0, 0.707107, 0.707107]
    """
    a = np.asarray(angles_deg)
    if a.dtype not in (np.float32, np.float64):
        a = a.astype(np.float64)
    half = np.radians(a) * a.dtype.type(0.5)
    return euler_quaternions_sc(np.sin(half), np.cos(half), order)


def euler_quaternions_sc(
    sin_half: np.ndarray, cos_half: np.ndarray, order: str, out: np.ndarray | None = None
) -> np.ndarray:
    """:func:`euler_quaternions_jm` from the sines and cosines of the half angles
    (``(k, F)`` each, one row per axis of ``order``), so a reader can take them for all
    its channels at once.

    Parameters
    ----------
    sin_half, cos_half : np.ndarray
        ``(len(order), F)`` sines and cosines of the half angles, row ``k`` for axis
        ``order[k]``.
    order : str
        One to three letters of ``XYZ``, either case.
    out : np.ndarray, optional
        ``(4, F)`` array to write the result into; None allocates one of ``sin_half``'s
        dtype.

    Returns
    -------
    np.ndarray
        ``(4, F)`` unit quaternions ``(x, y, z, w)`` (``out`` when given).
    """
    axes = [_AXIS_INDEX[c] for c in order.upper()]
    n = sin_half.shape[1]
    q = np.empty((4, n), dtype=sin_half.dtype) if out is None else out
    q[:3] = 0.0
    q[3] = cos_half[0]
    q[axes[0]] = sin_half[0]
    tmp = np.empty((4, n), dtype=q.dtype)
    for k in range(1, len(axes)):
        c, s = cos_half[k], sin_half[k]
        i = axes[k]
        j, m = (i + 1) % 3, (i + 2) % 3
        # q ⊗ (s e_i, c): only the terms with e_i survive
        np.multiply(q[3], s, out=tmp[i])
        tmp[i] += q[i] * c
        np.multiply(q[j], c, out=tmp[j])
        tmp[j] += q[m] * s
        np.multiply(q[m], c, out=tmp[m])
        tmp[m] -= q[j] * s
        np.multiply(q[3], c, out=tmp[3])
        tmp[3] -= q[i] * s
        q[...] = tmp
    return q


def quat_apply_jm(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate ``(3, F)`` vectors (or a constant ``(3,)``) by ``(4, F)`` unit quaternions.

    Parameters
    ----------
    q : np.ndarray
        ``(4, F)`` unit quaternions ``(x, y, z, w)``.
    v : np.ndarray
        ``(3, F)`` vectors, one per frame, or one ``(3,)`` vector for all frames.

    Returns
    -------
    np.ndarray
        ``(3, F)`` rotated vectors, ``R(q[:, f]) v[:, f]``.
    """
    u = q[:3]
    w = q[3]
    if v.ndim == 1:
        v = v[:, None]
    # t = 2 u x v ; v' = v + w t + u x t
    t0 = 2 * (u[1] * v[2] - u[2] * v[1])
    t1 = 2 * (u[2] * v[0] - u[0] * v[2])
    t2 = 2 * (u[0] * v[1] - u[1] * v[0])
    out = np.empty((3, q.shape[1]), dtype=np.result_type(q, v))
    out[0] = v[0] + w * t0 + (u[1] * t2 - u[2] * t1)
    out[1] = v[1] + w * t1 + (u[2] * t0 - u[0] * t2)
    out[2] = v[2] + w * t2 + (u[0] * t1 - u[1] * t0)
    return out

"""The BVH reader's quaternion kernels against scipy's rotations."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from buyofu.kinematics import euler_matrices, euler_quaternions_jm, quat_apply_jm, quat_mul_jm

ORDERS = ["XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX", "ZY", "X"]


@pytest.mark.parametrize("order", ORDERS)
def test_euler_quaternions_are_the_intrinsic_rotations(order):
    rng = np.random.default_rng(7)
    angles = rng.uniform(-180, 180, (len(order), 500))
    q = euler_quaternions_jm(angles, order)
    expected = Rotation.from_euler(order, angles.T, degrees=True).as_quat()
    # q and -q are one rotation
    np.testing.assert_allclose(np.abs(np.einsum("fc,cf->f", expected, q)), 1.0, atol=1e-12)
    # and the same one the matrix kernel (the ASF reader's) builds
    v = rng.normal(size=3)
    np.testing.assert_allclose(
        quat_apply_jm(q, v).T, euler_matrices(angles.T, order) @ v, atol=1e-12
    )


def test_products_compose_parent_then_child():
    rng = np.random.default_rng(8)
    a = euler_quaternions_jm(rng.uniform(-180, 180, (3, 200)), "ZYX")
    b = euler_quaternions_jm(rng.uniform(-180, 180, (3, 200)), "YXZ")
    expected = (Rotation.from_quat(a.T) * Rotation.from_quat(b.T)).as_quat()
    got = quat_mul_jm(a, b)
    np.testing.assert_allclose(np.abs(np.einsum("fc,cf->f", expected, got)), 1.0, atol=1e-12)


def test_float32_stays_float32():
    q = euler_quaternions_jm(np.zeros((3, 4), dtype=np.float32), "ZYX")
    assert q.dtype == np.float32
    assert quat_apply_jm(q, np.ones(3, dtype=np.float32)).dtype == np.float32

"""Tests for airis.core.geometry."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation, Slerp

from airis.core.geometry import (
    matrix_to_quat,
    pose_matrices,
    quat_angle_between,
    quat_slerp,
    quat_to_matrix,
    rotation_angle_between,
)


def _random_quats(rng: np.random.Generator, *shape: int) -> np.ndarray:
    q = rng.normal(size=(*shape, 4))
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def test_quat_to_matrix_matches_scipy_with_batch_shape() -> None:
    rng = np.random.default_rng(0)
    q = _random_quats(rng, 5, 7)
    R = quat_to_matrix(q)
    assert R.shape == (5, 7, 3, 3)
    expected = Rotation.from_quat(q.reshape(-1, 4)).as_matrix().reshape(5, 7, 3, 3)
    np.testing.assert_allclose(R, expected, atol=1e-12)


def test_quat_to_matrix_normalises_and_single() -> None:
    q = np.array([0.0, 0.0, 2.0, 2.0])  # 90 deg about z, not unit
    np.testing.assert_allclose(quat_to_matrix(q), [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-15)
    # [1, 0, 0, 0] turns the tool z axis to point down
    np.testing.assert_allclose(quat_to_matrix([1.0, 0, 0, 0]) @ [0, 0, 1], [0, 0, -1])


def test_matrix_to_quat_matches_scipy_and_is_sign_normalised() -> None:
    rng = np.random.default_rng(1)
    q = _random_quats(rng, 200)
    R = Rotation.from_quat(q).as_matrix()
    out = matrix_to_quat(R)
    assert out.shape == (200, 4)
    assert np.all(out[:, 3] >= 0.0)
    expected = np.where(q[:, 3:] < 0, -q, q)
    np.testing.assert_allclose(out, expected, atol=1e-12)
    np.testing.assert_allclose(quat_to_matrix(out), R, atol=1e-12)


def test_matrix_to_quat_near_pi_is_robust() -> None:
    rng = np.random.default_rng(2)
    axes = rng.normal(size=(50, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    angles = np.pi - rng.uniform(0.0, 1e-9, size=(50, 1))
    R = Rotation.from_rotvec(axes * angles).as_matrix()
    q = matrix_to_quat(R)
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(quat_to_matrix(q), R, atol=1e-12)


def test_slerp_endpoints_and_midpoint() -> None:
    rng = np.random.default_rng(3)
    q0, q1 = _random_quats(rng, 2)
    q1 = q1 if q0 @ q1 >= 0 else -q1
    np.testing.assert_array_equal(quat_slerp(q0, q1, 0.0), q0)
    np.testing.assert_allclose(quat_slerp(q0, q1, 1.0), q1, atol=1e-15)
    mid = quat_slerp(q0, q1, 0.5)
    total = quat_angle_between(q0, q1)
    np.testing.assert_allclose(quat_angle_between(q0, mid), total / 2, atol=1e-12)
    np.testing.assert_allclose(quat_angle_between(mid, q1), total / 2, atol=1e-12)


def test_slerp_takes_the_short_way_and_matches_scipy() -> None:
    rng = np.random.default_rng(4)
    q0, q1 = _random_quats(rng, 2)
    s = np.linspace(0.0, 1.0, 11)
    ours = quat_slerp(q0, -q1, s)  # the sign of q1 must not matter
    assert ours.shape == (11, 4)
    ref = Slerp([0.0, 1.0], Rotation.from_quat([q0, q1]))(s).as_matrix()
    np.testing.assert_allclose(quat_to_matrix(ours), ref, atol=1e-12)
    np.testing.assert_allclose(ours[-1], q1 if q0 @ q1 >= 0 else -q1, atol=1e-12)


def test_slerp_tiny_and_zero_angle() -> None:
    q0 = np.array([0.0, 0.0, 0.0, 1.0])
    np.testing.assert_array_equal(quat_slerp(q0, q0, 0.3), q0)
    q1 = Rotation.from_rotvec([1e-14, 0, 0]).as_quat()
    out = quat_slerp(q0, q1, np.array([0.0, 0.5, 1.0]))
    np.testing.assert_allclose(np.linalg.norm(out, axis=1), 1.0, atol=1e-15)
    assert np.all(np.isfinite(out))


def test_rotation_angle_between_matches_scipy_including_extremes() -> None:
    rng = np.random.default_rng(5)
    r0 = Rotation.from_quat(_random_quats(rng, 100))
    r1 = Rotation.from_quat(_random_quats(rng, 100))
    got = rotation_angle_between(r0.as_matrix(), r1.as_matrix())
    np.testing.assert_allclose(got, (r0.inv() * r1).magnitude(), atol=1e-10)
    eye = np.eye(3)
    for angle in (0.0, 1e-9, np.pi - 1e-9, np.pi):
        R = Rotation.from_rotvec([0.0, angle, 0.0]).as_matrix()
        assert rotation_angle_between(eye, R) == pytest.approx(angle, abs=1e-12)


def test_quat_angle_between_agrees_with_matrices() -> None:
    rng = np.random.default_rng(6)
    q0, q1 = _random_quats(rng, 30), _random_quats(rng, 30)
    np.testing.assert_allclose(
        quat_angle_between(q0, q1),
        rotation_angle_between(quat_to_matrix(q0), quat_to_matrix(q1)),
        atol=1e-10,
    )
    np.testing.assert_allclose(quat_angle_between(q0, -q0), 0.0, atol=1e-15)


def test_pose_matrices_layout() -> None:
    rng = np.random.default_rng(7)
    p = rng.normal(size=(4, 3))
    q = _random_quats(rng, 4)
    T = pose_matrices(p, q)
    assert T.shape == (4, 4, 4)
    np.testing.assert_allclose(T[:, :3, :3], quat_to_matrix(q))
    np.testing.assert_array_equal(T[:, :3, 3], p)
    np.testing.assert_array_equal(T[:, 3], np.tile([0.0, 0.0, 0.0, 1.0], (4, 1)))
    with pytest.raises(ValueError):
        pose_matrices(p[:3], q)


@settings(max_examples=50, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_property_quat_matrix_round_trip(seed: int) -> None:
    rng = np.random.default_rng(seed)
    q = _random_quats(rng, 8)
    back = matrix_to_quat(quat_to_matrix(q))
    assert np.all(back[:, 3] >= 0.0)
    np.testing.assert_allclose(np.abs(np.sum(back * q, axis=1)), 1.0, atol=1e-12)


@given(
    st.lists(st.floats(-1, 1), min_size=4, max_size=4).filter(lambda v: np.linalg.norm(v) > 1e-3)
)
def test_one_matrix_path_matches_the_batch_conversion(v):
    """The scalar path for one (3, 3) matrix gives scipy's canonical quaternion."""
    q = np.asarray(v) / np.linalg.norm(v)
    R = quat_to_matrix(q)
    one = matrix_to_quat(R)
    batch = matrix_to_quat(R[None])[0]
    np.testing.assert_allclose(one, batch, atol=1e-12)
    assert one[3] >= 0


def test_rigid_transform_checks():
    from airis.core.geometry import rigid_transform
    from airis.errors import InputError

    t = rigid_transform("mount", None)
    np.testing.assert_array_equal(t, np.eye(4))
    assert not t.flags.writeable
    bad = [
        np.eye(3),
        np.diag([1.0, 1.0, -1.0, 1.0]),
        np.full((4, 4), np.nan),
        np.eye(4) * 2.0,
        [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1]],
        "x",
    ]
    for value in bad:
        with pytest.raises(InputError) as err:
            rigid_transform("mount", value)
        assert err.value.param == "mount"
    with pytest.raises(InputError, match="required"):
        rigid_transform("mount", None, none_is_identity=False)

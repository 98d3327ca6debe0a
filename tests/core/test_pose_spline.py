"""PoseSpline: interpolation, derivatives against finite differences, the body-rate convention."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation, RotationSpline

from airis.core.pose_spline import PoseSpline
from airis.core.trajectory import PoseTrajectory
from tests.core.walks import walking_trajectory


def _vee(W: np.ndarray) -> np.ndarray:
    return 0.5 * np.stack(
        [W[:, 2, 1] - W[:, 1, 2], W[:, 0, 2] - W[:, 2, 0], W[:, 1, 0] - W[:, 0, 1]], axis=1
    )


@pytest.fixture(scope="module")
def spline() -> PoseSpline:
    return PoseSpline(walking_trajectory())


@pytest.fixture(scope="module")
def mid_times(spline: PoseSpline) -> np.ndarray:
    # midpoints between knots, so that a finite-difference stencil stays on one segment
    t = spline.traj.t
    return 0.5 * (t[1:-1:7] + t[2::7])


def test_passes_through_the_poses(spline: PoseSpline) -> None:
    traj = spline.traj
    R, p = spline.pose(traj.t)
    np.testing.assert_allclose(p, traj.positions, atol=1e-12)
    np.testing.assert_allclose(R, Rotation.from_quat(traj.quaternions).as_matrix(), atol=1e-12)
    T = spline.matrices(traj.t[:5])
    np.testing.assert_allclose(T[:, :3, :3], R[:5], atol=0)
    np.testing.assert_allclose(T[:, :3, 3], p[:5], atol=0)
    np.testing.assert_array_equal(T[:, 3], np.tile([0.0, 0.0, 0.0, 1.0], (5, 1)))
    assert spline.t0 == traj.t[0] and spline.t1 == traj.t[-1]


def test_rotations_equal_scipy_rotation_spline(spline: PoseSpline) -> None:
    traj = spline.traj
    ref = RotationSpline(traj.t, Rotation.from_quat(traj.quaternions))
    t = np.linspace(spline.t0, spline.t1, 3001)
    np.testing.assert_allclose(spline.pose(t).R, ref(t).as_matrix(), atol=1e-13)
    np.testing.assert_allclose(spline.rotations(t).as_matrix(), ref(t).as_matrix(), atol=1e-13)


def test_linear_derivatives_match_finite_differences(spline, mid_times) -> None:
    h = 1e-4
    t = mid_times
    v_fd = (spline.position(t + h) - spline.position(t - h)) / (2 * h)
    v = spline.velocity(t)
    assert np.abs(v - v_fd).max() <= 1e-5 * np.abs(v).max()
    a_fd = (spline.velocity(t + h) - spline.velocity(t - h)) / (2 * h)
    a = spline.acceleration(t)
    assert np.abs(a - a_fd).max() <= 1e-5 * np.abs(a).max()
    # and it is the walk's: 1.2 m/s, bounce acceleration 0.01 (2π 1.8)² ≈ 1.28 m/s²
    np.testing.assert_allclose(np.linalg.norm(v[:, :2], axis=1), 1.2, rtol=1e-3)
    assert 1.2 < np.abs(a[:, 2]).max() < 1.33


def test_angular_velocity_is_body_rate_of_finite_differences(spline, mid_times) -> None:
    h = 1e-5
    t = mid_times
    R = spline.pose(t).R
    R_dot = (spline.pose(t + h).R - spline.pose(t - h).R) / (2 * h)
    w_body_fd = _vee(np.transpose(R, (0, 2, 1)) @ R_dot)  # Rᵀ Ṙ = [ω_body]×
    w_world_fd = _vee(R_dot @ np.transpose(R, (0, 2, 1)))  # Ṙ Rᵀ = [ω_world]×
    w = spline.angular_velocity(t)
    scale = np.abs(w).max()
    assert np.abs(w - w_body_fd).max() <= 1e-5 * scale
    assert np.abs(w - w_world_fd).max() > 1e-3 * scale  # the conventions differ here


def test_angular_acceleration_is_derivative_of_body_rate(spline, mid_times) -> None:
    h = 1e-5
    t = mid_times
    alpha_fd = (spline.angular_velocity(t + h) - spline.angular_velocity(t - h)) / (2 * h)
    alpha = spline.angular_acceleration(t)
    assert np.abs(alpha - alpha_fd).max() <= 1e-5 * np.abs(alpha).max()


def test_constant_rate_spin_about_tilted_axis() -> None:
    # R(t) = R0 Rz(ψ̇ t): body rate (0, 0, ψ̇), world rate R0 (0, 0, ψ̇)
    rate = 0.7
    t = np.linspace(0.0, 3.0, 61)
    R0 = Rotation.from_euler("xyz", [30.0, -20.0, 10.0], degrees=True)
    rots = R0 * Rotation.from_euler("z", rate * t[:, None])
    s = PoseSpline(PoseTrajectory(t, np.zeros((t.size, 3)), rots.as_quat()))
    tq = np.linspace(0.0, 3.0, 97)
    np.testing.assert_allclose(s.angular_velocity(tq), np.tile([0, 0, rate], (97, 1)), atol=1e-9)
    np.testing.assert_allclose(s.angular_acceleration(tq), 0.0, atol=1e-8)
    np.testing.assert_allclose(
        s.pose(tq).R, (R0 * Rotation.from_euler("z", rate * tq[:, None])).as_matrix(), atol=1e-12
    )


def test_c2_across_knots(spline: PoseSpline) -> None:
    knots = spline.traj.t[5:-5:11]
    e = 1e-9
    for f in (spline.acceleration, spline.angular_acceleration):
        jump = np.abs(f(knots + e) - f(knots - e)).max()
        assert jump < 1e-5 * np.abs(f(knots)).max()


def test_not_a_knot_interpolates_a_smooth_motion_to_fourth_order() -> None:
    t = np.arange(0.0, 4.0 + 1e-9, 0.02)
    tq = np.linspace(0.0, 4.0, 1001)

    def pos(x):
        return np.c_[np.sin(1.3 * x), np.cos(2.0 * x), 0.1 * x**3 + 0.5 * x]

    q = np.tile([0.0, 0.0, 0.0, 1.0], (t.size, 1))
    s = PoseSpline(PoseTrajectory(t, pos(t), q))
    err = np.abs(s.position(tq) - pos(tq)).max(axis=1)
    # inside: ≈ 5/384 h⁴ max|p''''| = 5/384 · 1.6e-7 · 16 = 3.3e-8; a little more at the ends
    inner = (tq > 0.2) & (tq < 3.8)
    assert err[inner].max() < 5e-8
    assert err.max() < 2e-7
    # a natural spline (zero end acceleration) is far worse near the ends
    natural = CubicSpline(t, pos(t), axis=0, bc_type="natural")
    assert np.abs(natural(tq) - pos(tq)).max() > 100 * err.max()
    vel = np.c_[1.3 * np.cos(1.3 * tq), -2.0 * np.sin(2.0 * tq), 0.3 * tq**2 + 0.5]
    verr = np.abs(s.velocity(tq) - vel).max(axis=1)
    assert verr[inner].max() < 2e-6
    assert verr.max() < 5e-5


def test_times_outside_the_spline_raise(spline: PoseSpline) -> None:
    with pytest.raises(ValueError, match="outside"):
        spline.pose(np.array([spline.t0 - 1e-3]))
    with pytest.raises(ValueError, match="outside"):
        spline.velocity(np.array([spline.t0, spline.t1 + 0.01]))
    with pytest.raises(ValueError, match="outside"):
        spline.angular_velocity(np.array([np.nan]))
    # rounding of computed stamps is tolerated and clamped
    p = spline.position(np.array([spline.t1 + 1e-12]))
    np.testing.assert_allclose(p, spline.traj.positions[-1:], atol=1e-12)


def test_needs_two_poses() -> None:
    one = PoseTrajectory(np.array([0.0]), np.zeros((1, 3)), np.array([[0.0, 0.0, 0.0, 1.0]]))
    with pytest.raises(ValueError, match="at least 2"):
        PoseSpline(one)

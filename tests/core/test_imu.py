"""IMU model: analytic readings, lever arm, noise statistics and Eq. 2 retracing the walk."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from airis.core.imu import (
    GRAVITY,
    ImuData,
    ImuModel,
    integrate_imu,
    simulate_imu,
)
from airis.core.pose_spline import PoseSpline
from airis.core.trajectory import PoseTrajectory
from airis.errors import InputError
from tests.core.walks import walking_trajectory

G = 9.80665


def T_L1_I(x_i: float = -0.063, rpy_deg=(0.0, 0.0, 0.0)) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = Rotation.from_euler("xyz", rpy_deg, degrees=True).as_matrix()
    T[:3, 3] = (x_i, 0.0, -0.125)
    return T


def constant_pose_spline(rpy_deg=(0.0, 0.0, 0.0), duration: float = 5.0) -> PoseSpline:
    t = np.arange(0.0, duration + 1e-9, 0.01)
    q = np.tile(Rotation.from_euler("xyz", rpy_deg, degrees=True).as_quat(), (t.size, 1))
    return PoseSpline(PoseTrajectory(t, np.tile([1.0, 2.0, 1.9], (t.size, 1)), q))


@pytest.fixture(scope="module")
def walk() -> PoseSpline:
    return PoseSpline(walking_trajectory())


@pytest.mark.parametrize("sampling", ["interval", "instant"])
def test_stationary_level_reads_gravity_and_no_rate(sampling) -> None:
    model = ImuModel(sampling=sampling)
    imu, truth = simulate_imu(
        constant_pose_spline(), T_L1_I(), 0.0, 4.0, model, np.random.default_rng(0), noise=False
    )
    assert imu.n == (800 if sampling == "interval" else 801)
    np.testing.assert_allclose(imu.t[:3], [0.0, 0.005, 0.01], atol=1e-15)
    np.testing.assert_allclose(imu.acc, np.tile([0.0, 0.0, G], (imu.n, 1)), atol=1e-9)
    np.testing.assert_allclose(imu.gyro, 0.0, atol=1e-12)
    np.testing.assert_allclose(truth.p, np.tile([1.0 - 0.063, 2.0, 1.9 - 0.125], (imu.n, 1)))


def test_stationary_tilted_reads_rotated_gravity() -> None:
    rpy = (10.0, -20.0, 35.0)
    imu, _ = simulate_imu(
        constant_pose_spline(rpy), T_L1_I(), 0.0, 1.0, ImuModel(), np.random.default_rng(0), False
    )
    R = Rotation.from_euler("xyz", rpy, degrees=True).as_matrix()
    np.testing.assert_allclose(imu.acc, np.tile(R.T @ [0.0, 0.0, G], (imu.n, 1)), atol=1e-9)
    assert abs(np.linalg.norm(imu.acc[0]) - G) < 1e-9


def test_constant_spin_about_l1_sees_the_lever_arm() -> None:
    # L1 spins about its own vertical axis at ω; the IMU at r = (x, 0, z) circles it
    w, x = 2.0, -0.063
    t = np.arange(0.0, 3.0 + 1e-9, 0.01)
    q = Rotation.from_euler("z", w * t[:, None]).as_quat()
    s = PoseSpline(PoseTrajectory(t, np.zeros((t.size, 3)), q))
    rng = np.random.default_rng(0)
    inst, _ = simulate_imu(s, T_L1_I(x), 0.5, 2.5, ImuModel(sampling="instant"), rng, False)
    n = inst.n
    np.testing.assert_allclose(inst.acc, np.tile([-(w**2) * x, 0.0, G], (n, 1)), atol=1e-9)
    np.testing.assert_allclose(inst.gyro, np.tile([0.0, 0.0, w], (n, 1)), atol=1e-9)
    # interval sampling: Δv over [t_k, t_k+1] in the start frame, (Rz(θ) − I)(0, ωx, 0)/Δt
    model = ImuModel()
    itv, _ = simulate_imu(s, T_L1_I(x), 0.5, 2.5, model, rng, False)
    dt, th = model.dt, w * model.dt
    expected = [-w * x * math.sin(th) / dt, w * x * (math.cos(th) - 1.0) / dt, G]
    np.testing.assert_allclose(itv.acc, np.tile(expected, (itv.n, 1)), atol=1e-9)
    np.testing.assert_allclose(itv.gyro, np.tile([0.0, 0.0, w], (itv.n, 1)), atol=1e-9)


def test_instant_specific_force_matches_finite_differences(walk) -> None:
    # rotated mounting: checks R_L1_I in both the force and the rate
    T = T_L1_I(-0.063, (180.0, 0.0, 90.0))
    model = ImuModel(sampling="instant")
    imu, truth = simulate_imu(walk, T, 2.0, 3.0, model, np.random.default_rng(0), noise=False)
    h = 1e-4

    def imu_pos(tt):
        R, p = walk.pose(tt)
        return p + R @ T[:3, 3]

    a_fd = (imu_pos(imu.t + h) - 2 * imu_pos(imu.t) + imu_pos(imu.t - h)) / h**2
    a_world = np.einsum("nij,nj->ni", truth.R, imu.acc) + GRAVITY
    assert np.abs(a_world - a_fd).max() < 1e-4 * np.abs(a_fd).max()
    v_fd = (imu_pos(imu.t + h) - imu_pos(imu.t - h)) / (2 * h)
    assert np.abs(truth.v - v_fd).max() < 1e-6
    # gyro = R_L1_Iᵀ ω_L1 = body rate of R_world_I by finite differences
    R_wi = lambda tt: walk.pose(tt).R @ T[:3, :3]  # noqa: E731
    W = np.transpose(R_wi(imu.t), (0, 2, 1)) @ (R_wi(imu.t + h) - R_wi(imu.t - h)) / (2 * h)
    w_fd = 0.5 * np.c_[W[:, 2, 1] - W[:, 1, 2], W[:, 0, 2] - W[:, 2, 0], W[:, 1, 0] - W[:, 0, 1]]
    assert np.abs(imu.gyro - w_fd).max() < 1e-6
    np.testing.assert_allclose(truth.R, walk.pose(imu.t).R @ T[:3, :3], atol=1e-12)


def test_interval_samples_converge_to_instant_ones(walk) -> None:
    imu_i, _ = simulate_imu(walk, T_L1_I(), 2.0, 3.0, ImuModel(), None, noise=False)
    imu_p, _ = simulate_imu(
        walk, T_L1_I(), 2.0, 3.0, ImuModel(sampling="instant"), None, noise=False
    )
    # the interval average is the instant value at the midpoint to O(Δt²)
    n = imu_i.n
    mid_acc = 0.5 * (imu_p.acc[:n] + imu_p.acc[1 : n + 1])
    mid_gyro = 0.5 * (imu_p.gyro[:n] + imu_p.gyro[1 : n + 1])
    assert np.abs(imu_i.acc - mid_acc).max() < 0.01  # includes the ½ Δt ω × f frame term
    assert np.abs(imu_i.gyro - mid_gyro).max() < 1e-4
    assert np.abs(imu_i.acc - imu_p.acc[:n]).max() > 3 * np.abs(imu_i.acc - mid_acc).max()


def test_noise_free_imu_through_eq2_retraces_the_walk(walk) -> None:
    imu, truth = simulate_imu(walk, T_L1_I(), 1.0, 11.0, ImuModel(), None, noise=False)
    assert imu.t[-1] - imu.t[0] == pytest.approx(10.0 - 0.005)
    state = integrate_imu(imu, truth.p[0], truth.v[0], truth.R[0])
    pos_err = np.linalg.norm(state.p - truth.p, axis=1)
    assert pos_err.max() < 1e-3  # the issue: within 1 mm over 10 s
    assert np.linalg.norm(state.v - truth.v, axis=1).max() < 1e-4
    rot_err = Rotation.from_matrix(np.transpose(state.R, (0, 2, 1)) @ truth.R).magnitude()
    assert rot_err.max() < 1e-5
    # the walk really moves: 12 m travelled, bouncing and turning
    assert np.linalg.norm(truth.p[-1] - truth.p[0]) > 5.0
    assert np.ptp(imu.acc[:, 2]) > 2.0


def test_instant_samples_through_eq2_drift() -> None:
    # why the simulator reports interval increments: point samples lag the attitude
    s = PoseSpline(walking_trajectory())
    imu, truth = simulate_imu(
        s, T_L1_I(), 1.0, 11.0, ImuModel(sampling="instant"), None, noise=False
    )
    state = integrate_imu(imu, truth.p[0], truth.v[0], truth.R[0])
    assert np.linalg.norm(state.p[-1] - truth.p[-1]) > 0.01


def test_eq2_single_step_by_hand() -> None:
    dt = 0.005
    acc = np.array([[0.3, -0.2, 9.9], [0.0, 0.0, 0.0]])
    gyro = np.array([[0.1, -0.4, 0.8], [0.0, 0.0, 0.0]])
    b_a, b_w = np.array([0.01, 0.02, -0.03]), np.array([0.001, 0.0, -0.002])
    imu = ImuData(np.array([0.0, dt]), acc, gyro)
    R0 = Rotation.from_euler("xyz", [5.0, 10.0, 40.0], degrees=True)
    p0, v0 = np.array([1.0, 2.0, 3.0]), np.array([0.5, -0.1, 0.2])
    st = integrate_imu(imu, p0, v0, R0.as_matrix(), b_a, b_w)
    a_w = R0.apply(acc[0] - b_a) + GRAVITY
    np.testing.assert_allclose(st.v[1], v0 + a_w * dt, atol=1e-14)
    np.testing.assert_allclose(st.p[1], p0 + v0 * dt + 0.5 * a_w * dt**2, atol=1e-14)
    dq = np.r_[0.5 * dt * (gyro[0] - b_w), 1.0]  # [½ δt ω, 1], xyzw
    q1 = R0 * Rotation.from_quat(dq / np.linalg.norm(dq))  # q0 ⊗ δq
    np.testing.assert_allclose(st.R[1], q1.as_matrix(), atol=1e-14)


def test_biases_are_subtracted(walk) -> None:
    imu, truth = simulate_imu(walk, T_L1_I(), 1.0, 3.0, ImuModel(), None, noise=False)
    ba, bw = np.array([0.05, -0.05, 0.05]), np.full(3, math.radians(0.3))
    biased = ImuData(imu.t, imu.acc + ba, imu.gyro + bw)
    ref = integrate_imu(imu, truth.p[0], truth.v[0], truth.R[0])
    st = integrate_imu(biased, truth.p[0], truth.v[0], truth.R[0], ba, bw)
    np.testing.assert_allclose(st.p, ref.p, atol=1e-11)
    off = integrate_imu(biased, truth.p[0], truth.v[0], truth.R[0])
    assert np.linalg.norm(off.p[-1] - ref.p[-1]) > 0.05


def test_noise_and_bias_statistics() -> None:
    model = ImuModel()
    s = constant_pose_spline(duration=201.0)
    imu, truth = simulate_imu(s, T_L1_I(), 0.0, 200.0, model, np.random.default_rng(7))
    assert imu.n == 40000
    white_a = imu.acc - truth.acc - truth.bias_acc
    white_g = imu.gyro - truth.gyro - truth.bias_gyro
    # σ_d = density · √rate, per axis, within 5 %
    np.testing.assert_allclose(white_a.std(axis=0), 0.02 * math.sqrt(200.0), rtol=0.05)
    np.testing.assert_allclose(white_g.std(axis=0), 0.002 * math.sqrt(200.0), rtol=0.05)
    np.testing.assert_allclose(white_a.mean(axis=0), 0.0, atol=4 * 0.283 / 200)
    # random-walk increments: density · √Δt
    np.testing.assert_allclose(
        np.diff(truth.bias_acc, axis=0).std(axis=0), 5e-4 * math.sqrt(0.005), rtol=0.05
    )
    np.testing.assert_allclose(
        np.diff(truth.bias_gyro, axis=0).std(axis=0), 2e-5 * math.sqrt(0.005), rtol=0.05
    )
    # initial biases: the magnitudes per axis, random signs
    np.testing.assert_allclose(np.abs(truth.bias_acc[0]), 0.05, rtol=1e-12)
    np.testing.assert_allclose(np.abs(truth.bias_gyro[0]), math.radians(0.3), rtol=1e-12)
    # seeded: same seed, same data; other seed, other data
    again, _ = simulate_imu(s, T_L1_I(), 0.0, 200.0, model, np.random.default_rng(7))
    np.testing.assert_array_equal(again.acc, imu.acc)
    other, _ = simulate_imu(s, T_L1_I(), 0.0, 200.0, model, np.random.default_rng(8))
    assert np.abs(other.acc - imu.acc).max() > 0.1


def test_model_validation() -> None:
    with pytest.raises(InputError, match="rate_hz"):
        ImuModel(rate_hz=0.0)
    with pytest.raises(InputError, match="acc_noise"):
        ImuModel(acc_noise=-1.0)
    with pytest.raises(InputError, match="sampling"):
        ImuModel(sampling="midpoint")
    with pytest.raises(ValueError, match="strictly increasing"):
        ImuData(np.array([0.0, 0.0]), np.zeros((2, 3)), np.zeros((2, 3)))
    with pytest.raises(ValueError, match="outside"):
        simulate_imu(constant_pose_spline(), T_L1_I(), 0.0, 9.0, ImuModel(), None, False)

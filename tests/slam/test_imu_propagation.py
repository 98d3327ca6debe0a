"""Eq. 2 propagation, the in-segment pose for deskew, and the initial alignment."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from airis.slam.imu_propagation import (
    GRAVITY,
    ImuState,
    imu_segments,
    initial_alignment,
    propagate,
    so3_exp,
)

DT = 0.005


def imu(t, acc, gyro):
    return SimpleNamespace(t=np.asarray(t), acc=np.asarray(acc), gyro=np.asarray(gyro))


def start_state(t=0.0, ba=(0, 0, 0), bg=(0, 0, 0), v=(0, 0, 0)):
    return ImuState(t, np.eye(3), np.zeros(3), np.asarray(v, float), np.asarray(ba), np.asarray(bg))


def reference_integrate(state, t, acc, gyro, t_end):
    """An independent loop over samples (scipy rotations), zero-order hold."""
    R, p, v = Rotation.from_matrix(state.R), state.p.copy(), state.v.copy()
    bounds = np.concatenate([[state.t], t[(t > state.t) & (t < t_end)], [t_end]])
    for k in range(len(bounds) - 1):
        d = bounds[k + 1] - bounds[k]
        i = max(np.searchsorted(t, bounds[k], side="right") - 1, 0)
        a = R.apply(acc[i] - state.ba) + GRAVITY
        p = p + v * d + 0.5 * a * d * d
        v = v + a * d
        R = R * Rotation.from_rotvec((gyro[i] - state.bg) * d)
    return R.as_matrix(), p, v


def test_so3_exp_matches_scipy():
    w = np.random.default_rng(0).normal(0, 1, (50, 3))
    w[0] = 0
    w[1] = [1e-9, 0, 0]
    assert np.allclose(so3_exp(w), Rotation.from_rotvec(w).as_matrix(), atol=1e-14)


def test_propagate_equals_independent_loop():
    rng = np.random.default_rng(1)
    t = 0.003 + np.arange(40) * DT + rng.uniform(-1e-4, 1e-4, 40)
    acc = rng.normal(0, 2, (40, 3)) + np.array([0, 0, 9.8])
    gyro = rng.normal(0, 0.7, (40, 3))
    s = start_state(0.0107, ba=(0.05, -0.02, 0.1), bg=(0.01, 0.0, -0.02), v=(1.0, 0.2, 0.0))
    tr = propagate(s, imu(t, acc, gyro), 0.1801)
    R, p, v = reference_integrate(s, t, acc, gyro, 0.1801)
    assert tr.t[0] == s.t and tr.t[-1] == 0.1801
    assert np.allclose(tr.R[-1], R, atol=1e-12)
    assert np.allclose(tr.p[-1], p, atol=1e-12)
    assert np.allclose(tr.v[-1], v, atol=1e-12)
    # intermediate boundaries are the sample times
    assert np.allclose(tr.t[1:-1], t[(t > s.t) & (t < 0.1801)], atol=1e-12)


def _circle_error(dt: float) -> float:
    V, W = 1.2, 0.2
    t = np.arange(0, 10 + 1e-9, dt)
    acc = np.tile([0.0, V * W, 9.80665], (len(t), 1))
    gyro = np.tile([0.0, 0.0, W], (len(t), 1))
    tr = propagate(start_state(v=(V, 0, 0)), imu(t, acc, gyro), 10.0)
    r, ang = V / W, W * tr.t
    p_true = np.stack([r * np.sin(ang), r * (1 - np.cos(ang)), 0 * ang], 1)
    assert np.allclose(tr.R[-1], Rotation.from_euler("z", W * 10).as_matrix(), atol=1e-12)
    return float(np.abs(tr.p - p_true).max())


def test_circle_converges_first_order():
    """Constant yaw rate Ω at speed V: the body specific force (0, VΩ, g) is constant, and Eq. 2
    (world acceleration held at R_k a over each step) converges to the circle at order 1."""
    e1, e2 = _circle_error(DT), _circle_error(DT / 2)
    assert e1 < 6e-3
    assert e1 / e2 == pytest.approx(2.0, rel=0.05)


def test_pose_at_is_exact_inside_segments():
    rng = np.random.default_rng(2)
    t = np.arange(20) * DT
    acc = rng.normal(0, 1, (20, 3)) + np.array([0, 0, 9.8])
    gyro = rng.normal(0, 0.5, (20, 3))
    s = start_state(0.0, ba=(0.1, 0, 0), bg=(0, 0.01, 0))
    data = imu(t, acc, gyro)
    tr = propagate(s, data, 0.1)
    query = np.array([0.0, 0.0012, 0.0173, 0.05, 0.0999, 0.1])
    T = tr.pose_at(query)
    for q, Tq in zip(query, T, strict=True):
        end = propagate(s, data, q)
        assert np.allclose(Tq[:3, :3], end.R[-1], atol=1e-12)
        assert np.allclose(Tq[:3, 3], end.p[-1], atol=1e-12)
    # a rigidly attached frame
    T_I_X = np.eye(4)
    T_I_X[:3, 3] = [0.063, 0, 0.125]
    assert np.allclose(tr.pose_at(query, T_I_X), T @ T_I_X)


def test_first_order_quaternion_is_close_but_not_equal():
    t = np.arange(200) * DT
    gyro = np.tile([0.3, -0.2, 0.5], (200, 1))
    acc = np.tile([0, 0, 9.80665], (200, 1))
    exact = propagate(start_state(), imu(t, acc, gyro), 1.0)
    first = propagate(start_state(), imu(t, acc, gyro), 1.0, first_order=True)
    d = Rotation.from_matrix(exact.R[-1].T @ first.R[-1]).magnitude()
    # per step the angle is 2 atan(θ/2) = θ - θ³/12: 200 steps at θ = 3.1e-3 -> 5e-7 rad
    theta = np.linalg.norm(gyro[0]) * DT
    assert d == pytest.approx(200 * theta**3 / 12, rel=0.02)


def test_segments():
    t = np.array([0.0, 0.01, 0.02, 0.03])
    idx, dt = imu_segments(t, 0.005, 0.025)
    assert idx.tolist() == [0, 1, 2] and np.allclose(dt, [0.005, 0.01, 0.005])
    idx, dt = imu_segments(t, 0.01, 0.02)
    assert idx.tolist() == [1] and np.allclose(dt, [0.01])
    idx, dt = imu_segments(t, -0.01, 0.005)  # before the first sample: it holds
    assert idx.tolist() == [0, 0] and np.allclose(dt, [0.01, 0.005])
    assert len(imu_segments(t, 0.02, 0.02)[0]) == 0
    idx, dt = imu_segments(t, 0.03, 0.05)  # after the last: it holds
    assert idx.tolist() == [3] and np.allclose(dt, [0.02])


def _static_imu(rng, roll, pitch, bg, n=400):
    R = Rotation.from_euler("xyz", [roll, pitch, 0.7])  # yaw is unobservable
    f = R.inv().apply([0, 0, 9.80665])
    acc = f + rng.normal(0, 0.02 * np.sqrt(200), (n, 3))
    gyro = np.asarray(bg) + rng.normal(0, 0.002 * np.sqrt(200), (n, 3))
    return np.arange(n) * DT, acc, gyro


def test_initial_alignment_static():
    rng = np.random.default_rng(3)
    roll, pitch, bg = np.deg2rad(3.0), np.deg2rad(-2.0), np.deg2rad([0.3, -0.2, 0.1])
    t, acc, gyro = _static_imu(rng, roll, pitch, bg)
    al = initial_alignment(imu(t, acc, gyro), 2.0)
    assert al.is_static
    r, p, y = Rotation.from_matrix(al.R_W_I).as_euler("xyz")
    # 400 samples of 0.28 m/s² noise: tilt error ~ 0.014 / 9.8 rad = 0.08°
    assert abs(r - roll) < np.deg2rad(0.25) and abs(p - pitch) < np.deg2rad(0.25)
    assert abs(y) < 1e-12
    # mean gyro: 0.028 rad/s / sqrt(400) = 1.4e-3 rad/s per axis
    assert np.abs(al.bg - bg).max() < 4.5e-3
    # gravity is explained: R f = (0, 0, |f|)
    f = al.R_W_I @ acc.mean(axis=0)
    assert np.allclose(f[:2], 0, atol=1e-9)


def test_initial_alignment_moving():
    rng = np.random.default_rng(4)
    t, acc, gyro = _static_imu(rng, 0.0, 0.0, [0, 0, 0])
    acc = acc + 1.3 * np.sin(2 * np.pi * 1.8 * t)[:, None] * [0, 0, 1]
    gyro = gyro + 0.3 * np.sin(2 * np.pi * 0.9 * t)[:, None] * [1, 0, 0]
    al = initial_alignment(imu(t, acc, gyro), 2.0)
    assert not al.is_static
    assert al.t_end <= 0.2 + 1e-9
    assert np.all(al.bg == 0)

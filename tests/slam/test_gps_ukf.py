"""The UKF of ``--gps ukf``: equal to a linear Kalman filter on linear models; a biased walk."""

from __future__ import annotations

import numpy as np
import pytest

from airis.errors import InputError
from airis.slam.gps_ukf import GpsUkf, Ukf, UkfParams, merwe_weights


def test_merwe_weights():
    for p in (UkfParams(), UkfParams(alpha=0.5, beta=2.0, kappa=1.0)):
        wm, wc, lam = merwe_weights(6, p)
        assert wm.sum() == pytest.approx(1.0, abs=1e-9)
        assert lam == pytest.approx(p.alpha**2 * (6 + p.kappa) - 6)
        assert wc[0] - wm[0] == pytest.approx(1 - p.alpha**2 + p.beta)
    with pytest.raises(InputError, match="alpha"):
        UkfParams(alpha=0.0)


def test_unscented_transform_exact_for_linear_map():
    rng = np.random.default_rng(0)
    A = rng.normal(size=(6, 6))
    L = rng.normal(size=(6, 6))
    P = L @ L.T + np.eye(6)
    u = Ukf(rng.normal(size=6) * 100, P)
    x0 = u.x.copy()
    u.predict(lambda x: A @ x, np.zeros((6, 6)))
    assert np.allclose(u.x, A @ x0, atol=1e-9 * np.abs(A @ x0).max())
    assert np.allclose(u.P, A @ P @ A.T, rtol=1e-9, atol=1e-9)


def kf_predict(x, P, F, u, Q):
    return F @ x + u, F @ P @ F.T + Q


def kf_update(x, P, z, H, R):
    S = H @ P @ H.T + R
    K = P @ H.T @ np.linalg.inv(S)
    IKH = np.eye(len(x)) - K @ H
    return x + K @ (z - H @ x), IKH @ P @ IKH.T + K @ R @ K.T  # Joseph form


@pytest.mark.parametrize("mode", ["kinematic", "increment"])
def test_ukf_equals_linear_kf(mode):
    rng = np.random.default_rng(1)
    g = GpsUkf([10.0, -5.0, 2.0], [1.0, 0.2, 0.0], sigma_p0=2.0, sigma_v0=0.5, accel_noise=0.3)
    x, P = g.x.copy(), g.P.copy()
    H = np.hstack([np.eye(3), np.zeros((3, 3))])
    dt = 0.2
    for k in range(50):
        if mode == "kinematic":
            a = rng.normal(0, 0.5, 3)
            g.predict(dt, a)
            F = np.eye(6)
            F[:3, 3:] = np.eye(3) * dt
            u = np.r_[0.5 * a * dt * dt, a * dt]
            q = 0.3**2 * np.array([[dt**3 / 3, dt**2 / 2], [dt**2 / 2, dt]])
            x, P = kf_predict(x, P, F, u, np.kron(q, np.eye(3)))
        else:
            dp, dv = rng.normal(0, 0.3, 3), rng.normal(0, 0.05, 3)
            Q = np.r_[[0.01] * 3, [0.001] * 3]
            g.predict_increment(dp, dv, Q)
            x, P = kf_predict(x, P, np.eye(6), np.r_[dp, dv], np.diag(Q))
        if k % 2 == 0:
            z = x[:3] + rng.normal(0, 1.2, 3)
            R = np.diag([1.44, 1.44, 6.25])
            g.update_gps(z, np.diag(R))
            x, P = kf_update(x, P, z, H, R)
        assert np.allclose(g.x, x, atol=1e-9)
        assert np.allclose(g.P, P, atol=1e-9)


def _walk(bias: bool, seed: int, steps: int = 600):
    """A straight 1.2 m/s walk; odometry increments at 5 Hz, GPS (σ 1.2 / 2.5 m) every step."""
    rng = np.random.default_rng(seed)
    dt, sig_odo = 0.2, 0.02
    v = np.array([1.2, 0.0, 0.0])
    g = GpsUkf([0.0, 0.0, 0.0], v, sigma_p0=1.0, sigma_v0=0.1)
    p_true, p_odo = np.zeros(3), np.zeros(3)
    sig_gps = np.array([1.2, 1.2, 2.5])
    err, std, nees = [], [], []
    for _ in range(steps):
        p_true = p_true + v * dt
        dp = v * dt + rng.normal(0, sig_odo, 3)
        if bias:  # 5 % scale error and a lateral drift of 2 cm/s
            dp = dp * 1.05 + np.array([0, 0.02, 0]) * dt
        p_odo = p_odo + dp
        g.predict_increment(dp, None, [sig_odo**2] * 3)
        g.update_gps(p_true + rng.normal(0, sig_gps), sig_gps**2)
        e = g.x[:3] - p_true
        err.append(e)
        std.append(np.sqrt(np.diag(g.P)[:3]))
        nees.append(e @ np.linalg.solve(g.P[:3, :3], e))
    return np.array(err), np.array(std), np.array(nees), p_odo - p_true


def test_ukf_consistent_on_unbiased_walk():
    _, std, _, _ = _walk(False, 2)
    # the covariance settles (steady state) well below the fix's sigma
    assert np.allclose(std[-1], std[-100], rtol=1e-3)
    assert np.all(std[-1] < [1.2, 1.2, 2.5]) and np.all(std[-1] < std[0])
    # NEES of a consistent 3-D estimate averages 3 (Monte Carlo over independent runs: the
    # steady-state errors of one run are correlated over ~60 steps)
    final = np.array([_walk(False, 100 + s, steps=150)[2][-1] for s in range(40)])
    assert 2.0 < final.mean() < 4.0


def test_ukf_pulls_biased_odometry_to_gps():
    err, std, _, odo_err = _walk(True, 3)
    assert np.linalg.norm(odo_err) > 6.0  # odometry alone drifts (5 % of 144 m)
    # the filter stays tied to GPS: the last 20 s stay within 3 sigma of the fixes
    assert np.abs(err[-100:, :2]).max() < 1.5
    # steady-state lag of a random-walk filter behind a constant increment bias b: b (1 - K) / K
    P_prior = std[-1, :2] ** 2 + 0.02**2
    K = P_prior / (P_prior + 1.44)
    b = np.array([0.05 * 1.2 * 0.2, 0.02 * 0.2])
    assert np.allclose(err[-300:, :2].mean(axis=0), b * (1 - K) / K, rtol=0.3, atol=0.05)
    p, P = GpsUkf([1.0, 2.0, 3.0]).position_prior()
    assert np.allclose(p, [1, 2, 3]) and P.shape == (3, 3)

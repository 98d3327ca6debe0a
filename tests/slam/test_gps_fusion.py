"""GPS factor mode: the covariance gate and the 4-DOF local-to-ENU alignment."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import least_squares

from airis.errors import InputError
from airis.slam.gps_fusion import EnuAligner, GpsGate, align_yaw_translation


def loop_positions(n: int) -> np.ndarray:
    """Local positions around a 70 x 40 m block with a little height change."""
    s = np.linspace(0, 1, n, endpoint=False)
    ang = 2 * np.pi * s
    return np.stack([35 * np.cos(ang), 20 * np.sin(ang), 0.5 * np.sin(3 * ang)], axis=1)


def transform(yaw, t, q):
    c, s = np.cos(yaw), np.sin(yaw)
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    return q @ R.T + t


YAW, T = np.deg2rad(37.0), np.array([120.0, -45.0, 3.0])


def test_alignment_exact_without_noise():
    q = loop_positions(50)
    al = align_yaw_translation(q, transform(YAW, T, q))
    assert al.yaw == pytest.approx(YAW, abs=1e-12)
    assert np.allclose(al.t, T, atol=1e-10) and al.rms < 1e-10
    Ta = al.T_enu_local
    assert np.allclose(Ta[:3, :3] @ q[3] + Ta[:3, 3], transform(YAW, T, q)[3])


def test_alignment_recovers_yaw_and_translation_from_noisy_fixes():
    rng = np.random.default_rng(0)
    q = loop_positions(5000)
    sig = np.array([1.2, 1.2, 2.5])
    y = transform(YAW, T, q) + rng.normal(0, sig, q.shape)
    al = align_yaw_translation(q, y, np.tile(sig**2, (len(q), 1)))
    assert abs(np.rad2deg(al.yaw - YAW)) < 0.2
    assert np.abs(al.t - T).max() < 0.05
    assert al.rms == pytest.approx(np.sqrt(np.sum(sig**2)), rel=0.05)


def test_alignment_is_the_weighted_least_squares_minimum():
    """Heteroscedastic fixes: the closed form equals scipy's least_squares on the same cost."""
    rng = np.random.default_rng(1)
    q = loop_positions(200)
    sh = rng.uniform(0.5, 3.0, len(q))
    sz = rng.uniform(1.0, 4.0, len(q))
    var = np.stack([sh**2, sh**2, sz**2], 1)
    y = transform(YAW, T, q) + rng.normal(0, 1, q.shape) * np.sqrt(var)
    al = align_yaw_translation(q, y, var)

    def resid(x):
        return ((transform(x[0], x[1:], q) - y) / np.sqrt(var)).ravel()

    ref = least_squares(resid, np.zeros(4), xtol=1e-15, ftol=1e-15, gtol=1e-15).x
    assert al.yaw == pytest.approx(ref[0], abs=1e-8)
    assert np.allclose(al.t, ref[1:], atol=1e-6)


def test_aligner_waits_for_travel():
    rng = np.random.default_rng(2)
    al = EnuAligner(align_min_distance=10.0)
    q = np.stack([np.linspace(0, 20, 101), np.zeros(101), np.zeros(101)], 1)
    y = transform(YAW, T, q) + rng.normal(0, 0.05, q.shape)
    for i in range(len(q)):
        al.add(q[i], y[i], [0.0025] * 3)
        if q[i, 0] < 10.0 - 1e-9:
            assert not al.ready and al.solve() is None
    assert al.ready and al.travel == pytest.approx(20.0)
    res = al.solve()
    assert abs(np.rad2deg(res.yaw - YAW)) < 0.2 and res.n == 101
    with pytest.raises(InputError):
        al.add(q[0], y[0], [0.0, 1, 1])
    with pytest.raises(InputError):
        EnuAligner(align_min_distance=0.0)


def test_gate():
    fix = [1.44, 1.44, 6.25]
    assert GpsGate().accept(np.diag([2.0, 1.0, 0.1]), fix)
    assert not GpsGate().accept(np.diag([1.0, 1.0, 100.0]), fix)  # vertical ignored
    assert GpsGate(axes="all").accept(np.diag([1.0, 1.0, 100.0]), fix)
    assert not GpsGate(enabled=False).accept(np.eye(3) * 100, fix)
    assert GpsGate().accept(np.eye(3) * 2, np.diag(fix))
    with pytest.raises(InputError, match="axes"):
        GpsGate(axes="vertical")

"""WGS84 geodesy against independent formulas, and the GNSS receiver's error statistics."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from airis.core.gnss import (
    WGS84_A,
    WGS84_E2,
    WGS84_F,
    GnssModel,
    ecef_to_enu_rotation,
    ecef_to_lla,
    enu_to_lla,
    lla_to_ecef,
    lla_to_enu,
    simulate_gnss,
)
from airis.core.pose_spline import PoseSpline
from airis.core.trajectory import PoseTrajectory
from airis.errors import InputError

B = 6356752.314245179  # WGS84 semi-minor axis [m] (NIMA TR8350.2)
ORIGIN = np.array([48.137154, 11.576124, 519.0])


def _random_lla(n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.c_[rng.uniform(-90, 90, n), rng.uniform(-180, 180, n), rng.uniform(-500, 9000, n)]


def _ecef_reference(lla: np.ndarray) -> np.ndarray:
    # parametric (reduced) latitude β, tan β = (1 − f) tan φ: the ellipsoid point is
    # (a cos β cos λ, a cos β sin λ, b sin β); then h along the normal (cos φ cos λ, ...)
    phi, lam, h = np.radians(lla[:, 0]), np.radians(lla[:, 1]), lla[:, 2]
    beta = np.arctan2((1 - WGS84_F) * np.sin(phi), np.cos(phi))
    surf = np.c_[
        WGS84_A * np.cos(beta) * np.cos(lam), WGS84_A * np.cos(beta) * np.sin(lam), B * np.sin(beta)
    ]
    normal = np.c_[np.cos(phi) * np.cos(lam), np.cos(phi) * np.sin(lam), np.sin(phi)]
    return surf + h[:, None] * normal


def test_ecef_of_known_points() -> None:
    lla = np.array([[0.0, 0.0, 0.0], [90.0, 0.0, 0.0], [0.0, 90.0, 0.0], [-90.0, 33.0, 100.0]])
    expected = np.array(
        [[WGS84_A, 0.0, 0.0], [0.0, 0.0, B], [0.0, WGS84_A, 0.0], [0.0, 0.0, -(B + 100.0)]]
    )
    np.testing.assert_allclose(lla_to_ecef(lla), expected, rtol=0, atol=1e-8)
    assert WGS84_E2 == pytest.approx(0.00669437999014, abs=1e-14)


def test_ecef_matches_the_parametric_latitude_formula() -> None:
    lla = _random_lla(20000)
    np.testing.assert_allclose(lla_to_ecef(lla), _ecef_reference(lla), rtol=0, atol=1e-8)


def test_lla_ecef_round_trip() -> None:
    lla = _random_lla(100000, seed=1)
    ecef = lla_to_ecef(lla)
    back = ecef_to_lla(ecef)
    # in metres: latitude and height to nanometres, longitude wrapped
    assert np.abs(back[:, 0] - lla[:, 0]).max() * math.radians(1.0) * WGS84_A < 5e-9
    assert np.abs(back[:, 2] - lla[:, 2]).max() < 5e-9
    dlon = (back[:, 1] - lla[:, 1] + 180.0) % 360.0 - 180.0
    assert np.abs(dlon * np.cos(np.radians(lla[:, 0]))).max() * math.radians(1) * WGS84_A < 5e-9
    assert np.abs(lla_to_ecef(back) - ecef).max() < 5e-9
    # vectorized over any leading shape, and the poles
    assert ecef_to_lla(ecef.reshape(10, 10000, 3)).shape == (10, 10000, 3)
    pole = ecef_to_lla(np.array([0.0, 0.0, B + 50.0]))
    np.testing.assert_allclose(pole[[0, 2]], [90.0, 50.0], atol=1e-9)


def test_enu_round_trip_and_rotation() -> None:
    rng = np.random.default_rng(2)
    enu = np.c_[rng.uniform(-5000, 5000, (50000, 2)), rng.uniform(-100, 300, 50000)]
    back = lla_to_enu(enu_to_lla(enu, ORIGIN), ORIGIN)
    # exact to the rounding of latitude/longitude in degrees (7e-15° ≈ 0.8 nm here)
    assert np.abs(back - enu).max() < 1e-9
    lla = enu_to_lla(enu, ORIGIN)
    again = enu_to_lla(lla_to_enu(lla, ORIGIN), ORIGIN)
    assert np.abs(again[:, :2] - lla[:, :2]).max() < 1e-13  # degrees (≈ 1e-8 m)
    assert np.abs(again[:, 2] - lla[:, 2]).max() < 1e-11
    R = ecef_to_enu_rotation(ORIGIN)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-15)
    assert np.linalg.det(R) == pytest.approx(1.0)
    np.testing.assert_allclose(lla_to_enu(ORIGIN, ORIGIN), 0.0, atol=0)
    up = lla_to_enu(ORIGIN + np.array([0.0, 0.0, 100.0]), ORIGIN)
    np.testing.assert_allclose(up, [0.0, 0.0, 100.0], atol=1e-12)


def test_enu_equals_rotated_ecef_difference() -> None:
    # the cancellation-free ENU against the textbook R_enu_ecef (x − x0), anywhere on Earth
    for origin in (ORIGIN, np.array([-33.9, 151.2, 20.0]), np.array([89.99, -45.0, 3000.0])):
        lla = _random_lla(20000, seed=5)
        ref = (lla_to_ecef(lla) - lla_to_ecef(origin)) @ ecef_to_enu_rotation(origin).T
        np.testing.assert_allclose(lla_to_enu(lla, origin), ref, rtol=0, atol=2e-8)
        back = lla_to_enu(enu_to_lla(ref, origin), origin)
        np.testing.assert_allclose(back, ref, rtol=0, atol=3e-8)


def test_enu_of_known_points() -> None:
    o = np.zeros(3)
    # a quarter turn east on the equator: ECEF (0, a, 0) − (a, 0, 0)
    np.testing.assert_allclose(lla_to_enu([0.0, 90.0, 0.0], o), [WGS84_A, 0, -WGS84_A], atol=1e-8)
    # the north pole seen from (0, 0): ECEF (0, 0, b) − (a, 0, 0)
    np.testing.assert_allclose(lla_to_enu([90.0, 0.0, 0.0], o), [0.0, B, -WGS84_A], atol=1e-8)
    # 1° of latitude at the equator: the chord is a little shorter than the meridian arc
    # 110 574.3 m (arc − chord ≈ arc · θ²/24 ≈ 1.4 m)
    chord = np.linalg.norm(lla_to_enu([1.0, 0.0, 0.0], o))
    assert 110572.0 < chord < 110574.3


def test_enu_small_steps_follow_the_radii_of_curvature() -> None:
    phi = math.radians(ORIGIN[0])
    w = math.sqrt(1 - WGS84_E2 * math.sin(phi) ** 2)
    M = WGS84_A * (1 - WGS84_E2) / w**3  # meridian radius
    N = WGS84_A / w  # prime-vertical radius
    h = ORIGIN[2]
    d = 1e-5  # degrees (≈ 1 m)
    north = lla_to_enu(ORIGIN + np.array([d, 0.0, 0.0]), ORIGIN)
    east = lla_to_enu(ORIGIN + np.array([0.0, d, 0.0]), ORIGIN)
    np.testing.assert_allclose(north[1], (M + h) * math.radians(d), rtol=1e-6)
    np.testing.assert_allclose(east[0], (N + h) * math.cos(phi) * math.radians(d), rtol=1e-6)
    assert abs(north[0]) < 1e-8 and abs(east[1]) < 1e-6


def _circle_spline(duration: float) -> PoseSpline:
    t = np.arange(0.0, duration + 1e-9, 1.0)
    yaw = 2 * np.pi * t / 120.0
    p = np.c_[30 * np.cos(yaw), 30 * np.sin(yaw), np.full(t.size, 1.9)]
    q = Rotation.from_euler("z", yaw[:, None] + np.pi / 2).as_quat()
    return PoseSpline(PoseTrajectory(t, p, q))


def test_noise_free_fixes_are_the_antenna_positions() -> None:
    s = _circle_spline(60.0)
    antenna = np.array([0.1, -0.2, 0.3])
    fixes = simulate_gnss(s, 1.0, 11.0, ORIGIN, GnssModel(), None, antenna, noise=False)
    assert fixes.n == 51
    np.testing.assert_allclose(np.diff(fixes.t), 0.2, atol=1e-12)
    R, p = s.pose(fixes.t)
    np.testing.assert_allclose(lla_to_enu(fixes.lla, ORIGIN), p + R @ antenna, atol=1e-8)
    np.testing.assert_allclose(fixes.var_enu, np.tile([1.44, 1.44, 6.25], (51, 1)))


def test_error_model_parts() -> None:
    model = GnssModel()
    err = model.sample_errors(500_000, np.random.default_rng(3))  # 100 000 s = 3333 τ
    np.testing.assert_allclose(err.white.std(axis=0), [1.2, 1.2, 2.5], rtol=0.01)
    np.testing.assert_allclose(err.bias.std(axis=0), 0.5, rtol=0.10)
    b = err.bias
    lag1 = (b[1:] * b[:-1]).mean(axis=0) / (b * b).mean(axis=0)
    np.testing.assert_allclose(lag1, math.exp(-0.2 / 30.0), atol=2e-4)
    lag150 = (b[150:] * b[:-150]).mean(axis=0) / (b * b).mean(axis=0)  # one τ
    np.testing.assert_allclose(lag150, math.exp(-1.0), atol=0.05)
    # the bias moves by √(1 − φ²) σ_b per fix
    np.testing.assert_allclose(
        np.diff(b, axis=0).std(axis=0), 0.5 * math.sqrt(2 * (1 - model.phi)), rtol=0.01
    )


def test_fix_errors_match_sigma() -> None:
    model = GnssModel()
    duration = 7200.0  # two hours of fixes (36 000)
    s = _circle_spline(duration)
    fixes = simulate_gnss(s, 0.0, duration, ORIGIN, model, np.random.default_rng(4))
    err = lla_to_enu(fixes.lla, ORIGIN) - s.position(fixes.t)
    parts = model.sample_errors(fixes.n, np.random.default_rng(4))
    np.testing.assert_allclose(err, parts.white + parts.bias, atol=1e-7)
    sigma = np.array([1.2, 1.2, 2.5])
    # the issue: error std within 10 % of σ; total error includes the GM bias
    np.testing.assert_allclose(err.std(axis=0), np.hypot(sigma, 0.5), rtol=0.10)
    # σ itself from the fixes alone: var(Δe) = 2σ² + 2σ_b²(1 − φ) ≈ 2σ²
    np.testing.assert_allclose(np.diff(err, axis=0).std(axis=0) / math.sqrt(2), sigma, rtol=0.10)
    # and the white part alone
    np.testing.assert_allclose((err - parts.bias).std(axis=0), sigma, rtol=0.03)


def test_model_validation() -> None:
    with pytest.raises(InputError, match="sigma_h"):
        GnssModel(sigma_h=-1.0)
    with pytest.raises(InputError, match="bias_tau"):
        GnssModel(bias_tau=0.0)
    with pytest.raises(ValueError, match="shape"):
        lla_to_ecef(np.zeros(2))

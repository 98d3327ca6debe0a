"""Tests of airis.painting.workspace (paper 04, Eq. 13).

References: the paper's numbers (θ = −0.54 rad, radius 727 mm, height 602 mm; ERRATA 04:
−0.543 rad, 727.6 mm, 602.4 mm), a numerical maximization of Eq. 13, random inscribed
cylinders (none larger), the classic symmetric optimum ``V = 4πr³/(3√3)``, and the
analytic IK of airis.painting.ik.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from airis.errors import InfeasibleError, InputError
from airis.painting import ik, nine_axis
from airis.painting.workspace import (
    Cylinder,
    in_recommended,
    platform_height_range,
    targets_in_recommended,
    workspace_cylinder,
)

R = 850.0
C = 163.0


def eq13(theta: float, r: float = R, c: float = C) -> float:
    return math.pi * (r * math.cos(theta)) ** 2 * (c - r * math.sin(theta))


def sample_in_cylinder(cyl: Cylinder, n: int, rng: np.random.Generator) -> np.ndarray:
    """Points (n, 3) uniformly in the cylinder, in the platform frame [mm]."""
    rho = cyl.radius * np.sqrt(rng.uniform(0.0, 1.0, n))
    ph = rng.uniform(-math.pi, math.pi, n)
    s = rng.uniform(cyl.top_offset - cyl.height, cyl.top_offset, n)
    return cyl.centre_platform + np.c_[rho * np.cos(ph), rho * np.sin(ph), s]


def test_paper_oracle():
    cyl = workspace_cylinder(850.0)
    assert cyl.theta == pytest.approx(-0.543, abs=1e-3)
    assert cyl.radius == pytest.approx(727.6, abs=1.0)
    assert cyl.height == pytest.approx(602.4, abs=1.0)
    assert cyl.radius == pytest.approx(R * math.cos(cyl.theta))
    assert cyl.height == pytest.approx(C - R * math.sin(cyl.theta))
    assert cyl.volume == pytest.approx(eq13(cyl.theta))


def test_matches_numerical_maximum_of_eq13():
    res = minimize_scalar(lambda t: -eq13(t), bounds=(-math.pi / 2, 0.0), method="bounded",
                          options={"xatol": 1e-10})  # fmt: skip
    cyl = workspace_cylinder()
    assert cyl.theta == pytest.approx(res.x, abs=1e-6)
    assert cyl.volume == pytest.approx(-res.fun, rel=1e-12)


def test_placement_in_base_and_platform_frames():
    cyl = workspace_cylinder()
    # Ball centred on the shoulder, d1 along joint 1's axis; the arm hangs (Rot(x, π)).
    assert cyl.centre_base == (0.0, 0.0, nine_axis.TABLE1_DH.rows[0].d)
    assert np.allclose(cyl.centre_platform, [0.0, 0.0, -89.2])
    assert np.allclose(cyl.axis_platform, [0.0, 0.0, 1.0])
    assert np.allclose(cyl.centre_platform, nine_axis.shoulder_position())


def test_cylinder_inside_reach_ball_and_below_top_plane():
    cyl = workspace_cylinder()
    rng = np.random.default_rng(0)
    pts = sample_in_cylinder(cyl, 20000, rng)
    v = pts - cyl.centre_platform
    assert np.linalg.norm(v, axis=1).max() <= R + 1e-9
    assert v[:, 2].max() <= C + 1e-9
    # The bottom rim touches the ball, the top face lies inside it.
    rim_bottom = np.hypot(cyl.radius, cyl.top_offset - cyl.height)
    assert rim_bottom == pytest.approx(R, rel=1e-12)
    assert np.hypot(cyl.radius, cyl.top_offset) < R
    assert in_recommended(pts, cyl, np.zeros(3)).all()


def test_random_inscribed_cylinders_are_not_larger():
    """Vertical cylinders (any axis position) inside the ball and below the plane."""
    cyl = workspace_cylinder()
    rng = np.random.default_rng(1)
    n = 200000
    off = rng.uniform(0.0, R, n) * rng.uniform(0.0, 1.0, n)  # axis distance from the centre
    bottom = rng.uniform(-R, C, n)
    top = rng.uniform(bottom, C)
    # Largest radius with both faces' far rims inside the ball.
    far = np.maximum(np.abs(bottom), np.abs(top))
    rad = np.sqrt(np.maximum(R**2 - far**2, 0.0)) - off
    ok = rad > 0
    vol = math.pi * rad[ok] ** 2 * (top - bottom)[ok]
    assert vol.max() <= cyl.volume * (1.0 + 1e-12)
    assert vol.max() >= 0.95 * cyl.volume  # the sampling gets near the optimum


def test_symmetric_regime_and_invalid_inputs():
    # A plane that does not bind: the classic inscribed cylinder, half-height r/√3.
    cyl = workspace_cylinder(R, top_offset=2 * R)
    assert cyl.height == pytest.approx(2 * R / math.sqrt(3))
    assert cyl.volume == pytest.approx(4 * math.pi * R**3 / (3 * math.sqrt(3)))
    # A plane between r/√5 and r/√3 binds with both rims on the ball.
    c = 0.5 * R
    cyl = workspace_cylinder(R, top_offset=c)
    assert cyl.top_offset == pytest.approx(c)
    assert cyl.height == pytest.approx(2 * c)
    best = max(math.pi * (R**2 - max(b, c) ** 2) * (b + c) for b in np.linspace(0.0, R, 20001))
    assert cyl.volume >= best * (1 - 1e-9)
    # Below the centre.
    cyl = workspace_cylinder(R, top_offset=-300.0)
    assert np.hypot(cyl.radius, cyl.top_offset - cyl.height) == pytest.approx(R)
    assert cyl.volume == pytest.approx(
        -minimize_scalar(lambda t: -eq13(t, R, -300.0), bounds=(-1.57, 0), method="bounded").fun,
        rel=1e-8,
    )
    with pytest.raises(InputError):
        workspace_cylinder(-1.0)
    with pytest.raises(InputError):
        workspace_cylinder(R, top_offset=-R)
    with pytest.raises(InputError):
        Cylinder(theta=0.0, radius=-1.0, height=1.0, reach=R, top_offset=0.0)


def test_in_recommended_boundaries_and_platform_shift():
    cyl = workspace_cylinder()
    p = np.array([1200.0, -300.0, 1500.0])
    c = p + cyl.centre_platform
    eps = 1e-6
    bottom = cyl.top_offset - cyl.height
    pts = c + np.array(
        [
            [0.0, 0.0, 0.0],
            [cyl.radius - eps, 0.0, 0.0],
            [cyl.radius + eps, 0.0, 0.0],
            [0.0, 0.0, cyl.top_offset - eps],
            [0.0, 0.0, cyl.top_offset + eps],
            [0.0, 0.0, bottom + eps],
            [0.0, 0.0, bottom - eps],
            [50.0, 0.0, -100.0],
        ]
    )
    mask = in_recommended(pts, cyl, p)
    assert mask.tolist() == [True, True, False, True, False, True, False, True]
    core = in_recommended(pts, cyl, p, exclude_core=True)
    assert core.tolist() == [False, True, False, False, False, False, False, False]
    # Same points seen from a platform 2 m away: none.
    assert not in_recommended(pts, cyl, p + np.array([2000.0, 0.0, 0.0])).any()
    assert in_recommended(pts[0], cyl, p)
    with pytest.raises(InputError):
        in_recommended(pts, cyl, np.zeros(2))


def test_targets_in_recommended_uses_flange_points():
    cyl = workspace_cylinder()
    rng = np.random.default_rng(2)
    q = rng.uniform(-math.pi, math.pi, (500, 6))
    p = np.array([300.0, 200.0, 1000.0])
    T = nine_axis.fk(p, q)
    mask = targets_in_recommended(T, cyl, p)
    assert np.array_equal(mask, in_recommended(nine_axis.flange_positions(T), cyl, p))
    assert 0 < mask.sum() < len(mask)


def test_recommended_points_have_analytic_solutions_for_vertical_spray():
    """Every flange point of the cylinder (outside the d4 column of the shoulder
    singularity) has an analytic IK solution with the spray axis straight down."""
    cyl = workspace_cylinder()
    rng = np.random.default_rng(3)
    pts = sample_in_cylinder(cyl, 20000, rng)
    p = np.array([500.0, 0.0, 2000.0])
    T = np.tile(np.eye(4), (len(pts), 1, 1))
    yaw = rng.uniform(-math.pi, math.pi, len(pts))
    T[:, :3, 0] = np.c_[np.cos(yaw), np.sin(yaw), np.zeros(len(pts))]
    T[:, :3, 1] = np.c_[np.sin(yaw), -np.cos(yaw), np.zeros(len(pts))]
    T[:, :3, 2] = [0.0, 0.0, -1.0]
    T[:, :3, 3] = p + pts + T[:, :3, :3] @ nine_axis.T_FLANGE_TARGET[:3, 3]
    assert targets_in_recommended(T, cyl, p).all()
    solvable = np.isfinite(ik.ik_all(T, p)).all(axis=-1).any(axis=-1)
    rho = np.hypot(*(pts - cyl.centre_platform)[:, :2].T)
    d4 = nine_axis.TABLE1_DH.rows[3].d
    assert solvable[rho > d4 + 1e-6].all()
    assert not solvable[rho < d4 - 1e-6].any()


def test_platform_height_range():
    cyl = workspace_cylinder()
    rng = np.random.default_rng(4)
    pts = np.c_[rng.uniform(-300.0, 300.0, (50, 2)), rng.uniform(1000.0, 1400.0, 50)]
    lo, hi = platform_height_range(pts, cyl)
    assert hi - lo == pytest.approx(cyl.height - np.ptp(pts[:, 2]))
    for tz in (lo, 0.5 * (lo + hi), hi):
        p = np.array([0.0, 0.0, tz])
        assert in_recommended(pts, cyl, p).all()
    for tz in (lo - 1e-6, hi + 1e-6):
        assert not in_recommended(pts, cyl, np.array([0.0, 0.0, tz])).all()
    tall = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, cyl.height + 1.0]])
    with pytest.raises(InfeasibleError):
        platform_height_range(tall, cyl)

"""Tests of airis.painting.sqp (paper 04, Eqs. 20-22): the paper's 5 mm / 5° tolerances,
finite differences for the gradients."""

from __future__ import annotations

import math

import numpy as np
import pytest

from airis.painting import ik, nine_axis, sqp
from airis.painting.workspace import targets_in_recommended, workspace_cylinder
from tests.painting.nine_axis_reference import (
    PI,
    pin_pose,
    rot_x,
    trans,
)

BOUNDS = np.array([[-3000.0, 3000.0]] * 3)


def down_target(rng: np.random.Generator, radius: tuple[float, float]) -> np.ndarray:
    """A spray-down target whose flange point lies ``radius`` [mm] from joint 1's axis."""
    r, ph, z = rng.uniform(*radius), rng.uniform(-PI, PI), rng.uniform(-500.0, 0.0)
    T = np.eye(4)
    c, s = math.cos(ph), math.sin(ph)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0]) @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    T[:3, 3] = np.array([r * c, r * s, z]) + T[:3, :3] @ nine_axis.T_FLANGE_TARGET[:3, 3]
    return T


def check_sqp(res: sqp.SqpResult, T: np.ndarray) -> None:
    assert res.success
    err = nine_axis.pose_error(pin_pose(res.platform, res.q), T)
    assert err.position_mm <= nine_axis.POSITION_TOL_MM
    assert err.axis_deg <= nine_axis.AXIS_TOL_DEG
    assert err.position_mm == pytest.approx(res.position_error_mm, abs=1e-9)
    assert err.axis_deg == pytest.approx(res.axis_error_deg, abs=1e-7)
    assert np.all(np.abs(res.q) <= 2 * PI)
    assert np.all((res.platform >= BOUNDS[:, 0]) & (res.platform <= BOUNDS[:, 1]))


def test_sqp_reaches_non_recommended_targets():
    rng = np.random.default_rng(9)
    cyl = workspace_cylinder()
    p0 = np.zeros(3)
    out_of_reach = 0
    for _ in range(12):
        T = down_target(rng, (760.0, 1100.0))
        assert not targets_in_recommended(T, cyl, p0)
        out_of_reach += not np.isfinite(ik.ik_all(T, p0)).any()
        q0 = np.array([0.0, -1.0, 1.5, -0.5, -1.57, 0.0]) + rng.normal(0.0, 0.3, 6)
        check_sqp(sqp.sqp(T, p0, q0, BOUNDS), T)
    assert out_of_reach >= 3  # some need the platform to move


def test_sqp_random_targets_and_moved_platform():
    rng = np.random.default_rng(10)
    for _ in range(8):
        q, p_true = rng.uniform(-PI, PI, 6), rng.uniform(-500.0, 500.0, 3)
        T = nine_axis.fk(p_true, q)
        p0 = p_true + rng.normal(0.0, 300.0, 3)
        check_sqp(sqp.sqp(T, p0, q + rng.normal(0.0, 0.5, 6), BOUNDS), T)


def test_sqp_not_worse_than_analytic():
    """With an analytic solution at platform0, SQP costs at most as much (Eq. 20)."""
    rng = np.random.default_rng(11)
    for _ in range(5):
        q = rng.uniform(-PI, PI, 6)
        p0 = np.zeros(3)
        T = nine_axis.fk(p0, q)
        q0 = q + rng.normal(0.0, 0.3, 6)
        res = sqp.sqp(T, p0, q0, BOUNDS)
        check_sqp(res, T)
        qa = ik.ik_closest(T, p0, q0)
        opt = sqp.SqpOptions()
        cost = sqp.sqp_objective(np.r_[res.q, res.platform], q0, p0, opt.k_d)[0]
        assert cost <= float(np.sum((qa - q0) ** 2)) + 1e-9


def test_sqp_fixed_platform_unreachable_is_flagged():
    p0 = np.array([100.0, 0.0, 0.0])
    fixed = np.stack([p0, p0], axis=1)
    T = trans(2500.0, 0.0, -300.0) @ rot_x(PI)
    res = sqp.sqp(T, p0, np.zeros(6), fixed)
    assert not res.success
    assert res.position_error_mm > nine_axis.POSITION_TOL_MM
    assert np.array_equal(res.platform, p0)


def test_sqp_tolerance_options():
    rng = np.random.default_rng(12)
    T = down_target(rng, (900.0, 950.0))
    opt = sqp.SqpOptions(position_tol_mm=1.0, axis_tol_deg=1.0)
    res = sqp.sqp(T, np.zeros(3), np.array([0.0, -1.0, 1.5, -0.5, -1.57, 0.0]), BOUNDS, options=opt)
    assert res.success
    assert res.position_error_mm <= 1.0
    assert res.axis_error_deg <= 1.0


def test_sqp_gradients_match_finite_differences():
    rng = np.random.default_rng(13)
    T = down_target(rng, (800.0, 900.0))
    opt = sqp.SqpOptions()
    q0, p0 = rng.uniform(-PI, PI, 6), rng.uniform(-200.0, 200.0, 3)
    h = 1e-6
    for _ in range(5):
        x = np.r_[rng.uniform(-PI, PI, 6), rng.uniform(-300.0, 300.0, 3)]
        _, g = sqp.sqp_objective(x, q0, p0, opt.k_d)
        _, dc = sqp.sqp_constraints(x, T, opt)
        fd_g = np.empty(9)
        fd_c = np.empty((2, 9))
        for j in range(9):
            e = np.zeros(9)
            e[j] = h * (1.0 if j < 6 else 100.0)
            fd_g[j] = (
                sqp.sqp_objective(x + e, q0, p0, opt.k_d)[0]
                - sqp.sqp_objective(x - e, q0, p0, opt.k_d)[0]
            ) / (2 * e[j])
            fd_c[:, j] = (
                sqp.sqp_constraints(x + e, T, opt)[0] - sqp.sqp_constraints(x - e, T, opt)[0]
            ) / (2 * e[j])
        assert np.allclose(g, fd_g, rtol=1e-6, atol=1e-6)
        assert np.allclose(dc, fd_c, rtol=1e-5, atol=1e-6 * np.abs(dc).max())


def test_sqp_constraints_are_eq21_eq22():
    rng = np.random.default_rng(14)
    q, p = rng.uniform(-PI, PI, 6), rng.uniform(-300.0, 300.0, 3)
    T = nine_axis.fk(p, q)
    opt = sqp.SqpOptions(margin=0.0)
    g, _ = sqp.sqp_constraints(np.r_[q, p], T, opt)
    assert np.allclose(g, [1.0, 1.0])
    # 5 mm off and 5° off: both constraints exactly at their boundary.
    Tt = T @ trans(0.0, 0.0, 0.0)
    Tt[:3, 3] += 5.0 * np.array([0.6, 0.0, 0.8])
    Tt[:3, :3] = T[:3, :3] @ rot_x(math.radians(5.0))[:3, :3]
    g, _ = sqp.sqp_constraints(np.r_[q, p], Tt, opt)
    assert np.allclose(g, [0.0, 0.0], atol=1e-12)

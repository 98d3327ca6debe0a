"""Paper-01 planner pieces against hand derivations and finite differences."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from airis.mobile_manipulation.task import lissajous, orientation_error, task_velocity
from airis.mobile_manipulation.timing import beta, select_alpha, trapezoidal_timing
from airis.mobile_manipulation.weights import (
    collision_criterion,
    collision_criterion_derivative,
    combine,
    joint_limit_criterion,
    joint_limit_gradient,
    plane_distance,
    weights_from_gradient,
)


def test_beta_boundary_conditions_and_shape():
    t_f, t_b = 15.0, 2.5  # the paper's Fig. 3
    assert beta(0.0, t_f, t_b) == 0.0 and beta(t_f, t_f, t_b) == pytest.approx(0.0, abs=1e-12)
    assert beta(t_b, t_f, t_b) == pytest.approx(1.0) and beta(7.0, t_f, t_b) == 1.0
    h = 1e-5
    for t0 in (h, t_b - h, t_f - t_b + h, t_f - h):  # zero slope at the blend ends
        d = (beta(t0 + h / 2, t_f, t_b) - beta(t0 - h / 2, t_f, t_b)) / h
        assert abs(d) < 1e-3
    t = np.linspace(0, t_f, 1001)
    b = beta(t, t_f, t_b)
    assert np.all((b >= 0) & (b <= 1)) and np.all(np.diff(b[t <= t_b]) >= 0)
    np.testing.assert_allclose(b, b[::-1], atol=1e-12)  # symmetric


@settings(max_examples=200, deadline=None)
@given(st.integers(0, 10**6))
def test_select_alpha_respects_limits_whenever_feasible(seed):
    rng = np.random.default_rng(seed)
    n = 9
    u_max = rng.uniform(0.1, 3.0, n)
    u_p = rng.uniform(-1.0, 1.0, n) * u_max
    u_h = rng.normal(0, 1, n) * rng.choice([0, 1], n, p=[0.2, 0.8])
    b = rng.uniform(0, 1)
    a_s = rng.uniform(-5, 5)
    r = select_alpha(u_p, u_h, b, u_max, a_s)
    assert r.feasible  # |u_p| <= u_max, so alpha = 0 always works
    assert r.alpha_min <= r.alpha <= r.alpha_max
    assert np.all(np.abs(u_p + r.alpha * b * u_h) <= u_max * (1 + 1e-9))
    if r.alpha_min <= a_s <= r.alpha_max:
        assert r.alpha == a_s


def test_select_alpha_reports_infeasible_particular_solution():
    u_max = np.array([1.0, 1.0])
    r = select_alpha(np.array([1.5, 0.0]), np.array([0.0, 1.0]), 1.0, u_max, 3.0)
    assert not r.feasible and r.limiting == 0
    r = select_alpha(np.array([1.5, 0.0]), np.array([1.0, 1.0]), 0.0, u_max, 3.0)
    assert not r.feasible  # beta = 0: nothing can fix u_p


def test_trapezoid_reaches_s_f_at_rest():
    t = np.linspace(0, 10, 2001)
    s, sd = trapezoidal_timing(t, 10.0, 2 * np.pi)
    assert s[0] == 0 and s[-1] == pytest.approx(2 * np.pi) and sd[0] == 0 and sd[-1] == 0
    np.testing.assert_allclose(np.gradient(s, t), sd, atol=2e-2)


def test_joint_limit_gradient_matches_finite_differences():
    rng = np.random.default_rng(0)
    lo, hi = np.array([-1.0, 0.0, -np.inf]), np.array([2.0, np.pi, np.inf])
    q = np.array([0.3, 2.9, 5.0])
    g = joint_limit_gradient(q, lo, hi, gamma=2.0)
    h = 1e-6
    for i in range(2):
        dq = np.zeros(3)
        dq[i] = h
        fd = joint_limit_criterion(q + dq, lo, hi, 2.0) - joint_limit_criterion(q - dq, lo, hi, 2.0)
        assert g[i] == pytest.approx(fd / (2 * h), rel=1e-6)
    assert g[2] == 0.0
    mid = (lo[:2] + hi[:2]) / 2
    np.testing.assert_allclose(joint_limit_gradient(np.r_[mid, 0], lo, hi)[:2], 0, atol=1e-12)
    del rng


def test_weights_penalize_only_approaching_joints():
    w = weights_from_gradient(np.array([3.0, -3.0, 0.5]), np.array([2.0, -4.0, 0.5]))
    np.testing.assert_allclose(w, [1 / 4, 1.0, 1.0])
    assert np.all(weights_from_gradient(np.array([9.0]), None) == 1.0)
    np.testing.assert_allclose(combine(np.array([0.5, 1]), np.array([0.5, 0.2])), [0.25, 0.2])


def test_collision_criterion_derivative_and_distance_gradient():
    for d in (0.01, 0.05, 0.2):
        h = 1e-8
        fd = (collision_criterion(d + h) - collision_criterion(d - h)) / (2 * h)
        assert collision_criterion_derivative(d) == pytest.approx(fd, rel=1e-5)
    # Eq. 22 for the planner's point/plane pairs, p1 = A q (a linear "robot"): against
    # finite differences of the signed distance, and J1^T (p1 - p2) / d with p2 the foot
    # of p1 on the plane (the fixed point of Eq. 22) while d > 0
    rng = np.random.default_rng(1)
    A = rng.normal(size=(3, 4))
    q = rng.normal(size=4)
    for axis in range(3):
        for plane in ((A @ q)[axis] - 0.3, (A @ q)[axis] + 0.2):
            d, g = plane_distance(A @ q, A, axis, plane)
            assert d == pytest.approx((A @ q)[axis] - plane)
            fd = [
                (plane_distance(A @ (q + e), A, axis, plane)[0]
                 - plane_distance(A @ (q - e), A, axis, plane)[0]) / 2e-7
                for e in np.eye(4) * 1e-7
            ]  # fmt: skip
            np.testing.assert_allclose(g, fd, rtol=1e-6)
            if d > 0:
                p1 = A @ q
                p2 = p1.copy()
                p2[axis] = plane
                np.testing.assert_allclose(g, A.T @ (p1 - p2) / np.linalg.norm(p1 - p2))


def test_orientation_error_corrected_sign():
    q = Rotation.from_euler("xyz", [0.3, -0.2, 1.0]).as_quat()  # xyzw
    np.testing.assert_allclose(orientation_error(q, q), 0, atol=1e-15)
    # small rotation phi about n, desired = delta * current: e_O = n sin(phi/2)
    n, phi = np.array([1.0, 2.0, -2.0]) / 3, 1e-3
    q_d = (Rotation.from_rotvec(n * phi) * Rotation.from_quat(q)).as_quat()
    np.testing.assert_allclose(orientation_error(q_d, q), n * np.sin(phi / 2), rtol=1e-6)
    assert np.allclose(orientation_error(q_d, -q), orientation_error(q_d, q))  # sign convention
    # the printed Eq. 31 flips the error near the paper's Q_0 = {0, j} (a half turn, where
    # s_c s_d - v_d.v_c = -1 for aligned frames): ERRATA 01
    q0 = np.array([0.0, 1.0, 0.0, 0.0])
    q0_d = (Rotation.from_rotvec(n * phi) * Rotation.from_quat(q0)).as_quat()
    np.testing.assert_allclose(orientation_error(q0_d, q0), n * np.sin(phi / 2), rtol=1e-6)
    e_print = orientation_error(q0_d, q0, printed=True)
    np.testing.assert_allclose(e_print, -n * np.sin(phi / 2), rtol=1e-6)


def test_task_velocity_is_feedforward_plus_gain_times_error():
    q = np.array([0.0, 1.0, 0.0, 0.0])
    r = task_velocity([1, 2, 3], q, [0.1, 0, 0], [0, 0, 0.2], [0.9, 2, 3], q)
    np.testing.assert_allclose(r, [0.1 + 10 * 0.1, 0, 0, 0, 0, 0.2])


def test_lissajous_starts_and_ends_at_p0_with_the_papers_size():
    p0 = np.array([-0.009, -0.6491, 0.9884])
    tr = lissajous(p0, np.array([0.0, 1.0, 0.0, 0.0]))
    np.testing.assert_allclose(tr.p[0], p0, atol=1e-12)
    np.testing.assert_allclose(tr.p[-1], p0, atol=1e-9)
    ext = tr.p.max(axis=0) - tr.p.min(axis=0)
    np.testing.assert_allclose(ext, [2 * 1.3, 2 * 1.3, 2 * 0.27], rtol=1e-3)
    assert tr.t[-1] == pytest.approx(64.0) and np.allclose(np.diff(tr.t), 0.02)
    np.testing.assert_allclose(np.gradient(tr.p, tr.t, axis=0), tr.v, atol=2e-3)
    assert np.all(tr.v[0] == 0) and np.allclose(tr.v[-1], 0)

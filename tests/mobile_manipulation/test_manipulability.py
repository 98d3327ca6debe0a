"""Tests of airis.mobile_manipulation.manipulability (paper 01, Eqs. 13-16, ERRATA section 01).

References: sqrt(det(J Jᵀ)) evaluated directly, finite differences of Ω, the invariance
of Ω_a and Ω_{p+a} under the platform pose, and random feasible configurations as lower
bounds of the maxima.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from airis.errors import InputError
from airis.mobile_manipulation.manipulability import (
    MeasureSet,
    arm_manipulability,
    manipulabilities,
    manipulability,
    manipulability_gradient,
    maximum_manipulability,
    mm_manipulability,
    system_manipulability,
)
from airis.mobile_manipulation.mobile_manipulator import MobileManipulator, itri_mobile_manipulator
from tests.mobile_manipulation.mm_reference import PAPER01_QA, central_difference

PI = math.pi


def assert_gradient_close(analytic: np.ndarray, numeric: np.ndarray, rel: float = 1e-5) -> None:
    scale = max(np.linalg.norm(numeric), 1e-300)
    assert np.linalg.norm(analytic - numeric) <= rel * scale, (analytic, numeric)


@pytest.fixture(scope="module")
def maxima(itri):
    return (
        maximum_manipulability(itri, "arm", seed=0, restarts=8),
        maximum_manipulability(itri, "system", seed=0, restarts=8),
    )


@pytest.fixture(scope="module")
def measures(itri, maxima) -> MeasureSet:
    return MeasureSet(itri, maxima[0].value, maxima[1].value)


def unit_to_q(robot: MobileManipulator, t) -> np.ndarray:
    lo = np.where(np.isfinite(robot.lower), robot.lower, -3.0)
    hi = np.where(np.isfinite(robot.upper), robot.upper, 3.0)
    return lo + np.asarray(t) * (hi - lo)


def rcond(j: np.ndarray) -> float:
    s = np.linalg.svd(j, compute_uv=False)
    return float(s[-1] / s[0])


unit10 = st.lists(st.floats(0.0, 1.0), min_size=10, max_size=10)


# ----- the Yoshikawa measure ------------------------------------------------------------
def test_manipulability_equals_sqrt_det_JJt():
    rng = np.random.default_rng(0)
    for shape in ((6, 6), (6, 9), (3, 7)):
        j = rng.normal(size=shape)
        assert manipulability(j) == pytest.approx(math.sqrt(np.linalg.det(j @ j.T)), rel=1e-12)
    assert manipulability(np.eye(6)) == 1.0
    assert manipulability(np.diag([2.0, 3.0, 0.5])) == pytest.approx(3.0, rel=1e-15)


def test_rank_deficient_jacobian_gives_zero_and_a_finite_gradient():
    rng = np.random.default_rng(1)
    j = rng.normal(size=(6, 9))
    j[5] = 0.3 * j[0] - 2.0 * j[2]  # rank 5
    dj = rng.normal(size=(4, 6, 9))
    assert manipulability(j) == 0.0
    g = manipulability_gradient(j, dj)
    assert g.shape == (4,) and np.all(np.isfinite(g))
    np.testing.assert_array_equal(g, 0.0)  # a kink: Ω grows on both sides of it
    h = 1e-7
    for i in range(4):
        assert manipulability(j + h * dj[i]) > 0.0 and manipulability(j - h * dj[i]) > 0.0
    # fewer columns than rows and the zero matrix
    assert manipulability(np.ones((6, 3))) == 0.0
    np.testing.assert_array_equal(manipulability_gradient(np.ones((6, 3)), dj[:, :, :3]), 0.0)
    assert manipulability(np.zeros((6, 6))) == 0.0
    np.testing.assert_array_equal(manipulability_gradient(np.zeros((6, 6)), dj[:, :, :6]), 0.0)


def test_singular_itri_arm_configuration(itri):
    """q_a3 = 0 (elbow stretched) is a UR5 singularity: Ω_a = 0, gradient finite."""
    q = np.concatenate([[0.3, -0.2, 0.5, 0.1], PAPER01_QA])
    q[6] = 0.0
    a = arm_manipulability(itri, q)
    assert a.value == 0.0 and np.all(np.isfinite(a.gradient))
    assert system_manipulability(itri, q).value > 0.0  # J̄ keeps full rank (Sec. 4.1)


def test_gradient_of_a_matrix_function_matches_finite_differences():
    """J(q) = A0 + Σ q_i A_i + q_0 q_1 B: dJ is known exactly, Ω by Eq. 13."""
    rng = np.random.default_rng(2)
    a0, a, b = rng.normal(size=(6, 8)), rng.normal(size=(3, 6, 8)), rng.normal(size=(6, 8))

    def jac(q):
        return a0 + np.tensordot(q, a, 1) + q[0] * q[1] * b

    def djac(q):
        d = a.copy()
        d[0] += q[1] * b
        d[1] += q[0] * b
        return d

    for _ in range(10):
        q = rng.normal(size=3)
        g = manipulability_gradient(jac(q), djac(q))
        assert_gradient_close(g, central_difference(lambda x: manipulability(jac(x)), q))
        # ERRATA sign: a small step along +∇Ω increases Ω
        assert manipulability(jac(q + 1e-4 * g)) > manipulability(jac(q))


def test_singular_value_form_equals_the_literal_eq14():
    rng = np.random.default_rng(3)
    j, dj = rng.normal(size=(6, 9)), rng.normal(size=(5, 6, 9))
    a_inv = np.linalg.inv(j @ j.T)
    omega = np.sqrt(np.linalg.det(j @ j.T))
    eq14 = [0.5 * omega * np.trace(a_inv @ (d @ j.T + j @ d.T)) for d in dj]  # +½ (ERRATA)
    np.testing.assert_allclose(manipulability_gradient(j, dj), eq14, rtol=1e-10)


def test_near_singular_gradient_is_finite_and_accurate():
    rng = np.random.default_rng(4)
    u, _, vt = np.linalg.svd(rng.normal(size=(6, 9)), full_matrices=False)
    s = np.array([2.0, 1.5, 1.0, 0.7, 0.4, 1e-8])  # rcond 5e-9: SVD branch
    a = rng.normal(size=(2, 6, 9))

    def jac(q):
        return u @ np.diag(s) @ vt + np.tensordot(q, a, 1)

    q = np.zeros(2)
    g = manipulability_gradient(jac(q), a)
    assert np.all(np.isfinite(g))
    assert_gradient_close(g, central_difference(lambda x: manipulability(jac(x)), q, 1e-11), 1e-3)


def test_input_errors():
    with pytest.raises(InputError, match="2-d"):
        manipulability(np.ones(6))
    with pytest.raises(InputError, match="finite"):
        manipulability(np.full((6, 6), np.inf))
    with pytest.raises(InputError, match=r"shape \(n, 6, 6\)"):
        manipulability_gradient(np.eye(6), np.zeros((3, 6, 5)))


# ----- measures on the ITRI robot ------------------------------------------------------------
@settings(max_examples=40, deadline=None)
@given(unit10)
def test_measure_gradients_match_finite_differences(itri, measures, t):
    q = unit_to_q(itri, t)
    assume(rcond(itri.arm_jacobian(q)) > 1e-3 and rcond(itri.reduced_jacobian(q)) > 1e-3)
    r = measures(q)
    assert_gradient_close(r.grad_a, central_difference(lambda x: measures(x).omega_a, q))
    assert_gradient_close(r.grad_pa, central_difference(lambda x: measures(x).omega_pa, q))
    assert_gradient_close(r.grad_mm, central_difference(lambda x: measures(x).omega_mm, q))


@settings(max_examples=40, deadline=None)
@given(unit10, st.tuples(st.floats(-5, 5), st.floats(-5, 5), st.floats(-PI, PI)))
def test_platform_pose_does_not_change_omega_a_or_omega_pa(itri, t, pose):
    q = unit_to_q(itri, t)
    a, pa = arm_manipulability(itri, q), system_manipulability(itri, q)
    np.testing.assert_allclose(a.gradient[:3], 0.0, atol=1e-10)
    np.testing.assert_allclose(pa.gradient[:3], 0.0, atol=1e-10)
    moved = q.copy()
    moved[:3] = pose
    assert arm_manipulability(itri, moved).value == pytest.approx(a.value, rel=1e-10, abs=1e-14)
    assert system_manipulability(itri, moved).value == pytest.approx(pa.value, rel=1e-10)


def test_eq15_eq16_product_rule(itri, measures):
    q = itri.random_configuration(np.random.default_rng(5))
    r = measures(q)
    a, pa = arm_manipulability(itri, q), system_manipulability(itri, q)
    big = measures.omega_a_max * measures.omega_pa_max
    assert r.omega_mm == pytest.approx(a.value * pa.value / big, rel=1e-14)
    np.testing.assert_allclose(r.grad_mm, (a.value * pa.gradient + pa.value * a.gradient) / big)
    assert measures.omega_mm(q).value == r.omega_mm
    direct = mm_manipulability(itri, q, measures.omega_a_max, measures.omega_pa_max)
    assert direct.omega_mm == r.omega_mm
    four = manipulabilities(itri, q)
    assert (four.omega_a, four.omega_pa) == (a.value, pa.value)


def test_omni_system_measure_is_omega_of_full_jacobian(itri_omni):
    q = itri_omni.random_configuration(np.random.default_rng(6))
    v, g = system_manipulability(itri_omni, q)
    assert v == pytest.approx(manipulability(itri_omni.jacobian(q)), rel=1e-14)
    assert_gradient_close(
        g, central_difference(lambda x: system_manipulability(itri_omni, x).value, q)
    )


def test_paper_start_configuration_has_positive_arm_manipulability(itri, measures):
    q = np.concatenate([[-0.1, -0.13, -PI / 2, 0.2], PAPER01_QA])
    r = measures(q)
    assert math.isfinite(r.omega_a) and r.omega_a > 0.0
    assert 0.0 < r.omega_mm <= 1.0
    assert np.all(np.isfinite(r.grad_mm))


def ur5_closed_form(q: np.ndarray) -> float:
    """|det J_a| of the Table 1 UR5: |a2 a3 s3 s5 (a2 c2 + a3 c23 + d5 s234)| (signed a)."""
    a2, a3, d5 = -0.425, -0.39225, 0.09465
    q2, q3, q4, q5 = q[5], q[6], q[7], q[8]
    inner = a2 * math.cos(q2) + a3 * math.cos(q2 + q3) + d5 * math.sin(q2 + q3 + q4)
    return abs(a2 * a3 * math.sin(q3) * math.sin(q5) * inner)


def test_omega_a_equals_the_ur5_closed_form_determinant(itri):
    rng = np.random.default_rng(9)
    for _ in range(30):
        q = itri.random_configuration(rng)
        assert arm_manipulability(itri, q).value == pytest.approx(ur5_closed_form(q), rel=1e-10)


# ----- maxima -------------------------------------------------------------------------------
@pytest.mark.parametrize("which", ["arm", "system"])
def test_maximum_bounds_random_feasible_configurations(itri, maxima, which):
    best = maxima[0] if which == "arm" else maxima[1]
    measure = arm_manipulability if which == "arm" else system_manipulability
    assert np.all(best.q >= itri.lower) and np.all(best.q <= itri.upper)
    assert measure(itri, best.q).value == pytest.approx(best.value, rel=1e-12)
    rng = np.random.default_rng(8)
    for _ in range(50):
        q = itri.random_configuration(rng)
        assert measure(itri, q).value <= best.value


def test_arm_maximum_matches_a_grid_search_of_the_closed_form(maxima):
    """max over q_a2, q_a3 in their limits of a2 a3 s3 (|a2 c2 + a3 c23| + d5) (s5 = 1)."""
    a2, a3, d5 = 0.425, 0.39225, 0.09465
    q2 = np.linspace(-PI / 2, 0.4363, 1001)[:, None]
    q3 = np.linspace(0.0, PI, 1001)[None, :]
    grid = a2 * a3 * np.sin(q3) * (np.abs(a2 * np.cos(q2) + a3 * np.cos(q2 + q3)) + d5)
    assert grid.max() <= maxima[0].value < grid.max() * (1 + 1e-5)
    assert ur5_closed_form(maxima[0].q) == pytest.approx(maxima[0].value, rel=1e-10)


def test_maximum_is_reproducible_and_seed_robust(itri, maxima):
    again = maximum_manipulability(itri, "arm", seed=0, restarts=8)
    assert again.value == maxima[0].value
    np.testing.assert_array_equal(again.q, maxima[0].q)
    other = maximum_manipulability(itri, "arm", seed=1, restarts=4)
    assert other.value == pytest.approx(maxima[0].value, rel=1e-8)


def test_measureset_and_maximum_errors(itri, maxima):
    with pytest.raises(InputError, match="which"):
        maximum_manipulability(itri, "mm")  # type: ignore[arg-type]
    with pytest.raises(InputError, match="restarts"):
        maximum_manipulability(itri, "arm", restarts=0)
    with pytest.raises(InputError, match="omega_a_max"):
        MeasureSet(itri, 0.0, 1.0)
    with pytest.raises(InputError, match="MobileManipulator"):
        MeasureSet(object(), 1.0, 1.0)  # type: ignore[arg-type]
    ms = MeasureSet.from_optimization(itri, seed=3, restarts=4)
    assert ms.omega_a_max == pytest.approx(maxima[0].value, rel=1e-8)
    assert ms.omega_pa_max == pytest.approx(maxima[1].value, rel=1e-8)


def test_shared_kinematics_equal_the_separate_calls():
    robot = itri_mobile_manipulator()
    rng = np.random.default_rng(11)
    for _ in range(5):
        q = robot.random_configuration(rng)
        k = robot.differential_kinematics(q)
        np.testing.assert_allclose(k.J_bar, robot.reduced_jacobian(q), atol=1e-14)
        np.testing.assert_allclose(k.J_a, robot.arm_jacobian(q), atol=1e-14)
        np.testing.assert_allclose(k.dJ_bar, robot.reduced_jacobian_derivatives(q), atol=1e-14)
        np.testing.assert_allclose(k.dJ_a, robot.arm_jacobian_derivatives(q), atol=1e-14)
        m = manipulabilities(robot, q)
        a, pa = arm_manipulability(robot, q), system_manipulability(robot, q)
        assert m.omega_a == a.value and m.omega_pa == pa.value
        np.testing.assert_allclose(m.grad_a, a.gradient, atol=1e-14)
        np.testing.assert_allclose(m.grad_pa, pa.gradient, atol=1e-14)

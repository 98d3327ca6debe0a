"""The paper-01 planner on the Lissajous task (Sec. 5.4) and the Fig. 9 comparison."""

from functools import cache, partial

import numpy as np
import pytest

from airis.core.geometry import matrix_to_quat
from airis.mobile_manipulation.controllers.paper import PlannerOptions, plan
from airis.mobile_manipulation.manipulability import manipulabilities, maximum_manipulability
from airis.mobile_manipulation.mobile_manipulator import (
    ITRI_A_ZPJ_FIXED,
    ITRI_A_ZPJ_PRINTED,
    itri_mobile_manipulator,
)
from airis.mobile_manipulation.task import elliptic_arc, lissajous

#: Sec. 5.4 start: x_p, y_p, theta_p, z_pj and the arm of Sec. 5.3.
Q0 = np.r_[-0.1, -0.13, np.deg2rad(-90), 0.2, np.deg2rad([0, -80, 110, -120, -90, 0])]


@cache
def run(objective: str, a_zpj: float = ITRI_A_ZPJ_FIXED):
    robot = itri_mobile_manipulator(a_zpj=a_zpj)
    oa = maximum_manipulability(robot, "arm", restarts=4).value
    opa = maximum_manipulability(robot, "system", restarts=4).value
    T = robot.fk(Q0)
    task = lissajous(T[:3, 3], matrix_to_quat(T[:3, :3]))
    res = plan(robot, task, Q0, partial(manipulabilities, robot), oa, opa,
               PlannerOptions(objective=objective))  # fmt: skip
    return robot, res


def test_lissajous_with_omega_mm_meets_the_issue_targets():
    robot, res = run("mm")
    assert res.feasible and len(res.t) == 3201
    assert np.max(res.position_error) <= 1e-3 and np.max(res.orientation_error) <= 1e-3
    viol = np.any((res.q < robot.lower - 1e-9) | (res.q > robot.upper + 1e-9), axis=1)
    viol |= np.any(np.abs(res.u) > robot.u_max + 1e-9, axis=1)
    assert not viol.any()
    assert np.abs(res.u[0]).max() < 1e-12  # starts at rest
    assert np.abs(res.u[-2]).max() < 2e-3  # one step before t_f: beta = 0, s-dot ~ 0
    # the paper's finding: with Omega_MM both measures end above their start values
    assert res.omega_a[-1] > res.omega_a[0] and res.omega_pa[-1] > res.omega_pa[0]
    # self-collision distances stay positive (the elbow above the platform top)
    assert np.nanmin(res.d_elbow) > 0


@pytest.mark.slow
def test_fig9_ordering_with_the_start_consistent_lift_offset():
    """a_zpj = +0.011 reproduces the paper's start poses (ERRATA 01)."""
    _, arm = run("arm")
    assert not arm.feasible and "input" in arm.failure and "step" in arm.failure
    assert 40.0 < arm.t[-1] < 50.0  # the paper: the arm objective decays after t = 44 s
    _, system = run("system")
    assert system.feasible and system.omega_a[-1] < 0.2 * system.omega_a[0]
    _, linear = run("linear")
    _, mm = run("mm")
    assert linear.feasible and mm.feasible
    # Omega_MM ends best on both measures (here the linear mix also ends above its start)
    assert mm.omega_a[-1] > linear.omega_a[-1] > linear.omega_a[0]
    assert mm.omega_pa[-1] > linear.omega_pa[-1]


@pytest.mark.slow
def test_fig9_ordering_with_the_printed_lift_offset():
    """With Table 1's printed a_zpj = -0.049 every statement of Fig. 9 holds."""
    a = ITRI_A_ZPJ_PRINTED
    assert not run("arm", a)[1].feasible
    system = run("system", a)[1]
    assert system.feasible and system.omega_a[-1] < system.omega_a[0]
    linear = run("linear", a)[1]
    assert linear.feasible and linear.omega_a[-1] < linear.omega_a[0]
    assert linear.omega_pa[-1] > linear.omega_pa[0]
    mm = run("mm", a)[1]
    assert mm.omega_a[-1] > mm.omega_a[0] and mm.omega_pa[-1] > mm.omega_pa[0]


#: Sec. 5.5 start configuration and goal pose.
Q0_ELLIPSE = np.r_[-1.3, 0.56, 0.0, 0.24, np.deg2rad([0, -80, 110, -120, -90, 0])]
P_D = np.array([1.55, -1.0, 0.26])
Q_D = np.array([0.6533, 0.6533, -0.2706, 0.2706])  # {0.2706, 0.6533i + 0.6533j - 0.2706k}


def test_elliptic_arc_task():
    robot = itri_mobile_manipulator(a_zpj=ITRI_A_ZPJ_FIXED)
    T = robot.fk(Q0_ELLIPSE)
    np.testing.assert_allclose(T[:3, 3], [-0.781, 0.669, 1.028], atol=0.01)  # the paper's P_0
    task = elliptic_arc(T[:3, 3], matrix_to_quat(T[:3, :3]), P_D, Q_D / np.linalg.norm(Q_D))
    np.testing.assert_allclose(task.p[-1], P_D, atol=1e-12)
    # the centre is (P_0x, P_dy) and the path is a quarter ellipse through both ends
    c = np.array([T[0, 3], P_D[1]])
    A, B = P_D[0] - c[0], T[1, 3] - c[1]
    np.testing.assert_allclose(
        ((task.p[:, 0] - c[0]) / A) ** 2 + ((task.p[:, 1] - c[1]) / B) ** 2, 1
    )
    np.testing.assert_allclose(np.gradient(task.p, task.t, axis=0), task.v, atol=2e-3)
    oa = maximum_manipulability(robot, "arm", restarts=4).value
    opa = maximum_manipulability(robot, "system", restarts=4).value
    res = plan(robot, task, Q0_ELLIPSE, partial(manipulabilities, robot), oa, opa)
    assert res.feasible and len(res.t) == 1001
    assert np.max(res.position_error) <= 1e-3 and np.max(res.orientation_error) <= 1e-3
    viol = np.any((res.q < robot.lower - 1e-9) | (res.q > robot.upper + 1e-9), axis=1)
    viol |= np.any(np.abs(res.u) > robot.u_max + 1e-9, axis=1)
    assert not viol.any() and np.abs(res.u[0]).max() < 1e-12 and np.abs(res.u[-2]).max() < 1e-3
    assert np.nanmin(res.d_elbow) > 0

"""The paper-01 planner on the Lissajous task (Sec. 5.4) and the Fig. 9 comparison."""

from functools import cache, partial

import numpy as np
import pytest

from airis.core.geometry import matrix_to_quat
from airis.core.manipulability import manipulabilities, maximum_manipulability
from airis.core.mobile_manipulator import itri_mobile_manipulator
from airis.mobile_manipulation.planner import PlannerOptions, plan
from airis.mobile_manipulation.task import lissajous

#: Sec. 5.4 start: x_p, y_p, theta_p, z_pj and the arm of Sec. 5.3.
Q0 = np.r_[-0.1, -0.13, np.deg2rad(-90), 0.2, np.deg2rad([0, -80, 110, -120, -90, 0])]


@cache
def run(objective: str):
    robot = itri_mobile_manipulator()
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
def test_fig9_ordering():
    _, arm = run("arm")
    assert not arm.feasible and "input" in arm.failure and "step" in arm.failure
    _, system = run("system")
    assert system.feasible and system.omega_a[-1] < system.omega_a[0]
    _, linear = run("linear")
    assert linear.feasible and linear.omega_a[-1] < linear.omega_a[0]
    assert linear.omega_pa[-1] > linear.omega_pa[0]
    _, mm = run("mm")
    assert mm.omega_a[-1] > mm.omega_a[0] and mm.omega_pa[-1] > mm.omega_pa[0]

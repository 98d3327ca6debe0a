"""The QP resolved-rate peer baseline and the coal self-collision option, on the paper's
ellipse task (Sec. 5.5): tracking, limits, dampers, collision avoidance, failure report."""

from functools import cache, partial

import numpy as np
import pytest

from airis.mobile_manipulation.controllers.paper import PlannerOptions, plan
from airis.mobile_manipulation.controllers.qp import QPOptions, plan_qp
from airis.mobile_manipulation.manipulability import manipulabilities
from airis.mobile_manipulation.result import summary
from airis.mobile_manipulation.scenario import scenario
from airis.mobile_manipulation.self_collision import PlatformBox, PlatformClearance

pytest.importorskip("qpsolvers")

#: a platform box 18 cm taller than the reconstruction: the ellipse's elbow then dips into
#: it unless the controller avoids it
TALL_BOX = ((-0.45, -0.30, -0.15), (0.30, 0.30, 0.60))


@cache
def ellipse():
    return scenario("ellipse")


def args(sc):
    return (sc.robot, sc.task, sc.q0, partial(manipulabilities, sc.robot), sc.omega_a_max,
            sc.omega_pa_max)  # fmt: skip


@cache
def qp_run(**kw):
    return plan_qp(*args(ellipse()), QPOptions(**kw))


def test_qp_tracks_the_ellipse_within_limits():
    sc = ellipse()
    res = qp_run()
    s = summary(sc, res)
    assert res.feasible and s["steps"] == 1001
    assert s["max_position_error"] <= 1e-3 and s["max_orientation_error"] <= 1e-3
    assert s["limit_violations"] == 0
    assert s["input_norm_start"] < 1e-9  # β(0) = 0 and no task velocity at rest
    assert s["final"]["omega_mm"] > s["initial"]["omega_mm"]  # the gradient term works
    assert np.all(np.isfinite(res.extra["qp_ms"][:-1]))


def test_position_dampers_hold_the_stop_distance():
    sc = ellipse()
    opt = QPOptions()
    res = qp_run()
    lift = sc.robot.joint_names.index("z_pj")
    gap = np.minimum(res.q[:, lift] - sc.robot.lower[lift], sc.robot.upper[lift] - res.q[:, lift])
    assert gap.min() >= opt.stop_prismatic - 1e-6
    assert gap.min() < 2 * opt.stop_prismatic  # the damper was active, not idle


def test_start_inside_the_stop_zone_is_reported_not_clipped():
    sc = ellipse()
    q0 = sc.q0.copy()
    lift = sc.robot.joint_names.index("z_pj")
    q0[lift] = sc.robot.upper[lift] - 1e-4  # must retreat at 0.068 m/s > 0.025 m/s
    a = list(args(sc))
    a[2] = q0
    res = plan_qp(*a, QPOptions())
    assert not res.feasible and res.failure.startswith("step 0 ") and "QP" in res.failure


@pytest.mark.parametrize("controller", ["paper", "qp"])
def test_coal_clearances_keep_the_arm_off_a_tall_platform(controller):
    sc = ellipse()
    pc = PlatformClearance(sc.robot, PlatformBox(*TALL_BOX))
    if controller == "paper":
        free = plan(*args(sc), PlannerOptions(self_collision="none"))
        res = plan(*args(sc), PlannerOptions(self_collision="coal", platform_box=TALL_BOX))
    else:
        free = qp_run(self_collision="none")
        res = qp_run(self_collision="coal", platform_box=TALL_BOX)
    d_free = min(pc(q).distance.min() for q in free.q)
    d = np.array([pc(q).distance.min() for q in res.q])
    assert d_free < -0.01  # without avoidance the elbow enters the box
    assert res.feasible and d.min() > 0.0
    assert np.nanmin(res.distances) == pytest.approx(d[:-1].min(), abs=1e-9)
    assert res.distance_names == pc.bodies
    assert np.max(res.position_error) <= 1e-3


def test_bad_options():
    with pytest.raises(ValueError):
        QPOptions(stop_revolute=0.5)
    with pytest.raises(ValueError):
        QPOptions(self_collision="mesh")
    with pytest.raises(ImportError, match="not installed"):
        plan_qp(*args(ellipse()), QPOptions(solver="no-such-solver"))

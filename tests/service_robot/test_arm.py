"""Tests of airis.service_robot.arm (paper 03, Table 1).

References: an independent numpy product of the standard DH matrices written out element by
element from Table 1 as printed, central finite differences, FK-made IK targets and the
chain's reach bound.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from airis.errors import InfeasibleError, InputError
from airis.service_robot.arm import Arm

# Table 1 as printed, re-typed here: θ offset [deg], d [mm], l [mm], α [deg]
PRINTED = [
    (0.0, 0.00, 40.02, -90.0),
    (90.0, 66.10, 0.00, 90.0),
    (90.0, 287.83, 31.04, 90.0),
    (-26.6, 0.00, 0.00, -90.0),
    (0.0, 283.03, 59.74, 0.0),
]
LIM = math.pi / 2


def dh_matrix(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def numpy_fk(q: np.ndarray) -> np.ndarray:
    t = np.eye(4)
    for (off, d, l, al), qi in zip(PRINTED, q, strict=True):
        t = t @ dh_matrix(qi + math.radians(off), d * 1e-3, l * 1e-3, math.radians(al))
    return t


@pytest.fixture(scope="module")
def arm() -> Arm:
    return Arm()


def test_fk_equals_numpy_dh_product(arm):
    rng = np.random.default_rng(11)
    for q in [np.zeros(5), *rng.uniform(-LIM, LIM, (100, 5)), *rng.uniform(-4, 4, (20, 5))]:
        assert np.abs(arm.fk(q) - numpy_fk(q)).max() <= 1e-12


def test_model_limits_and_names(arm):
    lim = arm.robot.limits
    assert np.allclose(lim.lower, -LIM) and np.allclose(lim.upper, LIM)
    assert arm.robot.nq == 5 and arm.table.n == 5
    assert np.allclose(Arm(joint_limit=1.0).robot.limits.upper, 1.0)


def test_jacobian_vs_finite_differences(arm):
    rng = np.random.default_rng(12)
    h = 1e-6
    for q in rng.uniform(-LIM, LIM, (10, 5)):
        jac = arm.jacobian(q)
        num = np.empty((6, 5))
        for k in range(5):
            dq = np.zeros(5)
            dq[k] = h
            tp, tm = arm.fk(q + dq), arm.fk(q - dq)
            num[:3, k] = (tp[:3, 3] - tm[:3, 3]) / (2 * h)
            num[3:, k] = (tp[:3, 2] - tm[:3, 2]) / (2 * h)
        assert np.abs(jac - num).max() < 1e-8


def ik_round_trip(arm: Arm, n: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    for i, q in enumerate(rng.uniform(-LIM, LIM, (n, 5))):
        target = arm.position(q)
        res = arm.ik(target, seed=i)
        assert res.reachable, (q, res)
        assert res.position_error <= 1e-9
        assert np.linalg.norm(arm.position(res.q) - target) <= 1e-9  # independent re-check
        assert np.all(np.abs(res.q) <= LIM + 1e-15)


def test_ik_round_trip_position(arm):
    ik_round_trip(arm, 200, seed=13)


def test_ik_round_trip_1000(arm):  # issue 14's count; about 1 s
    ik_round_trip(arm, 1000, seed=14)


def test_ik_round_trip_with_forearm_axis(arm):
    rng = np.random.default_rng(15)
    for i, q in enumerate(rng.uniform(-LIM, LIM, (50, 5))):
        t = arm.fk(q)
        res = arm.ik(t[:3, 3], 2.0 * t[:3, 2], seed=i)  # any axis length
        assert res.reachable
        assert res.position_error <= 1e-9 and res.axis_error <= 1e-9
        got = arm.fk(res.q)
        assert np.linalg.norm(got[:3, 3] - t[:3, 3]) <= 1e-9
        assert np.linalg.norm(got[:3, 2] - t[:3, 2]) <= 1e-9


def test_unreachable_targets_flagged(arm):
    rng = np.random.default_rng(16)
    dirs = rng.normal(size=(20, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    for d in dirs:
        res = arm.ik(d * (arm.reach + 0.05))
        assert not res.reachable and res.position_error >= 0.05 - 1e-9
    with pytest.raises(InfeasibleError) as err:
        arm.ik([1.0, 0.0, 0.0], raise_unreachable=True)
    assert err.value.reason == "reach"


def test_reach_bound_holds(arm):
    rng = np.random.default_rng(17)
    q = rng.uniform(-math.pi, math.pi, (2000, 5))
    dist = np.linalg.norm([numpy_fk(qi)[:3, 3] for qi in q], axis=1)
    assert dist.max() <= arm.reach


def test_whole_body_fk_composition(arm):
    q = np.array([0.3, -0.2, 0.5, -0.7, 0.1])
    pose = (1.0, 2.0, 0.6)
    h = 0.9
    c, s = math.cos(0.6), math.sin(0.6)
    t_wb = np.array([[c, -s, 0, 1.0], [s, c, 0, 2.0], [0, 0, 1, 0], [0, 0, 0, 1]])
    t_b0 = np.array([[1, 0, 0, 0.0], [0, 0, -1, -0.2], [0, 1, 0, h], [0, 0, 0, 1]])
    ref = t_wb @ t_b0 @ numpy_fk(q)
    assert np.abs(arm.whole_body_fk(pose, h, q) - ref).max() <= 1e-12
    with pytest.raises(InputError):
        arm.whole_body_fk(pose, 1.5, q)  # above the lift's range


def test_whole_body_ik(arm):
    rng = np.random.default_rng(18)
    for i in range(10):
        pose = (rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-math.pi, math.pi))
        h = rng.uniform(*arm.lift_range)
        q = rng.uniform(-LIM, LIM, 5)
        target = arm.whole_body_fk(pose, h, q)[:3, 3]
        res = arm.whole_body_ik(target, pose, seed=i)
        assert res.arm.reachable
        got = arm.whole_body_fk(pose, res.lift_height, res.arm.q)[:3, 3]
        assert np.linalg.norm(got - target) <= 1e-9
    with pytest.raises(InfeasibleError):
        arm.whole_body_ik((10.0, 0.0, 0.5), (0.0, 0.0, 0.0), raise_unreachable=True)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"joint_limit": 0.0},
        {"joint_limit": 4.0},
        {"lift_range": (1.0, 0.5)},
        {"mount_xy": (0.0,)},
        {"starts": 0},
        {"position_tol": -1.0},
    ],
)
def test_bad_options(kwargs):
    with pytest.raises(InputError):
        Arm(**kwargs)


def test_bad_inputs(arm):
    with pytest.raises(InputError):
        arm.fk(np.zeros(4))
    with pytest.raises(InputError):
        arm.ik([0.1, 0.2])
    with pytest.raises(InputError):
        arm.ik([0.1, 0.2, 0.3], axis=[0.0, 0.0, 0.0])

"""Tests of airis.service_robot.arm_peer (issue 14's IK/FK peer: roboticstoolbox DHRobot).

References: our Pinocchio FK (Arm.fk), an independent numpy DH product re-typed from
Table 1, and FK-made IK targets.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("roboticstoolbox")

from airis.service_robot.arm import Arm
from airis.service_robot.arm_peer import (
    compare_ik,
    fk_agreement,
    peer_fk,
    peer_ik,
    peer_robot,
)

PRINTED = [  # θ offset [deg], d [mm], l [mm], α [deg]
    (0.0, 0.00, 40.02, -90.0),
    (90.0, 66.10, 0.00, 90.0),
    (90.0, 287.83, 31.04, 90.0),
    (-26.6, 0.00, 0.00, -90.0),
    (0.0, 283.03, 59.74, 0.0),
]


def numpy_fk(q):
    t = np.eye(4)
    for (off, d, a, al), qi in zip(PRINTED, q, strict=True):
        th, al = qi + math.radians(off), math.radians(al)
        ct, st, ca, sa = math.cos(th), math.sin(th), math.cos(al), math.sin(al)
        t = t @ np.array(
            [
                [ct, -st * ca, st * sa, a * 1e-3 * ct],
                [st, ct * ca, -ct * sa, a * 1e-3 * st],
                [0.0, sa, ca, d * 1e-3],
                [0.0, 0.0, 0.0, 1.0],
            ]
        )
    return t


def test_peer_table_matches():
    robot = peer_robot()
    assert robot.n == 5
    assert np.allclose(robot.qlim, [[-math.pi / 2] * 5, [math.pi / 2] * 5])
    assert np.allclose(peer_robot(1.0).qlim[1], 1.0)


def test_fk_equals_ours_and_numpy():
    arm = Arm()
    rng = np.random.default_rng(21)
    for q in [np.zeros(5), *rng.uniform(-math.pi, math.pi, (200, 5))]:
        t_peer = peer_fk(q)
        assert np.abs(t_peer - arm.fk(q)).max() <= 1e-12
        assert np.abs(t_peer - numpy_fk(q)).max() <= 1e-12
    agree = fk_agreement(n=100, seed=3)
    assert agree.n == 100 and agree.max_abs_diff <= 1e-12


def test_peer_ik_on_fk_targets():
    arm = Arm()
    rng = np.random.default_rng(22)
    ok = 0
    for i, q in enumerate(rng.uniform(-math.pi / 2, math.pi / 2, (20, 5))):
        p = arm.position(q)
        s = peer_ik(p, arm=arm, seed=i)
        # the reported error is our FK's, independent of the peer
        assert s.position_error_m == pytest.approx(np.linalg.norm(arm.position(s.q) - p))
        if s.success:
            ok += 1
            assert s.position_error_m <= 1e-9 and np.all(np.abs(s.q) <= math.pi / 2 + 1e-12)
    assert ok >= 15  # measured 19 of 20 (misses: solutions beyond the limits)
    far = peer_ik([1.0, 0.0, 0.0], arm=arm, slimit=2)
    assert not far.success and far.position_error_m > 0.3


def test_compare_ik_same_targets_and_seeded():
    a = compare_ik(n=20, seed=5)
    b = compare_ik(n=20, seed=5)
    assert a.n == 20 and a.ours_success_rate == 1.0 and a.ours_max_error_m <= 1e-9
    assert 0.5 <= a.peer_success_rate <= 1.0
    assert a.peer_success_rate == b.peer_success_rate and a.peer_max_error_m == b.peer_max_error_m
    assert a.ours_mean_time_s > 0.0 and a.peer_mean_time_s > 0.0

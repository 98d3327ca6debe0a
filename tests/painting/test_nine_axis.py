"""Tests of airis.painting.nine_axis (paper 04, Eq. 8, Table 1) against Pinocchio's model
of the same DH table and the Eq. 8 chain written out as 4×4 matrices."""

from __future__ import annotations

import math

import numpy as np
import pytest

from airis.painting import nine_axis
from tests.painting.nine_axis_reference import (
    PI,
    TABLE1,
    eq8,
    pin_pose,
    random_configs,
    rot_x,
    trans,
)


def test_table1_as_printed():
    rows = nine_axis.TABLE1_DH.rows
    assert nine_axis.TABLE1_DH.convention == "standard"
    assert [(r.d, r.a, r.alpha, r.theta) for r in rows] == [(*row, 0.0) for row in TABLE1]
    assert all(r.lower == -2 * PI and r.upper == 2 * PI for r in rows)
    assert np.array_equal(nine_axis.T_TOOL, trans(5.5, 94.5, 165.5))
    assert np.array_equal(nine_axis.T_DIS, trans(0.0, 0.0, 113.0))
    assert np.allclose(nine_axis.ROT_X_PI, rot_x(PI), atol=1e-15)


def test_fk_matches_pinocchio_model():
    rng = np.random.default_rng(0)
    q, p = random_configs(rng, 200)
    T = nine_axis.fk(p, q)
    ref = np.stack([pin_pose(pi, qi) for pi, qi in zip(p, q, strict=True)])
    assert np.abs(T - ref).max() <= 1e-9


def test_fk_matches_eq8_product():
    rng = np.random.default_rng(1)
    q, p = random_configs(rng, 100)
    q[:50] *= 2.0  # the full ±2π range
    T = nine_axis.fk(p, q)
    ref = np.stack([eq8(pi, qi) for pi, qi in zip(p, q, strict=True)])
    assert np.abs(T - ref).max() <= 1e-9


def test_fk_broadcasts_and_zero_pose():
    q = np.zeros(6)
    # q = 0: arm stretched along x0; hung by Rot(x, π).
    T = nine_axis.fk(np.zeros(3), q)
    assert np.allclose(T, eq8(np.zeros(3), q), atol=1e-12)
    qs = np.random.default_rng(2).uniform(-PI, PI, (4, 3, 6))
    T = nine_axis.fk(np.array([10.0, 20.0, 30.0]), qs)
    assert T.shape == (4, 3, 4, 4)
    assert np.allclose(T[2, 1], eq8(np.array([10.0, 20.0, 30.0]), qs[2, 1]), atol=1e-9)


def test_spray_axis_and_flange_positions():
    rng = np.random.default_rng(3)
    q, p = random_configs(rng, 50)
    T = nine_axis.fk(p, q)
    flange = nine_axis.flange_positions(T)
    for i in range(50):
        t6 = pin_pose(p[i], q[i], "link_6")
        assert np.allclose(flange[i], t6[:3, 3], atol=1e-9)
        # T_tool, T_dis are translations: the spray axis is the flange z axis, and the
        # target is 113 mm along it from the gun.
        assert np.allclose(T[i, :3, 2], t6[:3, 2], atol=1e-12)
        gun = t6 @ nine_axis.T_TOOL
        assert np.allclose(T[i, :3, 3], gun[:3, 3] + 113.0 * t6[:3, 2], atol=1e-9)


def test_pose_error():
    T = np.eye(4)
    Tt = trans(3.0, 4.0, 0.0) @ rot_x(math.radians(3.0))
    err = nine_axis.pose_error(T, Tt)
    assert err.position_mm == pytest.approx(5.0)
    assert err.axis_deg == pytest.approx(3.0)
    # Rotation about the spray axis is not an axis error.
    rz = np.eye(4)
    rz[:2, :2] = [[0.0, -1.0], [1.0, 0.0]]
    assert nine_axis.pose_error(rz, T).axis_deg == pytest.approx(0.0, abs=1e-12)
    assert nine_axis.pose_error(np.stack([T, Tt]), Tt).position_mm.shape == (2,)

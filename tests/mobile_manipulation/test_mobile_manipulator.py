"""Tests of airis.mobile_manipulation.mobile_manipulator (paper 01, Section 2 and Tables 1-2).

References: the numpy DH product of Table 1 (:meth:`DHTable.fk`, written out here from the
paper), central finite differences, the nonholonomic constraint of a differential drive,
a fixed-base UR5 (DH rows of Table 1 and the example-robot-data URDF) and hand-written
platform transforms.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from airis.core.dh import DHRow, DHTable, build_model
from airis.core.robot import RobotModel, example_robot_urdf, load_urdf
from airis.errors import InputError, RobotModelError
from airis.mobile_manipulation.mobile_manipulator import (
    ITRI_A_ZPJ_FIXED,
    MobileManipulator,
    itri_mobile_manipulator,
    mobile_manipulator_from_urdf,
)
from tests.mobile_manipulation.mm_reference import PAPER01_QA, central_difference

PI = math.pi


# ----- independent references ------------------------------------------------------------
def table1(a_zpj: float = -0.049) -> DHTable:
    """Paper 01 Table 1 as printed: platform θ_p, lift z_pj, UR5 (θ_1 = q_a1 + π)."""
    printed = [  # (a, α, d offset, θ offset, joint)
        (0.0, 0.0, 0.0, 0.0, "revolute"),
        (a_zpj, 0.0, 0.5562, 0.0, "prismatic"),
        (0.0, PI / 2, 0.08916, PI, "revolute"),
        (-0.425, 0.0, 0.0, 0.0, "revolute"),
        (-0.39225, 0.0, 0.0, 0.0, "revolute"),
        (0.0, PI / 2, 0.1093, 0.0, "revolute"),
        (0.0, -PI / 2, 0.09465, 0.0, "revolute"),
        (0.0, 0.0, 0.0823, 0.0, "revolute"),
    ]
    rows = [DHRow(a=a, alpha=al, d=d, theta=th, joint=j) for a, al, d, th, j in printed]
    return DHTable(rows=rows, name="table1")


def trans(x: float, y: float, z: float) -> np.ndarray:
    t = np.eye(4)
    t[:3, 3] = (x, y, z)
    return t


def platform_pose(x: float, y: float, theta: float) -> np.ndarray:
    t = trans(x, y, 0.0)
    c, s = math.cos(theta), math.sin(theta)
    t[:2, :2] = [[c, -s], [s, c]]
    return t


def twist_from_poses(tp: np.ndarray, tm: np.ndarray, t0: np.ndarray, eps: float) -> np.ndarray:
    """[v; ω] (world axes, origin at the frame) from poses at q ± eps."""
    v = (tp[:3, 3] - tm[:3, 3]) / (2 * eps)
    dr = (tp[:3, :3] - tm[:3, :3]) / (2 * eps) @ t0[:3, :3].T
    return np.concatenate([v, [dr[2, 1], dr[0, 2], dr[1, 0]]])


# ----- fixtures ---------------------------------------------------------------------------
MOUNT = platform_pose(0.12, -0.05, 0.3) @ trans(0.0, 0.0, 0.42)


@pytest.fixture(scope="module")
def ur5_mm() -> MobileManipulator:
    return mobile_manipulator_from_urdf(example_robot_urdf("ur5"), "tool0", mount=MOUNT)


@pytest.fixture(scope="module")
def robots(itri, itri_omni, ur5_mm) -> dict[str, MobileManipulator]:
    return {"itri": itri, "itri_omni": itri_omni, "ur5_urdf": ur5_mm}


def unit_to_q(robot: MobileManipulator, t: list[float]) -> np.ndarray:
    """Map [0, 1]^n into the limits (platform pose in [-3, 3])."""
    lo = np.where(np.isfinite(robot.lower), robot.lower, -3.0)
    hi = np.where(np.isfinite(robot.upper), robot.upper, 3.0)
    return lo + np.asarray(t) * (hi - lo)


unit10 = st.lists(st.floats(0.0, 1.0), min_size=10, max_size=10)


# ----- structure and data -----------------------------------------------------------------
def test_itri_structure_and_table2_limits(itri):
    assert itri.nq == 10 and itri.nu == 9 and itri.base_kind == "differential"
    assert itri.joint_names == ["x_p", "y_p", "theta_p", "z_pj"] + [f"q_a{i}" for i in range(1, 7)]
    assert itri.arm_joint_indices == (4, 5, 6, 7, 8, 9)  # UR5 joints, not the lift
    inf = math.inf
    np.testing.assert_array_equal(
        itri.lower, [-inf, -inf, -inf, 0.0, -1.7453, -PI / 2, 0.0] + [-2 * PI] * 3
    )
    np.testing.assert_array_equal(
        itri.upper, [inf, inf, inf, 0.25, 0.0175, 0.4363, PI] + [2 * PI] * 3
    )
    np.testing.assert_array_equal(itri.u_max, [0.3, PI / 2, 0.025] + [PI] * 6)
    assert not itri.u_max.flags.writeable and not itri.lower.flags.writeable


def test_random_configuration_within_limits(itri):
    q = np.array([itri.random_configuration(np.random.default_rng(s)) for s in range(50)])
    assert np.all(q >= itri.lower) and np.all(q <= itri.upper)
    assert np.all(np.abs(q[:, :3]) <= PI)


# ----- forward kinematics -----------------------------------------------------------------
@pytest.mark.parametrize("a_zpj", [-0.049, ITRI_A_ZPJ_FIXED])
def test_fk_matches_table1_dh_product(a_zpj):
    robot = itri_mobile_manipulator(a_zpj=a_zpj)
    table = table1(a_zpj)
    rng = np.random.default_rng(3)
    for _ in range(30):
        q = robot.random_configuration(rng, unbounded=5.0)
        ref = table.fk(q[2:], base=trans(q[0], q[1], 0.0))
        np.testing.assert_allclose(robot.fk(q), ref, rtol=0, atol=1e-12)


def test_errata_a_zpj_reproduces_the_papers_start_pose():
    """Sec. 5.4 start: P_0 = (−0.009, −0.6491, 0.9884); within 2 cm only with a = +0.011."""
    q = np.concatenate([[-0.1, -0.13, -PI / 2, 0.2], PAPER01_QA])
    p0 = np.array([-0.009, -0.6491, 0.9884])
    printed = itri_mobile_manipulator().fk(q)[:3, 3]
    fixed = itri_mobile_manipulator(a_zpj=ITRI_A_ZPJ_FIXED).fk(q)[:3, 3]
    assert np.linalg.norm(fixed - p0) < 0.02 < np.linalg.norm(printed - p0)


def test_ur5_urdf_variant_fk_is_platform_mount_and_urdf_fk(ur5_mm):
    ur5 = load_urdf(example_robot_urdf("ur5"), with_collision=False)
    assert ur5_mm.nq == 9 and ur5_mm.nu == 8 and ur5_mm.arm_joint_indices == tuple(range(3, 9))
    assert ur5_mm.arm_base_frame == "base_link"
    rng = np.random.default_rng(5)
    for _ in range(20):
        q = ur5_mm.random_configuration(rng)
        ref = platform_pose(*q[:3]) @ MOUNT @ ur5.fk(q[3:], "tool0")
        np.testing.assert_allclose(ur5_mm.fk(q), ref, rtol=0, atol=1e-12)
    np.testing.assert_allclose(ur5_mm.u_max[2:], ur5.limits.velocity)
    assert np.all(np.isinf(ur5_mm.u_max[:2]))


# ----- Jacobians --------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["itri", "itri_omni", "ur5_urdf"])
def test_jacobian_matches_finite_differences_of_fk(robots, name):
    robot = robots[name]
    rng = np.random.default_rng(7)
    eps = 1e-6
    for _ in range(5):
        q = robot.random_configuration(rng)
        jac = robot.jacobian(q)
        assert jac.shape == (6, robot.nq)
        t0 = robot.fk(q)
        for i in range(robot.nq):
            dq = np.zeros(robot.nq)
            dq[i] = eps
            col = twist_from_poses(robot.fk(q + dq), robot.fk(q - dq), t0, eps)
            np.testing.assert_allclose(jac[:, i], col, rtol=0, atol=1e-6)


def test_arm_jacobian_is_the_fixed_base_ur5_in_its_base_frame(itri):
    """J_a equals the Jacobian of the six UR5 rows alone, at the flange, in the UR5 base."""
    ur5 = build_model(DHTable(rows=table1().rows[2:], name="ur5_rows"))
    rng = np.random.default_rng(11)
    for _ in range(10):
        q = itri.random_configuration(rng)
        ref = ur5.jacobian(q[4:], "tool", "local_world_aligned")
        np.testing.assert_allclose(itri.arm_jacobian(q), ref, rtol=0, atol=1e-12)


def test_arm_jacobian_of_urdf_variant_matches_the_urdf_robot(ur5_mm):
    ur5 = load_urdf(example_robot_urdf("ur5"), with_collision=False)
    q = ur5_mm.random_configuration(np.random.default_rng(2))
    ref = ur5.jacobian(q[3:], "tool0", "local_world_aligned")  # URDF root axes
    np.testing.assert_allclose(ur5_mm.arm_jacobian(q), ref, rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", ["itri", "itri_omni", "ur5_urdf"])
@pytest.mark.parametrize("kind", ["J", "Jbar", "Ja"])
def test_jacobian_derivatives_match_central_differences(robots, name, kind):
    robot = robots[name]
    f, df = {
        "J": (robot.jacobian, robot.jacobian_derivatives),
        "Jbar": (robot.reduced_jacobian, robot.reduced_jacobian_derivatives),
        "Ja": (robot.arm_jacobian, robot.arm_jacobian_derivatives),
    }[kind]
    rng = np.random.default_rng(13)
    for _ in range(5):
        q = robot.random_configuration(rng)
        analytic = df(q)
        assert analytic.shape == (robot.nq, *f(q).shape)
        np.testing.assert_allclose(analytic, central_difference(f, q), rtol=0, atol=1e-6)


@settings(max_examples=25, deadline=None)
@given(unit10)
def test_itri_derivatives_match_central_differences_property(itri, t):
    q = unit_to_q(itri, t)
    for f, df in (
        (itri.jacobian, itri.jacobian_derivatives),
        (itri.reduced_jacobian, itri.reduced_jacobian_derivatives),
        (itri.arm_jacobian, itri.arm_jacobian_derivatives),
    ):
        np.testing.assert_allclose(df(q), central_difference(f, q), rtol=0, atol=1e-6)


# ----- input map S(q) ---------------------------------------------------------------------
@settings(max_examples=50, deadline=None)
@given(unit10, st.lists(st.floats(-1.0, 1.0, allow_subnormal=False), min_size=9, max_size=9))
def test_differential_S_satisfies_the_nonholonomic_constraint(itri, t, u):
    q = unit_to_q(itri, t)
    s = itri.S(q)
    assert s.shape == (10, 9)
    qdot = s @ np.asarray(u)
    theta = q[2]
    assert abs(qdot[1] * math.cos(theta) - qdot[0] * math.sin(theta)) < 1e-12  # no sideslip
    assert np.linalg.matrix_rank(s) == 9  # δ_m admissible directions
    np.testing.assert_array_equal(qdot[3:], u[2:])  # q̇_a = u_a (Eq. 3)
    np.testing.assert_allclose(qdot[0] * math.cos(theta) + qdot[1] * math.sin(theta), u[0])
    assert qdot[2] == u[1]


def test_dS_matches_central_differences(itri):
    q = itri.random_configuration(np.random.default_rng(17))
    np.testing.assert_allclose(itri.dS(q), central_difference(itri.S, q), rtol=0, atol=1e-9)
    assert np.count_nonzero(itri.dS(q)[np.arange(10) != 2]) == 0


def test_omni_base_has_identity_S_and_reduced_jacobian_equals_jacobian(itri_omni):
    assert itri_omni.nu == 10
    np.testing.assert_array_equal(itri_omni.u_max[:3], [0.3, 0.3, PI / 2])
    q = itri_omni.random_configuration(np.random.default_rng(19))
    np.testing.assert_array_equal(itri_omni.S(q), np.eye(10))
    assert not np.any(itri_omni.dS(q))
    np.testing.assert_array_equal(itri_omni.reduced_jacobian(q), itri_omni.jacobian(q))
    np.testing.assert_array_equal(
        itri_omni.reduced_jacobian_derivatives(q), itri_omni.jacobian_derivatives(q)
    )


def test_reduced_jacobian_is_J_times_S(itri):
    q = itri.random_configuration(np.random.default_rng(23))
    np.testing.assert_allclose(itri.reduced_jacobian(q), itri.jacobian(q) @ itri.S(q))


# ----- errors -----------------------------------------------------------------------------
def test_bad_inputs_raise_airis_errors(itri):
    with pytest.raises(InputError, match="base_kind"):
        itri_mobile_manipulator("tracked")  # type: ignore[arg-type]
    with pytest.raises(InputError, match=r"shape \(10,\)"):
        itri.fk(np.zeros(9))
    with pytest.raises(InputError, match="finite"):
        itri.jacobian(np.full(10, np.nan))
    with pytest.raises(InputError, match="u_max"):
        MobileManipulator(itri.model, "differential", "tool", "arm_base", (4, 5), np.ones(3))
    with pytest.raises(InputError, match="arm_joint_indices"):
        MobileManipulator(itri.model, "differential", "tool", "arm_base", (1, 5), np.ones(9))
    with pytest.raises(RobotModelError, match="between the arm base"):
        MobileManipulator(itri.model, "differential", "tool", "arm_base", (3, 5), np.ones(9))
    with pytest.raises(RobotModelError, match="no frame"):
        MobileManipulator(itri.model, "differential", "nope", "arm_base", (4,), np.ones(9))


def test_model_without_platform_is_rejected():
    fixed = load_urdf(example_robot_urdf("ur5"), with_collision=False)
    with pytest.raises(RobotModelError, match="PX -> PY -> RZ"):
        MobileManipulator(fixed, "omni", "tool0", "base_link", (3,), np.ones(6))
    with pytest.raises(InputError, match="RobotModel"):
        MobileManipulator(fixed.model, "omni", "tool0", "base_link", (3,), np.ones(6))  # type: ignore[arg-type]


def test_multi_dof_joint_is_rejected():
    m = pin.Model()
    for jm, name in (
        (pin.JointModelPX(), "x"),
        (pin.JointModelPY(), "y"),
        (pin.JointModelRZ(), "t"),
    ):
        m.addJoint(m.njoints - 1, jm, pin.SE3.Identity(), name)
    m.addJoint(3, pin.JointModelSpherical(), pin.SE3.Identity(), "ball")
    with pytest.raises(RobotModelError, match="1-dof"):
        MobileManipulator(RobotModel(model=m), "omni", "ball", "t", (3,), np.ones(6))


def test_urdf_builder_errors():
    urdf = example_robot_urdf("ur5")
    with pytest.raises(RobotModelError, match="no frame 'flange'"):
        mobile_manipulator_from_urdf(urdf, "flange")
    with pytest.raises(RobotModelError, match="no arm joint 'elbow'"):
        mobile_manipulator_from_urdf(urdf, "tool0", arm_joints=["elbow"])
    with pytest.raises(InputError, match="rigid"):
        mobile_manipulator_from_urdf(urdf, "tool0", mount=2 * np.eye(4))
    with pytest.raises(InputError, match="platform_velocity"):
        mobile_manipulator_from_urdf(urdf, "tool0", platform_velocity=(0.3, -1.0))
    sub = mobile_manipulator_from_urdf(
        urdf, "tool0", arm_joints=["shoulder_lift_joint", "elbow_joint"], base_kind="omni"
    )
    assert sub.arm_joint_indices == (4, 5) and sub.arm_jacobian(np.zeros(9)).shape == (6, 2)

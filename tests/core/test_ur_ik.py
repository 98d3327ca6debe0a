"""Tests of the closed-form UR kinematics (airis.core.ur_ik) against Pinocchio."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

from airis.core.robot import load_example_robot
from airis.core.ur_ik import (
    SLOT_LABELS,
    UR_DH,
    URKinematics,
    wrap_angle,
)
from airis.errors import InputError, RobotModelError

PI = np.pi


@pytest.fixture(scope="module", params=["ur3", "ur5"])
def arm(request):
    robot = load_example_robot(request.param, with_collision=False)
    return robot, URKinematics.from_robot(robot, request.param)


@pytest.fixture(scope="module")
def ur5():
    robot = load_example_robot("ur5", with_collision=False)
    return robot, URKinematics.from_robot(robot, "ur5")


def pose_error(kin: URKinematics, q: np.ndarray, T: np.ndarray) -> np.ndarray:
    """Max abs entry difference between fk(q) and T, per leading index."""
    return np.abs(kin.fk(q) - T).max(axis=(-2, -1))


def recovery_error(sols: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Min over the 8 slots of the max wrapped joint difference to q (NaN-free result)."""
    d = np.abs(wrap_angle(sols - q[..., None, :])).max(axis=-1)
    return np.nanmin(np.where(np.isnan(d), np.inf, d), axis=-1)


def check_round_trip(kin: URKinematics, q: np.ndarray, recover_tol: float | None = 1e-7):
    T = kin.fk(q)
    sols = kin.ik(T)
    valid = ~np.isnan(sols[..., 0])
    # A solution row is all-NaN or all-finite.
    assert np.array_equal(np.isnan(sols).any(axis=-1), np.isnan(sols).all(axis=-1))
    assert np.all(valid.sum(axis=-1) >= 1)
    T_sols = np.broadcast_to(T[..., None, :, :], (*sols.shape[:-1], 4, 4))
    assert pose_error(kin, sols[valid], T_sols[valid]).max() <= 1e-9
    assert np.nanmax(np.abs(sols)) <= PI
    if recover_tol is not None:
        assert recovery_error(sols, q).max() <= recover_tol
    return sols


# ----- construction ---------------------------------------------------------------------
def test_ur_dh_table():
    assert set(UR_DH) == {"ur3", "ur5", "ur10", "ur3e", "ur5e", "ur10e"}
    for p in UR_DH.values():
        assert p["a2"] < 0 and p["a3"] < 0 and p["d1"] > 0
    assert SLOT_LABELS[5] == (1, 0, 1)


def test_fk_matches_pinocchio(arm):
    robot, kin = arm
    q = np.random.default_rng(1).uniform(-PI, PI, size=(200, 6))
    assert np.abs(kin.fk(q) - robot.fk_batch(q, "tool0")).max() <= 1e-12
    assert kin.fk(q[0]).shape == (4, 4)


def test_from_robot_constant_transforms(ur5):
    robot, kin = ur5
    rz_pi = np.diag([-1.0, -1.0, 1.0, 1.0])  # the URDF's `base` frame
    assert np.abs(kin.T_base_dh - rz_pi).max() <= 1e-9
    assert np.abs(kin.T_flange_tool - np.eye(4)).max() <= 1e-9  # tool0 is the flange
    assert np.abs(kin.joint_offsets).max() <= 1e-10  # only the URDF's rounded pi/2
    other = URKinematics.from_robot(robot, "ur5", base_frame="base")
    assert np.abs(other.T_base_dh - np.eye(4)).max() <= 1e-9


def test_from_robot_ur10_and_mismatch():
    robot = load_example_robot("ur10", with_collision=False)
    URKinematics.from_robot(robot, "UR10")
    with pytest.raises(RobotModelError, match="does not match UR family 'ur5' within 1e-09"):
        URKinematics.from_robot(robot, "ur5")
    with pytest.raises(RobotModelError, match="unknown UR family"):
        URKinematics.from_robot(robot, "kr6")
    with pytest.raises(RobotModelError, match="no frame"):
        URKinematics.from_robot(robot, "ur10", tool_frame="nope")


def test_dataclass_validation():
    with pytest.raises(ValueError, match="a2 and a3"):
        URKinematics(0.1, 0.0, -0.3, 0.1, 0.1, 0.1)
    bad = np.eye(4)
    bad[0, 0] = 2.0
    with pytest.raises(InputError, match="rigid"):
        URKinematics.from_family("ur5", T_base_dh=bad)
    with pytest.raises(ValueError, match="joint_offsets"):
        URKinematics.from_family("ur5", joint_offsets=np.zeros(5))
    kin = URKinematics.from_family("ur5")
    assert not kin.T_base_dh.flags.writeable
    with pytest.raises(AttributeError):
        kin.d1 = 1.0  # type: ignore[misc]


# ----- inverse kinematics ---------------------------------------------------------------
def test_ik_round_trip_against_pinocchio(arm):
    robot, kin = arm
    q = np.random.default_rng(2).uniform(-PI, PI, size=(300, 6))
    T = robot.fk_batch(q, "tool0")
    sols = kin.ik(T)
    valid = ~np.isnan(sols[..., 0])
    pin_T = robot.fk_batch(sols[valid], "tool0")
    assert np.abs(pin_T - np.repeat(T, valid.sum(axis=1), axis=0)).max() <= 1e-9
    assert recovery_error(sols, q).max() <= 1e-7


def test_generic_poses_have_8_distinct_solutions(ur5):
    _, kin = ur5
    for q in ([0.3, -1.2, 1.4, -0.8, 1.1, 0.5], [-2.0, -0.6, -1.9, 2.5, -0.7, 3.0]):
        sols = check_round_trip(kin, np.array(q))
        assert not np.isnan(sols).any()
        d = np.abs(wrap_angle(sols[:, None] - sols[None])).max(axis=-1)
        assert d[~np.eye(8, dtype=bool)].min() > 1e-3


def test_batch_shapes_and_offsets():
    rng = np.random.default_rng(3)
    a = np.eye(4)
    a[:3, :3] = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    a[:3, 3] = [0.4, -0.2, 0.8]
    b = np.eye(4)
    b[:3, :3] = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
    b[:3, 3] = [0.01, 0.02, 0.15]
    kin = URKinematics.from_family(
        "ur10e", T_base_dh=a, T_flange_tool=b, joint_offsets=[0.1, -0.2, 3.0, 0.5, -1.0, 2.0]
    )
    q = rng.uniform(-PI, PI, size=(2, 3, 6))
    sols = check_round_trip(kin, q)
    assert sols.shape == (2, 3, 8, 6)
    assert kin.ik(kin.fk(q[0, 0])).shape == (8, 6)
    # More poses than one vectorized pass holds.
    check_round_trip(kin, rng.uniform(-PI, PI, size=(2100, 6)))


def test_unreachable_poses_are_all_nan(ur5):
    _, kin = ur5
    far = np.eye(4)
    far[:3, 3] = [5.0, 0.0, 0.0]
    on_axis = np.eye(4)  # wrist centre on the base axis: closer than d4
    on_axis[:3, 3] = [0.0, 0.0, 0.4]
    assert np.isnan(kin.ik(np.stack([far, on_axis]))).all()


def test_non_rigid_target_gives_no_wrong_solution(ur5):
    _, kin = ur5
    T = kin.fk(np.array([0.3, -1.2, 1.4, -0.8, 1.1, 0.5]))
    T[:3, :3] *= 1.001
    assert np.isnan(kin.ik(T)).all()


def test_wrist_near_singular_round_trip(ur5):
    _, kin = ur5
    q = np.array([0.3, -1.2, 1.4, -0.8, 1e-10, 0.5])
    # q6 is determined only to ~eps/|sin q5| ~ 1e-6 here (and q4, q2, q3 follow).
    check_round_trip(kin, q, recover_tol=1e-5)


def test_wrist_exact_singular_sets_q6_zero(ur5):
    _, kin = ur5
    q = np.array([0.3, -1.2, 1.4, -0.8, 0.0, 0.5])
    sols = check_round_trip(kin, q, recover_tol=None)
    same_shoulder = np.abs(wrap_angle(sols[:, 0] - q[0])) < 1e-9
    assert same_shoulder.sum() == 4
    assert np.all(sols[same_shoulder, 5] == 0.0)
    # Both wrist slots coincide; joints 2+3+4+6 (the in-plane angle) are preserved.
    np.testing.assert_allclose(sols[4:6], sols[6:8], atol=1e-12)
    plane = wrap_angle(sols[same_shoulder][:, [1, 2, 3, 5]].sum(axis=1) - q[[1, 2, 3, 5]].sum())
    assert np.abs(plane).max() <= 1e-9


def test_wrist_singular_moves_q6_when_q6_zero_is_out_of_reach(ur5):
    _, kin = ur5
    q = np.array([0.3, -1.2, 0.05, -0.8, 0.0, 2.5])  # q6 = 0 would over-stretch the elbow
    sols = check_round_trip(kin, q, recover_tol=None)
    same = np.abs(wrap_angle(sols[:, 0] - q[0])) < 1e-9
    assert same.sum() == 4 and not np.isnan(sols[same]).any()
    assert np.all(np.abs(sols[same, 5]) > 0.1)
    np.testing.assert_allclose(sols[4:6], sols[6:8], atol=1e-9)


def test_stretched_elbow_keeps_both_solutions(ur5):
    _, kin = ur5
    for q3 in (0.0, 1e-12):
        q = np.array([0.3, -1.2, q3, -0.8, 1.1, 0.5])
        sols = check_round_trip(kin, q)
        k = int(np.nanargmin(np.abs(wrap_angle(sols - q)).max(axis=1))) // 2
        pair = sols[2 * k : 2 * k + 2]
        assert not np.isnan(pair).any()
        assert np.abs(pair[0] - pair[1]).max() <= 1e-7


def test_shoulder_singular_round_trip(ur5):
    _, kin = ur5
    a2, a3 = kin.a2, kin.a3
    q3 = 1.0
    q2 = brentq(lambda x: a2 * np.cos(x) + a3 * np.cos(x + q3), -PI / 2 - 0.5, -PI / 2 + 1.0)
    q = np.array([0.3, q2, q3, -q2 - q3, 0.9, 0.5])  # wrist centre at |d4| from the base axis
    sols = check_round_trip(kin, q)
    np.testing.assert_allclose(sols[:4, 0], sols[4:, 0], atol=1e-6)  # shoulders coincide


@settings(max_examples=150, deadline=None)
@given(q=st.lists(st.floats(-PI, PI, allow_nan=False), min_size=6, max_size=6))
def test_ik_round_trip_property(ur5, q):
    _, kin = ur5
    q = np.array(q)
    T = kin.fk(q)
    sols = kin.ik(T)
    valid = ~np.isnan(sols[:, 0])
    if valid.any():
        assert pose_error(kin, sols[valid], T).max() <= 1e-9
    th = q + kin.joint_offsets
    shoulder = kin.a2 * np.cos(th[1]) + kin.a3 * np.cos(th[1] + th[2])
    shoulder += kin.d5 * np.sin(th[1:4].sum())  # 0 at the shoulder singularity
    wrist, elbow = abs(np.sin(th[4])), abs(np.sin(th[2]))
    if wrist > 1e-6:
        assert valid.any()
    # q is recovered to 1e-7 off the singularities; the pose fixes it only to ~sqrt(eps)
    # times a conditioning factor at a stretched/folded elbow or the shoulder singularity,
    # and to ~eps/|sin q5| near the wrist singularity (amplified by the others).
    if min(wrist, elbow, abs(shoulder)) > 1e-3:
        assert recovery_error(sols, q) <= 1e-7
    elif wrist > 1e-3:
        assert recovery_error(sols, q) <= 1e-5

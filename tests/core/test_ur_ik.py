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
    BranchSet,
    URKinematics,
    fit_to_limits,
    limit_fit,
    track_branches,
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


# ----- branch tracking ------------------------------------------------------------------
def sine_path(n: int, q0, amp, freq) -> np.ndarray:
    t = np.linspace(0.0, 1.0, n)[:, None]
    return np.asarray(q0) + np.asarray(amp) * np.sin(2 * PI * np.asarray(freq) * t)


def reference_track(sols: np.ndarray, max_step) -> dict[int, tuple[list[int], int]]:
    """Plain-loop nearest-neighbour tracking: start slot -> (slots, broken_at)."""
    out = {}
    for s in np.flatnonzero(~np.isnan(sols[0, :, 0])):
        cur, row, broken = int(s), [int(s)], -1
        for k in range(1, len(sols)):
            d = (np.abs(wrap_angle(sols[k] - sols[k - 1, cur])) / max_step).max(axis=1)
            d[np.isnan(d)] = np.inf
            if d.min() > 1.0:
                broken = k
                break
            if d[cur] > d.min() + 1e-12:
                cur = int(np.flatnonzero(d <= d.min() + 1e-12)[0])
            row.append(cur)
        out[int(s)] = (row, broken)
    return out


def matching_branch(bs: BranchSet, q: np.ndarray, tol: float) -> int:
    shift = 2 * PI * np.round((bs.paths[:, :1] - q[:1]) / (2 * PI))  # start turns
    err = np.nanmax(np.abs(bs.paths - shift - q), axis=(1, 2))
    hits = np.flatnonzero(err <= tol)
    assert len(hits) == 1, err
    return int(hits[0])


def assert_matches_reference(bs: BranchSet, sols: np.ndarray, max_step) -> None:
    ref = reference_track(sols, max_step)
    for b, s in enumerate(bs.start_slots):
        row, broken = ref[int(s)]
        assert bs.broken_at[b] == broken
        assert list(bs.slots[b, : len(row)]) == row
        assert np.all(bs.slots[b, len(row) :] == -1)
        assert np.isnan(bs.paths[b, len(row) :]).all()


def test_track_recovers_smooth_path(ur5):
    _, kin = ur5
    # q6 crosses ±pi: the recovered branch must be unwrapped.
    q = sine_path(
        400, [0.3, -1.2, 1.4, -0.8, 1.1, 3.0], [0.8, 0.4, 0.5, 0.7, 0.6, 0.5], [1, 2, 1, 3, 1, 2]
    )
    sols = kin.ik(kin.fk(q))
    bs = track_branches(sols, 0.1)
    b = matching_branch(bs, q, 1e-8)
    assert bs.broken_at[b] == -1 and bs.ok[b]
    assert np.all(bs.slots[b] == bs.start_slots[b])  # the common case: one slot
    assert np.abs(np.diff(bs.paths[b], axis=0)).max() <= 0.1
    assert bs.paths[b, :, 5].max() > PI  # continuous beyond +pi
    assert len(bs.continuous) == int(bs.ok.sum())
    assert_matches_reference(bs, sols, 0.1)
    # Per-joint steps: joint 6 may not move 0.1 rad per sample -> that branch breaks.
    tight = track_branches(sols, np.array([0.1, 0.1, 0.1, 0.1, 0.1, 0.001]))
    assert np.all(tight.broken_at == 1)


def test_track_through_wrist_crossing(ur5):
    _, kin = ur5
    q = sine_path(
        301, [0.3, -1.2, 1.4, -0.8, 0.0123, 0.5], [0.5, 0.3, 0.4, 0.6, 0.3, 0.8], [1, 1, 1, 2, 1, 1]
    )
    assert np.abs(np.sin(q[:, 4])).min() > 1e-4  # passes near, never onto, the singularity
    sols = kin.ik(kin.fk(q))
    bs = track_branches(sols, 0.1)
    b = matching_branch(bs, q, 1e-8)
    assert bs.broken_at[b] == -1
    wrist_bits = (bs.slots[b] >> 1) & 1
    assert len(np.unique(wrist_bits)) == 2  # it changed slot where q5 changed sign
    assert_matches_reference(bs, sols, 0.1)


@pytest.mark.parametrize("case", ["elbow", "shoulder", "random"])
@pytest.mark.parametrize("max_step", [0.05, 0.3, (0.3, 0.3, 0.3, 0.3, 0.3, 0.02)])
def test_track_matches_plain_nearest_neighbour(ur5, case, max_step):
    _, kin = ur5
    rng = np.random.default_rng(7)
    if case == "elbow":  # passes near the stretched elbow (q3 changes sign)
        q = sine_path(
            200,
            [0.3, -1.2, 0.003, -0.8, 1.1, 0.5],
            [0.2, 0.2, 0.05, 0.2, 0.2, 0.2],
            [1, 1, 1, 1, 1, 1],
        )
    elif case == "shoulder":  # crosses the shoulder singularity
        a2, a3 = kin.a2, kin.a3
        q2 = brentq(lambda x: a2 * np.cos(x) + a3 * np.cos(x + 1.0), -PI / 2 - 0.5, -PI / 2 + 1)
        q = sine_path(
            200,
            [0.3, q2 + 0.001, 1.0, -q2 - 1.0, 0.9, 0.5],
            [0.1, 0.05, 0.0, 0.0, 0.1, 0.1],
            [1, 1, 1, 1, 1, 1],
        )
    else:
        q = sine_path(300, rng.uniform(-PI, PI, 6), rng.uniform(0.5, 2.0, 6), rng.integers(1, 3, 6))
    sols = kin.ik(kin.fk(q))
    bs = track_branches(sols, np.array(max_step))
    assert_matches_reference(bs, sols, np.array(max_step))


def test_track_exact_wrist_singularity_breaks_with_index(ur5):
    _, kin = ur5
    n = 41
    q = np.tile([0.3, -1.2, 1.4, -0.8, 0.0, 0.7], (n, 1))
    q[:, 4] = np.linspace(-0.2, 0.2, n)
    q[20, 4] = 0.0  # exactly singular: ik sets q6 = 0, a jump of 0.7 rad
    sols = kin.ik(kin.fk(q))
    bs = track_branches(sols, 0.2)
    shift = 2 * PI * np.round((bs.paths[:, :1] - q[:1]) / (2 * PI))
    err = np.nanmax(np.abs(bs.paths[:, :20] - shift - q[:20]), axis=(1, 2))
    b = int(np.argmin(err))
    assert err[b] <= 1e-8
    assert bs.broken_at[b] == 20
    assert np.isnan(bs.paths[b, 20:]).all() and np.all(bs.slots[b, 20:] == -1)
    assert_matches_reference(bs, sols, 0.2)


def test_track_merges_coinciding_start_slots(ur5):
    _, kin = ur5
    q = sine_path(
        100, [0.3, -1.2, 0.0, -0.8, 1.1, 0.5], [0.3, 0.2, 0.0, 0.3, 0.2, 0.4], [1, 1, 1, 1, 1, 1]
    )
    sols = kin.ik(kin.fk(q))  # elbow stretched all along: its two slots coincide
    bs = track_branches(sols, 0.1)
    b = matching_branch(bs, q, 1e-7)
    pair = {int(bs.start_slots[b]) & ~1, int(bs.start_slots[b]) | 1}
    assert len(pair & set(bs.start_slots.tolist())) == 1
    valid0 = int((~np.isnan(sols[0, :, 0])).sum())
    assert len(bs.start_slots) < valid0


def test_track_breaks_when_leaving_reach(ur5):
    _, kin = ur5
    T = np.repeat(kin.fk(np.array([0.3, -1.2, 1.4, -0.8, 1.1, 0.5]))[None], 50, axis=0)
    T[:, 0, 3] += np.linspace(0.0, 1.5, 50)  # drives the tool out of reach
    sols = kin.ik(T)
    first_empty = int(np.flatnonzero(np.isnan(sols[:, :, 0]).all(axis=1))[0])
    bs = track_branches(sols, 0.5)
    assert len(bs.start_slots) == 8
    assert not bs.ok.any() and np.all(bs.broken_at <= first_empty)
    assert len(bs.continuous) == 0
    assert_matches_reference(bs, sols, 0.5)


def test_track_single_sample_and_validation():
    sols = np.full((1, 8, 6), np.nan)
    sols[0, 3] = 0.1
    bs = track_branches(sols, 0.1)
    assert bs.start_slots.tolist() == [3] and bs.broken_at.tolist() == [-1]
    assert bs.paths.shape == (1, 1, 6)
    with pytest.raises(ValueError, match="shape"):
        track_branches(np.zeros((3, 6)), 0.1)
    with pytest.raises(ValueError, match="max_step"):
        track_branches(np.zeros((3, 8, 6)), 0.0)


# ----- joint limits ---------------------------------------------------------------------
def test_fit_to_limits():
    lo, hi = np.full(6, -PI), np.full(6, PI)
    q = np.zeros((5, 6))
    q[:, 0] = np.linspace(3.5, 4.0, 5)  # fits after -2pi
    out = fit_to_limits(q, lo, hi)
    assert out is not None
    np.testing.assert_allclose(out[:, 0], q[:, 0] - 2 * PI)
    np.testing.assert_array_equal(out[:, 1:], 0.0)
    # Several shifts fit: the start closest to 0 wins.
    wide_lo, wide_hi = np.full(6, -2 * PI), np.full(6, 2 * PI)
    np.testing.assert_allclose(fit_to_limits(np.full((3, 6), 3.0), wide_lo, wide_hi), 3.0)
    np.testing.assert_allclose(fit_to_limits(np.full((3, 6), 3.5), wide_lo, wide_hi), 3.5 - 2 * PI)
    # A joint spanning more than its range cannot fit.
    q = np.zeros((5, 6))
    q[:, 2] = np.linspace(-2.0, 2.0, 5)
    elbow_lo, elbow_hi = lo.copy(), hi.copy()
    elbow_lo[2], elbow_hi[2] = -1.5, 1.5
    assert fit_to_limits(q, elbow_lo, elbow_hi) is None
    res = limit_fit(q, elbow_lo, elbow_hi)
    assert res.q is None and res.failed_joint == 2
    ok = limit_fit(np.zeros((2, 6)), lo, hi)
    assert ok.failed_joint is None and ok.q is not None
    with pytest.raises(ValueError, match="finite"):
        fit_to_limits(np.full((2, 6), np.nan), lo, hi)


def test_fit_tracked_branch_to_robot_limits(ur5):
    robot, kin = ur5
    q = sine_path(
        200, [0.3, -1.2, 1.4, -0.8, 1.1, 3.0], [0.8, 0.4, 0.5, 0.7, 0.6, 0.5], [1, 2, 1, 3, 1, 2]
    )
    bs = track_branches(kin.ik(kin.fk(q)), 0.1)
    lim = robot.limits
    n_fit = 0
    for path in bs.continuous:
        fitted = fit_to_limits(path, lim.lower, lim.upper)
        if fitted is None:
            assert limit_fit(path, lim.lower, lim.upper).failed_joint is not None
            continue
        n_fit += 1
        assert np.all(fitted >= lim.lower - 1e-9) and np.all(fitted <= lim.upper + 1e-9)
        assert np.abs(kin.fk(fitted) - kin.fk(path)).max() <= 1e-12
        steps = np.round((fitted - path) / (2 * PI))
        np.testing.assert_allclose(fitted - path, 2 * PI * steps, atol=1e-12)
        assert np.all(steps == steps[0])
    assert n_fit >= 1


if __name__ == "__main__":
    import timeit

    kin = URKinematics.from_robot(load_example_robot("ur5", with_collision=False), "ur5")
    q = sine_path(
        1000, [0.3, -1.2, 1.4, -0.8, 1.1, 0.5], [0.8, 0.4, 0.5, 0.7, 0.6, 1.5], [1, 2, 1, 3, 1, 2]
    )
    T = kin.fk(q)
    sols = kin.ik(T)
    for name, fn in (
        ("ik (1000 poses)", lambda: kin.ik(T)),
        ("track_branches (1000 samples)", lambda: track_branches(sols, 0.1)),
        ("ik + track_branches", lambda: track_branches(kin.ik(T), 0.1)),
    ):
        times = np.array(timeit.repeat(fn, number=50, repeat=7)) / 50
        print(f"{name}: min {times.min() * 1e3:.3f} ms, median {np.median(times) * 1e3:.3f} ms")

"""Tests of airis.painting.kinematics (paper 04, Eqs. 8–22).

References: Pinocchio's model of the same DH table (via airis.core.dh.build_model), the
Eq. 8 chain written out here as a product of 4×4 matrices (Eq. 10 links, correct Rot
signs), brute-force enumeration for the closest-solution rule, finite differences for the
SQP gradients, and the paper's 5 mm / 5° tolerances.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from airis.errors import InfeasibleError, InputError
from airis.painting import kinematics as K
from airis.painting.workspace import targets_in_recommended, workspace_cylinder

PI = math.pi


# ----- independent reference: Eq. 8 as a product of 4×4 matrices -------------------------
def trans(x: float, y: float, z: float) -> np.ndarray:
    t = np.eye(4)
    t[:3, 3] = (x, y, z)
    return t


def rot_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def dh_link(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """Eq. 10 (standard DH link), element by element."""
    ct, st_, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array(
        [
            [ct, -st_ * ca, st_ * sa, a * ct],
            [st_, ct * ca, -ct * sa, a * st_],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


TABLE1 = [  # (d [mm], a [mm], alpha [rad]) as printed in Table 1, θ offsets 0
    (89.2, 0.0, PI / 2),
    (0.0, 425.0, 0.0),
    (0.0, 392.3, 0.0),
    (109.2, 0.0, PI / 2),
    (94.7, 0.0, -PI / 2),
    (82.3, 0.0, 0.0),
]


def eq8(platform: np.ndarray, q: np.ndarray) -> np.ndarray:
    """T = Trans(t) · Rot(x, π) · Π T_i(q_i) · T_tool · T_dis."""
    t = trans(*platform) @ rot_x(PI)
    for (d, a, alpha), qi in zip(TABLE1, q, strict=True):
        t = t @ dh_link(qi, d, a, alpha)
    return t @ trans(5.5, 94.5, 165.5) @ trans(0.0, 0.0, 113.0)


def pin_pose(platform: np.ndarray, q: np.ndarray, frame: str = "tool") -> np.ndarray:
    t = K.arm_model().fk(q, frame)
    t[:3, 3] += platform
    return t


def wrap(x: np.ndarray) -> np.ndarray:
    return (np.asarray(x) + PI) % (2 * PI) - PI


def random_configs(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    return rng.uniform(-PI, PI, (n, 6)), rng.uniform(-1500.0, 1500.0, (n, 3))


# ----- the table and the forward kinematics ------------------------------------------------
def test_table1_as_printed():
    rows = K.TABLE1_DH.rows
    assert K.TABLE1_DH.convention == "standard"
    assert [(r.d, r.a, r.alpha, r.theta) for r in rows] == [(*row, 0.0) for row in TABLE1]
    assert all(r.lower == -2 * PI and r.upper == 2 * PI for r in rows)
    assert np.array_equal(K.T_TOOL, trans(5.5, 94.5, 165.5))
    assert np.array_equal(K.T_DIS, trans(0.0, 0.0, 113.0))
    assert np.allclose(K.ROT_X_PI, rot_x(PI), atol=1e-15)


def test_fk_matches_pinocchio_model():
    rng = np.random.default_rng(0)
    q, p = random_configs(rng, 200)
    T = K.fk(p, q)
    ref = np.stack([pin_pose(pi, qi) for pi, qi in zip(p, q, strict=True)])
    assert np.abs(T - ref).max() <= 1e-9


def test_fk_matches_eq8_product():
    rng = np.random.default_rng(1)
    q, p = random_configs(rng, 100)
    q[:50] *= 2.0  # the full ±2π range
    T = K.fk(p, q)
    ref = np.stack([eq8(pi, qi) for pi, qi in zip(p, q, strict=True)])
    assert np.abs(T - ref).max() <= 1e-9


def test_fk_broadcasts_and_zero_pose():
    q = np.zeros(6)
    # q = 0: arm stretched along x0; hung by Rot(x, π).
    T = K.fk(np.zeros(3), q)
    assert np.allclose(T, eq8(np.zeros(3), q), atol=1e-12)
    qs = np.random.default_rng(2).uniform(-PI, PI, (4, 3, 6))
    T = K.fk(np.array([10.0, 20.0, 30.0]), qs)
    assert T.shape == (4, 3, 4, 4)
    assert np.allclose(T[2, 1], eq8(np.array([10.0, 20.0, 30.0]), qs[2, 1]), atol=1e-9)


def test_spray_axis_and_flange_positions():
    rng = np.random.default_rng(3)
    q, p = random_configs(rng, 50)
    T = K.fk(p, q)
    flange = K.flange_positions(T)
    for i in range(50):
        t6 = pin_pose(p[i], q[i], "link_6")
        assert np.allclose(flange[i], t6[:3, 3], atol=1e-9)
        # T_tool, T_dis are translations: the spray axis is the flange z axis, and the
        # target is 113 mm along it from the gun.
        assert np.allclose(T[i, :3, 2], t6[:3, 2], atol=1e-12)
        gun = t6 @ K.T_TOOL
        assert np.allclose(T[i, :3, 3], gun[:3, 3] + 113.0 * t6[:3, 2], atol=1e-9)


def test_pose_error():
    T = np.eye(4)
    Tt = trans(3.0, 4.0, 0.0) @ rot_x(math.radians(3.0))
    err = K.pose_error(T, Tt)
    assert err.position_mm == pytest.approx(5.0)
    assert err.axis_deg == pytest.approx(3.0)
    # Rotation about the spray axis is not an axis error.
    rz = np.eye(4)
    rz[:2, :2] = [[0.0, -1.0], [1.0, 0.0]]
    assert K.pose_error(rz, T).axis_deg == pytest.approx(0.0, abs=1e-12)
    assert K.pose_error(np.stack([T, Tt]), Tt).position_mm.shape == (2,)


# ----- analytic inverse kinematics ---------------------------------------------------------
def certify(sols: np.ndarray, T: np.ndarray, p: np.ndarray) -> float:
    """Max FK error (Pinocchio) of all finite solutions (N, 8, 6) against T (N, 4, 4)."""
    worst = 0.0
    for i in range(len(sols)):
        for s in sols[i][np.isfinite(sols[i]).all(axis=1)]:
            worst = max(worst, float(np.abs(pin_pose(p[i], s) - T[i]).max()))
    return worst


def test_ik_round_trip_all_solutions():
    rng = np.random.default_rng(4)
    q, p = random_configs(rng, 300)
    T = K.fk(p, q)
    sols = K.ik_all(T, p)
    assert sols.shape == (300, 8, 6)
    finite = np.isfinite(sols)
    assert np.array_equal(finite.all(axis=-1), finite.any(axis=-1))  # whole rows
    assert np.all(finite.all(axis=-1).sum(axis=1) >= 1)
    assert np.nanmax(np.abs(sols)) <= PI
    # Every returned solution reproduces its target (Pinocchio) to 1e-9 mm / 1e-9.
    assert certify(sols, T, p) <= 1e-9
    # ... and the generating configuration is among them (away from singularities).
    d = np.abs(wrap(sols - q[:, None, :])).max(axis=-1)
    regular = np.abs(np.sin(q[:, 4])) > 1e-3
    assert np.nanmin(np.where(np.isnan(d), np.inf, d), axis=1)[regular].max() <= 1e-7


def test_ik_generic_pose_has_eight_solutions():
    q = np.array([0.4, -1.1, 1.3, -0.6, 1.0, 0.5])
    p = np.array([100.0, -50.0, 800.0])
    sols = K.ik_all(K.fk(p, q), p)[0]
    assert np.isfinite(sols).all()
    # Eight distinct solutions.
    assert len({tuple(np.round(s, 6)) for s in sols}) == 8


@settings(max_examples=60, deadline=None)
@given(
    q=st.lists(st.floats(-2 * PI, 2 * PI), min_size=6, max_size=6),
    p=st.lists(st.floats(-5000.0, 5000.0), min_size=3, max_size=3),
)
def test_ik_round_trip_property(q, p):
    q, p = np.array(q), np.array(p)
    T = K.fk(p, q)
    sols = K.ik_all(T, p)
    assert np.isfinite(sols).all(axis=-1).any()
    assert certify(sols, T[None], p[None]) <= 1e-9


def test_ik_single_pose_and_platform_broadcast():
    rng = np.random.default_rng(5)
    q, _ = random_configs(rng, 10)
    p = np.array([250.0, -400.0, 1200.0])
    T = K.fk(p, q)
    batch = K.ik_all(T, p)
    one = K.ik_all(T[3], p)
    assert one.shape == (1, 8, 6)
    assert np.array_equal(np.isnan(one[0]), np.isnan(batch[3]))
    assert np.allclose(one[0], batch[3], equal_nan=True)


def test_ik_unreachable_is_nan():
    T = trans(3000.0, 0.0, 0.0)
    assert np.isnan(K.ik_all(T, np.zeros(3))).all()


def brute_force_closest(sols: np.ndarray, q_prev: np.ndarray, lim: np.ndarray) -> float:
    """Smallest Euclidean distance over all solutions and all 2π shifts within limits."""
    best = math.inf
    for s in sols[np.isfinite(sols).all(axis=1)]:
        for ks in itertools.product((-1, 0, 1), repeat=6):  # enough for (−π, π] and ±2π
            c = s + 2 * PI * np.array(ks)
            if np.all(c >= lim[:, 0]) and np.all(c <= lim[:, 1]):
                best = min(best, float(np.linalg.norm(c - q_prev)))
    return best


def test_ik_closest_picks_nearest_equivalent():
    rng = np.random.default_rng(6)
    for _ in range(5):
        q = rng.uniform(-PI, PI, 6)
        q[np.abs(q) < 0.2] = 0.5  # keep clear of |q| ~ 0 so that q ± 2π both fit
        p = rng.uniform(-500, 500, 3)
        T = K.fk(p, q)
        # Some joints one turn over, toward the other side of 0 (still within ±2π).
        q_true = q - 2 * PI * np.sign(q) * rng.integers(0, 2, 6)
        q_prev = q_true + rng.normal(0.0, 0.02, 6)
        got = K.ik_closest(T, p, q_prev)
        assert np.allclose(got, q_true, atol=1e-7)
        sols = K.ik_all(T, p)[0]
        assert np.linalg.norm(got - q_prev) == pytest.approx(
            brute_force_closest(sols, q_prev, K.JOINT_LIMITS), abs=1e-9
        )


def test_ik_closest_respects_limits_and_raises():
    q = np.array([0.4, -1.1, 1.3, -0.6, 1.0, 0.5])
    p = np.zeros(3)
    T = K.fk(p, q)
    lim = np.array(K.JOINT_LIMITS)
    lim[0] = [-0.1, 0.1]  # no solution has joint 1 there
    with pytest.raises(InfeasibleError) as e:
        K.ik_closest(T, p, q, joint_limits=lim)
    assert e.value.reason == "joint_limits"
    with pytest.raises(InfeasibleError) as e:
        K.ik_closest(trans(0.0, 0.0, -3000.0), p, q)
    assert e.value.reason == "reach"
    # Tight limits around q are honoured, even with q_prev outside them.
    lim = np.stack([q - 0.05, q + 0.05], axis=1)
    assert np.allclose(K.ik_closest(T, p, q + 2 * PI, joint_limits=lim), q, atol=1e-7)


def test_ik_sequence_matches_closest_and_flags_unreachable():
    rng = np.random.default_rng(7)
    qs = np.array([0.3, -1.0, 1.2, -0.4, 1.1, 0.2]) + np.cumsum(
        rng.normal(0.0, 0.04, (400, 6)), axis=0
    )
    p = np.array([0.0, 0.0, 900.0])
    T = K.fk(p, qs)
    T[::37, :3, 3] += 5000.0  # unreachable targets
    seq = K.ik_sequence(T, p, qs[0])
    assert seq.q.shape == (400, 6)
    assert np.array_equal(~seq.reachable, np.arange(400) % 37 == 0)
    assert np.isnan(seq.q[~seq.reachable]).all()
    prev = qs[0]
    for i in range(400):
        if not seq.reachable[i]:
            with pytest.raises(InfeasibleError):
                K.ik_closest(T[i], p, prev)
            continue
        ref = K.ik_closest(T[i], p, prev)
        assert np.allclose(seq.q[i], ref, atol=1e-12)
        # The generating configuration is a solution, so the chosen step is no longer.
        assert np.linalg.norm(ref - prev) <= np.linalg.norm(wrap(qs[i] - prev)) + 1e-9
        prev = ref
    # Mostly on the generating branch (it may switch near a singularity).
    ok = seq.reachable
    assert np.mean(np.abs(seq.q[ok] - qs[ok]).max(axis=1) <= 1e-7) > 0.5


def test_ik_sequence_random_jumps_match_closest():
    """Large jumps wander beyond ±2π: the exact (limit-aware) path must take over."""
    rng = np.random.default_rng(8)
    q, p = random_configs(rng, 60)
    T = K.fk(p, q)
    seq = K.ik_sequence(T, p, np.zeros(6))
    prev = np.zeros(6)
    for i in range(60):
        ref = K.ik_closest(T[i], p[i], prev)
        assert np.allclose(seq.q[i], ref, atol=1e-12)
        prev = ref
    assert np.all(np.abs(seq.q) <= 2 * PI)


def test_bad_inputs():
    with pytest.raises(InputError):
        K.fk(np.zeros(2), np.zeros(6))
    with pytest.raises(InputError):
        K.ik_all(np.eye(3), np.zeros(3))
    with pytest.raises(InputError):
        K.ik_all(np.full((4, 4), np.nan), np.zeros(3))
    with pytest.raises(InputError):
        K.ik_all(np.diag([2.0, 1.0, 1.0, 1.0]), np.zeros(3))
    with pytest.raises(InputError):
        K.ik_all(np.stack([np.eye(4)] * 3), np.zeros((2, 3)))
    with pytest.raises(InputError):
        K.ik_closest(np.eye(4), np.zeros(3), np.zeros(5))
    with pytest.raises(InputError):
        K.SqpOptions(position_tol_mm=-1.0)
    with pytest.raises(InputError):
        K.sqp(np.eye(4), np.full(3, 10.0), np.zeros(6), np.zeros((3, 2)))


# ----- SQP ------------------------------------------------------------------------------
BOUNDS = np.array([[-3000.0, 3000.0]] * 3)


def down_target(rng: np.random.Generator, radius: tuple[float, float]) -> np.ndarray:
    """A spray-down target whose flange point lies ``radius`` [mm] from joint 1's axis."""
    r, ph, z = rng.uniform(*radius), rng.uniform(-PI, PI), rng.uniform(-500.0, 0.0)
    T = np.eye(4)
    c, s = math.cos(ph), math.sin(ph)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0]) @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    T[:3, 3] = np.array([r * c, r * s, z]) + T[:3, :3] @ K.T_FLANGE_TARGET[:3, 3]
    return T


def check_sqp(res: K.SqpResult, T: np.ndarray) -> None:
    assert res.success
    err = K.pose_error(pin_pose(res.platform, res.q), T)
    assert err.position_mm <= K.POSITION_TOL_MM
    assert err.axis_deg <= K.AXIS_TOL_DEG
    assert err.position_mm == pytest.approx(res.position_error_mm, abs=1e-9)
    assert err.axis_deg == pytest.approx(res.axis_error_deg, abs=1e-7)
    assert np.all(np.abs(res.q) <= 2 * PI)
    assert np.all((res.platform >= BOUNDS[:, 0]) & (res.platform <= BOUNDS[:, 1]))


def test_sqp_reaches_non_recommended_targets():
    rng = np.random.default_rng(9)
    cyl = workspace_cylinder()
    p0 = np.zeros(3)
    out_of_reach = 0
    for _ in range(12):
        T = down_target(rng, (760.0, 1100.0))
        assert not targets_in_recommended(T, cyl, p0)
        out_of_reach += not np.isfinite(K.ik_all(T, p0)).any()
        q0 = np.array([0.0, -1.0, 1.5, -0.5, -1.57, 0.0]) + rng.normal(0.0, 0.3, 6)
        check_sqp(K.sqp(T, p0, q0, BOUNDS), T)
    assert out_of_reach >= 3  # some need the platform to move


def test_sqp_random_targets_and_moved_platform():
    rng = np.random.default_rng(10)
    for _ in range(8):
        q, p_true = rng.uniform(-PI, PI, 6), rng.uniform(-500.0, 500.0, 3)
        T = K.fk(p_true, q)
        p0 = p_true + rng.normal(0.0, 300.0, 3)
        check_sqp(K.sqp(T, p0, q + rng.normal(0.0, 0.5, 6), BOUNDS), T)


def test_sqp_not_worse_than_analytic():
    """With an analytic solution at platform0, SQP costs at most as much (Eq. 20)."""
    rng = np.random.default_rng(11)
    for _ in range(5):
        q = rng.uniform(-PI, PI, 6)
        p0 = np.zeros(3)
        T = K.fk(p0, q)
        q0 = q + rng.normal(0.0, 0.3, 6)
        res = K.sqp(T, p0, q0, BOUNDS)
        check_sqp(res, T)
        qa = K.ik_closest(T, p0, q0)
        opt = K.SqpOptions()
        cost = K.sqp_objective(np.r_[res.q, res.platform], q0, p0, opt.k_d)[0]
        assert cost <= float(np.sum((qa - q0) ** 2)) + 1e-9


def test_sqp_fixed_platform_unreachable_is_flagged():
    p0 = np.array([100.0, 0.0, 0.0])
    fixed = np.stack([p0, p0], axis=1)
    T = trans(2500.0, 0.0, -300.0) @ rot_x(PI)
    res = K.sqp(T, p0, np.zeros(6), fixed)
    assert not res.success
    assert res.position_error_mm > K.POSITION_TOL_MM
    assert np.array_equal(res.platform, p0)


def test_sqp_tolerance_options():
    rng = np.random.default_rng(12)
    T = down_target(rng, (900.0, 950.0))
    opt = K.SqpOptions(position_tol_mm=1.0, axis_tol_deg=1.0)
    res = K.sqp(T, np.zeros(3), np.array([0.0, -1.0, 1.5, -0.5, -1.57, 0.0]), BOUNDS, options=opt)
    assert res.success
    assert res.position_error_mm <= 1.0
    assert res.axis_error_deg <= 1.0


def test_sqp_gradients_match_finite_differences():
    rng = np.random.default_rng(13)
    T = down_target(rng, (800.0, 900.0))
    opt = K.SqpOptions()
    q0, p0 = rng.uniform(-PI, PI, 6), rng.uniform(-200.0, 200.0, 3)
    h = 1e-6
    for _ in range(5):
        x = np.r_[rng.uniform(-PI, PI, 6), rng.uniform(-300.0, 300.0, 3)]
        _, g = K.sqp_objective(x, q0, p0, opt.k_d)
        _, dc = K.sqp_constraints(x, T, opt)
        fd_g = np.empty(9)
        fd_c = np.empty((2, 9))
        for j in range(9):
            e = np.zeros(9)
            e[j] = h * (1.0 if j < 6 else 100.0)
            fd_g[j] = (
                K.sqp_objective(x + e, q0, p0, opt.k_d)[0]
                - K.sqp_objective(x - e, q0, p0, opt.k_d)[0]
            ) / (2 * e[j])
            fd_c[:, j] = (
                K.sqp_constraints(x + e, T, opt)[0] - K.sqp_constraints(x - e, T, opt)[0]
            ) / (2 * e[j])
        assert np.allclose(g, fd_g, rtol=1e-6, atol=1e-6)
        assert np.allclose(dc, fd_c, rtol=1e-5, atol=1e-6 * np.abs(dc).max())


def test_sqp_constraints_are_eq21_eq22():
    rng = np.random.default_rng(14)
    q, p = rng.uniform(-PI, PI, 6), rng.uniform(-300.0, 300.0, 3)
    T = K.fk(p, q)
    opt = K.SqpOptions(margin=0.0)
    g, _ = K.sqp_constraints(np.r_[q, p], T, opt)
    assert np.allclose(g, [1.0, 1.0])
    # 5 mm off and 5° off: both constraints exactly at their boundary.
    Tt = T @ trans(0.0, 0.0, 0.0)
    Tt[:3, 3] += 5.0 * np.array([0.6, 0.0, 0.8])
    Tt[:3, :3] = T[:3, :3] @ rot_x(math.radians(5.0))[:3, :3]
    g, _ = K.sqp_constraints(np.r_[q, p], Tt, opt)
    assert np.allclose(g, [0.0, 0.0], atol=1e-12)

"""Tests of airis.painting.ik (paper 04, Sec. 4.1): every solution certified by FK,
brute-force enumeration for the closest-solution rule, bad inputs."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from airis.errors import InfeasibleError, InputError
from airis.painting import ik, nine_axis, sqp
from tests.painting.nine_axis_reference import (
    PI,
    pin_pose,
    random_configs,
    trans,
    wrap,
)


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
    T = nine_axis.fk(p, q)
    sols = ik.ik_all(T, p)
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
    sols = ik.ik_all(nine_axis.fk(p, q), p)[0]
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
    # the exact wrist singularity (sin q5 = 0: q4 and q6 turn about one axis, a continuum of
    # solutions) is outside what the closed form of core.ur_ik returns
    assume(abs(math.sin(q[4])) > 1e-10)
    T = nine_axis.fk(p, q)
    sols = ik.ik_all(T, p)
    assert np.isfinite(sols).all(axis=-1).any()
    assert certify(sols, T[None], p[None]) <= 1e-9


def test_ik_single_pose_and_platform_broadcast():
    rng = np.random.default_rng(5)
    q, _ = random_configs(rng, 10)
    p = np.array([250.0, -400.0, 1200.0])
    T = nine_axis.fk(p, q)
    batch = ik.ik_all(T, p)
    one = ik.ik_all(T[3], p)
    assert one.shape == (1, 8, 6)
    assert np.array_equal(np.isnan(one[0]), np.isnan(batch[3]))
    assert np.allclose(one[0], batch[3], equal_nan=True)


def test_ik_unreachable_is_nan():
    T = trans(3000.0, 0.0, 0.0)
    assert np.isnan(ik.ik_all(T, np.zeros(3))).all()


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
        T = nine_axis.fk(p, q)
        # Some joints one turn over, toward the other side of 0 (still within ±2π).
        q_true = q - 2 * PI * np.sign(q) * rng.integers(0, 2, 6)
        q_prev = q_true + rng.normal(0.0, 0.02, 6)
        got = ik.ik_closest(T, p, q_prev)
        assert np.allclose(got, q_true, atol=1e-7)
        sols = ik.ik_all(T, p)[0]
        assert np.linalg.norm(got - q_prev) == pytest.approx(
            brute_force_closest(sols, q_prev, nine_axis.JOINT_LIMITS), abs=1e-9
        )


def test_ik_closest_respects_limits_and_raises():
    q = np.array([0.4, -1.1, 1.3, -0.6, 1.0, 0.5])
    p = np.zeros(3)
    T = nine_axis.fk(p, q)
    lim = np.array(nine_axis.JOINT_LIMITS)
    lim[0] = [-0.1, 0.1]  # no solution has joint 1 there
    with pytest.raises(InfeasibleError) as e:
        ik.ik_closest(T, p, q, joint_limits=lim)
    assert e.value.reason == "joint_limits"
    with pytest.raises(InfeasibleError) as e:
        ik.ik_closest(trans(0.0, 0.0, -3000.0), p, q)
    assert e.value.reason == "reach"
    # Tight limits around q are honoured, even with q_prev outside them.
    lim = np.stack([q - 0.05, q + 0.05], axis=1)
    assert np.allclose(ik.ik_closest(T, p, q + 2 * PI, joint_limits=lim), q, atol=1e-7)


def test_ik_sequence_matches_closest_and_flags_unreachable():
    rng = np.random.default_rng(7)
    qs = np.array([0.3, -1.0, 1.2, -0.4, 1.1, 0.2]) + np.cumsum(
        rng.normal(0.0, 0.04, (400, 6)), axis=0
    )
    p = np.array([0.0, 0.0, 900.0])
    T = nine_axis.fk(p, qs)
    T[::37, :3, 3] += 5000.0  # unreachable targets
    seq = ik.ik_sequence(T, p, qs[0])
    assert seq.q.shape == (400, 6)
    assert np.array_equal(~seq.reachable, np.arange(400) % 37 == 0)
    assert np.isnan(seq.q[~seq.reachable]).all()
    prev = qs[0]
    for i in range(400):
        if not seq.reachable[i]:
            with pytest.raises(InfeasibleError):
                ik.ik_closest(T[i], p, prev)
            continue
        ref = ik.ik_closest(T[i], p, prev)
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
    T = nine_axis.fk(p, q)
    seq = ik.ik_sequence(T, p, np.zeros(6))
    prev = np.zeros(6)
    for i in range(60):
        ref = ik.ik_closest(T[i], p[i], prev)
        assert np.allclose(seq.q[i], ref, atol=1e-12)
        prev = ref
    assert np.all(np.abs(seq.q) <= 2 * PI)


def test_bad_inputs():
    with pytest.raises(InputError):
        nine_axis.fk(np.zeros(2), np.zeros(6))
    with pytest.raises(InputError):
        ik.ik_all(np.eye(3), np.zeros(3))
    with pytest.raises(InputError):
        ik.ik_all(np.full((4, 4), np.nan), np.zeros(3))
    with pytest.raises(InputError):
        ik.ik_all(np.diag([2.0, 1.0, 1.0, 1.0]), np.zeros(3))
    with pytest.raises(InputError):
        ik.ik_all(np.stack([np.eye(4)] * 3), np.zeros((2, 3)))
    with pytest.raises(InputError):
        ik.ik_closest(np.eye(4), np.zeros(3), np.zeros(5))
    with pytest.raises(InputError):
        sqp.SqpOptions(position_tol_mm=-1.0)
    with pytest.raises(InputError):
        sqp.sqp(np.eye(4), np.full(3, 10.0), np.zeros(6), np.zeros((3, 2)))

"""Eqs. 4-10 of Kot et al. against hand computations and the paper's own Table 2."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from airis.placement.paper import PAPER_TABLE2
from airis.placement.wear import (
    RATINGS,
    JointRatings,
    improvement,
    joint_work,
    time_weights,
    wear_score,
)


def test_table1_ratings_are_the_papers():
    r = RATINGS["ur3"]
    assert r.torque.tolist() == [56, 56, 28, 12, 12, 12]
    np.testing.assert_allclose(r.velocity, [np.pi, np.pi, np.pi, 2 * np.pi, 2 * np.pi, 2 * np.pi])


def test_work_of_constant_power_is_power_times_duration():
    t = np.linspace(0.0, 2.0, 201)
    tau = np.tile([2.0, -3.0, 0.5, 0, 1, -1], (len(t), 1))
    om = np.tile([1.5, 1.0, -4.0, 7, -2, 0], (len(t), 1))
    W = joint_work(tau, om, t)
    np.testing.assert_allclose(W, np.abs(tau[0] * om[0]) * 2.0, rtol=1e-12)


def test_work_uses_absolute_power_so_a_closed_motion_is_not_zero():
    # Eq. 2 would give zero for τ ω = sin; Eq. 3/4 gives ∫|sin| = 4 over [0, 2π].
    t = np.linspace(0.0, 2 * np.pi, 20001)
    p = np.sin(t)
    W = joint_work(p[:, None], np.ones((len(t), 1)), t)
    assert W[0] == pytest.approx(4.0, rel=1e-6)


def test_time_weights_sum_to_duration_and_match_uniform_dt():
    t = np.array([0.0, 0.1, 0.2, 0.3])
    w = time_weights(t)
    np.testing.assert_allclose(w, [0.05, 0.1, 0.1, 0.05])
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.001, 0.02, 50))
    assert time_weights(t).sum() == pytest.approx(t[-1] - t[0])


def test_score_by_hand():
    ratings = JointRatings(torque=np.ones(6) * 2.0, velocity=np.ones(6) * 0.5)
    W = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])  # w = W / (2·0.5) = W
    s = wear_score(W, ratings)
    assert s.A == pytest.approx(3.5)
    assert s.sigma == pytest.approx(np.sqrt(17.5 / 6))  # population std
    assert s.f_f == pytest.approx(3.5 / 2 + np.sqrt(17.5 / 6) / 2)


@pytest.mark.parametrize("run", sorted(PAPER_TABLE2))
def test_improvements_reproduce_paper_table2(run):
    # Table 2 prints f_f to 4 decimals: the improvements must lie within what the
    # rounded values allow (E1's 47.4 % needs f_f^B and f_f^A at opposite rounding ends).
    _, fb, fw, fa, imp_w, imp_a = PAPER_TABLE2[run]
    h = 0.5e-4
    for f_ref, imp in ((fw, imp_w), (fa, imp_a)):
        lo = improvement(fb + h, f_ref - h) - 0.05
        hi = improvement(fb - h, f_ref + h) + 0.05
        assert lo <= imp <= hi


@settings(max_examples=50, deadline=None)
@given(st.lists(st.floats(0, 100), min_size=6, max_size=6), st.floats(0.1, 10))
def test_balanced_wear_has_zero_sigma_and_f_f_scales(ws, k):
    r = RATINGS["ur3"]
    s = wear_score(np.array(ws) * r.torque * r.velocity, r)
    np.testing.assert_allclose(s.w, ws, rtol=1e-12, atol=1e-12)
    s2 = wear_score(k * np.array(ws) * r.torque * r.velocity, r)
    assert s2.f_f == pytest.approx(k * s.f_f, rel=1e-9, abs=1e-12)
    same = wear_score(np.full(6, ws[0]) * r.torque * r.velocity, r)
    assert same.sigma == pytest.approx(0.0, abs=1e-9)


def test_improvement_of_nothing_is_nan():
    assert np.isnan(improvement(0.0, 0.0))

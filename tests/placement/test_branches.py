"""Tests of IK branch tracking and joint-limit fitting (airis.placement.branches) on the
analytic UR IK, against a plain-loop nearest-neighbour reference."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq

from airis.core.robot import load_example_robot
from airis.core.ur_ik import URKinematics, wrap_angle
from airis.placement.branches import BranchSet, fit_to_limits, limit_fit, track_branches

PI = np.pi


@pytest.fixture(scope="module")
def ur5():
    robot = load_example_robot("ur5", with_collision=False)
    return robot, URKinematics.from_robot(robot, "ur5")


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

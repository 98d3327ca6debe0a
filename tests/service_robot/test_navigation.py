"""Tests of the seeded navigation trials (paper 03, issue 14 "Must show" navigation)."""

import math
import pickle

import numpy as np
import pytest

from airis.service_robot.navigation import (
    NavigationTrial,
    make_jobs,
    make_navigator,
    run_trial,
    sample_pairs,
    summarize,
)
from airis.service_robot.route import RoutePlanner
from airis.service_robot.world import load_world


def test_pairs_are_free_far_apart_reachable_and_seeded():
    w = load_world("nursing_home")
    rp = RoutePlanner(w.grid)
    pairs = sample_pairs(w, 20, seed=5, route_planner=rp)
    assert pairs == sample_pairs(w, 20, seed=5, route_planner=rp)
    assert pairs != sample_pairs(w, 20, seed=6, route_planner=rp)
    for p in pairs:
        assert math.hypot(p.start[0] - p.goal[0], p.start[1] - p.goal[1]) >= 3.0
        assert rp.is_free(p.start) and rp.is_free(p.goal)
        assert w.reachable(p.start, p.goal)
        assert p.optimal_length >= 3.0 - 0.1


def test_job_is_picklable_and_the_trial_deterministic():
    (job,) = make_jobs("apartment", 1, people=1, seed=2)
    assert pickle.loads(pickle.dumps(job)) == job and job.record_trajectory
    a, b = run_trial(job), run_trial(pickle.loads(pickle.dumps(job)))
    assert a == b and isinstance(a, NavigationTrial)
    assert a.optimal_length_m > 0 and len(a.trajectory) > 2


def test_summary_by_hand():
    def trial(success, collided, collision, approach, t, path, opt, clear):
        return NavigationTrial(0, "ds", [0, 0, 0], [1, 1], success, collided, collision,
                               approach, t, path, opt, clear, "", 0, [])  # fmt: skip

    ts = [trial(True, False, "", 0.0, 10.0, 4.4, 4.0, 0.2),
          trial(True, False, "", 0.0, 20.0, 6.0, 5.0, 0.1),
          trial(False, True, "person", -0.2, 3.0, 1.0, 6.0, -0.01),
          trial(False, True, "wall", 0.3, 3.0, 1.0, 6.0, -0.02)]  # fmt: skip
    s = summarize(ts)
    assert (s.trials, s.successes, s.success_rate) == (4, 2, 0.5)
    assert (s.collisions, s.wall_collisions, s.person_collisions, s.robot_collisions) == (
        2, 1, 1, 1)  # fmt: skip
    assert s.mean_time_s == 15.0 and s.mean_path_length_m == pytest.approx(5.2)
    assert s.mean_optimal_length_m == 4.5 and s.path_ratio == pytest.approx((1.1 + 1.2) / 2)
    assert s.min_clearance_m == -0.02
    assert math.isnan(summarize([]).success_rate)


def test_planner_factory():
    g = load_world("apartment").grid
    assert type(make_navigator("ds", g)).__name__ == "DSNavigator"
    assert type(make_navigator("astar", g)).__name__ == "PursuitPeer"


@pytest.mark.slow
@pytest.mark.parametrize("name", ["apartment", "nursing_home"])
def test_trials_without_people_succeed(name):
    trials = [run_trial(j) for j in make_jobs(name, 10, people=0, seed=1)]
    s = summarize(trials)
    assert s.success_rate >= 0.9 and s.collisions == 0
    assert s.mean_path_length_m <= 1.15 * s.mean_optimal_length_m
    assert np.isfinite(s.min_clearance_m) and s.min_clearance_m > 0.0

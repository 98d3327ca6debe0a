"""Tests of the closed-loop navigation simulator (paper 03, Sec. 2.2.3 trials)."""

import math
import time

import numpy as np
import pytest

from airis.core.lidar2d import occupied_mask
from airis.core.occupancy_grid import grid_from_rectangles
from airis.service_robot.ds_navigator import DSNavigator
from airis.service_robot.navigator import Command
from airis.service_robot.simulation import SimParams, footprint_clearance, simulate


class _Constant:
    """A navigator that always sends one world-frame-free body command."""

    def __init__(self, v):
        self.v = np.asarray(v, float)

    def reset(self, start, goal):
        pass

    def command(self, t, pose, scan, points):
        return Command(self.v.copy())


class _Walker:
    """A blind person walking at constant velocity (the WalkingPeople interface; it
    ignores the robot discs it is given, like ``yield_gap=0``)."""

    def __init__(self, xy, v, r=0.25):
        self.positions = np.array([xy], float)
        self.velocities = np.array([v], float)
        self.r = r

    @property
    def count(self):
        return 1

    def circles(self):
        return np.hstack((self.positions, [[self.r]]))

    def step(self, dt, robots=None):
        self.positions = self.positions + dt * self.velocities


def test_clearance_against_brute_force():
    grid = grid_from_rectangles((4.0, 4.0), 0.05, [(1.0, 1.0, 1.5, 2.0), (2.5, 0.0, 2.6, 4.0)])
    mask = occupied_mask(grid, unknown_is_obstacle=True)
    occ = np.argwhere(mask)[:, ::-1] * 0.05  # lower-left corners (x, y)
    rng = np.random.default_rng(1)
    for xy in rng.uniform(0.3, 2.4, (40, 2)):
        d = np.hypot(*np.maximum(np.maximum(occ - xy, xy - (occ + 0.05)), 0.0).T).min()
        d = min(d, xy[0], xy[1], 4.0 - xy[0], 4.0 - xy[1])  # the map's outside
        wall, person, j = footprint_clearance(mask, grid, xy, np.array([[0.0, 0.0, 0.2]]),
                                              cap=3.0)  # fmt: skip
        assert wall == pytest.approx(d - 0.27, abs=1e-12)
        assert person == pytest.approx(math.hypot(*xy) - 0.2 - 0.27) and j == 0


def test_straight_run_is_seeded_and_measured():
    grid = grid_from_rectangles((6.0, 4.0), 0.05, [])
    nav = DSNavigator(grid)
    a = simulate(grid, nav, (1.0, 2.0, 0.0), (4.0, 2.0), seed=3)
    b = simulate(grid, nav, (1.0, 2.0, 0.0), (4.0, 2.0), seed=3)
    assert a == b
    assert a.success and not a.collided and a.reason == "arrived"
    assert 2.9 <= a.path_length_m <= 3.05
    assert 3.0 / 0.5 < a.time_s < 12.0
    assert a.trajectory[0] == [0.0, 1.0, 2.0, 0.0] and len(a.trajectory) > 30
    assert math.hypot(a.trajectory[-1][1] - 4.0, a.trajectory[-1][2] - 2.0) <= 0.10


def test_wall_collision_and_time_limit():
    grid = grid_from_rectangles((6.0, 4.0), 0.05, [(3.0, 0.0, 3.2, 4.0)])
    rec = simulate(grid, _Constant([0.5, 0.0, 0.0]), (1.0, 2.0, 0.0), (5.0, 2.0))
    assert rec.collided and rec.collision == "wall" and rec.reason == "collision"
    assert rec.approach_speed == pytest.approx(0.5)
    # the robot's edge reaches the wall face at x = 3.0 - 0.27 after 1.73 m
    assert rec.path_length_m == pytest.approx(1.73, abs=0.03)
    rec = simulate(grid, _Constant([0.0, 0.0, 0.0]), (1.0, 2.0, 0.0), (5.0, 2.0),
                   params=SimParams(time_limit=2.0))  # fmt: skip
    assert not rec.success and rec.reason == "time limit" and rec.time_s == pytest.approx(2.0)


def test_a_person_walking_into_a_standing_robot_counts():
    grid = grid_from_rectangles((6.0, 4.0), 0.05, [])
    person = _Walker((4.0, 2.0), (-0.8, 0.0))
    rec = simulate(grid, _Constant([0.0, 0.0, 0.0]), (1.0, 2.0, 0.0), (5.0, 3.0), people=person)
    assert rec.collided and rec.collision == "person" and rec.approach_speed == 0.0
    assert rec.time_s == pytest.approx((3.0 - 0.52) / 0.8, abs=0.06)


def test_faster_than_real_time():
    grid = grid_from_rectangles((8.0, 4.0), 0.05, [(3.8, 0.0, 4.2, 2.5)])
    nav = DSNavigator(grid)
    simulate(grid, nav, (1.0, 1.0, 0.0), (7.0, 1.0), seed=0)  # compile
    t0 = time.perf_counter()
    rec = simulate(grid, nav, (1.0, 1.0, 0.0), (7.0, 1.0), seed=1)
    assert rec.success
    assert rec.time_s / (time.perf_counter() - t0) > 20.0

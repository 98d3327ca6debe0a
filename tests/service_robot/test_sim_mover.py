"""The closed-loop mover of the chores: a drive is a navigation trial (the robot ends at
the goal, collisions are the simulator's), blocked ends fail, and follow-me's unmapped
barrier is seen and driven around."""

from __future__ import annotations

import numpy as np

from airis.service_robot.chores import ChoreJob, run_chore
from airis.service_robot.chores.base import GridMover
from airis.service_robot.chores.sim_mover import SimMover
from airis.service_robot.world import load_world


def test_a_drive_arrives_and_is_longer_than_the_grid_route():
    w = load_world("apartment")
    a, b = w.place("kitchen_table").pose[:2], w.place("sofa").pose[:2]
    m = SimMover(w, people=0)(a, b, seed=1)
    g = GridMover(w)(a, b)
    assert m.success and not m.collided
    assert m.path_length_m >= 0.85 * g.path_length_m  # never a shortcut through walls
    assert m.time_s >= m.path_length_m / 0.5 - 1e-9  # v_max 0.5 m/s


def test_blocked_ends_fail_without_driving():
    w = load_world("apartment")
    wall = np.array([0.05, 0.05])  # in the outer wall
    m = SimMover(w)(wall, w.place("sofa").pose[:2], seed=0)
    assert not m.success and m.time_s == 0.0


def test_an_unmapped_barrier_is_driven_around():
    w = load_world("apartment")
    mover = SimMover(w, people=0)
    a, b = (2.0, 4.0), (8.0, 4.0)  # along the hall
    free = mover(a, b, seed=0)
    barrier = [(4.9, 3.3, 5.1, 4.0)]  # half the hall's width, not in the robot's map
    around = mover(a, b, seed=0, obstacles=barrier)
    assert free.success and around.success and not around.collided
    assert around.path_length_m > free.path_length_m


def test_a_chore_with_closed_loop_drives_is_seeded():
    a = run_chore(ChoreJob("follow-me", seed=5, mover="sim"))
    b = run_chore(ChoreJob("follow-me", seed=5, mover="sim"))
    assert a == b
    assert a.success and not a.collided

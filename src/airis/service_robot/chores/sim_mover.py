"""The closed-loop mover of the chores (paper 03, Ribeiro et al., Sec. 2.2.3 and Sec. 3):
each drive of a chore is a navigation trial: the dynamical-systems navigator with its A*
carrot (:class:`~airis.service_robot.ds_navigator.DSNavigator`) in the simulator
(:func:`~airis.service_robot.simulation.simulate`: URG-04LX scans, omni base, exact
collision checks) with walking people, instead of :class:`~.base.GridMover`'s
collision-free-by-construction route.

A chore's extra obstacles (follow-me's barrier) are drawn into the *true* grid only: the
robot's map does not have them, so it sees them with the lidar and replans (Sec. 3.5,
"calculates an alternative route"). A drive that does not arrive (no route, no progress,
the time limit) is tried again from where the robot stopped, up to ``retries`` times (a
deadlock with people in a narrow hall clears once everyone moves on); then it is a failed
move. A contact is a collision.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numpy as np

from airis.core.checks import require_int
from airis.core.occupancy_grid import OccupancyGrid
from airis.service_robot.chores.base import Move, Rect
from airis.service_robot.ds_navigator import DSNavigator
from airis.service_robot.people import WalkingPeople
from airis.service_robot.route import RoutePlanner
from airis.service_robot.simulation import SimParams, simulate
from airis.service_robot.world import World

__all__ = ["SimMover"]


class SimMover:
    """Drives through the closed-loop simulation (module docstring).

    Args:
        world: the world.
        people: walking people during each drive (new ones per drive, seeded).
        sim: the simulator's settings (time limit, goal tolerance, ...).
        retries: further attempts after a drive that stopped without arriving.
    """

    def __init__(self, world: World, people: int = 2, sim: SimParams | None = None,
                 retries: int = 2):  # fmt: skip
        self.world = world
        self.people = require_int("people", people, lo=0, hi=50)
        self.retries = require_int("retries", retries, lo=0, hi=100)
        self.sim = sim or dataclasses.replace(SimParams(), time_limit=120.0)
        self.planner = RoutePlanner(world.grid)

    def _with(self, obstacles: Sequence[Rect]) -> OccupancyGrid:
        g = self.world.grid
        occ = g.occupancy.copy()
        h, w = occ.shape
        xs = g.origin[0] + (np.arange(w) + 0.5) * g.resolution
        ys = g.origin[1] + (np.arange(h) + 0.5) * g.resolution
        for x0, y0, x1, y1 in obstacles:
            inside = ((xs[None, :] >= x0) & (xs[None, :] <= x1)
                      & (ys[:, None] >= y0) & (ys[:, None] <= y1))  # fmt: skip
            occ[inside] = 100
        return dataclasses.replace(g, occupancy=occ)

    def __call__(
        self,
        start_xy: np.ndarray,
        goal_xy: np.ndarray,
        seed: int = 0,
        obstacles: Sequence[Rect] = (),
    ) -> Move:
        """One simulated drive from ``start_xy`` to ``goal_xy`` [m] (seeded people and
        lidar noise)."""
        a = np.asarray(start_xy, float).reshape(-1)[:2]
        b = np.asarray(goal_xy, float).reshape(-1)[:2]
        if not (self.planner.is_free(a) and self.planner.is_free(b)):
            return Move(False, False, 0.0, 0.0)
        truth = self._with(obstacles) if obstacles else self.world.grid
        time_s = length = 0.0
        pose = (a[0], a[1], math.atan2(b[1] - a[1], b[0] - a[0]))
        for attempt in range(self.retries + 1):
            people_seed, lidar_seed = np.random.SeedSequence([seed, 7, attempt]).generate_state(2)
            crowd = None
            if self.people:
                crowd = WalkingPeople(truth, self.people, seed=int(people_seed),
                                      keep_out=[[pose[0], pose[1], 1.0]])  # fmt: skip
            nav = DSNavigator(self.world.grid, planner=self.planner)
            rec = simulate(truth, nav, pose, b, people=crowd, params=self.sim,
                           seed=int(lidar_seed), record_trajectory=True)  # fmt: skip
            time_s += float(rec.time_s)
            length += float(rec.path_length_m)
            if rec.success or rec.collided or not rec.trajectory:
                break
            pose = tuple(rec.trajectory[-1][1:4])
        return Move(bool(rec.success), bool(rec.collided), time_s, length)

"""The closed-loop navigation simulator of paper 03's trials (Ribeiro et al., Sec. 2.2.3;
issue 14 "Must show": seeded trials with walking people, goal tolerance 0.10 m).

The paper reports no navigation benchmark (ERRATA 03: success rates, collisions and
timings are ours to define). One trial, :func:`simulate`:

* **Robot.** The pose (x, y, yaw) moves by the navigator's body-frame command (vx, vy, ω),
  held constant over the control period and integrated exactly on SE(2)
  (:func:`airis.service_robot.omni_base.integrate`); no acceleration limits beyond the
  navigator's own speed attractor, no localisation error (the navigator gets the true pose).
* **Lidar.** Every control period (``dt`` = 0.1 s, the URG-04LX's 10 Hz) one full scan of
  the :class:`~airis.core.lidar2d.LidarModel` (240°, 667 beams at 0.36°, 0.02–5.6 m, the
  datasheet noise, seeded) is cast from the robot's centre against the grid (occupied and
  unknown cells, and the map's outside) and the people's discs
  (:func:`airis.core.lidar2d.cast`); all beams are cast and handed over (the DS controller
  bins them into Δθ sectors itself).
* **People.** :class:`~airis.service_robot.people.WalkingPeople` step with the robot;
  they yield to it (do not close in on the robot's disc below ``yield_gap``, and walk
  off after waiting; :mod:`~airis.service_robot.people`), so a contact is the robot
  driving into someone; ``PeopleParams(yield_gap=0)`` gives blind walkers.
* **Collisions.** The footprint is the disc of the circumradius 0.27 m (it contains the
  octagon 0.54 m across corners, so no octagon contact is missed; it flags contacts up to
  0.27 − 0.249 = 0.021 m early at the octagon's faces). ``substeps`` times per control
  period (default 2: every 0.05 s, the robot then moves ≤ 0.025 m and a person ≤ 0.04 m
  between checks) the clearance is computed exactly: the distance from the robot's centre
  to the nearest obstacle cell *square* (occupancy ≥ 65 or unknown, or outside the map;
  searched out to ``clearance_cap``) and to each person's disc, minus 0.27 m. A negative
  clearance is a collision and ends the trial; **every** contact counts, also a person
  walking into a standing robot (``approach_speed``, the robot's own speed toward the
  obstacle at contact, tells who moved into whom).
* **End.** Success when the robot's centre is within ``goal_tolerance`` (0.10 m) of the
  goal; failure at ``time_limit`` or when the navigator reports ``failed``.

The record (:class:`TrialRecord`) holds floats and lists only (JSON-ready).

Example:
    >>> from airis.core.occupancy_grid import grid_from_rectangles
    >>> from airis.service_robot.ds_navigator import DSNavigator
    >>> grid = grid_from_rectangles((6.0, 4.0), 0.05, [])
    >>> rec = simulate(grid, DSNavigator(grid), (1.0, 2.0, 0.0), (4.0, 2.0), seed=1)
    >>> rec.success, rec.collided, bool(2.9 < rec.path_length_m < 3.1)
    (True, False, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

from airis.core.checks import require_finite, require_int, require_seed
from airis.core.lidar2d import LidarModel, cast, occupied_mask, scan_points
from airis.errors import InputError
from airis.service_robot.dynamical_system import ROBOT_RADIUS
from airis.service_robot.navigator import Navigator
from airis.service_robot.omni_base import integrate

__all__ = ["SimParams", "TrialRecord", "footprint_clearance", "simulate"]


@dataclass(frozen=True)
class SimParams:
    """The simulator (module docstring; values ours).

    Attributes:
        dt: control period, one scan each [s] (0.1 s: the lidar's 10 Hz).
        substeps: collision checks (and people steps) per control period [-].
        time_limit: a trial fails after this long [s].
        goal_tolerance: success within this distance of the goal [m].
        robot_radius: the footprint disc's radius [m].
        lidar: the :class:`~airis.core.lidar2d.LidarModel` (URG-04LX).
        noise: draw the lidar's range noise (seeded) or cast exactly.
        clearance_cap: clearances are measured out to this distance [m].
    """

    dt: float = 0.1
    substeps: int = 2
    time_limit: float = 120.0
    goal_tolerance: float = 0.10
    robot_radius: float = ROBOT_RADIUS
    lidar: LidarModel = field(default_factory=LidarModel)
    noise: bool = True
    clearance_cap: float = 1.0

    def __post_init__(self) -> None:
        require_finite("dt", self.dt, lo=0.0, hi=1.0, lo_open=True)
        require_int("substeps", self.substeps, lo=1, hi=100)
        require_finite("time_limit", self.time_limit, lo=0.0, hi=1e5, lo_open=True)
        require_finite("goal_tolerance", self.goal_tolerance, lo=0.0, lo_open=True)
        require_finite("robot_radius", self.robot_radius, lo=0.0, lo_open=True)
        if not isinstance(self.lidar, LidarModel):
            raise TypeError(f"lidar must be a LidarModel, got {type(self.lidar).__name__}")
        if not isinstance(self.noise, bool):
            raise InputError(f"must be true or false, got {self.noise!r}", param="noise")
        require_finite("clearance_cap", self.clearance_cap, lo=0.0, lo_open=True)


class TrialRecord(NamedTuple):
    """One trial (JSON-ready: floats, bools, strings, lists).

    Attributes:
        start: [x, y, yaw] [m, m, rad].
        goal: [x, y] [m].
        success: reached the goal within the tolerance without a collision.
        collided: the footprint touched a wall cell or a person.
        collision: "" , "wall" or "person".
        approach_speed: the robot's speed toward the obstacle at contact [m/s] (≤ 0: it
            stood or moved away: the person walked into it); 0 without a collision.
        time_s: simulated time at the end [s].
        path_length_m: length driven by the robot's centre [m].
        min_clearance_m: smallest footprint clearance to walls and people [m] (negative
            at a collision; at most ``clearance_cap`` − radius).
        reason: "arrived", "collision", "time limit" or the navigator's reason.
        replans: routes the navigator planned after the first (0 if it does not say).
        trajectory: [[t, x, y, yaw], ...] once per control period and at the end.
    """

    start: list
    goal: list
    success: bool
    collided: bool
    collision: str
    approach_speed: float
    time_s: float
    path_length_m: float
    min_clearance_m: float
    reason: str
    replans: int
    trajectory: list


@njit(cache=True)
def _wall_distance(mask, ox, oy, res, x, y, cap):
    """Exact distance from (x, y) to the nearest ``mask`` cell square (the outside of the
    map counts), at most ``cap`` [m]."""
    h, w = mask.shape
    k = math.ceil(cap / res) + 1
    cx = math.floor((x - ox) / res)
    cy = math.floor((y - oy) / res)
    best = cap
    for iy in range(cy - k, cy + k + 1):
        y0 = oy + iy * res
        dy = max(y0 - y, 0.0, y - (y0 + res))
        if dy >= best:
            continue
        for ix in range(cx - k, cx + k + 1):
            if 0 <= ix < w and 0 <= iy < h and not mask[iy, ix]:
                continue
            x0 = ox + ix * res
            dx = max(x0 - x, 0.0, x - (x0 + res))
            d = math.sqrt(dx * dx + dy * dy)
            if d < best:
                best = d
    return best


def footprint_clearance(
    mask: np.ndarray,
    grid,
    xy: ArrayLike,
    people: np.ndarray | None = None,
    radius: float = ROBOT_RADIUS,
    cap: float = 1.0,
) -> tuple[float, float, int]:
    """The disc footprint's clearances (module docstring).

    Args:
        mask: (H, W) bool obstacle cells (``occupied_mask(grid, unknown_is_obstacle=True)``).
        grid: the grid (origin, resolution).
        xy: the robot's centre [m].
        people: (K, 3) discs x, y, radius [m], or None.
        radius: the footprint radius [m].
        cap: walls are searched out to this distance [m].

    Returns:
        (wall clearance [m], people clearance [m] (``inf`` without people), index of the
        nearest person (-1 without)).
    """
    x, y = float(xy[0]), float(xy[1])
    ox, oy = grid.origin[0], grid.origin[1]
    wall = _wall_distance(mask, ox, oy, grid.resolution, x, y, cap) - radius
    if people is None or not len(people):
        return wall, math.inf, -1
    d = np.hypot(people[:, 0] - x, people[:, 1] - y) - people[:, 2] - radius
    j = int(np.argmin(d))
    return wall, float(d[j]), j


def simulate(
    grid,
    navigator: Navigator,
    start: ArrayLike,
    goal: ArrayLike,
    *,
    people=None,
    params: SimParams | None = None,
    seed: int = 0,
    record_trajectory: bool = True,
    mask: np.ndarray | None = None,
) -> TrialRecord:
    """Run one closed-loop trial (module docstring).

    Args:
        grid: the :class:`~airis.core.occupancy_grid.OccupancyGrid` (the true world).
        navigator: a :class:`~airis.service_robot.navigator.Navigator` (reset here).
        start: (x, y, yaw) [m, m, rad].
        goal: (x, y) [m].
        people: a :class:`~airis.service_robot.people.WalkingPeople` (stepped here) or
            None.
        params: the :class:`SimParams` (defaults when None).
        seed: the lidar noise seed.
        record_trajectory: keep [[t, x, y, yaw], ...] (else an empty list).
        mask: the obstacle cells, precomputed (``occupied_mask(grid,
            unknown_is_obstacle=True)``), else computed.

    Returns:
        The :class:`TrialRecord`.
    """
    p = SimParams() if params is None else params
    pose = np.asarray(start, float).reshape(-1)
    g = np.asarray(goal, float).reshape(-1)
    if pose.shape != (3,) or not np.isfinite(pose).all():
        raise InputError(f"must be finite (x, y, yaw), got {start!r}", param="start")
    if g.shape != (2,) or not np.isfinite(g).all():
        raise InputError(f"must be finite (x, y), got {goal!r}", param="goal")
    rng = np.random.default_rng(require_seed(seed)) if p.noise else None
    if mask is None:
        mask = occupied_mask(grid, unknown_is_obstacle=True)
    navigator.reset(pose.copy(), g.copy())
    h = p.dt / p.substeps
    n_steps = math.ceil(p.time_limit / p.dt - 1e-9)
    t = 0.0
    length = 0.0
    min_clear = math.inf
    traj: list = []
    collision, approach, reason = "", 0.0, "time limit"
    circles = people.circles() if people is not None and people.count else None
    wall, person, _ = footprint_clearance(mask, grid, pose, circles, p.robot_radius,
                                          p.clearance_cap)  # fmt: skip
    min_clear = min(wall, person)
    done = min_clear < 0.0
    if done:
        collision, reason = ("wall" if wall < person else "person"), "collision"
    for step in range(n_steps):
        if done:
            break
        if record_trajectory:
            traj.append([t, float(pose[0]), float(pose[1]), float(pose[2])])
        if float(np.hypot(*(pose[:2] - g))) <= p.goal_tolerance:
            reason, done = "arrived", True
            break
        scan = cast(grid, pose, p.lidar, circles=circles, rng=rng, unknown_is_obstacle=True)
        cmd = navigator.command(t, pose, scan, scan_points(scan, pose))
        if cmd.status == "failed":
            reason = cmd.reason or "failed"
            break
        vel = np.asarray(cmd.velocity, float)
        for k in range(p.substeps):
            new = integrate(pose, vel, h)
            length += float(math.hypot(new[0] - pose[0], new[1] - pose[1]))
            pose = new
            if people is not None and people.count:
                people.step(h, robots=((pose[0], pose[1], p.robot_radius),))
                circles = people.circles()
            t = (step * p.substeps + k + 1) * h
            wall, person, j = footprint_clearance(mask, grid, pose, circles, p.robot_radius,
                                                  p.clearance_cap)  # fmt: skip
            clear = min(wall, person)
            min_clear = min(min_clear, clear)
            if clear < 0.0:
                collision = "wall" if wall <= person else "person"
                c, s = math.cos(pose[2]), math.sin(pose[2])
                v_world = np.array([c * vel[0] - s * vel[1], s * vel[0] + c * vel[1]])
                if collision == "person":
                    to = circles[j, :2] - pose[:2]
                    approach = float(v_world @ to / max(float(np.hypot(*to)), 1e-12))
                else:
                    approach = float(np.hypot(*v_world))
                reason, done = "collision", True
                break
            if float(np.hypot(*(pose[:2] - g))) <= p.goal_tolerance:
                reason, done = "arrived", True
                break
    if record_trajectory:
        traj.append([t, float(pose[0]), float(pose[1]), float(pose[2])])
    success = reason == "arrived"
    return TrialRecord(
        start=[float(v) for v in np.asarray(start, float).reshape(-1)],
        goal=[float(v) for v in g],
        success=success,
        collided=bool(collision),
        collision=collision,
        approach_speed=approach,
        time_s=float(t),
        path_length_m=float(length),
        min_clearance_m=float(min_clear),
        reason=reason,
        replans=int(getattr(navigator, "replans", 0) or 0),
        trajectory=traj,
    )

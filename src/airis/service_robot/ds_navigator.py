"""CHARMIE's dynamical-systems navigator: paper 03 (Ribeiro et al., Sec. 2.2.3, Eqs. 1–5)
closed over the lidar, the virtual obstacle map and (``mode="ds+global"``) a global A*
route (issue 14: "a grid A* route on the inflated map (replanned when blocked, as in
Follow Me) feeds the attractor a carrot; ``--planner ds`` is the purely reactive form").

Each control period (:meth:`DSNavigator.command`, the :class:`~airis.service_robot.
navigator.Navigator` protocol):

1. **Obstacles.** The scan's map-frame hit points are split by the known map: a point
   whose cell lies within ``static_match`` of a non-free map cell is a *wall point*, the
   others are *unmapped* (people, anything not in the map). Unmapped points feed the
   virtual obstacle map (:func:`~airis.service_robot.obstacles.update_obstacle_map`:
   clusters with centre, size and velocity from consecutive scans, tracked out to
   ``track_range``). Repellers (Eq. 1) are, with ``obstacles="hybrid"`` (default), the
   wall points (binned into Δθ sectors by :class:`~airis.service_robot.dynamical_system.
   DSController`) and every cluster as a disc; a cluster moving faster than
   ``moving_speed`` also repels from where it will be, its centre advanced by its velocity
   over ``predict_steps`` instants up to ``predict_horizon`` (people walk into a robot
   that only reacts to where they are). ``"points"``: every hit point is a point
   repeller; ``"clusters"``: every cluster of all points is a disc (the paper's literal
   virtual obstacle map; walls become poor discs).
2. **Target.** ``ds+global``: ψ_tar points at the carrot, ``lookahead`` along the route
   (:func:`~airis.service_robot.route.carrot`) planned by :class:`~airis.service_robot.
   route.RoutePlanner`; ``ds``: ψ_tar points at the goal (purely reactive: it is trapped
   by local minima such as a U-shaped wall between it and the goal).
3. **Heading and speed.** φ (the world-frame direction of travel) and v follow the
   controller's integration rule (Eq. 5, the linearly implicit Euler step; the speed
   attractor dv/dt = −c_v(v − v_des)), with the repellers above; obstacles farther than
   d_goal + R are dropped (the final approach to a goal beside a wall). Our v_des =
   v_max · min(1, d_goal/d_slow) · view · turn: the *view factor* is 1 while the direction
   of travel lies within ``see_angle`` of the yaw (the lidar looks forward over ±120°),
   falling linearly to 0 at ``blind_angle``; the *turn factor* max(``min_turn_speed``,
   cos(φ − ψ_tar)) slows the robot while its heading lags the carrot (no overshoot at
   route corners).
4. **Safety layers (ours; the paper has none).** (a) *Filter.* The world velocity
   u = v·(cos φ, sin φ) is replaced by the nearest velocity (least squares, solved exactly
   in 2-D: u itself, a projection onto one bound or a vertex of two) whose approach speed
   toward each obstacle within ``safety_range`` of the footprint is at most
   k·(gap − margin) (k = ``safety_gain``): for the map's walls (the obstacle cells that
   border free space, as discs of radius res/√2, behind the robot too: it is localised
   on a known map; plus the points of long unmapped clusters) one bound per local
   minimum of the polar gap profile (72 sectors: one witness per wall face or corner,
   the distance field's gradient), margin ``stop_distance``; for clusters (people),
   margin ``person_margin``, plus the person's own velocity along the line, floored at
   −``person_backoff`` (how fast it may back off from a person walking at it; 0 by
   default: the simulated people yield, :mod:`~airis.service_robot.people`, and backing
   off in front of a walker in a 1.3 m hall only gets the robot pushed along it). The
   base slides along walls instead of stalling. Where the bounds conflict, backing off
   is dropped first (the robot then closes in on no person), then every bound becomes
   "do not close in" (standing still satisfies them all). (b) *Exact guard.* The body
   command (vx, vy, ω), integrated
   exactly over the control period (:func:`~airis.service_robot.omni_base.integrate`,
   ``guard_samples`` poses), must keep the footprint disc at least min(present clearance,
   ``wall_margin``) from the map's exact obstacle squares
   (:func:`~airis.service_robot.simulation.footprint_clearance`, the map and the true
   pose are known); else its translation is halved (thrice), then stopped (ω is kept).
   Standing still keeps the clearance, so no wall is ever touched by the robot's doing.
5. **Yaw and command.** The yaw is steered apart by :func:`~airis.service_robot.
   dynamical_system.yaw_rate` toward φ (where the robot means to go: the view factor's
   reference), swung ±``glance_angle`` every half ``glance_period`` while φ lies within
   ``see_angle`` of the yaw and the robot moves, so the 240° scan sweeps the sector
   behind; tracks that leave the field of view are kept for ``track_memory``, predicted
   at their smoothed velocity. The command is u rotated into the body frame, with that
   yaw rate: (vx, vy, ω). **Re-aim (ours):** when φ lags ψ_tar by more than
   ``reaim_angle`` (a heading caught between two repellers, pointing away from the
   carrot: Eq. 5's target term vanishes near φ − ψ_tar = π) or the filter has held the
   robot below 30 % of the DS speed for ``reaim_time``, Eq. 5 restarts from φ = ψ_tar.
   **Make way (ours):** held within 0.6 m of a person (moved < 0.15 m in
   ``make_way_after``: the person, who yields to the robot, waits for it as well), the
   target direction becomes "away from that person" for ``make_way_time`` or until every
   tracked person is ``make_way_gap`` away.
6. **Replanning** (``ds+global``; ours, the paper gives no rule). Every ``replan_period``:
   when an obstacle that *blocks* lies within ``robot_radius + block_margin`` of the
   route's next ``block_horizon`` metres (:func:`~airis.service_robot.route.blocked`),
   the route is replanned with those obstacles lethal (a failed replan keeps the static
   route: the robot waits). Blocking: the points of long unmapped clusters (an unmapped
   wall or box), still clusters larger than ``person_size``, and person-sized clusters
   that have stood still (slower than ``moving_speed``) for ``person_wait``; a walking or
   waiting person is left to the DS repellers and the filter (evaded locally and waited
   for, not detoured around through other rooms). The route is also replanned from the
   robot's position when it is more than ``off_route`` from the route, and when the
   robot has moved less than ``stuck_distance`` in ``stuck_time``.
7. **Giving up.** ``failed`` when no route exists at the start, or when the distance to
   the goal has not shrunk by 0.1 m for ``give_up_time`` (the reactive form in a trap).

Example:
    >>> from airis.core.occupancy_grid import grid_from_rectangles
    >>> from airis.core.lidar2d import cast, scan_points
    >>> grid = grid_from_rectangles((6.0, 4.0), 0.05, [])
    >>> nav = DSNavigator(grid)
    >>> nav.reset(np.array([1.0, 2.0, 0.0]), np.array([5.0, 2.0]))
    >>> pose = np.array([1.0, 2.0, 0.0])
    >>> scan = cast(grid, pose)
    >>> cmd = nav.command(0.0, pose, scan, scan_points(scan, pose))
    >>> cmd.status, bool(cmd.velocity[0] > 0.0)
    ('moving', True)
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from scipy import ndimage
from scipy.spatial import cKDTree

from airis.core.checks import require_choice, require_finite, require_int
from airis.core.lidar2d import Scan, occupied_mask
from airis.errors import InfeasibleError, InputError
from airis.service_robot.dynamical_system import (
    DSController,
    DSParams,
    Repellers,
    heading_rate,
    wrap_angle,
    yaw_rate,
)
from airis.service_robot.navigator import Command
from airis.service_robot.obstacles import (
    ObstacleMap,
    ObstacleParams,
    cluster_points,
    fit_circle,
    update_obstacle_map,
)
from airis.service_robot.omni_base import integrate
from airis.service_robot.route import Route, RouteParams, RoutePlanner, blocked, carrot
from airis.service_robot.simulation import footprint_clearance

logger = logging.getLogger(__name__)

__all__ = ["MODES", "OBSTACLE_SOURCES", "DSNavigator", "NavigatorParams"]

#: ``ds+global``: DS toward an A* carrot; ``ds``: DS toward the goal (purely reactive)
MODES = ("ds+global", "ds")
#: which repellers the scan gives (module docstring, step 1)
OBSTACLE_SOURCES = ("hybrid", "points", "clusters")
_ZERO = np.zeros(3)
#: the safety filter's polar wall profile: sectors of this width [rad]
_SECTORS = 72
_SECTOR = 2.0 * math.pi / _SECTORS


@dataclass(frozen=True)
class NavigatorParams:
    """The navigator around the DS controller (module docstring; values ours).

    Attributes:
        lookahead: the carrot's distance along the route [m].
        goal_tolerance: ``arrived`` within this distance of the goal [m].
        obstacles: repeller source, one of :data:`OBSTACLE_SOURCES`.
        static_match: a hit point within this of a non-free map cell is a wall point [m].
        track_range: unmapped points within this are clustered and tracked [m].
        moving_speed: a cluster faster than this is moving [m/s].
        predict_horizon: a moving cluster also repels from its position this far ahead [s].
        predict_steps: instants of that prediction (evenly up to the horizon) [-].
        max_disc: cluster discs are clipped to this radius [m].
        min_turn_speed: v_des is scaled by cos(φ − ψ_tar), at least this fraction [-].
        safety_range: obstacles within this gap of the footprint bound the velocity [m].
        safety_gain: k, the approach speed toward an obstacle at gap g is at most
            k·(g − margin) (plus a person's own speed toward the robot) [1/s].
        stop_distance: the margin for wall points [m].
        person_margin: the margin for clusters (people) [m].
        safety_iterations: projections of the velocity onto the violated bounds [-].
        evade_speed: the filtered speed may reach this multiple of v_max [-].
        person_backoff: the fastest the filter backs away from a person walking at the
            robot [m/s] (people yield: :mod:`~airis.service_robot.people`).
        wall_margin: the exact guard's clearance to the map's obstacle squares [m]
            (step 4b).
        guard_samples: poses checked by the exact guard along one control period [-].
        person_size: a still cluster at most this large (radius) is a person [m].
        person_wait: a person-sized still cluster blocks the route (replan around it)
            only after standing this long; before, the robot evades it locally and
            waits [s].
        velocity_smoothing: α of the exponential smoothing of a track's velocity [-].
        see_angle: full speed while the travel direction is within this of the yaw [rad].
        blind_angle: no speed beyond this angle between travel direction and yaw [rad].
        glance_angle: while moving, the yaw swings this far to either side of the
            travel direction (the 240° lidar then sweeps the blind sector behind) [rad].
        glance_period: the period of that swing [s].
        fov: the lidar's field of view (tracks predicted into it but unseen are dropped)
            [rad].
        fov_margin: the field of view is narrowed by this for that test [rad].
        track_memory: a track that left the field of view is kept, predicted at its
            velocity, this long [s].
        replan_period: how often the route is checked for blocking obstacles [s].
        block_horizon: route length ahead checked [m].
        block_margin: an obstacle within robot_radius + this of the route blocks it [m].
        off_route: replan when the robot is farther than this from the route [m].
        stuck_time: replan when the robot moved less than ``stuck_distance`` in this [s].
        stuck_distance: see ``stuck_time`` [m].
        give_up_time: ``failed`` when the goal distance has not shrunk by 0.1 m in this [s].
        reaim_angle: φ restarts from ψ_tar when it lags ψ_tar by more than this [rad].
        reaim_time: ... or when the safety filter held the robot to under 30 % of the
            DS speed this long [s].
        make_way_after: held near a person (within 0.6 m), moving less than 0.15 m in
            this long, the robot makes way [s].
        make_way_time: it then heads away from that person at most this long [s] ...
        make_way_gap: ... and until every person is at least this far [m].
    """

    lookahead: float = 1.5
    goal_tolerance: float = 0.10
    obstacles: Literal["hybrid", "points", "clusters"] = "hybrid"
    static_match: float = 0.1
    track_range: float = 3.0
    moving_speed: float = 0.15
    predict_horizon: float = 1.0
    predict_steps: int = 2
    max_disc: float = 0.5
    min_turn_speed: float = 0.2
    safety_range: float = 1.0
    safety_gain: float = 1.5
    stop_distance: float = 0.02
    person_margin: float = 0.25
    safety_iterations: int = 8
    evade_speed: float = 1.0
    person_backoff: float = 0.0
    wall_margin: float = 0.015
    guard_samples: int = 4
    person_size: float = 0.45
    person_wait: float = 6.0
    velocity_smoothing: float = 0.5
    see_angle: float = math.radians(75.0)
    blind_angle: float = math.radians(115.0)
    glance_angle: float = math.radians(50.0)
    glance_period: float = 3.0
    fov: float = math.radians(240.0)
    fov_margin: float = math.radians(10.0)
    track_memory: float = 3.0
    replan_period: float = 0.5
    block_horizon: float = 2.5
    block_margin: float = 0.05
    off_route: float = 0.8
    stuck_time: float = 5.0
    stuck_distance: float = 0.2
    give_up_time: float = 60.0
    reaim_angle: float = math.radians(120.0)
    reaim_time: float = 1.0
    make_way_after: float = 3.5
    make_way_time: float = 3.0
    make_way_gap: float = 0.7

    def __post_init__(self) -> None:
        require_finite("lookahead", self.lookahead, lo=0.0, lo_open=True)
        require_finite("goal_tolerance", self.goal_tolerance, lo=0.0, lo_open=True)
        require_choice("obstacles", self.obstacles, OBSTACLE_SOURCES)
        require_finite("static_match", self.static_match, lo=0.0)
        require_finite("track_range", self.track_range, lo=0.0, lo_open=True)
        require_finite("moving_speed", self.moving_speed, lo=0.0)
        require_finite("predict_horizon", self.predict_horizon, lo=0.0)
        require_int("predict_steps", self.predict_steps, lo=0, hi=20)
        require_finite("max_disc", self.max_disc, lo=0.0, lo_open=True)
        require_finite("min_turn_speed", self.min_turn_speed, lo=0.0, hi=1.0)
        require_finite("safety_range", self.safety_range, lo=0.0)
        require_finite("safety_gain", self.safety_gain, lo=0.0, lo_open=True)
        require_finite("stop_distance", self.stop_distance, lo=0.0)
        require_finite("person_margin", self.person_margin, lo=0.0)
        require_int("safety_iterations", self.safety_iterations, lo=1, hi=100)
        require_finite("evade_speed", self.evade_speed, lo=1.0, hi=5.0)
        require_finite("person_backoff", self.person_backoff, lo=0.0)
        require_finite("wall_margin", self.wall_margin, lo=0.0)
        require_int("guard_samples", self.guard_samples, lo=1, hi=100)
        require_finite("person_size", self.person_size, lo=0.0)
        require_finite("person_wait", self.person_wait, lo=0.0)
        require_finite("velocity_smoothing", self.velocity_smoothing, lo=0.0, hi=1.0,
                       lo_open=True)  # fmt: skip
        require_finite("see_angle", self.see_angle, lo=0.0, hi=math.pi)
        require_finite("blind_angle", self.blind_angle, lo=self.see_angle, hi=math.pi)
        require_finite("glance_angle", self.glance_angle, lo=0.0, hi=math.pi / 2)
        require_finite("glance_period", self.glance_period, lo=0.0, lo_open=True)
        require_finite("fov", self.fov, lo=0.0, hi=2 * math.pi, lo_open=True)
        require_finite("fov_margin", self.fov_margin, lo=0.0, hi=math.pi)
        require_finite("track_memory", self.track_memory, lo=0.0)
        require_finite("replan_period", self.replan_period, lo=0.0, lo_open=True)
        require_finite("block_horizon", self.block_horizon, lo=0.0)
        require_finite("block_margin", self.block_margin, lo=0.0)
        require_finite("off_route", self.off_route, lo=0.0, lo_open=True)
        require_finite("stuck_time", self.stuck_time, lo=0.0, lo_open=True)
        require_finite("stuck_distance", self.stuck_distance, lo=0.0)
        require_finite("give_up_time", self.give_up_time, lo=0.0, lo_open=True)
        require_finite("reaim_angle", self.reaim_angle, lo=0.0, hi=math.pi)
        require_finite("reaim_time", self.reaim_time, lo=0.0, lo_open=True)
        require_finite("make_way_after", self.make_way_after, lo=0.0, lo_open=True)
        require_finite("make_way_time", self.make_way_time, lo=0.0)
        require_finite("make_way_gap", self.make_way_gap, lo=0.0)


def _nearest_feasible(u0: np.ndarray, n: np.ndarray, a: np.ndarray) -> np.ndarray | None:
    """argmin |u − u0| subject to n_i·u ≤ a_i (unit n_i), exactly in 2-D: the optimum is
    u0, a projection onto one bound or a vertex of two; None when nothing is feasible."""
    if not len(n):
        return u0.copy()
    cands = [u0[None, :], np.zeros((1, 2))]
    excess = n @ u0 - a
    cands.append(u0[None, :] - np.maximum(excess, 0.0)[:, None] * n)
    m = len(n)
    if m > 1:
        i, j = np.triu_indices(m, 1)
        det = n[i, 0] * n[j, 1] - n[i, 1] * n[j, 0]
        ok = np.abs(det) > 1e-9
        i, j, det = i[ok], j[ok], det[ok]
        x = (a[i] * n[j, 1] - a[j] * n[i, 1]) / det
        y = (n[i, 0] * a[j] - n[j, 0] * a[i]) / det
        cands.append(np.column_stack((x, y)))
    c = np.vstack(cands)
    feasible = (c @ n.T <= a[None, :] + 1e-9).all(axis=1)
    if not feasible.any():
        return None
    c = c[feasible]
    return c[int(np.argmin(((c - u0) ** 2).sum(axis=1)))].copy()


def _empty_repellers() -> Repellers:
    z = np.zeros(0)
    return Repellers(z, z, z, z, z)


def _concat(parts: list[Repellers]) -> Repellers:
    parts = [p for p in parts if p.psi.size]
    if not parts:
        return _empty_repellers()
    if len(parts) == 1:
        return parts[0]
    return Repellers(*(np.concatenate(f) for f in zip(*parts, strict=True)))


@dataclass
class _State:
    """The navigator's per-trial state."""

    goal: np.ndarray
    phi: float = 0.0
    v: float = 0.0
    route: Route | None = None
    index: int = 0
    obstacle_map: ObstacleMap | None = None
    next_check: float = 0.0
    anchor_t: float = 0.0
    anchor_xy: np.ndarray = field(default_factory=lambda: np.zeros(2))
    best_goal: float = math.inf
    best_t: float = 0.0
    started: bool = False
    failure: str = ""
    replans: int = 0
    disc_velocity: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    track_velocity: dict = field(default_factory=dict)
    memory: dict = field(default_factory=dict)
    long_points: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    still_since: dict = field(default_factory=dict)
    still_for: np.ndarray = field(default_factory=lambda: np.zeros(0))
    blocked_for: float = 0.0
    held_for: float = 0.0
    hold_t: float = 0.0
    hold_xy: np.ndarray = field(default_factory=lambda: np.zeros(2))
    retreat_until: float = -1.0
    retreat_dir: float | None = None


class DSNavigator:
    """The DS navigator of paper 03 (module docstring), a :class:`~airis.service_robot.
    navigator.Navigator`.

    Args:
        world_or_grid: a :class:`~airis.service_robot.world.World` (its grid is used) or
            an :class:`~airis.core.occupancy_grid.OccupancyGrid`.
        params: the :class:`~airis.service_robot.dynamical_system.DSParams` (defaults).
        mode: ``"ds+global"`` (A* carrot) or ``"ds"`` (purely reactive).
        nav: the :class:`NavigatorParams` (defaults).
        route_params: the :class:`~airis.service_robot.route.RouteParams` (defaults).
        obstacle_params: the :class:`~airis.service_robot.obstacles.ObstacleParams` of
            the virtual obstacle map (defaults, with ``obstacle_range = nav.track_range``).
        planner: a prebuilt :class:`~airis.service_robot.route.RoutePlanner` of the same
            grid (shared between trials), else one is built.

    Attributes:
        replans: routes planned in the current trial after the first.
        route: the current route (None in ``ds`` mode).
    """

    def __init__(
        self,
        world_or_grid,
        params: DSParams | None = None,
        mode: str = "ds+global",
        *,
        nav: NavigatorParams | None = None,
        route_params: RouteParams | None = None,
        obstacle_params: ObstacleParams | None = None,
        planner: RoutePlanner | None = None,
    ) -> None:
        grid = getattr(world_or_grid, "grid", world_or_grid)
        self.grid = grid
        self.params = DSParams() if params is None else params
        self.mode = require_choice("planner", mode, MODES)
        self.nav = NavigatorParams() if nav is None else nav
        if not isinstance(self.params, DSParams) or not isinstance(self.nav, NavigatorParams):
            raise TypeError("params must be DSParams and nav NavigatorParams")
        self.controller = DSController(self.params)
        self.obstacle_params = (
            ObstacleParams(obstacle_range=self.nav.track_range)
            if obstacle_params is None
            else obstacle_params
        )
        if planner is None and self.mode == "ds+global":
            planner = RoutePlanner(grid, route_params)
        self.planner = planner
        res = grid.resolution
        nonfree = np.pad(np.asarray(grid.occupancy) != 0, 1, constant_values=True)
        dist = ndimage.distance_transform_edt(~nonfree)[1:-1, 1:-1] * res
        self._wall_cells = dist <= self.nav.static_match + 1e-9
        # the map's obstacle cells that border free space, as discs around their centres
        # (radius res/√2 covers the square): the safety filter's walls, behind it too
        occ = np.pad(np.asarray(grid.occupancy) != 0, 1, constant_values=True)
        edge = occ & ndimage.binary_dilation(~occ, structure=np.ones((3, 3), bool))
        iy, ix = np.nonzero(edge)
        iy, ix = iy - 1, ix - 1  # the padded ring is the map's outside
        centres = grid.cell_center(np.column_stack((ix, iy))) if len(ix) else np.zeros((0, 2))
        self._map_walls = np.column_stack((centres, np.full(len(centres), res / math.sqrt(2))))
        self._wall_tree = cKDTree(centres) if len(centres) else None
        self._origin = np.asarray(grid.origin[:2], float)
        self._mask = occupied_mask(grid, unknown_is_obstacle=True)
        self._state: _State | None = None
        self._last_t: float | None = None

    # -- protocol ----------------------------------------------------------------------
    @property
    def route(self) -> Route | None:
        """The current route (None before :meth:`reset` or in ``ds`` mode)."""
        return None if self._state is None else self._state.route

    @property
    def replans(self) -> int:
        """Routes planned in this trial after the first."""
        return 0 if self._state is None else self._state.replans

    def reset(self, start: np.ndarray, goal: np.ndarray) -> None:
        """A new trial from ``start`` (x, y, yaw) to ``goal`` (x, y) [m, rad]."""
        s = np.asarray(start, float).reshape(-1)
        g = np.asarray(goal, float).reshape(-1)[:2]
        if s.size != 3 or not np.isfinite(s).all() or not np.isfinite(g).all():
            raise InputError("start must be (x, y, yaw) and goal (x, y), finite", param="start")
        st = _State(goal=g.copy(), phi=float(s[2]), anchor_xy=s[:2].copy())
        if self.mode == "ds+global":
            try:
                st.route = self.planner.plan(s[:2], g)
            except InfeasibleError as exc:
                st.failure = str(exc)
        self._state = st
        self._last_t = None

    def command(self, t: float, pose: np.ndarray, scan: Scan, points: np.ndarray) -> Command:
        """The body-frame command at time ``t`` [s] for ``pose`` (x, y, yaw) given the scan
        and its (K, 2) map-frame hit points [m] (module docstring)."""
        st = self._state
        if st is None:
            raise RuntimeError("reset() must be called before command()")
        if st.failure:
            return Command(_ZERO.copy(), "failed", st.failure)
        x, y, yaw = (float(v) for v in pose)
        xy = np.array([x, y])
        d_goal = float(np.hypot(*(st.goal - xy)))
        if d_goal <= self.nav.goal_tolerance:
            return Command(_ZERO.copy(), "arrived")
        # progress bookkeeping (give up / stuck)
        if d_goal < st.best_goal - 0.1:
            st.best_goal, st.best_t = d_goal, t
        elif not math.isfinite(st.best_goal):
            st.best_goal, st.best_t = d_goal, t
        if t - st.best_t > self.nav.give_up_time:
            st.failure = f"no progress toward the goal for {self.nav.give_up_time:g} s"
            return Command(_ZERO.copy(), "failed", st.failure)
        # 1. obstacles
        self._now = (t, xy, yaw)
        pts = np.asarray(points, float).reshape(-1, 2)
        wall, unmapped = self._split(pts)
        st.obstacle_map = update_obstacle_map(
            st.obstacle_map, unmapped, xy, t, self.obstacle_params
        )
        discs, moving = self._discs(st.obstacle_map)
        rep_pts, rep_discs = self._obstacle_sets(xy, pts, wall, discs, moving, st.obstacle_map)
        rep_pts, rep_discs = self._near_goal(xy, rep_pts, rep_discs, d_goal)
        ctrl = self.controller
        rep = _concat([ctrl.repellers(xy, rep_pts), ctrl.repellers(xy, rep_discs)])
        # 2. target (and replanning)
        if self.mode == "ds+global":
            target = self._carrot_target(t, xy, discs, moving)
            if st.failure:
                return Command(_ZERO.copy(), "failed", st.failure)
        else:
            target = st.goal
        to_t = target - xy
        psi_tar = math.atan2(to_t[1], to_t[0]) if np.hypot(*to_t) > 0 else st.phi
        # make way (ours): held up by a person who waits for it too, the robot backs away
        retreat = self._make_way(t, xy, discs, st)
        if retreat is not None:
            psi_tar = retreat
        if not st.started:  # the first heading: toward the target
            st.phi, st.started = psi_tar, True
        # re-aim (ours): a heading caught behind the robot's target or held by the safety
        # filter for ``reaim_time`` restarts Eq. 5 from ψ_tar (a local-minimum escape)
        lag = abs(float(wrap_angle(st.phi - psi_tar)))
        if lag > self.nav.reaim_angle or st.blocked_for >= self.nav.reaim_time:
            st.phi, st.blocked_for = psi_tar, 0.0
        # 3. heading (Eq. 5, linearly implicit Euler) and speed attractor
        p, nav = self.params, self.nav
        dt = self._dt(t)
        f, df = heading_rate(st.phi, rep, psi_tar, p.lambda_tar)  # Eq. 5
        dphi = dt * f / (1.0 + dt * max(0.0, -df))
        bound = p.max_heading_rate * dt
        st.phi = float(wrap_angle(st.phi + min(bound, max(-bound, dphi))))
        v_des = p.v_max * min(1.0, d_goal / p.d_slow) * self._view_factor(st.phi, yaw)
        # slow while the heading lags the target direction (no overshoot at route turns)
        v_des *= min(1.0, max(nav.min_turn_speed, math.cos(wrap_angle(st.phi - psi_tar))))
        st.v = v_des + (st.v - v_des) * math.exp(-p.c_v * dt)  # dv/dt = -c_v (v - v_des)
        u = st.v * np.array([math.cos(st.phi), math.sin(st.phi)])
        # 4. the safety filter on the world velocity (walls, people and their motion)
        walls = self._walls_near(xy)
        if len(st.long_points):
            lp = st.long_points
            walls = np.vstack((walls, np.column_stack((lp, np.zeros(len(lp))))))
        u_ds = float(np.hypot(*u))
        u = self._safety(u, xy, walls, discs, st)
        if u_ds > 0.2 * p.v_max and float(np.hypot(*u)) < 0.3 * u_ds:
            st.blocked_for += dt
        else:
            st.blocked_for = 0.0
        gaps = np.hypot(*(discs[:, :2] - xy).T) - discs[:, 2] - p.robot_radius
        near_person = bool(len(discs)) and float(gaps.min()) < 0.6
        if near_person and float(np.hypot(*(xy - st.hold_xy))) < 0.15:
            st.held_for = t - st.hold_t
        else:
            st.hold_xy, st.hold_t, st.held_for = xy.copy(), t, 0.0
        # 5. yaw apart, body-frame command
        speed = float(np.hypot(*u))
        facing = st.phi  # the DS heading: where it means to go (the view factor's reference)
        aligned = abs(float(wrap_angle(st.phi - yaw))) <= nav.see_angle
        if nav.glance_angle > 0.0 and aligned and speed > 0.25 * p.v_max:  # over the shoulder
            phase = math.sin(2.0 * math.pi * t / nav.glance_period)
            facing += math.copysign(nav.glance_angle, phase)
        w = yaw_rate(yaw, facing, p)
        c, s = math.cos(yaw), math.sin(yaw)
        body = np.array([c * u[0] + s * u[1], -s * u[0] + c * u[1], w])
        return Command(self._guard(np.array([x, y, yaw]), body, dt))

    # -- steps -------------------------------------------------------------------------
    def _dt(self, t: float) -> float:
        """The control period from consecutive calls (0.1 s for the first)."""
        last, self._last_t = self._last_t, t
        if last is None or not t > last:
            return 0.1
        return min(t - last, 1.0)

    def _split(self, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if not len(pts):
            return pts, pts
        g = self.grid
        ij = np.floor((pts - self._origin) / g.resolution).astype(np.int64)
        h, w = self._wall_cells.shape
        inside = (ij[:, 0] >= 0) & (ij[:, 0] < w) & (ij[:, 1] >= 0) & (ij[:, 1] < h)
        is_wall = np.ones(len(pts), bool)
        k = np.flatnonzero(inside)
        is_wall[k] = self._wall_cells[ij[k, 1], ij[k, 0]]
        return pts[is_wall], pts[~is_wall]

    def _discs(self, om: ObstacleMap) -> tuple[np.ndarray, np.ndarray]:
        """(K, 3) cluster discs and (K,) whether each is moving; the tracks' smoothed
        velocities go to ``state.disc_velocity``."""
        st = self._state
        discs = om.discs().reshape(-1, 3)
        compact = discs[:, 2] <= self.nav.max_disc
        # a long cluster (an unmapped wall or box) acts by its points, not a poor disc
        st.long_points = (np.concatenate([c.points for c, k in zip(om.clusters, compact,
                                                                   strict=True) if not k])
                          if not compact.all() else np.zeros((0, 2)))  # fmt: skip
        om = om._replace(clusters=tuple(c for c, k in zip(om.clusters, compact, strict=True)
                                        if k))  # fmt: skip
        discs = discs[compact]
        discs[:, 2] = np.maximum(discs[:, 2], 0.02)
        a = self.nav.velocity_smoothing
        vel = np.zeros((len(om.clusters), 2))
        tracks = {}
        for i, c in enumerate(om.clusters):
            old = st.track_velocity.get(c.id)
            vel[i] = c.velocity if old is None else a * c.velocity + (1.0 - a) * old
            tracks[c.id] = vel[i]
        st.track_velocity = tracks
        st.disc_velocity = vel
        ages = np.array([c.age for c in om.clusters], dtype=np.int64)
        moving = (np.hypot(*vel.T) > self.nav.moving_speed) & (ages >= 1)
        # how long each track has stood still (a waiting person is not a wall)
        t_now = self._now[0]
        since = {}
        still_for = np.zeros(len(om.clusters))
        for i, c in enumerate(om.clusters):
            since[c.id] = t_now if moving[i] else st.still_since.get(c.id, t_now)
            still_for[i] = t_now - since[c.id]
        st.still_since = since
        # remembered tracks that left the field of view: predicted at constant velocity
        t, xy, yaw = self._now
        seen = {c.id for c in om.clusters}
        memory = {}
        extra = []
        half = 0.5 * self.nav.fov - self.nav.fov_margin
        for i, c in enumerate(om.clusters):
            memory[c.id] = (discs[i].copy(), vel[i].copy(), t)
        for cid, (disc, v, t_seen) in st.memory.items():
            if cid in seen or t - t_seen > self.nav.track_memory:
                continue
            d = disc.copy()
            d[:2] += v * (t - t_seen)
            rel = d[:2] - xy
            bearing = abs(float(wrap_angle(math.atan2(rel[1], rel[0]) - yaw)))
            if bearing <= half and np.hypot(*rel) < self.nav.track_range:
                continue  # it would be seen: it is gone
            memory[cid] = (disc, v, t_seen)
            extra.append((d, v))
        st.memory = memory
        st.still_for = np.concatenate((still_for, np.zeros(len(extra))))
        if extra:
            discs = np.vstack([discs] + [d[None] for d, _ in extra])
            vel = np.vstack([vel] + [v[None] for _, v in extra])
            moving = np.concatenate((moving, [np.hypot(*v) > self.nav.moving_speed
                                              for _, v in extra]))  # fmt: skip
            st.disc_velocity = vel
        return discs, moving

    def _obstacle_sets(self, xy, pts, wall, discs, moving, om: ObstacleMap):
        """(points (K, 2), discs (M, 3)) that repel, per ``obstacles`` (step 1)."""
        nav = self.nav
        none = np.zeros((0, 3))
        if nav.obstacles == "points":
            return pts, none
        if nav.obstacles == "clusters":
            out = []
            if len(pts):
                near = pts[np.hypot(*(pts - xy).T) <= self.params.obstacle_range]
                labels = cluster_points(near, self.obstacle_params.cluster_gap)
                for k in range(int(labels.max()) + 1 if labels.size else 0):
                    g = near[labels == k]
                    fit = fit_circle(g)
                    if fit is not None and fit[1] <= self.obstacle_params.max_circle_radius:
                        c, r = fit
                    else:
                        c = g.mean(axis=0)
                        r = float(np.hypot(*(g - c).T).max())
                    out.append((c[0], c[1], r))
            return np.zeros((0, 2)), (np.array(out) if out else none)
        wall = np.vstack((wall, self._state.long_points)) if len(self._state.long_points) else wall
        if not len(discs):
            return wall, none
        all_discs = [discs]
        if moving.any() and nav.predict_steps and nav.predict_horizon > 0:
            vel = self._state.disc_velocity[moving]
            for tau in np.linspace(0.0, nav.predict_horizon, nav.predict_steps + 1)[1:]:
                ahead = discs[moving].copy()
                ahead[:, :2] += tau * vel
                all_discs.append(ahead)
        return wall, np.vstack(all_discs)

    def _near_goal(self, xy, points, discs, d_goal):
        """Drop obstacles beyond the goal (farther than d_goal + R): the final approach to
        a goal beside a wall (step 3)."""
        reach = d_goal + self.params.robot_radius
        if len(points):
            points = points[np.hypot(*(points - xy).T) <= reach]
        if len(discs):
            discs = discs[np.hypot(*(discs[:, :2] - xy).T) - discs[:, 2] <= reach]
        return points, discs

    def _walls_near(self, xy) -> np.ndarray:
        """(K, 3) the map's wall discs within reach of the safety filter."""
        if self._wall_tree is None:
            return np.zeros((0, 3))
        reach = self.params.robot_radius + self.nav.safety_range + self.grid.resolution
        idx = self._wall_tree.query_ball_point(xy, reach)
        return self._map_walls[idx]

    def _safety(self, u, xy, walls, discs, st) -> np.ndarray:
        """The world velocity ``u`` [m/s] nearest to the DS's whose approach speed toward
        every obstacle within ``safety_range`` is bounded (module docstring, step 4a)."""
        nav, r = self.nav, self.params.robot_radius
        w_n, w_a, p_n, p_a = [], [], [], []
        if len(walls):
            rel = walls[:, :2] - xy
            d = np.hypot(rel[:, 0], rel[:, 1])
            gap = d - walls[:, 2] - r
            near = np.flatnonzero((gap < nav.safety_range) & (d > 1e-9))
            if near.size:
                # the polar gap profile's local minima: one witness per wall face or
                # corner (the distance field's gradient), not every cell of it
                bins = np.floor((np.arctan2(rel[near, 1], rel[near, 0]) + math.pi)
                                / _SECTOR).astype(np.int64) % _SECTORS  # fmt: skip
                order = np.lexsort((gap[near], bins))
                b_sorted = bins[order]
                first = np.concatenate(([True], b_sorted[1:] != b_sorted[:-1]))
                k = near[order[first]]
                profile = np.full(_SECTORS, np.inf)
                profile[b_sorted[first]] = gap[k]
                g = profile[b_sorted[first]]
                lo = g <= profile[(b_sorted[first] - 1) % _SECTORS]
                hi = g <= profile[(b_sorted[first] + 1) % _SECTORS]
                k = k[lo & hi]
                w_n.append(rel[k] / d[k, None])
                w_a.append(nav.safety_gain * (gap[k] - nav.stop_distance))
        if len(discs):
            rel = discs[:, :2] - xy
            d = np.hypot(rel[:, 0], rel[:, 1])
            gap = d - discs[:, 2] - r
            near = (gap < nav.safety_range) & (d > 1e-9)
            if near.any():
                n = rel[near] / d[near, None]
                vel = st.disc_velocity[near] if len(st.disc_velocity) else np.zeros_like(n)
                # a person walking toward the robot (v·n < 0) makes it back away, slowly
                allow = (vel * n).sum(axis=1) + nav.safety_gain * (gap[near] - nav.person_margin)
                p_n.append(n)
                p_a.append(np.maximum(allow, -nav.person_backoff))
        if not w_n and not p_n:
            return u
        wn = np.concatenate(w_n) if w_n else np.zeros((0, 2))
        wa = np.concatenate(w_a) if w_a else np.zeros(0)
        pn = np.concatenate(p_n) if p_n else np.zeros((0, 2))
        pa = np.concatenate(p_a) if p_a else np.zeros(0)
        n_all = np.vstack((wn, pn))
        out = _nearest_feasible(u, n_all, np.concatenate((wa, pa)))
        if out is None:  # backing off people and walls conflict: do not back off
            out = _nearest_feasible(u, n_all, np.concatenate((wa, np.maximum(pa, 0.0))))
        if out is None:  # squeezed: close in on nothing (standing still is feasible)
            out = _nearest_feasible(u, n_all, np.maximum(np.concatenate((wa, pa)), 0.0))
        speed = float(np.hypot(*out))
        cap = self.params.v_max * nav.evade_speed
        return out if speed <= cap else out * (cap / speed)

    def _guard(self, pose: np.ndarray, cmd: np.ndarray, dt: float) -> np.ndarray:
        """The body command ``cmd`` with its translation scaled down until the footprint
        keeps ``wall_margin`` (or its present clearance, if smaller) from the map's exact
        obstacle squares along the control period (module docstring, step 4b)."""
        nav, r = self.nav, self.params.robot_radius
        cap = r + nav.safety_range
        c0 = footprint_clearance(self._mask, self.grid, pose[:2], None, r, cap)[0]
        floor = min(c0, nav.wall_margin)
        taus = dt * np.arange(1, nav.guard_samples + 1) / nav.guard_samples
        for scale in (1.0, 0.5, 0.25, 0.125):
            trial = np.array([cmd[0] * scale, cmd[1] * scale, cmd[2]])
            if float(np.hypot(trial[0], trial[1])) * dt < 1e-6:
                break
            ok = True
            for tau in taus:
                p = integrate(pose, trial, float(tau))
                if footprint_clearance(self._mask, self.grid, p[:2], None, r, cap)[0] < floor:
                    ok = False
                    break
            if ok:
                return trial
        return np.array([0.0, 0.0, cmd[2]])

    def _make_way(self, t, xy, discs, st) -> float | None:
        """The retreat direction [rad] while making way for a person (module docstring,
        step 5b), else None."""
        nav = self.nav
        if t < st.retreat_until and st.retreat_dir is not None:
            gaps = np.hypot(*(discs[:, :2] - xy).T) - discs[:, 2] - self.params.robot_radius
            if len(discs) and float(gaps.min()) < nav.make_way_gap:
                return st.retreat_dir
            st.retreat_until = t  # far enough from every person: back to the route
        if st.held_for < nav.make_way_after or not len(discs):
            return None
        rel = discs[:, :2] - xy
        j = int(np.argmin(np.hypot(*rel.T) - discs[:, 2]))
        st.retreat_dir = math.atan2(-rel[j, 1], -rel[j, 0])
        st.retreat_until = t + nav.make_way_time
        st.held_for, st.hold_t = 0.0, t + nav.make_way_time
        return st.retreat_dir

    def _view_factor(self, phi: float, yaw: float) -> float:
        off = abs(float(wrap_angle(phi - yaw)))
        a, b = self.nav.see_angle, self.nav.blind_angle
        if off <= a:
            return 1.0
        if off >= b or b <= a:
            return 0.0
        return (b - off) / (b - a)

    def _carrot_target(self, t, xy, discs, moving) -> np.ndarray:
        st, nav = self._state, self.nav
        c = carrot(st.route, xy, nav.lookahead, from_index=st.index, window=3.0)
        st.index = c.index
        if t >= st.next_check:
            st.next_check = t + nav.replan_period
            still = self._blocking(discs, moving)
            clearance = self.params.robot_radius + nav.block_margin
            if c.offset > nav.off_route:
                self._replan(xy, still, "off the route")
            elif len(still) and blocked(st.route, st.index, still, clearance,
                                        horizon=nav.block_horizon):  # fmt: skip
                self._replan(xy, still, "blocked")
            elif t - st.anchor_t >= nav.stuck_time:
                if np.hypot(*(xy - st.anchor_xy)) < nav.stuck_distance:
                    self._replan(xy, still, "stuck")
                st.anchor_t, st.anchor_xy = t, xy.copy()
            c = carrot(st.route, xy, nav.lookahead, from_index=st.index, window=3.0)
            st.index = c.index
        return c.point

    def _blocking(self, discs: np.ndarray, moving: np.ndarray) -> np.ndarray:
        """(K, 3) the obstacles a route must avoid (step 6): long unmapped clusters (by
        their points), larger still clusters, and person-sized ones still for
        ``person_wait``."""
        st, nav = self._state, self.nav
        out = [np.column_stack((st.long_points, np.zeros(len(st.long_points))))]
        if len(discs):
            big = discs[:, 2] > nav.person_size
            waited = st.still_for[: len(discs)] >= nav.person_wait
            out.append(discs[~moving & (big | waited)])
        return np.vstack(out)

    def _replan(self, xy, obstacles, why: str) -> None:
        st = self._state
        try:
            st.route = self.planner.plan(xy, st.goal, obstacles)
        except InfeasibleError:
            try:  # around the obstacles is impossible: the static route, and wait
                st.route = self.planner.plan(xy, st.goal)
            except InfeasibleError as exc:
                logger.debug("replan (%s) failed: %s", why, exc)
                return
        st.index = 0
        st.replans += 1
        logger.debug("replanned (%s): %.2f m", why, st.route.length)

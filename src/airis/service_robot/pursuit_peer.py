"""The navigation peer of paper 03's trials (Ribeiro et al., Sec. 2.2.3; issue 14 "Peer
baseline": "grid A* (``pyastar2d``) + pure pursuit, replanning at 2 Hz, same robot, lidar
and people"): what a stock ROS-style stack would do with CHARMIE's base, as a
:class:`~airis.service_robot.navigator.Navigator`. The paper has no peer; every value
below is ours (Nav2's defaults where Nav2 has one). ERRATA 03 (σ_i, the speed attractor)
does not concern it.

**Costmap** (rebuilt on every replan, no memory between scans). The static map's occupied
cells (occupancy ≥ 65) and the cells of the current scan's hit points within
``obstacle_range`` (except those on or next to a static obstacle) are lethal; around them
:func:`airis.core.costmap.inflation` (Nav2's ``InflationLayer``) gives 253 within the
inscribed radius ``r_i = robot_radius + res/√2`` (a disc of ``robot_radius``, the
octagon's circumradius, centred anywhere in such a cell keeps off the lethal squares) and
``floor(252·exp(−cost_scaling·(d − r_i)))`` out to ``inflation_radius``. Cells at 253 or
254 are impassable; a free cell's A* weight is NavFn's ``(COST_NEUTRAL + COST_FACTOR·c) /
COST_NEUTRAL = 1 + 0.8·c / 50``. If the robot's own cell has become impassable (a person
came close), the impassable-but-not-lethal cells within ``r_i`` of it get the weight of
cost 252 so that it can leave.

**Planner.** ``pyastar2d.astar_path`` (8-connected; a diagonal step costs the weight of
the cell entered, as an orthogonal one: pyastar2d's own metric) from the robot's cell to
the goal's; the path is the cell centres with the robot's position first and the exact
goal last. pyastar2d's metric makes many staircase paths equally short, so with ``smooth``
the path is shortcut greedily by line of sight: a segment replaces a stretch of the path
when no cell it crosses (sampled every res/2) costs more than the stretch's costliest
cell, so the smoothing never brings the path closer to an obstacle's inflation.
Replanning: every ``1 / replan_hz`` s of sim time, and at once when a scan hit (not on or
next to a static obstacle: lidar noise) lies within ``r_i`` of the path's next
``block_distance`` metres. When no path exists the robot stops and waits for the next
periodic replan; after ``max_failures`` failed plans in a row (20 at 2 Hz: 10 s) it gives
up (``failed``, reason ``no path ...``).

**Pure pursuit** (Coulter 1992, for an omnidirectional base). The robot tracks the first
point of the path at the lookahead distance from it (Nav2 RPP's adaptive one: the last
speed times ``lookahead_time`` within [``min_lookahead``, ``lookahead``]) beyond the
closest path point (progress along the path never goes back); the goal itself once the
rest of the path is shorter. With no non-holonomic constraint there is no arc: the base
translates straight toward the lookahead point at ``v = min(v_max, v_max·d_goal /
slow_radius, v_max·d_obs / slow_distance)``, floored at ``v_min`` (Nav2 RPP's regulation
by goal distance and obstacle proximity; ``d_obs`` is the scan's nearest hit minus
``robot_radius``). Yaw: ``yaw_mode="motion"`` steers it toward the direction of travel,
``"keep"`` holds the start yaw, both as ``ω = clip(k_yaw·Δψ, ±omega_max)``. It arrives
within ``goal_tolerance`` (0.10 m) of the goal. There is no collision monitor: a person
walking into the robot is avoided only by replanning and slowing.

Example:
    >>> from airis.core.lidar2d import cast, scan_points
    >>> from airis.core.occupancy_grid import grid_from_rectangles
    >>> grid = grid_from_rectangles((4.0, 3.0), 0.05, [(1.9, 0.0, 2.1, 1.8)])
    >>> peer = PursuitPeer(grid)
    >>> peer.reset(np.array([1.0, 1.0, 0.0]), np.array([3.0, 1.0]))
    >>> pose = np.array([1.0, 1.0, 0.0])
    >>> scan = cast(grid, pose)
    >>> cmd = peer.command(0.0, pose, scan, scan_points(scan, pose))
    >>> cmd.status, round(float(np.hypot(*cmd.velocity[:2])), 3)
    ('moving', 0.5)
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, fields
from typing import Literal

import numpy as np
import pyastar2d
from scipy import ndimage

from airis.core.checks import require_choice, require_finite, require_int
from airis.core.costmap import INSCRIBED, inflation
from airis.core.lidar2d import Scan
from airis.errors import InputError
from airis.service_robot.navigator import Command

logger = logging.getLogger(__name__)

__all__ = ["PursuitParams", "PursuitPeer"]

#: NavFn's cost of a free cell and its factor on the costmap value
_COST_NEUTRAL, _COST_FACTOR = 50.0, 0.8
#: occupancy at or above which a map cell is lethal (as the lidar and ``map_saver``)
_OCCUPIED = 65


@dataclass(frozen=True)
class PursuitParams:
    """The peer's settings (ours; Nav2's defaults where it has one).

    Attributes:
        robot_radius: the disc the planner keeps off obstacles: the octagon's
            circumradius [m].
        inflation_radius: the cost band's reach (Nav2 0.55) [m].
        cost_scaling: the band's decay (Nav2 ``cost_scaling_factor`` 3.0) [1/m].
        lookahead: pure pursuit's (largest) lookahead distance [m].
        min_lookahead: the smallest lookahead distance (Nav2 RPP 0.3) [m].
        lookahead_time: the lookahead is the last speed times this, clamped to
            [min_lookahead, lookahead] (Nav2 RPP ``lookahead_time`` 1.5) [s].
        v_max: top speed [m/s].
        v_min: the regulated speed's floor [m/s].
        omega_max: top yaw rate [rad/s].
        k_yaw: yaw gain [1/s].
        yaw_mode: ``"motion"`` (face the direction of travel) or ``"keep"`` (hold the
            start yaw).
        replan_hz: periodic replanning rate [Hz].
        goal_tolerance: arrival distance [m].
        slow_radius: speed falls linearly within this distance of the goal [m].
        slow_distance: speed falls linearly when the nearest hit is closer than this to
            the footprint (Nav2 RPP ``cost_scaling_dist`` 0.3) [m].
        obstacle_range: scan hits farther than this are not marked (Nav2 2.5) [m].
        block_distance: how far ahead along the path a hit triggers a replan [m].
        max_failures: consecutive failed plans before giving up.
        smooth: shortcut the A* path by line of sight (see the module).
    """

    robot_radius: float = 0.27
    inflation_radius: float = 0.55
    cost_scaling: float = 3.0
    lookahead: float = 0.5
    min_lookahead: float = 0.25
    lookahead_time: float = 1.5
    v_max: float = 0.5
    v_min: float = 0.1
    omega_max: float = 1.0
    k_yaw: float = 2.0
    yaw_mode: Literal["motion", "keep"] = "motion"
    replan_hz: float = 2.0
    goal_tolerance: float = 0.10
    slow_radius: float = 0.5
    slow_distance: float = 0.3
    obstacle_range: float = 2.5
    block_distance: float = 1.5
    max_failures: int = 20
    smooth: bool = True

    def __post_init__(self) -> None:
        for f in fields(self):
            if f.name in ("yaw_mode", "max_failures", "smooth"):
                continue
            lo_open = f.name not in ("cost_scaling", "v_min")
            v = require_finite(f.name, getattr(self, f.name), lo=0.0, lo_open=lo_open)
            object.__setattr__(self, f.name, v)
        require_choice("yaw_mode", self.yaw_mode, ("motion", "keep"))
        object.__setattr__(self, "max_failures", require_int("max_failures", self.max_failures,
                                                             lo=1))  # fmt: skip
        if self.v_min > self.v_max:
            raise InputError(f"must not exceed v_max {self.v_max:g}, got {self.v_min:g}",
                             param="v_min")  # fmt: skip


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


class PursuitPeer:
    """Grid A* (``pyastar2d``) + pure pursuit on CHARMIE's omni base (see the module).

    Args:
        grid: the map, an :class:`~airis.core.occupancy_grid.OccupancyGrid`.
        params: the settings; keyword arguments override single fields
            (``PursuitPeer(grid, lookahead=0.8)``).

    Attributes:
        path: the current (P, 2) path [m] (empty before the first plan).
        plans: plans made since :meth:`reset` (successful or not).
    """

    def __init__(self, grid, params: PursuitParams | None = None, **overrides) -> None:
        params = PursuitParams() if params is None else params
        if overrides:
            names = {f.name for f in fields(PursuitParams)}
            bad = sorted(set(overrides) - names)
            if bad:
                raise TypeError(f"unknown PursuitPeer option(s) {bad}; valid: {sorted(names)}")
            params = PursuitParams(**{**params.__dict__, **overrides})
        self.params = params
        self.grid = grid
        self._res = grid.resolution
        self._origin = np.asarray(grid.origin[:2], float)
        self._inscribed = params.robot_radius + self._res / math.sqrt(2.0)
        self._static_lethal = np.asarray(grid.occupancy) >= _OCCUPIED
        # a hit on or next to a static obstacle is the static map (lidar noise < one cell)
        self._static_near = ndimage.binary_dilation(self._static_lethal, np.ones((3, 3), bool))
        self._static_costs = self._inflate(self._static_lethal)
        self.reset(np.zeros(3), self._origin + self._res / 2)

    # -- costmap and planning ----------------------------------------------------------
    def _inflate(self, lethal: np.ndarray) -> np.ndarray:
        p = self.params
        return inflation(lethal, self._res, max(p.inflation_radius, self._inscribed),
                         p.cost_scaling, self._inscribed)  # fmt: skip

    def _hit_cells(self, pose: np.ndarray, points: np.ndarray) -> np.ndarray:
        """(K, 2) in-map cells (ix, iy) of the hit points within ``obstacle_range`` that are
        not on or next to a static obstacle."""
        pts = np.asarray(points, float).reshape(-1, 2)
        pts = pts[np.all(np.isfinite(pts), axis=1)]
        pts = pts[np.hypot(*(pts - pose[:2]).T) <= self.params.obstacle_range]
        cells = self.grid.world_to_cell(pts)
        cells = cells[self.grid.inside(cells)]
        return cells[~self._static_near[cells[:, 1], cells[:, 0]]]

    def costs(self, pose: np.ndarray, points: np.ndarray) -> np.ndarray:
        """The (H, W) uint8 costmap of a replan: static + scan hits, inflated."""
        cells = self._hit_cells(pose, points)
        if len(cells) == 0:
            return self._static_costs
        lethal = np.zeros(self._static_lethal.shape, bool)
        lethal[cells[:, 1], cells[:, 0]] = True
        return np.maximum(self._static_costs, self._inflate(lethal))

    def _plan(self, pose: np.ndarray, points: np.ndarray) -> bool:
        self.plans += 1
        costs = self.costs(pose, points)
        weights = (1.0 + _COST_FACTOR * costs.astype(np.float32) / _COST_NEUTRAL).astype(np.float32)
        weights[costs >= INSCRIBED] = np.inf
        start = self.grid.world_to_cell(pose[:2])
        goal = self.grid.world_to_cell(self.goal)
        if not (self.grid.inside(start) and self.grid.inside(goal)):
            return False
        sx, sy = int(start[0]), int(start[1])
        if costs[sy, sx] >= INSCRIBED:  # the robot's own cell is impassable: let it out
            k = math.ceil(self._inscribed / self._res)
            y0, y1 = max(0, sy - k), min(costs.shape[0], sy + k + 1)
            x0, x1 = max(0, sx - k), min(costs.shape[1], sx + k + 1)
            sub = costs[y0:y1, x0:x1]
            yy, xx = np.mgrid[y0:y1, x0:x1]
            near = np.hypot(xx - sx, yy - sy) * self._res <= self._inscribed
            escape = near & (sub == INSCRIBED)
            weights[y0:y1, x0:x1][escape] = 1.0 + _COST_FACTOR * (INSCRIBED - 1) / _COST_NEUTRAL
            if sub[sy - y0, sx - x0] != INSCRIBED:
                return False  # standing on a lethal cell
        ij = pyastar2d.astar_path(weights, (sy, sx), (int(goal[1]), int(goal[0])),
                                  allow_diagonal=True)  # fmt: skip
        if ij is None:
            return False
        xy = self.grid.cell_center(np.asarray(ij)[:, ::-1])
        xy = (
            np.vstack([pose[:2], xy[1:-1], self.goal])
            if len(xy) > 1
            else np.vstack([pose[:2], self.goal])
        )
        self.path = self._shortcut(xy, costs) if self.params.smooth else xy
        self._progress = 0
        return True

    def _segment_cost(self, a: np.ndarray, b: np.ndarray, costs: np.ndarray) -> int:
        n = max(2, math.ceil(float(np.hypot(*(b - a))) / (0.5 * self._res)) + 1)
        cells = self.grid.world_to_cell(a + np.linspace(0.0, 1.0, n)[:, None] * (b - a))
        cells = np.clip(cells, 0, [costs.shape[1] - 1, costs.shape[0] - 1])
        return int(costs[cells[:, 1], cells[:, 0]].max())

    def _shortcut(self, xy: np.ndarray, costs: np.ndarray) -> np.ndarray:
        """Greedy line-of-sight smoothing: from each kept vertex, the farthest later vertex
        reached by a straight segment (sampled every res/2) whose highest cell cost is no
        higher than the original path's between them (and below inscribed)."""
        cells = self.grid.world_to_cell(xy)
        cells = np.clip(cells, 0, [costs.shape[1] - 1, costs.shape[0] - 1])
        c = costs[cells[:, 1], cells[:, 0]].astype(int)
        out, i = [xy[0]], 0
        while i < len(xy) - 1:
            j = i + 1
            while j + 1 < len(xy):
                limit = min(max(int(c[i : j + 2].max()), 0), INSCRIBED - 1)
                if self._segment_cost(xy[i], xy[j + 1], costs) > limit:
                    break
                j += 1
            out.append(xy[j])
            i = j
        return np.array(out)

    def _blocked(self, pose: np.ndarray, points: np.ndarray) -> bool:
        """Whether a current hit lies within the inscribed radius of the path ahead."""
        if len(self.path) == 0:
            return False  # no path: wait for the periodic replan
        cells = self._hit_cells(pose, points)
        if len(cells) == 0:
            return False
        ahead = self.path[self._progress :]
        along = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(ahead, axis=0).T))])
        s = np.arange(0.0, min(along[-1], self.params.block_distance) + 1e-12, self._res)
        ahead = np.column_stack(
            [np.interp(s, along, ahead[:, 0]), np.interp(s, along, ahead[:, 1])]
        )
        # the lethal cells' centres against the path points' cell centres (as the costmap)
        hits = self.grid.cell_center(cells)
        path_c = self.grid.cell_center(self.grid.world_to_cell(ahead))
        d2 = np.sum((path_c[:, None, :] - hits[None, :, :]) ** 2, axis=2)
        return bool(np.any(d2 <= self._inscribed**2 + 1e-12))

    # -- pure pursuit ------------------------------------------------------------------
    def _lookahead_point(self, xy: np.ndarray, lookahead: float) -> np.ndarray:
        path = self.path
        a, b = path[self._progress : -1], path[self._progress + 1 :]
        if len(a):
            ab = b - a
            t = np.clip(np.sum((xy - a) * ab, axis=1) / np.maximum(np.sum(ab * ab, axis=1),
                                                                   1e-18), 0.0, 1.0)  # fmt: skip
            d = np.hypot(*(a + t[:, None] * ab - xy).T)
            self._progress += int(np.argmin(d))
        # the first vertex beyond the closest point at >= lookahead from the robot; the
        # point on that segment at exactly the lookahead distance (circle–segment)
        rest = path[self._progress + 1 :]
        far = np.flatnonzero(np.hypot(*(rest - xy).T) >= lookahead)
        if len(far) == 0:
            return path[-1]
        j = self._progress + 1 + int(far[0])
        p0, p1 = path[j - 1], path[j]
        d = p1 - p0
        f = p0 - xy
        aa, bb = float(d @ d), 2.0 * float(f @ d)
        cc = float(f @ f) - lookahead**2
        disc = bb * bb - 4.0 * aa * cc
        if aa <= 0.0 or disc < 0.0:
            return p1
        t = (-bb + math.sqrt(disc)) / (2.0 * aa)
        return p0 + min(max(t, 0.0), 1.0) * d

    def reset(self, start: np.ndarray, goal: np.ndarray) -> None:
        """A new trial from ``start`` (x, y, yaw) to ``goal`` (x, y) [m, rad]."""
        start = np.asarray(start, float)
        self.goal = np.asarray(goal, float).reshape(-1)[:2].copy()
        self.start_yaw = float(start[2])
        self.path = np.zeros((0, 2))
        self.plans = 0
        self._progress = 0
        self._failures = 0
        self._last_plan = -math.inf
        self._speed = 0.0

    def command(self, t: float, pose: np.ndarray, scan: Scan, points: np.ndarray) -> Command:
        """The command at time ``t`` [s] for ``pose`` (x, y, yaw) given ``scan`` and its
        (K, 2) map-frame hit points [m]."""
        p = self.params
        pose = np.asarray(pose, float)
        xy = pose[:2]
        d_goal = float(np.hypot(*(self.goal - xy)))
        if d_goal <= p.goal_tolerance:
            return Command(np.zeros(3), "arrived")
        due = t - self._last_plan >= 1.0 / p.replan_hz - 1e-9
        if due or self._blocked(pose, points):
            self._last_plan = t
            if self._plan(pose, points):
                self._failures = 0
            else:
                self._failures += 1
                self.path = np.zeros((0, 2))
                logger.debug("no path at t = %.2f s (%d in a row)", t, self._failures)
                if self._failures >= p.max_failures:
                    return Command(np.zeros(3), "failed",
                                   f"no path from ({xy[0]:.2f}, {xy[1]:.2f}) to "
                                   f"({self.goal[0]:.2f}, {self.goal[1]:.2f}) in "
                                   f"{p.max_failures} plans in a row")  # fmt: skip
        if len(self.path) == 0:
            self._speed = 0.0
            return Command(np.zeros(3))  # wait for the next plan
        lookahead = min(max(self._speed * p.lookahead_time, p.min_lookahead), p.lookahead)
        target = self._lookahead_point(xy, lookahead)
        delta = target - xy
        dist = float(np.hypot(*delta))
        # regulated speed: goal and obstacle proximity
        r = np.asarray(scan.ranges, float)
        near = float(np.min(r[np.isfinite(r)])) if np.isfinite(r).any() else math.inf
        v = min(p.v_max, p.v_max * d_goal / p.slow_radius,
                p.v_max * max(near - p.robot_radius, 0.0) / p.slow_distance)  # fmt: skip
        v = max(v, p.v_min) if dist > 0.0 else 0.0
        self._speed = v
        heading = math.atan2(delta[1], delta[0]) if dist > 0 else pose[2]
        v_world = v * np.array([math.cos(heading), math.sin(heading)])
        c, s = math.cos(pose[2]), math.sin(pose[2])
        vx, vy = c * v_world[0] + s * v_world[1], -s * v_world[0] + c * v_world[1]
        want = heading if p.yaw_mode == "motion" else self.start_yaw
        omega = float(np.clip(p.k_yaw * _wrap(want - pose[2]), -p.omega_max, p.omega_max))
        return Command(np.array([vx, vy, omega]))

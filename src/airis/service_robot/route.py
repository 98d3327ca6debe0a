"""The global route of CHARMIE's navigation: paper 03 (Ribeiro et al., Sec. 2.2.3; issue 14:
"a grid A* route on the inflated map (replanned when blocked, as in Follow Me) feeds the
attractor a carrot").

The paper's dynamical system (Eqs. 1–5) steers toward a target direction ψ_tar; it prints
no global planner. Ours (ERRATA 03 lists nothing here):

**Inflated map.** A cell is *free* when its centre lies more than ``robot_radius +
res/√2`` from the centre of every non-free cell (occupancy ≠ 0: occupied or unknown; the
map's outside is non-free): the disc of the robot's circumradius (0.27 m, half the octagon's
0.54 m across corners) centred on the cell centre then keeps off every non-free square
(exactly :meth:`airis.service_robot.world.World.free_mask`). Non-free cells cost 254
(lethal); free cells get the inflation band of :func:`airis.core.costmap.inflation`,
``floor(252·exp(−cost_scaling·(d − r_c)))`` for d ≤ ``inflation_radius`` (d the distance
to the nearest non-free cell centre, r_c = robot_radius + res/√2), capped at 252, 0 beyond.

**Search.** :func:`airis.core.grid_search.grid_search`, 8-connected, A* (octile heuristic,
weight 1), step cost (M(v) + ``move_cost``)·(1 | √2) (Eq. 3 of paper 02's kernel), so the
route keeps to the middle of corridors and doors. The route is the cell centres of the
path with the first replaced by the start and the last by the goal.

**Replanning.** :meth:`RoutePlanner.plan` accepts extra obstacles, (K, 2) points (lidar
hits) or (K, 3) discs (tracked clusters x, y, radius): every cell whose centre lies within
``radius + robot_radius + res/√2`` of one is made lethal for that query ("as in Follow
Me": the route around a blocking person). A start or goal cell that is not free (the robot
drifted close to a wall, or a person stands on the goal) is snapped to the nearest free
cell within ``snap_radius``.

**Optimal length** (``mean_optimal_length_m`` of the trials): :meth:`RoutePlanner.
optimal_length` is the length [m] of the shortest 8-connected path between the start's and
the goal's cells on the free cells above (A* with unit cell costs and octile steps; no
inflation band, no extra obstacles), then string-pulled: from each vertex the path jumps
to the farthest later vertex in line of sight on the free cells (the segment sampled
every res/4), from the start position to the goal position. A grid path alone exceeds the
any-angle shortest path by up to 1/cos(22.5°) − 1 ≈ 8.2 %; pulled, it is within a few
per cent of it, so path / optimum is not flattered by the grid.

Example:
    >>> from airis.core.occupancy_grid import grid_from_rectangles
    >>> grid = grid_from_rectangles((6.0, 4.0), 0.05, [(2.9, 0.0, 3.1, 2.6)])
    >>> planner = RoutePlanner(grid)
    >>> route = planner.plan((1.0, 1.0), (5.0, 1.0))
    >>> bool(route.length > 4.0), bool(route.points[:, 1].max() > 2.6)
    (True, True)
    >>> c = carrot(route, (1.0, 1.0), 0.5)
    >>> round(c.arclength, 3), round(float(np.hypot(*(c.point - route.points[0]))), 2)
    (0.0, 0.5)
    >>> blocked(route, 0, np.array([[5.0, 1.2]]), 0.3)
    True
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike
from scipy import ndimage

from airis.core.checks import require_finite
from airis.core.costmap import LETHAL, inflation
from airis.core.grid_search import grid_search
from airis.errors import InfeasibleError, InputError
from airis.service_robot.dynamical_system import ROBOT_RADIUS

__all__ = [
    "Carrot",
    "Route",
    "RouteParams",
    "RoutePlanner",
    "blocked",
    "carrot",
    "route_from_points",
]

#: band costs stay below this; 253 and above are blocked
_BAND_MAX = 252
_LETHAL_THRESHOLD = 253


@dataclass(frozen=True)
class RouteParams:
    """The global route's costmap and search (module docstring; values ours).

    Attributes:
        robot_radius: the disc the inflated map keeps off non-free cells [m].
        inflation_radius: the cost band reaches this far from non-free cell centres [m].
        cost_scaling: the band's decay rate [1/m].
        move_cost: Ω, added to every step's cell cost (Eq. 3 of the grid kernel) [-].
        snap_radius: a non-free start or goal moves to the nearest free cell within this
            [m].
    """

    robot_radius: float = ROBOT_RADIUS
    inflation_radius: float = 1.0
    cost_scaling: float = 6.0
    move_cost: float = 50.0
    snap_radius: float = 0.6

    def __post_init__(self) -> None:
        require_finite("route.robot_radius", self.robot_radius, lo=0.0)
        require_finite("route.inflation_radius", self.inflation_radius, lo=0.0)
        require_finite("route.cost_scaling", self.cost_scaling, lo=0.0)
        require_finite("route.move_cost", self.move_cost, lo=0.0, lo_open=True)
        require_finite("route.snap_radius", self.snap_radius, lo=0.0)


class Route(NamedTuple):
    """A route in the map frame.

    Attributes:
        points: (N, 2) waypoints [m], start first, goal last (N ≥ 1).
        arclength: (N,) cumulative length along the points [m], 0 first.
        length: total length [m].
        cost: the search's Eq. 3 cost (``nan`` for a route not from a search).
    """

    points: np.ndarray
    arclength: np.ndarray
    length: float
    cost: float


class Carrot(NamedTuple):
    """The look-ahead point on a route (:func:`carrot`).

    Attributes:
        point: (2,) the carrot [m].
        index: the segment (its first point's index) of the robot's projection.
        arclength: the projection's distance along the route [m].
        offset: the robot's distance from the route [m].
    """

    point: np.ndarray
    index: int
    arclength: float
    offset: float


def route_from_points(points: ArrayLike, cost: float = math.nan) -> Route:
    """A :class:`Route` through (N, 2) ``points`` [m] (N ≥ 1, finite)."""
    p = np.asarray(points, float).reshape(-1, 2)
    if p.shape[0] == 0 or not np.isfinite(p).all():
        raise InputError("must be at least one finite (x, y) point", param="route")
    seg = np.hypot(*np.diff(p, axis=0).T) if len(p) > 1 else np.zeros(0)
    s = np.concatenate(([0.0], np.cumsum(seg)))
    return Route(p, s, float(s[-1]), float(cost))


def _as_route(route: Route | ArrayLike) -> Route:
    return route if isinstance(route, Route) else route_from_points(route)


def _obstacles(obstacles: ArrayLike | None) -> np.ndarray:
    """(K, 3) discs x, y, radius from None, (K, 2) points or (K, 3) discs."""
    if obstacles is None or np.size(obstacles) == 0:
        return np.zeros((0, 3))
    a = np.asarray(obstacles, float)
    if a.ndim != 2 or a.shape[1] not in (2, 3) or not np.isfinite(a).all():
        raise InputError(
            f"must be finite (K, 2) points or (K, 3) discs, got shape {a.shape}",
            param="obstacles",
        )
    if a.shape[1] == 2:
        return np.column_stack((a, np.zeros(len(a))))
    if (a[:, 2] < 0).any():
        raise InputError("disc radii must be >= 0 [m]", param="obstacles")
    return a


def _segment_distances(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(K, M) distances from points (K, 2) to the segments a[m]–b[m] (M, 2)."""
    ab = b - a
    den = np.maximum((ab * ab).sum(axis=1), 1e-18)
    rel = points[:, None, :] - a[None, :, :]
    u = np.clip((rel * ab[None]).sum(axis=2) / den[None], 0.0, 1.0)
    d = rel - u[..., None] * ab[None]
    return np.hypot(d[..., 0], d[..., 1])


def carrot(
    route: Route | ArrayLike,
    pose_xy: ArrayLike,
    lookahead: float,
    *,
    from_index: int = 0,
    window: float = math.inf,
) -> Carrot:
    """The point ``lookahead`` [m] along the route beyond the robot's projection on it.

    The projection is the nearest point of the segments from ``from_index`` on whose
    start lies within ``window`` [m] of arclength of segment ``from_index`` (so a route that
    doubles back does not capture the robot); the carrot is clipped to the route's end.

    Args:
        route: a :class:`Route` or (N, 2) points [m].
        pose_xy: the robot's (x, y) [m] (a longer pose: its first two values).
        lookahead: distance along the route [m] (≥ 0).
        from_index: the first segment searched (the previous :attr:`Carrot.index`).
        window: arclength searched beyond ``from_index`` [m].

    Returns:
        A :class:`Carrot`.
    """
    r = _as_route(route)
    lookahead = require_finite("lookahead", lookahead, lo=0.0)
    xy = np.asarray(pose_xy, float).reshape(-1)[:2]
    p, s = r.points, r.arclength
    n = len(p)
    if n == 1:
        return Carrot(p[0].copy(), 0, 0.0, float(np.hypot(*(xy - p[0]))))
    i0 = min(max(int(from_index), 0), n - 2)
    i1 = n - 1 if not math.isfinite(window) else int(np.searchsorted(s, s[i0] + window, "right"))
    i1 = min(max(i1, i0 + 1), n - 1)
    a, b = p[i0:i1], p[i0 + 1 : i1 + 1]
    ab = b - a
    den = np.maximum((ab * ab).sum(axis=1), 1e-18)
    u = np.clip(((xy - a) * ab).sum(axis=1) / den, 0.0, 1.0)
    foot = a + u[:, None] * ab
    d = np.hypot(*(foot - xy).T)
    k = int(np.argmin(d))
    idx = i0 + k
    s_proj = float(s[idx] + u[k] * (s[idx + 1] - s[idx]))
    target = min(s_proj + lookahead, r.length)
    j = min(int(np.searchsorted(s, target, "right")) - 1, n - 2)
    seg = s[j + 1] - s[j]
    f = 0.0 if seg <= 0.0 else (target - s[j]) / seg
    point = p[j] + min(max(f, 0.0), 1.0) * (p[j + 1] - p[j])
    return Carrot(point, idx, s_proj, float(d[k]))


def blocked(
    route: Route | ArrayLike,
    from_index: int,
    obstacle_points: ArrayLike,
    clearance: float,
    *,
    horizon: float = math.inf,
) -> bool:
    """Whether an obstacle lies within ``clearance`` [m] of the route ahead.

    Args:
        route: a :class:`Route` or (N, 2) points [m].
        from_index: the first segment checked (the robot's :attr:`Carrot.index`).
        obstacle_points: (K, 2) points or (K, 3) discs x, y, radius [m] (a disc counts
            from its rim).
        clearance: the distance an obstacle must keep from the route [m] (e.g. the robot
            radius plus a margin).
        horizon: only the route within this arclength of segment ``from_index`` [m].

    Returns:
        True when some obstacle is closer than ``clearance`` to a checked segment.
    """
    r = _as_route(route)
    clearance = require_finite("clearance", clearance, lo=0.0)
    obs = _obstacles(obstacle_points)
    if not len(obs):
        return False
    p, s = r.points, r.arclength
    n = len(p)
    i0 = min(max(int(from_index), 0), n - 1)
    i1 = n - 1 if not math.isfinite(horizon) else int(np.searchsorted(s, s[i0] + horizon, "right"))
    i1 = min(max(i1, i0), n - 1)
    a = p[i0 : max(i1, i0 + 1)] if n > 1 else p
    b = p[i0 + 1 : max(i1, i0 + 1) + 1] if n > 1 else p
    # a cheap box prefilter: only obstacles near the checked part's bounding box
    lo = np.minimum(a.min(axis=0), b.min(axis=0)) - clearance - obs[:, 2:3]
    hi = np.maximum(a.max(axis=0), b.max(axis=0)) + clearance + obs[:, 2:3]
    near = ((obs[:, :2] >= lo) & (obs[:, :2] <= hi)).all(axis=1)
    if not near.any():
        return False
    o = obs[near]
    d = _segment_distances(o[:, :2], a, b).min(axis=1) - o[:, 2]
    return bool((d < clearance).any())


class RoutePlanner:
    """A* routes on one map inflated by the robot (module docstring).

    Args:
        grid: an :class:`~airis.core.occupancy_grid.OccupancyGrid` (0 free, 100 occupied,
            -1 unknown; only 0 is free).
        params: the :class:`RouteParams` (defaults when None).

    Attributes:
        free: (H, W) bool, the inflated map's free cells.
        costs: (H, W) uint8 costmap: 254 on non-free cells, the band (≤ 252) elsewhere.
    """

    def __init__(self, grid, params: RouteParams | None = None) -> None:
        self.grid = grid
        self.params = RouteParams() if params is None else params
        res = grid.resolution
        self._r_clear = self.params.robot_radius + res / math.sqrt(2.0)
        nonfree = np.asarray(grid.occupancy) != 0
        padded = np.pad(~nonfree, 1)  # the map's outside is non-free
        dist = ndimage.distance_transform_edt(padded)[1:-1, 1:-1] * res
        self.free = dist > self._r_clear
        band = inflation(
            nonfree,
            res,
            self.params.inflation_radius,
            self.params.cost_scaling,
            inscribed_radius=self._r_clear,
        )
        costs = np.minimum(band, _BAND_MAX).astype(np.uint8)
        costs[~self.free] = LETHAL
        self.costs = costs
        self.free.setflags(write=False)
        self.costs.setflags(write=False)
        self._unit = np.where(self.free, 0, LETHAL).astype(np.uint8)
        self._unit.setflags(write=False)

    # -- cells -------------------------------------------------------------------------
    def _cell(self, xy: ArrayLike, name: str) -> tuple[int, int]:
        p = np.asarray(xy, float).reshape(-1)
        if p.size < 2 or not np.isfinite(p[:2]).all():
            raise InputError(f"must be a finite (x, y), got {xy!r}", param=name)
        ij = self.grid.world_to_cell(p[:2])
        if not self.grid.inside(ij):
            raise InputError(f"({p[0]:g}, {p[1]:g}) lies outside the map", param=name)
        return int(ij[0]), int(ij[1])

    def is_free(self, xy: ArrayLike) -> bool:
        """Whether the cell holding ``xy`` [m] is free on the inflated map (False outside)."""
        ij = self.grid.world_to_cell(np.asarray(xy, float).reshape(-1)[:2])
        return bool(self.grid.inside(ij) and self.free[ij[1], ij[0]])

    def _snap(self, cell: tuple[int, int], costs: np.ndarray, name: str) -> tuple[int, int]:
        ix, iy = cell
        if costs[iy, ix] < _LETHAL_THRESHOLD:
            return cell
        k = max(1, math.ceil(self.params.snap_radius / self.grid.resolution))
        h, w = costs.shape
        x0, x1, y0, y1 = max(ix - k, 0), min(ix + k + 1, w), max(iy - k, 0), min(iy + k + 1, h)
        win = costs[y0:y1, x0:x1] < _LETHAL_THRESHOLD
        jy, jx = np.nonzero(win)
        d2 = (jx + x0 - ix) ** 2 + (jy + y0 - iy) ** 2
        ok = d2 <= k * k
        if not ok.any():
            raise InfeasibleError(
                f"{name} cell ({ix}, {iy}) is blocked and no free cell lies within "
                f"{self.params.snap_radius:g} m",
                reason="no route",
            )
        m = int(np.flatnonzero(ok)[np.argmin(d2[ok])])
        return int(jx[m] + x0), int(jy[m] + y0)

    def costs_with(self, obstacles: ArrayLike | None) -> np.ndarray:
        """The costmap with ``obstacles`` ((K, 2) points or (K, 3) discs [m]) made lethal
        over ``radius + robot_radius + res/√2`` (module docstring)."""
        obs = _obstacles(obstacles)
        if not len(obs):
            return self.costs
        costs = self.costs.copy()
        g = self.grid
        res = g.resolution
        ox, oy = g.origin[0], g.origin[1]
        h, w = costs.shape
        for x, y, rad in obs:
            reach = rad + self._r_clear
            k = math.ceil(reach / res) + 1
            cx, cy = math.floor((x - ox) / res), math.floor((y - oy) / res)
            x0, x1, y0, y1 = max(cx - k, 0), min(cx + k + 1, w), max(cy - k, 0), min(cy + k + 1, h)
            if x0 >= x1 or y0 >= y1:
                continue
            gx = ox + (np.arange(x0, x1) + 0.5) * res - x
            gy = oy + (np.arange(y0, y1) + 0.5) * res - y
            inside = gx[None, :] ** 2 + gy[:, None] ** 2 <= reach * reach
            costs[y0:y1, x0:x1][inside] = LETHAL
        return costs

    # -- queries -----------------------------------------------------------------------
    def plan(
        self, start_xy: ArrayLike, goal_xy: ArrayLike, obstacles: ArrayLike | None = None
    ) -> Route:
        """The route from ``start_xy`` to ``goal_xy`` [m], around ``obstacles`` if given.

        Args:
            start_xy: the start (x, y) [m] (a pose: its first two values).
            goal_xy: the goal (x, y) [m].
            obstacles: extra (K, 2) points or (K, 3) discs made lethal for this query.

        Returns:
            The :class:`Route` (start, cell centres, goal).

        Raises:
            InputError: a start or goal outside the map.
            InfeasibleError: no route (reason ``"no route"``).
        """
        costs = self.costs_with(obstacles)
        s = self._snap(self._cell(start_xy, "start"), costs, "start")
        g = self._snap(self._cell(goal_xy, "goal"), costs, "goal")
        res = grid_search(
            costs,
            s,
            g,
            move_cost=self.params.move_cost,
            connectivity=8,
            heuristic_weight=1.0,
            lethal_threshold=_LETHAL_THRESHOLD,
        )
        if not res.found:
            raise InfeasibleError(
                f"no route from ({s[0]}, {s[1]}) to ({g[0]}, {g[1]}) on the map inflated by "
                f"{self.params.robot_radius:g} m",
                reason="no route",
            )
        pts = self.grid.cell_center(res.path)
        a = np.asarray(start_xy, float).reshape(-1)[:2]
        b = np.asarray(goal_xy, float).reshape(-1)[:2]
        pts = np.vstack((a, pts[1:-1], b)) if len(pts) > 1 else np.vstack((a, b))
        return route_from_points(pts, res.cost)

    def optimal_length(self, start_xy: ArrayLike, goal_xy: ArrayLike) -> float:
        """The shortest 8-connected octile path length [m] between the cells of
        ``start_xy`` and ``goal_xy`` on the inflated map (module docstring).

        Raises:
            InputError: a start or goal outside the map or not free.
            InfeasibleError: no path (reason ``"no route"``).
        """
        s = self._cell(start_xy, "start")
        g = self._cell(goal_xy, "goal")
        for name, (ix, iy) in (("start", s), ("goal", g)):
            if not self.free[iy, ix]:
                raise InputError(
                    f"cell ({ix}, {iy}) is within {self._r_clear:.3f} m of an obstacle",
                    param=name,
                )
        res = grid_search(self._unit, s, g, move_cost=1.0, connectivity=8, heuristic_weight=1.0)
        if not res.found:
            raise InfeasibleError(f"no path from {s} to {g}", reason="no route")
        pts = np.vstack((np.asarray(start_xy, float).reshape(-1)[:2],
                         self.grid.cell_center(res.path)[1:-1],
                         np.asarray(goal_xy, float).reshape(-1)[:2]))  # fmt: skip
        return _pulled_length(pts, self.free, self.grid)


def _line_free(a: np.ndarray, b: np.ndarray, free: np.ndarray, grid) -> bool:
    """Whether the segment a→b [m] stays on ``free`` cells (sampled every res/4)."""
    n = max(2, math.ceil(float(np.hypot(*(b - a))) / (0.25 * grid.resolution)) + 1)
    pts = a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)
    ij = grid.world_to_cell(pts)
    ix, iy = ij[:, 0], ij[:, 1]
    h, w = free.shape
    if (ix < 0).any() or (iy < 0).any() or (ix >= w).any() or (iy >= h).any():
        return False
    return bool(free[iy, ix].all())


def _pulled_length(pts: np.ndarray, free: np.ndarray, grid) -> float:
    """Length [m] of the polyline ``pts`` string-pulled on ``free`` (module docstring)."""
    total, i, n = 0.0, 0, len(pts)
    while i < n - 1:
        j = n - 1
        while j > i + 1 and not _line_free(pts[i], pts[j], free, grid):
            j -= 1
        total += float(np.hypot(*(pts[j] - pts[i])))
        i = j
    return total

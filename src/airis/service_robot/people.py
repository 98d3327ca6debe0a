"""Walking people for CHARMIE's simulated homes and nursing homes (paper 03, Ribeiro et al.,
Sec. 2.2.3: the navigation must avoid dynamic obstacles; issue 14: "2 walking people").

The paper has no people model; ours: each person is a disc of ``radius`` (0.25 m) that
walks at a constant ``speed`` (0.8 m/s) along an 8-connected grid route (the A* of
:func:`airis.core.grid_search.grid_search`) to a goal drawn at random (seeded) from the
free space it can reach, at least ``min_goal_distance`` away; at the goal it draws the
next one. People do not see each other; they see the robot only as much as a person
stepping aside does (``yield_gap``, ours): a step that would bring a person closer than
``yield_gap`` to a robot disc passed to :meth:`WalkingPeople.step` while closing in is not
taken (the person waits), and after ``reroute_after`` seconds of waiting the person walks
off to a new goal. A collision is then the robot's doing (it drove into someone), as
in a real home where people step aside for a slow robot; ``yield_gap=0`` gives blind
walkers. :meth:`WalkingPeople.circles` gives (K, 3) rows x, y, radius, the
``circles`` that :func:`airis.core.lidar2d.cast` accepts.

**Free space.** A cell is walkable when its centre is at least ``radius + √2·res`` from
the centre of every blocked cell (occupied ≥ 65, unknown, or outside the map: a
Euclidean distance transform). The nearest point of a blocked square is then at least
``radius + res/√2`` away, and every point of a route segment between two neighbouring
walkable centres lies within ``res/√2`` of one of them, so the disc never overlaps a
blocked cell.

Example:
    >>> from airis.core.occupancy_grid import grid_from_rectangles
    >>> grid = grid_from_rectangles((6.0, 4.0), 0.05, [(2.8, 0.0, 3.2, 2.5)])
    >>> people = WalkingPeople(grid, 2, seed=1)
    >>> people.circles().shape, float(people.circles()[0, 2])
    ((2, 3), 0.25)
    >>> people.step(0.1)
    >>> bool((np.hypot(*people.velocities.T) <= 0.8 + 1e-12).all())
    True
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy import ndimage

from airis.core.checks import require_finite, require_int, require_seed
from airis.core.grid_search import grid_search
from airis.core.lidar2d import occupied_mask
from airis.errors import InfeasibleError, InputError

__all__ = ["PeopleParams", "WalkingPeople", "walkable_mask"]


@dataclass(frozen=True)
class PeopleParams:
    """The walking people (values ours; the paper has none).

    Attributes:
        radius: a person's disc radius [m].
        speed: walking speed [m/s].
        min_goal_distance: a new goal is drawn at least this far away when the reachable
            free space allows [m].
        yield_gap: a person does not close in on a robot disc nearer than this [m]
            (0: blind walkers).
        reroute_after: a person who waited this long for a robot draws a new goal [s].
    """

    radius: float = 0.25
    speed: float = 0.8
    min_goal_distance: float = 2.0
    yield_gap: float = 0.3
    reroute_after: float = 3.0

    def __post_init__(self) -> None:
        require_finite("people.radius", self.radius, lo=0.0, lo_open=True)
        require_finite("people.speed", self.speed, lo=0.0)
        require_finite("people.min_goal_distance", self.min_goal_distance, lo=0.0)
        require_finite("people.yield_gap", self.yield_gap, lo=0.0)
        require_finite("people.reroute_after", self.reroute_after, lo=0.0, lo_open=True)


def walkable_mask(grid, radius: float) -> np.ndarray:
    """Cells a person of ``radius`` [m] may stand on and walk between (module docstring):
    (H, W) bool, rows y-up like the grid."""
    blocked = occupied_mask(grid, unknown_is_obstacle=True)
    padded = np.pad(~blocked, 1, constant_values=False)  # the outside is blocked
    dist = ndimage.distance_transform_edt(padded)[1:-1, 1:-1] * grid.resolution
    return dist >= radius + math.sqrt(2.0) * grid.resolution


class WalkingPeople:
    """People walking on a map, advanced by :meth:`step` (a mutable simulation).

    Args:
        grid: an :class:`~airis.core.occupancy_grid.OccupancyGrid`.
        count: number of people (≥ 0).
        params: the :class:`PeopleParams` (defaults when None).
        seed: seed of the start, goal and route draws.
        keep_out: (M, 3) discs x, y, radius [m] no person may start in (the robot).

    Raises:
        InfeasibleError: no walkable cell for a person to start on (reason "free space").
    """

    def __init__(
        self,
        grid,
        count: int,
        params: PeopleParams | None = None,
        *,
        seed: int = 0,
        keep_out: ArrayLike | None = None,
    ) -> None:
        self.grid = grid
        self.params = PeopleParams() if params is None else params
        n = require_int("people", count, lo=0, hi=10_000)
        self._rng = np.random.default_rng(require_seed(seed))
        self.walkable = walkable_mask(grid, self.params.radius)
        self._labels, _ = ndimage.label(self.walkable, structure=np.ones((3, 3)))
        self._costs = np.where(self.walkable, 0, 254).astype(np.uint8)
        iy, ix = np.nonzero(self.walkable)
        self._cells = np.column_stack((ix, iy))
        self._centres = grid.cell_center(self._cells) if len(ix) else np.zeros((0, 2))
        start_ok = np.ones(len(self._cells), bool)
        if keep_out is not None and np.size(keep_out):
            ko = np.asarray(keep_out, float)
            if ko.size % 3 or not np.isfinite(ko).all():
                raise InputError("must be finite (M, 3) discs", param="keep_out")
            ko = ko.reshape(-1, 3)
            for x, y, r in ko:
                gap = np.hypot(self._centres[:, 0] - x, self._centres[:, 1] - y)
                start_ok &= gap >= r + self.params.radius
        if n and not start_ok.any():
            raise InfeasibleError(
                f"no free cell for a person of radius {self.params.radius:g} m",
                reason="free space",
            )
        starts = self._rng.choice(np.flatnonzero(start_ok), size=n) if n else np.zeros(0, int)
        self.positions = self._centres[starts].copy() if n else np.zeros((0, 2))
        self.velocities = np.zeros((n, 2))
        self._start_cells = self._cells[starts] if n else np.zeros((0, 2), int)
        self._routes: list[np.ndarray] = []
        self._legs = np.zeros(n, np.int64)
        self.goals = np.zeros((n, 2))
        self._waited = np.zeros(n)
        for i in range(n):
            self._routes.append(np.zeros((0, 2)))
            self._new_goal(i, tuple(self._start_cells[i]))

    @property
    def count(self) -> int:
        """Number of people."""
        return self.positions.shape[0]

    def circles(self) -> np.ndarray:
        """(K, 3) rows x, y, radius [m] (``circles`` for ``lidar2d.cast``)."""
        r = np.full((self.count, 1), self.params.radius)
        return np.hstack((self.positions, r))

    def _new_goal(self, i: int, cell: tuple[int, int]) -> None:
        """Draw a reachable goal for person ``i`` standing on ``cell`` and route to it."""
        ix, iy = int(cell[0]), int(cell[1])
        h, w = self._labels.shape
        if not (0 <= ix < w and 0 <= iy < h and self._labels[iy, ix]):
            # stopped between two walkable centres (a yielding wait): the nearest one
            k = int(np.argmin(np.hypot(*(self._centres - self.positions[i]).T)))
            ix, iy = int(self._cells[k, 0]), int(self._cells[k, 1])
        label = self._labels[iy, ix]
        same = np.flatnonzero(self._labels[self._cells[:, 1], self._cells[:, 0]] == label)
        here = self._centres[same]
        far = same[np.hypot(*(here - self.positions[i]).T) >= self.params.min_goal_distance]
        pool = far if far.size else same
        g = int(self._rng.choice(pool))
        goal = (int(self._cells[g, 0]), int(self._cells[g, 1]))
        res = grid_search(
            self._costs, (ix, iy), goal, move_cost=1.0, connectivity=8, heuristic_weight=1.0
        )
        route = self.grid.cell_center(res.path) if res.found else self.positions[i][None, :]
        self._routes[i] = np.vstack((self.positions[i][None, :], route))
        self._legs[i] = 1
        self.goals[i] = route[-1]

    def step(self, dt: float, robots: ArrayLike | None = None) -> None:
        """Walk everyone ``dt`` [s] along their routes at ``speed`` (new goals on arrival),
        yielding to the ``robots``, (M, 3) discs x, y, radius [m] (module docstring)."""
        dt = require_finite("dt", dt, lo=0.0, lo_open=True)
        discs = np.zeros((0, 3)) if robots is None else np.asarray(robots, float).reshape(-1, 3)
        if not np.isfinite(discs).all():
            raise InputError("must be finite (M, 3) discs", param="robots")
        before = self.positions.copy()
        for i in range(self.count):
            left = self.params.speed * dt
            start = self.positions[i].copy()
            for _ in range(10_000):  # legs walked this step (bounded for safety)
                if left <= 0.0:
                    break
                route, k = self._routes[i], self._legs[i]
                if k >= len(route):  # arrived: the next goal
                    cell = self.grid.world_to_cell(self.positions[i])
                    self._new_goal(i, (int(cell[0]), int(cell[1])))
                    if len(self._routes[i]) <= 2:
                        break  # a goal at its feet: stand this step
                    continue
                seg = route[k] - self.positions[i]
                dist = float(np.hypot(*seg))
                if dist > left:
                    self.positions[i] = self.positions[i] + seg * (left / dist)
                    break
                self.positions[i] = route[k].copy()
                left -= dist
                self._legs[i] = k + 1
            if discs.size and self.params.yield_gap > 0.0 and self._blocked(i, start, discs):
                self.positions[i] = start  # wait for the robot
                self._waited[i] += dt
                if self._waited[i] >= self.params.reroute_after:
                    self._waited[i] = 0.0
                    cell = self.grid.world_to_cell(start)
                    self._new_goal(i, (int(cell[0]), int(cell[1])))
            else:
                self._waited[i] = 0.0
        self.velocities = (self.positions - before) / dt

    def _blocked(self, i: int, start: np.ndarray, discs: np.ndarray) -> bool:
        """Whether person ``i``'s step from ``start`` closes in on a robot within the gap."""
        r = self.params.radius + discs[:, 2]
        old = np.hypot(*(discs[:, :2] - start).T) - r
        new = np.hypot(*(discs[:, :2] - self.positions[i]).T) - r
        return bool(((new < self.params.yield_gap) & (new < old)).any())

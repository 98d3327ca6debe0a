"""The four global planners of paper 02's Table 1 (Engemann et al., Sec. 2.2, 3.1) on a zone
costmap: A* and Dijkstra on Eq. 3's potential Φ(prev) + M(cell) + Ω_mv, and A*_zone /
Dijkstra_zone, the same searches with Algorithm 1 and Eq. 4 applied during expansion
(:mod:`airis.inspection.lane_rule`). All four run in the compiled kernel of
:mod:`airis.core.grid_search`.

A*'s heuristic is ``heuristic_weight`` · the cheapest step · the Manhattan (8-connected:
octile) cell distance. For A* the cheapest step is Ω_mv (ROS global_planner's heuristic):
weight 1 is admissible and A* returns Dijkstra's optimum. For A*_zone it is the lane step
of Eq. 4 when that is cheaper, so weight 1 is admissible for the zone potential too and
A*_zone's lanes match Dijkstra_zone's; the zone planners are not meant to be optimal under
Eq. 3, they are meant to drive on the right.
"""

from __future__ import annotations

import time
from typing import NamedTuple

import numpy as np

from airis.core.grid_search import SearchResult, grid_search
from airis.errors import InfeasibleError, InputError
from airis.inspection.lane_rule import lane_tables
from airis.inspection.layers import Costmap
from airis.inspection.options import PlanOptions


class PlannerRun(NamedTuple):
    """One planner on one query.

    Attributes:
        name: ``astar``, ``dijkstra``, ``astar_zone`` or ``dijkstra_zone``.
        search: the kernel's result (cells, Eq. 3 cost, Φ(goal), expanded cells).
        path_xy: (N, 2) cell centres start → goal [m].
        time_ms: wall time of the search [ms].
        length_m: path length [m].
    """

    name: str
    search: SearchResult
    path_xy: np.ndarray
    time_ms: float
    length_m: float


class Planners:
    """The planners of one costmap: Algorithm 1's tables are built once, then queried.

    Args:
        costmap: the master costmap.
        options: the planner options (traffic, Ω_mv, connectivity, heuristic weight,
            lethal threshold, unknown cells).
    """

    def __init__(self, costmap: Costmap, options: PlanOptions):
        self.costmap = costmap
        self.options = options
        self._lane: tuple[np.ndarray, float] | None = None

    @property
    def lane(self) -> tuple[np.ndarray, float]:
        if self._lane is None:
            rule, cell_step = lane_tables(self.costmap.costs, self.options.traffic,
                                          self.options.algorithm1)  # fmt: skip
            step = self.options.lane_cost
            if step is None:  # Eq. 4 with M_Corridor the step into a corridor cell
                step = cell_step + self.options.move_cost / 4.0
            self._lane = (rule, float(step))
        return self._lane

    def cell(self, xy, what: str) -> tuple[int, int]:
        """The cell (ix, iy) of the map-frame point ``xy``, checked inside and passable."""
        grid = self.costmap.grid
        ij = grid.world_to_cell(np.asarray(xy, dtype=float))
        ix, iy = int(ij[0]), int(ij[1])
        if not grid.inside(np.array([ix, iy])):
            lo = np.asarray(grid.origin[:2])
            hi = lo + np.array([grid.width, grid.height]) * grid.resolution
            raise InputError(f"{what} ({xy[0]:g}, {xy[1]:g}) is outside the map "
                             f"[{lo[0]:g}, {hi[0]:g}] x [{lo[1]:g}, {hi[1]:g}] m",
                             param=what)  # fmt: skip
        c = int(self.costmap.costs[iy, ix])
        blocked = c >= self.options.lethal_threshold and not (
            c == 255 and self.options.allow_unknown
        )
        if blocked:
            kind = "unknown" if c == 255 else "lethal"
            raise InputError(f"{what} ({xy[0]:g}, {xy[1]:g}) is in a {kind} cell (cost {c} >= "
                             f"lethal threshold {self.options.lethal_threshold})",
                             param=what)  # fmt: skip
        return ix, iy

    def run(self, name: str, start_xy, goal_xy, *, keep_potential: bool = False) -> PlannerRun:
        """Plan with one planner; no path raises :class:`InfeasibleError` with the
        expanded-cell count."""
        o = self.options
        s = self.cell(start_xy, "start")
        g = self.cell(goal_xy, "goal")
        zone = name.endswith("_zone")
        rule, step = self.lane if zone else (None, 0.0)
        weight = o.heuristic_weight if name.startswith("astar") else 0.0
        if zone and o.zone_heuristic == "lane" and o.move_cost > 0 and step < o.move_cost:
            weight *= step / o.move_cost  # the cheapest step is the lane's
        t0 = time.perf_counter()
        res = grid_search(self.costmap.costs, s, g, move_cost=o.move_cost,
                          connectivity=o.connectivity, heuristic_weight=weight,
                          lethal_threshold=o.lethal_threshold, allow_unknown=o.allow_unknown,
                          lane_rule=rule, lane_step=step,
                          keep_potential=keep_potential)  # fmt: skip
        ms = 1e3 * (time.perf_counter() - t0)
        if not res.found:
            raise InfeasibleError(f"{name}: no path from ({start_xy[0]:g}, {start_xy[1]:g}) to "
                                  f"({goal_xy[0]:g}, {goal_xy[1]:g}) after {res.expanded} "
                                  "expanded cells")  # fmt: skip
        xy = self.costmap.grid.cell_center(res.path)
        length = float(np.linalg.norm(np.diff(xy, axis=0), axis=1).sum()) if len(xy) > 1 else 0.0
        return PlannerRun(name, res, xy, ms, length)

"""The four planners on a shipped hall: Dijkstra's and A*'s costs equal the csgraph optimum,
every path is connected start to goal and never enters a cell at or above the lethal
threshold; the peers agree on the optimum; bad queries are refused before any search."""

from __future__ import annotations

import numpy as np
import pytest

from airis.errors import InfeasibleError, InputError
from airis.inspection.hall import load_hall
from airis.inspection.layers import build_costmap
from airis.inspection.options import PLANNERS, PlanOptions
from airis.inspection.peer import GridGraph, mcp, pyastar2d, weights
from airis.inspection.planners import Planners


@pytest.fixture(scope="module")
def hall01():
    hall = load_hall("hall01")
    opts = PlanOptions()
    cm = build_costmap(hall.grid, hall.zones, opts.costmap)
    return hall, cm, Planners(cm, opts), opts


def test_dijkstra_and_astar_equal_the_csgraph_optimum(hall01):
    hall, cm, pl, opts = hall01
    w = weights(cm.costs, opts.move_cost, opts.lethal_threshold)
    graph = GridGraph(w)
    for t in hall.tuples[:4]:
        d = pl.run("dijkstra", t.start, t.goal)
        a = pl.run("astar", t.start, t.goal)
        s, g = pl.cell(t.start, "start"), pl.cell(t.goal, "goal")
        best = graph.cost(s, g, limit=d.search.cost * 1.001 + 1)
        assert d.search.cost == pytest.approx(best, rel=1e-9)
        assert a.search.cost == pytest.approx(best, rel=1e-9)
        assert a.search.expanded < d.search.expanded
        assert pyastar2d(w, s, g).cost == pytest.approx(best, rel=1e-9)
        assert mcp(w, s, g).cost == pytest.approx(best, rel=1e-9)


@pytest.mark.parametrize("name", PLANNERS)
def test_paths_are_connected_and_passable(hall01, name):
    hall, cm, pl, opts = hall01
    for t in hall.tuples[::3]:
        r = pl.run(name, t.start, t.goal)
        cells = r.search.path
        assert tuple(cells[0]) == pl.cell(t.start, "start")
        assert tuple(cells[-1]) == pl.cell(t.goal, "goal")
        steps = np.abs(np.diff(cells, axis=0)).sum(axis=1)
        assert (steps == 1).all()  # 4-connected
        assert (cm.costs[cells[:, 1], cells[:, 0]] < opts.lethal_threshold).all()
        assert np.allclose(r.path_xy, hall.grid.cell_center(cells))


def test_zone_planners_drive_on_the_lane(hall01):
    hall, _, pl, _ = hall01
    t = hall.tuples[-1]  # corridor to corridor
    for name in ("astar_zone", "dijkstra_zone"):
        r = pl.run(name, t.start, t.goal)
        on_lane = (pl.lane[0][r.search.path[:, 1], r.search.path[:, 0], 0] >= 0).mean()
        assert on_lane > 0.5, name


def test_bad_queries(hall01):
    hall, _, pl, _ = hall01
    with pytest.raises(InputError, match="outside the map"):
        pl.run("astar", (-5.0, 3.0), hall.tuples[0].goal)
    with pytest.raises(InputError, match="lethal"):
        pl.run("astar", (0.1, 0.1), hall.tuples[0].goal)  # in the outer wall


def test_no_path_reports_the_expanded_cells():
    from airis.core.occupancy_grid import grid_from_rectangles
    from airis.inspection.zones import Zones

    grid = grid_from_rectangles((6.0, 3.0), 0.1, [(2.9, 0.0, 3.1, 3.0)])  # a full wall
    zones = Zones(restricted=([[0, 0], [6, 0], [6, 3], [0, 3]],))
    pl = Planners(build_costmap(grid, zones, PlanOptions().costmap), PlanOptions())
    with pytest.raises(InfeasibleError, match=r"after \d+ expanded cells"):
        pl.run("dijkstra", (1.0, 1.5), (5.0, 1.5))

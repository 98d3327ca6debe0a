"""The mission's zone map around the workpiece: the footprint is lethal, the stops lie in
the station zone, the dock in the corridor, and A*_zone connects them."""

from __future__ import annotations

import numpy as np

from airis.inspection.layers import ZONE_COSTS, build_costmap
from airis.inspection.options import PlanOptions
from airis.inspection.planners import Planners
from airis.inspection.workshop import STATION_MARGIN, build_workshop


def test_workshop_zones_and_a_route():
    bounds = np.array([[0.0, 0.0, 0.0], [0.9, 2.0, 0.8]])
    w = build_workshop(bounds)
    opts = PlanOptions(planners=("astar_zone",))
    cm = build_costmap(w.grid, w.zones, opts.costmap)

    def cost(x, y):
        ix, iy = w.grid.world_to_cell(np.array([x, y]))
        return int(cm.costs[iy, ix])

    assert cost(0.45, 1.0) == 254  # the footprint
    assert cost(-0.5 * STATION_MARGIN, 1.0) == ZONE_COSTS["station"]
    assert cost(*w.dock) == ZONE_COSTS["corridor"]
    assert w.zones.kind_at([w.dock])[0] == "corridor"
    pl = Planners(cm, opts)
    run = pl.run("astar_zone", w.dock, (1.4, 1.0))  # around the workpiece to the far side
    assert run.search.found and run.length_m > np.hypot(1.4 - w.dock[0], 1.0 - w.dock[1])
    cells = run.search.path
    assert (cm.costs[cells[:, 1], cells[:, 0]] < 254).all()

"""The zone costmap of Sec. 2.1: layer costs, the paper's overwrite order, protection of
lethal/unknown cells, the guard-rail band, the human and obstacle layers, inflation."""

from __future__ import annotations

import numpy as np
import pytest

from airis.core.occupancy_grid import OccupancyGrid, grid_from_rectangles
from airis.inspection.layers import GUARD_RAIL_COST, HUMAN_COST, ZONE_COSTS, build_costmap
from airis.inspection.options import CostmapOptions
from airis.inspection.zones import Scan, Zones

RES = 0.1


def rect(x0, y0, x1, y1):
    return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]


def small_world(**zone_kw):
    grid = grid_from_rectangles((10.0, 6.0), RES, [(0.0, 0.0, 10.0, 0.2)])  # a wall at y < 0.2
    zones = Zones(
        corridor=(rect(0, 2, 10, 4),),
        restricted=(rect(0, 0, 10, 2), rect(0, 4, 10, 6)),
        station=(rect(4, 4, 6, 6),),
        prohibition=(rect(8, 4.5, 9, 5.5),),
        **zone_kw,
    )
    return grid, zones


def cost_at(cm, x, y):
    ix, iy = cm.grid.world_to_cell(np.array([x, y]))
    return int(cm.costs[iy, ix])


def test_zone_costs_and_order():
    grid, zones = small_world()
    cm = build_costmap(grid, zones, CostmapOptions(guard_rail=0.3, inflation_radius=0.0))
    assert cost_at(cm, 1.05, 3.05) == ZONE_COSTS["corridor"]
    assert cost_at(cm, 1.05, 1.05) == ZONE_COSTS["restricted"]
    assert cost_at(cm, 5.05, 5.05) == ZONE_COSTS["station"]  # drawn over restricted
    assert cost_at(cm, 8.55, 5.05) == ZONE_COSTS["prohibition"]
    assert cost_at(cm, 1.05, 0.05) == 254  # the wall: zones never overwrite lethal


def test_guard_rail_band_inside_the_corridor_border():
    grid, zones = small_world()
    cm = build_costmap(grid, zones, CostmapOptions(guard_rail=0.3, inflation_radius=0.0))
    col = cm.costs[:, 50]
    rows = np.flatnonzero(col == GUARD_RAIL_COST)
    # corridor rows 20..39; a 0.3 m band = 3 cells on each side inside the border
    assert rows.tolist() == [20, 21, 22, 37, 38, 39]
    assert (col[23:37] == ZONE_COSTS["corridor"]).all()
    assert cm.guard_rail[:, 50].sum() == 6


def test_unknown_cells_are_protected():
    grid, zones = small_world()
    occ = grid.occupancy.copy()
    occ[30, 10] = -1
    g2 = OccupancyGrid(occ, grid.resolution, grid.origin)
    cm = build_costmap(g2, zones, CostmapOptions(inflation_radius=0.0))
    assert cm.costs[30, 10] == 255


def test_human_layer_buffer_and_safety():
    grid, _ = small_world()
    heat = np.zeros(grid.occupancy.shape)
    heat[30, 50] = 0.9
    heat[30, 80] = 0.4  # below the threshold: ignored
    _, zones = small_world(humans=heat)
    cm = build_costmap(grid, zones, CostmapOptions(human_buffer=0.2, human_safety=0.5,
                                                   inflation_radius=0.0))  # fmt: skip
    assert cm.costs[30, 50] == HUMAN_COST
    assert cm.costs[30, 52] == HUMAN_COST and cm.costs[30, 53] != HUMAN_COST
    assert cm.costs[30, 80] == ZONE_COSTS["corridor"]
    assert cm.human_safety[30, 55] and not cm.human_safety[30, 56]
    assert cm.humans.sum() == 1


def test_obstacle_layer_and_inflation():
    grid, _ = small_world()
    _, zones = small_world(scan=Scan(np.array([1.05, 3.05]), np.array([[3.05, 3.05]])))
    cm = build_costmap(grid, zones, CostmapOptions(inflation_radius=0.3, cost_scaling=10.0))
    assert cost_at(cm, 3.05, 3.05) == 254  # Eq. 2: the hit
    assert cost_at(cm, 2.05, 3.05) == ZONE_COSTS["corridor"]  # cleared cells keep the zone
    near = cost_at(cm, 3.25, 3.05)  # 0.2 m away: Nav2 decay, above the corridor's cost
    assert near == int(252 * np.exp(-10.0 * 0.2))
    assert cost_at(cm, 3.45, 3.05) == ZONE_COSTS["corridor"]  # beyond the radius
    # inflation never lowers a cost: the prohibition zone stays 250 next to nothing lethal
    assert cost_at(cm, 8.55, 5.05) == ZONE_COSTS["prohibition"]


@pytest.mark.parametrize("guard", [0.0, 0.5])
def test_no_band_without_width(guard):
    grid, zones = small_world()
    cm = build_costmap(grid, zones, CostmapOptions(guard_rail=guard, inflation_radius=0.0))
    assert (cm.costs == GUARD_RAIL_COST).any() == (guard > 0)


def test_prohibition_stays_closed_under_guard_rail_and_humans():
    grid, _ = small_world()
    heat = np.zeros(grid.occupancy.shape)
    heat[30, 60] = 1.0  # a person right next to the prohibition zone below
    zones = Zones(corridor=(rect(0, 2, 10, 4),), prohibition=(rect(6.5, 2.0, 7.5, 4.0),),
                  humans=heat)  # fmt: skip
    cm = build_costmap(grid, zones, CostmapOptions(guard_rail=0.3, human_buffer=0.5,
                                                   inflation_radius=0.0))  # fmt: skip
    block = cm.costs[20:40, 65:75]
    assert (block == ZONE_COSTS["prohibition"]).all()  # no guard rail, no human cost in it
    assert cm.costs[30, 60] == HUMAN_COST

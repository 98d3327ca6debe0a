"""The zone costmap of paper 02 (Engemann et al., Sec. 2.1, Fig. 3c): the layers in the
paper's order over one master costmap M.

1. static layer, Eq. 1: free 0, occupied 254, no information 255;
2.-5. zone layers: corridor 10, restricted 100, station 120, prohibition 250;
6. guard rail 12: a band of ``guard_rail`` metres inside the border of the corridor union;
7. human layer 200: heatmap cells of confidence ≥ the threshold, inflated by the buffer
   radius (the larger safety radius is reported, not drawn);
8. obstacle layer, Eq. 2: the 2-D lidar's hits 254 (cleared cells keep the zone cost);
9. inflation of the lethal cells (Nav2's exponential decay, capped below lethal, never
   lowering a cost).

Each later layer overwrites the earlier ones where it has data, except that the zone,
guard-rail and human layers never overwrite a lethal or unknown cell (issue 13); the guard
rail marks only cells that are still corridor after layers 2-5, and the human layer only
raises costs (a prohibition zone next to a person stays closed).

Example:
    >>> ZONE_COSTS["corridor"], GUARD_RAIL_COST, HUMAN_COST
    (10, 12, 200)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from airis.core.costmap import (
    LETHAL,
    Layer,
    band_inside,
    combine,
    inflation,
    obstacle_layer,
    polygon_mask,
    static_layer,
)
from airis.core.occupancy_grid import OccupancyGrid
from airis.inspection.options import CostmapOptions
from airis.inspection.zones import Zones

#: the zone layers' costs Ω² .. Ω⁵, in the paper's layer order
ZONE_COSTS: dict[str, int] = {"corridor": 10, "restricted": 100, "station": 120,
                              "prohibition": 250}  # fmt: skip
GUARD_RAIL_COST = 12
HUMAN_COST = 200


@dataclass(frozen=True)
class Costmap:
    """The master costmap and the masks the planners and plots need.

    Attributes:
        costs: (H, W) uint8 master costmap M, rows y-up.
        grid: the occupancy grid it was built on (resolution, origin).
        corridor: (H, W) bool, the corridor union.
        guard_rail: (H, W) bool, the guard-rail band.
        humans: (H, W) bool, the human cells (confidence ≥ threshold).
        human_safety: (H, W) bool, cells within the safety radius of a human cell.
    """

    costs: np.ndarray
    grid: OccupancyGrid
    corridor: np.ndarray
    guard_rail: np.ndarray
    humans: np.ndarray
    human_safety: np.ndarray

    @property
    def resolution(self) -> float:
        return self.grid.resolution

    @property
    def origin(self) -> tuple[float, float, float]:
        return self.grid.origin


def _union(shape, grid: OccupancyGrid, polygons) -> np.ndarray:
    mask = np.zeros(shape, dtype=bool)
    for poly in polygons:
        mask |= polygon_mask(shape, grid.resolution, grid.origin[:2], poly)
    return mask


def _disc(mask: np.ndarray, radius_cells: float) -> np.ndarray:
    """Cells within ``radius_cells`` of a True cell (Euclidean, centre to centre)."""
    if not mask.any() or radius_cells <= 0:
        return mask.copy()
    from scipy.ndimage import distance_transform_edt

    return distance_transform_edt(~mask) <= radius_cells + 1e-9


def build_costmap(grid: OccupancyGrid, zones: Zones, options: CostmapOptions) -> Costmap:
    """Layers 1-9 of Sec. 2.1 over ``grid`` with ``zones``."""
    shape = grid.occupancy.shape
    res = grid.resolution
    static = static_layer(grid)  # Eq. 1
    masks = {name: _union(shape, grid, getattr(zones, name)) for name in ZONE_COSTS}
    zoned = combine(static, [Layer(name, masks[name], cost) for name, cost in ZONE_COSTS.items()])
    # the guard rail marks corridor cells only (a zone drawn over the corridor keeps its cost)
    guard = band_inside(masks["corridor"], options.guard_rail, res) & (
        zoned == ZONE_COSTS["corridor"]
    )
    layers = [Layer("guard_rail", guard, GUARD_RAIL_COST)]
    humans = np.zeros(shape, dtype=bool)
    if zones.humans is not None:
        humans = np.asarray(zones.humans) >= options.human_threshold
    # the human buffer raises costs to 200, never lowers one (a prohibition zone stays closed)
    layers.append(Layer("human", _disc(humans, options.human_buffer / res), HUMAN_COST,
                        method="max"))  # fmt: skip
    if zones.scan is not None and len(zones.scan.points):
        m_lidar = obstacle_layer(shape, res, grid.origin[:2], zones.scan.points,
                                 zones.scan.origin)  # fmt: skip  # Eq. 2
        layers.append(Layer("obstacle", m_lidar == 1, LETHAL, protect=False))
    master = combine(zoned, layers)
    lethal = master == LETHAL
    if options.inflation_radius > 0 and lethal.any():
        infl = inflation(lethal, res, options.inflation_radius, options.cost_scaling,
                         options.inscribed_radius)  # fmt: skip
        raise_ = (infl > master) & (master < LETHAL)
        master = np.where(raise_, infl, master).astype(np.uint8)
    safety = _disc(humans, options.human_safety / res)
    return Costmap(master, grid, masks["corridor"], guard & (master == GUARD_RAIL_COST),
                   humans, safety)  # fmt: skip

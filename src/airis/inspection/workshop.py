"""The floor the mission's platform drives on (paper 02, Engemann et al., Sec. 3.2, Fig. 15b):
a zone map around the workpiece, planned on with A*_zone between the stops.

The paper's experiment hall is not published; ours is built around the workpiece's
footprint (mesh frame = map frame, floor z = 0): the footprint is occupied, a station zone
of ``STATION_MARGIN`` around it holds the platform's stops, a corridor along the station's
south side leads west to the dock, the rest of the floor is restricted, and a wall closes
the map. The platform starts and ends at the dock (the corridor's west end).

Example:
    >>> import numpy as np
    >>> w = build_workshop(np.array([[0.0, 0.0, 0.0], [0.9, 2.0, 0.8]]))
    >>> w.dock, w.grid.resolution
    ((-2.8, -2.5), 0.05)
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from airis.core.occupancy_grid import OccupancyGrid, grid_from_rectangles
from airis.inspection.zones import Zones

#: metres of station zone around the workpiece's footprint (the stops lie in it)
STATION_MARGIN = 1.5
#: corridor width [m] and the free floor beyond the station on every side [m]
CORRIDOR_WIDTH = 2.0
FLOOR_MARGIN = 2.5
WALL = 0.2
RESOLUTION = 0.05


class Workshop(NamedTuple):
    """The mission's map: ``grid`` (walls and the workpiece footprint), ``zones``, the
    ``dock`` (x, y) [m] and the workpiece footprint (x0, y0, x1, y1) [m]."""

    grid: OccupancyGrid
    zones: Zones
    dock: tuple[float, float]
    footprint: tuple[float, float, float, float]


def _rect(x0: float, y0: float, x1: float, y1: float) -> list[list[float]]:
    return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]


def _snap(v: float, down: bool) -> float:
    k = np.floor(v / RESOLUTION) if down else np.ceil(v / RESOLUTION)
    return round(float(k) * RESOLUTION, 6)


def build_workshop(bounds: np.ndarray) -> Workshop:
    """The zone map around a workpiece with axis-aligned ``bounds`` (2, 3) [m]."""
    b = np.asarray(bounds, dtype=float)
    fx0, fy0 = _snap(b[0, 0], True), _snap(b[0, 1], True)
    fx1, fy1 = _snap(b[1, 0], False), _snap(b[1, 1], False)
    sx0, sy0 = fx0 - STATION_MARGIN, fy0 - STATION_MARGIN
    sx1, sy1 = fx1 + STATION_MARGIN, fy1 + STATION_MARGIN
    cy1 = sy0
    cy0 = cy1 - CORRIDOR_WIDTH
    x0, y0 = sx0 - FLOOR_MARGIN, cy0 - WALL
    x1, y1 = sx1 + FLOOR_MARGIN, sy1 + FLOOR_MARGIN
    size = (round(x1 - x0, 6), round(y1 - y0, 6))
    # map frame = mesh frame: the grid's origin at (x0, y0)
    walls = [(0.0, 0.0, size[0], WALL), (0.0, size[1] - WALL, size[0], size[1]),
             (0.0, 0.0, WALL, size[1]), (size[0] - WALL, 0.0, size[0], size[1]),
             (fx0 - x0, fy0 - y0, fx1 - x0, fy1 - y0)]  # fmt: skip
    local = grid_from_rectangles(size, RESOLUTION, walls)
    grid = OccupancyGrid(local.occupancy, RESOLUTION, (x0, y0, 0.0))
    cx0 = x0 + WALL
    corridor = _rect(cx0, cy0, sx1, cy1)
    station = _rect(sx0, sy0, sx1, sy1)
    restricted = (_rect(x0, y0, x1, cy0), _rect(x0, cy1, sx0, y1), _rect(sx1, cy0, x1, y1),
                  _rect(sx0, sy1, sx1, y1), _rect(x0, cy0, cx0, cy1))  # fmt: skip
    zones = Zones(corridor=(corridor,), restricted=restricted, station=(station,))
    dock = (round(cx0 + 1.0, 6), round(0.5 * (cy0 + cy1), 6))
    return Workshop(grid, zones, dock, (fx0, fy0, fx1, fy1))

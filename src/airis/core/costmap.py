"""Generic layered-costmap primitives of paper 02 (Engemann et al., Sec. 2.1, Eq. 1-2).

The master costmap M is uint8, rows y-up like :class:`~airis.core.occupancy_grid.
OccupancyGrid`: 0 free … 253 inscribed, 254 lethal, 255 unknown (ROS ``costmap_2d``).
This module holds what any layered costmap needs; the paper's zone values (corridor 10,
restricted 100, …) and its layer order live in the system.

* :func:`static_layer`: Eq. 1, the a-priori map G → 0 / 254 / 255.
* :func:`polygon_mask`: the cells whose centres lie inside a zone polygon.
* :func:`band_inside`: the cells of a mask within a width of its border (the guard rail).
* :func:`inflation`: Nav2's ``InflationLayer`` decay around lethal cells.
* :func:`obstacle_layer`: Eq. 2's M_Lidar: hit cells occupied, cells ray-traced from the
  sensor to a hit free (Bresenham), the rest no information; :func:`obstacle_costs` maps
  it to 0 / 254 / 255.
* :class:`Layer` and :func:`combine`: layers written over the static costs in order; a
  protecting layer never overwrites lethal or unknown cells of the running master.

Example:
    >>> import numpy as np
    >>> static = np.array([[0, 0, 254]], np.uint8)
    >>> zone = Layer("corridor", np.array([[True, True, True]]), 10)
    >>> combine(static, [zone]).tolist()
    [[10, 10, 254]]
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy import ndimage

from airis.core.checks import require_finite
from airis.errors import InputError

__all__ = [
    "FREE",
    "INSCRIBED",
    "LETHAL",
    "UNKNOWN",
    "Layer",
    "band_inside",
    "combine",
    "inflation",
    "obstacle_costs",
    "obstacle_layer",
    "polygon_mask",
    "static_layer",
]

FREE, INSCRIBED, LETHAL, UNKNOWN = 0, 253, 254, 255


def static_layer(grid, lethal_threshold: int = 100) -> np.ndarray:
    """Eq. 1: the static layer of an occupancy grid.

    Args:
        grid: an :class:`~airis.core.occupancy_grid.OccupancyGrid` (or its (H, W) int8
            occupancy: -1 unknown, 0..100).
        lethal_threshold: occupancy at or above which a cell is occupied (Nav2's
            ``lethal_cost_threshold``, 100; ``map_server`` trinary maps hold only -1, 0, 100).

    Returns:
        (H, W) uint8: 0 free, 254 occupied, 255 no information.
    """
    occ = np.asarray(getattr(grid, "occupancy", grid))
    out = np.full(occ.shape, FREE, np.uint8)  # Eq. 1
    out[occ >= lethal_threshold] = LETHAL
    out[occ < 0] = UNKNOWN
    return out


def _geometry(polygon):
    import shapely

    if isinstance(polygon, shapely.Geometry):
        geom = polygon
    else:
        pts = np.asarray(polygon, float)
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 3:
            raise InputError(
                f"needs at least 3 [x, y] points, got shape {pts.shape}",
                param="polygon",
            )
        if not np.all(np.isfinite(pts)):
            raise InputError("points must be finite", param="polygon")
        geom = shapely.Polygon(pts)
    if geom.is_empty or geom.convex_hull.area <= 0.0:
        raise InputError("has no area", param="polygon")
    if not geom.is_valid:
        raise InputError(f"is invalid ({shapely.is_valid_reason(geom)})", param="polygon")
    return geom


def polygon_mask(
    shape: tuple[int, int],
    resolution: float,
    origin_xy: Sequence[float],
    polygon,
) -> np.ndarray:
    """The cells whose centres lie strictly inside ``polygon``.

    Args:
        shape: (H, W) of the grid.
        resolution: [m/cell].
        origin_xy: (x, y) of cell (0, 0)'s lower-left corner [m].
        polygon: (N, 2) vertices [m] in the map frame (closed implicitly), or a shapely
            polygon (holes allowed).

    Returns:
        (H, W) bool, rows y-up.

    Raises:
        InputError: fewer than 3 points, non-finite, no area or self-intersecting.
    """
    import shapely

    geom = _geometry(polygon)
    h, w = shape
    ox, oy = float(origin_xy[0]), float(origin_xy[1])
    mask = np.zeros((h, w), bool)
    minx, miny, maxx, maxy = geom.bounds
    # cells whose centres (ox + (i + 0.5) res) can fall inside the bounding box
    ix0 = max(0, math.floor((minx - ox) / resolution - 0.5))
    ix1 = min(w, math.ceil((maxx - ox) / resolution - 0.5) + 1)
    iy0 = max(0, math.floor((miny - oy) / resolution - 0.5))
    iy1 = min(h, math.ceil((maxy - oy) / resolution - 0.5) + 1)
    if ix1 <= ix0 or iy1 <= iy0:
        return mask
    xs = ox + (np.arange(ix0, ix1) + 0.5) * resolution
    ys = oy + (np.arange(iy0, iy1) + 0.5) * resolution
    shapely.prepare(geom)
    gx, gy = np.meshgrid(xs, ys)
    mask[iy0:iy1, ix0:ix1] = shapely.contains_xy(geom, gx, gy)
    return mask


def band_inside(mask: np.ndarray, width_m: float, resolution: float) -> np.ndarray:
    """The cells of ``mask`` within ``width_m`` of its border (the guard-rail band).

    A cell is in the band when its Euclidean distance (cell centres, EDT) to the nearest
    cell outside the mask is 1 … width / res cells; the map's edge counts as outside.

    Args:
        mask: (H, W) bool region (e.g. the corridor union).
        width_m: the band's width [m].
        resolution: [m/cell].

    Returns:
        (H, W) bool, a subset of ``mask``.
    """
    width_m = require_finite("width_m", width_m, lo=0.0)
    mask = np.asarray(mask, bool)
    if width_m == 0.0 or not mask.any():
        return np.zeros(mask.shape, bool)
    # the EDT on the mask's bounding box padded by one outside cell is exact: every
    # outside cell is at least as far as the pad ring cell clamped towards it
    rows = np.flatnonzero(mask.any(axis=1))
    cols = np.flatnonzero(mask.any(axis=0))
    r0, r1, c0, c1 = rows[0], rows[-1] + 1, cols[0], cols[-1] + 1
    dist = ndimage.distance_transform_edt(np.pad(mask[r0:r1, c0:c1], 1))[1:-1, 1:-1]
    out = np.zeros(mask.shape, bool)
    out[r0:r1, c0:c1] = mask[r0:r1, c0:c1] & (dist <= width_m / resolution + 1e-9)
    return out


def inflation(
    lethal_mask: np.ndarray,
    resolution: float,
    radius: float,
    scaling: float,
    inscribed_radius: float = 0.0,
) -> np.ndarray:
    """Nav2 ``InflationLayer`` costs around lethal cells.

    With d the Euclidean distance [m] from a cell centre to the nearest lethal cell's
    centre (EDT): 254 at d = 0 (the lethal cell), 253 for d <= ``inscribed_radius``,
    ``floor(252 · exp(-scaling · (d - inscribed_radius)))`` for d <= ``radius``, 0 beyond
    (Nav2 reaches out to ``ceil(radius / res)`` cells; this stops at ``radius``).

    Args:
        lethal_mask: (H, W) bool lethal cells.
        resolution: [m/cell].
        radius: inflation radius [m].
        scaling: ``cost_scaling_factor`` [1/m].
        inscribed_radius: the robot's inscribed radius [m].

    Returns:
        (H, W) uint8: 254 on lethal cells, at most 253 elsewhere.
    """
    radius = require_finite("radius", radius, lo=0.0)
    scaling = require_finite("scaling", scaling, lo=0.0)
    inscribed_radius = require_finite("inscribed_radius", inscribed_radius, lo=0.0)
    lethal_mask = np.asarray(lethal_mask, bool)
    out = np.zeros(lethal_mask.shape, np.uint8)
    if not lethal_mask.any():
        return out
    d = ndimage.distance_transform_edt(~lethal_mask) * resolution
    near = (d > 0) & (d <= radius + 1e-12)
    dn = d[near]
    decay = np.floor((INSCRIBED - 1) * np.exp(-scaling * (dn - inscribed_radius)))
    cost = np.where(dn <= inscribed_radius + 1e-12, INSCRIBED, np.minimum(decay, INSCRIBED))
    out[near] = cost.astype(np.uint8)
    out[lethal_mask] = LETHAL
    return out


@njit(cache=True)
def _raytrace(out, x0, y0, hits):
    """Bresenham from (x0, y0) to each hit (exclusive): in-map cells → 0 (free)."""
    h, w = out.shape
    for k in range(hits.shape[0]):
        x1 = hits[k, 0]
        y1 = hits[k, 1]
        dx = abs(x1 - x0)
        dy = -abs(y1 - y0)
        sx = 1 if x0 < x1 else -1
        sy = 1 if y0 < y1 else -1
        err = dx + dy
        x = x0
        y = y0
        while x != x1 or y != y1:
            if 0 <= x < w and 0 <= y < h:
                out[y, x] = 0
            e2 = 2 * err
            if e2 >= dy:
                err += dy
                x += sx
            if e2 <= dx:
                err += dx
                y += sy


def obstacle_layer(
    shape: tuple[int, int],
    resolution: float,
    origin_xy: Sequence[float],
    points_xy: np.ndarray,
    sensor_xy: Sequence[float] | None = None,
) -> np.ndarray:
    """Eq. 2's M_Lidar: the 2-D scan in costmap space.

    Args:
        shape: (H, W) of the grid.
        resolution: [m/cell].
        origin_xy: (x, y) of cell (0, 0)'s lower-left corner [m].
        points_xy: (N, 2) scan end points [m] in the map frame; points outside the map are
            ignored.
        sensor_xy: the sensor's position [m]; when given, the cells on the Bresenham line
            from its cell to each hit cell (exclusive) are free.

    Returns:
        (H, W) int8: 1 occupied (hit), 0 free (ray-traced), -1 no information. A hit
        cell stays occupied even if another ray crosses it.
    """
    h, w = shape
    out = np.full((h, w), -1, np.int8)
    pts = np.asarray(points_xy, float).reshape(-1, 2)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    origin = np.asarray(origin_xy[:2], float)
    cells = np.floor((pts - origin) / resolution).astype(np.int64)
    inside = (cells[:, 0] >= 0) & (cells[:, 0] < w) & (cells[:, 1] >= 0) & (cells[:, 1] < h)
    cells = cells[inside]
    if sensor_xy is not None and len(cells):
        s = np.floor((np.asarray(sensor_xy[:2], float) - origin) / resolution).astype(np.int64)
        _raytrace(out, int(s[0]), int(s[1]), np.ascontiguousarray(cells))
    out[cells[:, 1], cells[:, 0]] = 1  # marking after clearing, as costmap_2d
    return out


def obstacle_costs(observation: np.ndarray) -> np.ndarray:
    """Eq. 2: M_Lidar (1 / 0 / -1) → 254 / 0 / 255."""
    obs = np.asarray(observation)
    out = np.full(obs.shape, UNKNOWN, np.uint8)
    out[obs == 0] = FREE
    out[obs == 1] = LETHAL
    return out


@dataclass(frozen=True)
class Layer:
    """One costmap layer: where it writes and what.

    Attributes:
        name: the layer's name (for logs and plots).
        mask: (H, W) bool cells the layer writes.
        cost: the cost written (0..255), or an (H, W) uint8 array read at ``mask``.
        protect: never write over cells the running master holds as lethal (254) or
            unknown (255).
        method: ``"overwrite"`` (the paper's hierarchical order) or ``"max"`` (keep the
            larger cost, as Nav2's inflation updates the master).
    """

    name: str
    mask: np.ndarray
    cost: int | np.ndarray
    protect: bool = True
    method: str = "overwrite"

    def __post_init__(self):
        mask = np.asarray(self.mask)
        if mask.dtype != bool or mask.ndim != 2:
            raise ValueError(f"layer {self.name!r}: mask must be a 2-D bool array")
        object.__setattr__(self, "mask", mask)
        if isinstance(self.cost, np.ndarray):
            if self.cost.shape != mask.shape or self.cost.dtype != np.uint8:
                raise ValueError(f"layer {self.name!r}: cost array must be uint8 {mask.shape}")
        else:
            c = self.cost
            if isinstance(c, bool) or not isinstance(c, int | np.integer) or not 0 <= c <= 255:
                raise ValueError(f"layer {self.name!r}: cost must be in 0..255, got {c!r}")
            object.__setattr__(self, "cost", int(c))
        if self.method not in ("overwrite", "max"):
            raise ValueError(f"layer {self.name!r}: method must be overwrite or max")


def combine(static_costs: np.ndarray, layers: Sequence[Layer]) -> np.ndarray:
    """The master costmap: ``layers`` written over ``static_costs`` in order.

    Args:
        static_costs: (H, W) uint8, e.g. :func:`static_layer` (Eq. 1); not modified.
        layers: applied first to last; a later layer overwrites an earlier one (or keeps
            the larger cost, ``method="max"``); a ``protect`` layer skips cells that are
            lethal or unknown in the running master.

    Returns:
        (H, W) uint8 master costmap.
    """
    master = np.array(static_costs, np.uint8, copy=True)
    for layer in layers:
        if layer.mask.shape != master.shape:
            raise ValueError(
                f"layer {layer.name!r}: mask {layer.mask.shape} != costmap {master.shape}"
            )
        m = layer.mask
        if layer.protect:
            m = m & (master != LETHAL) & (master != UNKNOWN)
        cost = layer.cost[m] if isinstance(layer.cost, np.ndarray) else np.uint8(layer.cost)
        if layer.method == "max":
            master[m] = np.maximum(master[m], cost)
        else:
            master[m] = cost
    return master

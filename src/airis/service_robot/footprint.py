"""CHARMIE's footprint and the independent collision check of the navigation trials
(paper 03, Ribeiro et al., Sec. 2.1.1: "a regular octagonal shape with a 54 cm diameter";
issue 14's "0 collisions (footprint vs cells and people, independent test)").

**Footprint.** A regular octagon 0.54 m across corners: circumradius R = 0.27 m, inradius
``R·cos(π/8) = 0.2494`` m, side ``0.54·sin(π/8) = 0.2067`` m. Orientation (ours, the
paper gives none; it matches :mod:`airis.service_robot.omni_base`, whose wheels sit under
the faces at 45°, 135°, …): a **face** points along body +x, so the face normals lie at
``yaw + k·π/4`` and the corners at ``yaw + π/8 + k·π/4``, k = 0..7, counter-clockwise.

**Obstacles.** An occupied cell (occupancy ≥ ``occupied_threshold``, 65 as the lidar and
``map_saver``; unknown cells only with ``unknown_is_obstacle``; the map's outside is
ignored) is its closed square ``origin + [ix, ix+1]·res × [iy, iy+1]·res``; a person is
a closed disc (x, y, radius).

**Clearance.** The Euclidean distance between the octagon and the nearest obstacle, 0 when
they touch or overlap. Per square: the separating-axis test (the square's two axes and the
octagon's four face-normal directions) says whether they overlap; for disjoint convex
polygons the distance is reached at a vertex of one against the other, so it is the least
of the octagon's corners against the square (point–box distance) and the square's corners
against the octagon (point–segment distances), vectorised in numpy. A disc's distance is
its centre's distance to the octagon minus its radius. Only cells in a window around the
pose are examined; the window grows (doubling) until the nearest square found is closer
than anything outside it could be, so the answer is exact, not capped. The tests check
it against shapely's polygon distance.

Example:
    >>> from airis.core.occupancy_grid import grid_from_rectangles
    >>> grid = grid_from_rectangles((3.0, 2.0), 0.05, [(2.0, 0.0, 2.1, 2.0)])
    >>> round(clearance([1.0, 1.0, 0.0], grid), 4)  # face towards the wall at x = 2
    0.7506
    >>> round(clearance([1.0, 1.0, math.pi / 8], grid), 4)  # a corner towards it
    0.73
    >>> collides([1.8, 1.0, 0.0], grid), collides([1.0, 1.0, 0.0], grid, [[1.6, 1.0, 0.4]])
    (True, True)
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from airis.core.checks import require_finite_vector, require_int
from airis.errors import InputError
from airis.service_robot.omni_base import ACROSS_CORNERS, INRADIUS

__all__ = ["CIRCUMRADIUS", "INRADIUS", "OCCUPIED_THRESHOLD", "clearance", "collides", "octagon"]

#: the octagon's circumradius, half its 0.54 m across corners [m]
CIRCUMRADIUS: float = 0.5 * ACROSS_CORNERS
#: occupancy at or above which a cell is an obstacle (as ``lidar2d`` and ``map_saver``)
OCCUPIED_THRESHOLD: int = 65

_CORNER_ANGLES = math.pi / 8.0 + np.arange(8) * (math.pi / 4.0)
_NORMAL_ANGLES = np.arange(4) * (math.pi / 4.0)  # four directions: ± cover all 8 faces
#: the first window's half size beyond the circumradius [m]
_WINDOW = 0.5


def _pose(pose: ArrayLike) -> np.ndarray:
    return np.array(require_finite_vector("pose", np.asarray(pose, float).tolist(), size=3))


def octagon(pose: ArrayLike) -> np.ndarray:
    """The footprint's corners in the map frame.

    Args:
        pose: (x, y, yaw) [m, m, rad].

    Returns:
        (8, 2) corners [m], counter-clockwise, the first at ``yaw + π/8``.
    """
    x, y, yaw = _pose(pose)
    a = yaw + _CORNER_ANGLES
    return np.stack([x + CIRCUMRADIUS * np.cos(a), y + CIRCUMRADIUS * np.sin(a)], axis=1)


def _people(people_circles: ArrayLike | None) -> np.ndarray:
    if people_circles is None:
        return np.zeros((0, 3))
    c = np.asarray(people_circles, float)
    if c.size == 0:
        return np.zeros((0, 3))
    if c.ndim != 2 or c.shape[1] != 3 or not np.all(np.isfinite(c)) or np.any(c[:, 2] < 0):
        raise InputError(
            f"must be (K, 3) finite rows x, y, radius >= 0, got shape {c.shape}",
            param="people_circles",
        )
    return c


def _point_polygon_distance(points: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Distance [m] from (N, 2) points to a convex counter-clockwise polygon (M, 2), 0 inside."""
    a = poly
    b = np.roll(poly, -1, axis=0)
    ab = b - a  # (M, 2)
    ap = points[:, None, :] - a[None, :, :]  # (N, M, 2)
    cross = ab[None, :, 0] * ap[..., 1] - ab[None, :, 1] * ap[..., 0]
    inside = np.all(cross >= 0.0, axis=1)
    t = np.clip(np.einsum("nmk,mk->nm", ap, ab) / np.einsum("mk,mk->m", ab, ab), 0.0, 1.0)
    d = ap - t[..., None] * ab[None, :, :]
    dist = np.sqrt(np.min(np.einsum("nmk,nmk->nm", d, d), axis=1))
    return np.where(inside, 0.0, dist)


def _squares_distance(oct_xy: np.ndarray, yaw: float, lo: np.ndarray, res: float) -> float:
    """Least distance [m] between the octagon and the squares [lo, lo + res]² (N, 2)."""
    if len(lo) == 0:
        return math.inf
    h = 0.5 * res
    centre = lo + h
    # separating axes: x and y (the squares') and the octagon's face normals
    normals = np.stack([np.cos(yaw + _NORMAL_ANGLES), np.sin(yaw + _NORMAL_ANGLES)], axis=1)
    axes = np.vstack([[[1.0, 0.0], [0.0, 1.0]], normals])  # (6, 2)
    proj_oct = oct_xy @ axes.T  # (8, 6)
    o_lo, o_hi = proj_oct.min(axis=0), proj_oct.max(axis=0)
    c = centre @ axes.T  # (N, 6)
    half = h * (np.abs(axes[:, 0]) + np.abs(axes[:, 1]))  # (6,)
    overlap = np.all((c - half <= o_hi) & (c + half >= o_lo), axis=1)
    if overlap.any():
        return 0.0
    # octagon corners against each box
    dx = np.maximum(np.maximum(lo[None, :, 0] - oct_xy[:, None, 0], 0.0),
                    oct_xy[:, None, 0] - (lo[None, :, 0] + res))  # fmt: skip
    dy = np.maximum(np.maximum(lo[None, :, 1] - oct_xy[:, None, 1], 0.0),
                    oct_xy[:, None, 1] - (lo[None, :, 1] + res))  # fmt: skip
    d1 = float(np.sqrt(np.min(dx * dx + dy * dy)))
    # box corners against the octagon
    corners = (lo[:, None, :] + res * np.array([[0, 0], [1, 0], [1, 1], [0, 1]])).reshape(-1, 2)
    d2 = float(np.min(_point_polygon_distance(corners, oct_xy)))
    return min(d1, d2)


def _obstacle_mask(grid, lo_ij, hi_ij, occupied_threshold, unknown_is_obstacle):
    occ = grid.occupancy[lo_ij[1] : hi_ij[1], lo_ij[0] : hi_ij[0]]
    mask = occ >= occupied_threshold
    if unknown_is_obstacle:
        mask |= occ < 0
    return mask


def _grid_clearance(p, oct_xy, grid, occupied_threshold, unknown_is_obstacle) -> float:
    res = grid.resolution
    origin = np.asarray(grid.origin[:2], float)
    h, w = grid.shape
    # the map's extent (in metres) bounds the useful window
    span = math.hypot(w * res, h * res) + math.hypot(*(p[:2] - origin)) + 1.0
    half = CIRCUMRADIUS + _WINDOW
    while True:
        lo = np.floor((p[:2] - half - origin) / res).astype(int)
        hi = np.floor((p[:2] + half - origin) / res).astype(int) + 1
        lo_c = np.clip(lo, 0, [w, h])
        hi_c = np.clip(hi, 0, [w, h])
        mask = _obstacle_mask(grid, lo_c, hi_c, occupied_threshold, unknown_is_obstacle)
        iy, ix = np.nonzero(mask)
        corners = origin + (np.stack([ix + lo_c[0], iy + lo_c[1]], axis=1)) * res
        d = _squares_distance(oct_xy, float(p[2]), corners, res)
        # every square outside the window lies more than `half` from the centre (the window
        # covers [p - half, p + half]), so more than half - R from the footprint
        whole = bool(np.all(lo <= 0) and hi[0] >= w and hi[1] >= h)
        if d <= half - CIRCUMRADIUS or whole or half > span:
            return d
        half *= 2.0


def clearance(
    pose: ArrayLike,
    grid,
    people_circles: ArrayLike | None = None,
    *,
    occupied_threshold: int = OCCUPIED_THRESHOLD,
    unknown_is_obstacle: bool = False,
) -> float:
    """The distance from the footprint at ``pose`` to the nearest obstacle.

    Args:
        pose: (x, y, yaw) [m, m, rad].
        grid: an :class:`~airis.core.occupancy_grid.OccupancyGrid`.
        people_circles: (K, 3) discs x, y, radius [m], or None.
        occupied_threshold: occupancy at or above which a cell is an obstacle (1..100).
        unknown_is_obstacle: whether unknown cells (-1) are obstacles.

    Returns:
        The least distance [m] to an occupied cell's square or a person's disc; 0 when the
        footprint touches or overlaps one; ``inf`` with no obstacle at all.

    Raises:
        InputError: a non-finite pose or malformed people circles.
    """
    p = _pose(pose)
    require_int("occupied_threshold", occupied_threshold, lo=1, hi=100)
    oct_xy = octagon(p)
    d = _grid_clearance(p, oct_xy, grid, occupied_threshold, unknown_is_obstacle)
    people = _people(people_circles)
    if len(people):
        dp = _point_polygon_distance(people[:, :2], oct_xy) - people[:, 2]
        d = min(d, float(np.min(dp)))
    return max(d, 0.0)


def collides(
    pose: ArrayLike,
    grid,
    people_circles: ArrayLike | None = None,
    *,
    occupied_threshold: int = OCCUPIED_THRESHOLD,
    unknown_is_obstacle: bool = False,
) -> bool:
    """Whether the footprint at ``pose`` touches or overlaps an obstacle (see :func:`clearance`).

    Args:
        pose: (x, y, yaw) [m, m, rad].
        grid: an :class:`~airis.core.occupancy_grid.OccupancyGrid`.
        people_circles: (K, 3) discs x, y, radius [m], or None.
        occupied_threshold: occupancy at or above which a cell is an obstacle (1..100).
        unknown_is_obstacle: whether unknown cells (-1) are obstacles.

    Returns:
        True when the clearance is 0.
    """
    d = clearance(
        pose,
        grid,
        people_circles,
        occupied_threshold=occupied_threshold,
        unknown_is_obstacle=unknown_is_obstacle,
    )
    return d <= 0.0

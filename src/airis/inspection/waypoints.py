"""Surface-orthogonal 6-D sensor waypoints of paper 02 (Engemann et al., Sec. 2.3.2, Fig. 8,
Fig. 17-18).

The scan area is rasterised into a grid (the cell centres, Fig. 8a); the centres are
projected onto the reconstructed surface (Fig. 8b), shifted along the surface normal to
the standoff distance, and the waypoint's z axis is the negative surface normal
(Fig. 8c):

    p = s + standoff · n,   z = −n.

ERRATA 02: the paper does not give the waypoints' x and y axes. Ours: x is the grid's
row direction (the mesh x axis by default, along which a grid row runs) projected into
the tangent plane, ``x = normalize(r − (r·z) z)``, and ``y = z × x`` (right-handed).
The projection is along −z of the mesh frame (the grid lies in its x-y plane), the same
as the segmentation's projection onto the mesh.

Example:
    >>> wp = surface_frames(np.array([[0.0, 0.0, 1.0]]), np.array([[0.0, 0.0, 1.0]]), 0.1)
    >>> wp.positions.tolist(), (wp.rotations[0] + 0.0).tolist()
    ([[0.0, 0.0, 1.1]], [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from airis.core.checks import require_finite
from airis.core.geometry import matrix_to_quat
from airis.errors import InputError
from airis.inspection.surface import SurfaceFit

__all__ = ["Waypoints", "grid_waypoints", "surface_frames"]


class Waypoints(NamedTuple):
    """Sensor poses in the mesh frame.

    Attributes:
        positions: (N, 3) sensor positions [m].
        rotations: (N, 3, 3) sensor orientations (columns: x, y, z axes).
        quaternions: (N, 4) the same as quaternions, xyzw, w ≥ 0.
        surface_points: (N, 3) the projected grid points on the surface [m].
        normals: (N, 3) unit surface normals there (away from the surface).
    """

    positions: np.ndarray
    rotations: np.ndarray
    quaternions: np.ndarray
    surface_points: np.ndarray
    normals: np.ndarray


def surface_frames(surface_points: np.ndarray, normals: np.ndarray, standoff: float,
                   row_direction=(1.0, 0.0, 0.0)) -> Waypoints:  # fmt: skip
    """Waypoints from surface points and unit normals: shifted by ``standoff`` [m] along
    the normal, z = −normal, x = ``row_direction`` in the tangent plane."""
    standoff = require_finite("standoff", standoff, lo=0.0)
    s = np.asarray(surface_points, dtype=float).reshape(-1, 3)
    n = np.asarray(normals, dtype=float).reshape(-1, 3)
    n = n / np.linalg.norm(n, axis=1, keepdims=True)
    z = -n
    r = np.asarray(row_direction, dtype=float)
    x = r - (z @ r)[:, None] * z
    norm = np.linalg.norm(x, axis=1)
    if np.any(norm < 1e-6):
        raise InputError("the grid row direction is normal to the surface", param="row_direction")
    x /= norm[:, None]
    rot = np.stack([x, np.cross(z, x), z], axis=2)
    return Waypoints(s + standoff * n, rot, matrix_to_quat(rot), s, n)


def grid_waypoints(fit: SurfaceFit, grid_xy: np.ndarray, standoff: float,
                   row_direction=(1.0, 0.0, 0.0)) -> Waypoints:  # fmt: skip
    """Sec. 2.3.2 on a fitted surface: project the grid points (N, 2) [m] straight down onto
    ``fit``, shift them by ``standoff`` [m] along the normal, z = −normal.

    Raises:
        InputError: a grid point falls outside the fitted cloud's extent (the fit would
            extrapolate there).
    """
    xy = np.asarray(grid_xy, dtype=float).reshape(-1, 2)
    top = np.column_stack([xy, np.zeros(len(xy))])
    proj = fit.project(top)
    if not np.all(proj.inside):
        bad = int(np.flatnonzero(~proj.inside)[0])
        raise InputError(f"grid point {bad} at ({xy[bad, 0]:.3f}, {xy[bad, 1]:.3f}) m lies "
                         "outside the scanned cloud", param="cloud")  # fmt: skip
    return surface_frames(proj.points, proj.normals, standoff, row_direction)

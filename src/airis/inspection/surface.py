"""Surface reconstruction of a local scan area, paper 02 (Engemann et al., Sec. 2.3.1,
Fig. 7): voxel down-sampling and a B-spline surface fit.

The paper down-samples the camera's cloud and fits a B-spline surface with PCL [40];
here, with numpy and scipy:

1. **Down-sampling**: one point per ``voxel`` cube (the centroid,
   :func:`airis.core.pointcloud.voxel_downsample`).
2. **Fit frame**: the principal axes of the down-sampled points: origin at their
   centroid, w along the smallest axis (turned to the side of ``up``, towards the
   camera), u along the mesh's x axis projected into the fitted plane, v = w × u. The
   surface is a height field w = f(u, v) in that frame.
3. **Fit**: a least-squares bicubic tensor-product B-spline
   (``scipy.interpolate.LSQBivariateSpline``) with interior knots about every
   ``knot_spacing`` (10 cm) in u and v; the knot spacing is the smoothing: the spline has
   far fewer coefficients than there are points, so the range noise averages out
   (our choice of PCL's control-point grid and smoothness weight).

:class:`SurfaceFit` evaluates points, the partial derivatives f_u, f_v and unit normals
n ∝ (−f_u, −f_v, 1) (rotated to the mesh frame), and projects points onto the surface
along a direction (Newton's method on the line-surface intersection).

Example:
    >>> rng = np.random.default_rng(0)
    >>> p = np.column_stack([rng.uniform(0, 0.5, (2000, 2)), np.zeros(2000)])
    >>> p[:, 2] = 0.8 + 0.1 * p[:, 0] ** 2
    >>> fit = fit_surface(p)
    >>> s, n = fit.project(np.array([[0.25, 0.25, 1.0]]))[:2]
    >>> round(float(s[0, 2]), 5), round(float(n[0, 0]), 4)
    (0.80625, -0.0499)
"""

from __future__ import annotations

import logging
import math
import warnings
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from scipy.interpolate import LSQBivariateSpline

from airis.core.checks import require_finite
from airis.core.pointcloud import voxel_downsample
from airis.errors import InputError

__all__ = ["Projection", "SurfaceFit", "fit_frame", "fit_surface"]

logger = logging.getLogger(__name__)

_MIN_POINTS = 16  # (kx + 1)(ky + 1) of a bicubic patch


class Projection(NamedTuple):
    """Points projected onto a fitted surface.

    Attributes:
        points: (N, 3) surface points in the mesh frame [m].
        normals: (N, 3) unit normals (the fit frame's +w side) in the mesh frame.
        uv: (N, 2) surface parameters [m] in the fit frame.
        inside: (N,) whether uv lies within the fitted data's bounds.
    """

    points: np.ndarray
    normals: np.ndarray
    uv: np.ndarray
    inside: np.ndarray


@dataclass(frozen=True, eq=False)
class SurfaceFit:
    """A B-spline height field w = f(u, v) in a fit frame.

    Attributes:
        T_mesh_fit: the fit frame in the mesh frame (4, 4).
        spline: the scipy spline of f.
        lower: (u, v) lower bounds of the data [m].
        upper: (u, v) upper bounds [m].
        n_points: points after down-sampling.
        rms: root-mean-square residual of the fit on them [m].
    """

    T_mesh_fit: np.ndarray
    spline: LSQBivariateSpline
    lower: np.ndarray
    upper: np.ndarray
    n_points: int
    rms: float

    def height(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """f(u, v) [m]."""
        return self.spline.ev(np.asarray(u, float), np.asarray(v, float))

    def derivatives(self, u: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The partial derivatives (f_u, f_v) at (u, v)."""
        u, v = np.asarray(u, float), np.asarray(v, float)
        return self.spline.ev(u, v, dx=1), self.spline.ev(u, v, dy=1)

    def point(self, uv: np.ndarray) -> np.ndarray:
        """Surface points (N, 3) in the mesh frame at parameters uv (N, 2) [m]."""
        uv = np.asarray(uv, dtype=float).reshape(-1, 2)
        local = np.column_stack([uv, self.height(uv[:, 0], uv[:, 1])])
        return local @ self.T_mesh_fit[:3, :3].T + self.T_mesh_fit[:3, 3]

    def normal(self, uv: np.ndarray) -> np.ndarray:
        """Unit normals (N, 3) in the mesh frame at uv (N, 2): ∝ (−f_u, −f_v, 1) in the fit
        frame."""
        uv = np.asarray(uv, dtype=float).reshape(-1, 2)
        fu, fv = self.derivatives(uv[:, 0], uv[:, 1])
        n = np.column_stack([-fu, -fv, np.ones(len(uv))])
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        return n @ self.T_mesh_fit[:3, :3].T

    def project(self, points: np.ndarray, direction=(0.0, 0.0, -1.0),
                iterations: int = 12) -> Projection:  # fmt: skip
        """Intersect the lines ``p + t·direction`` (mesh frame) with the surface.

        Args:
            points: (N, 3) points [m] (a grid point's height does not matter for a
                direction along the fit frame's w axis).
            direction: line direction in the mesh frame (default straight down).
            iterations: Newton steps on t.
        """
        p = np.asarray(points, dtype=float).reshape(-1, 3)
        r, o = self.T_mesh_fit[:3, :3], self.T_mesh_fit[:3, 3]
        d = np.asarray(direction, dtype=float)
        d = r.T @ (d / np.linalg.norm(d))
        q0 = (p - o) @ r
        if abs(d[2]) < 1e-6:
            raise InputError("projection direction lies in the fitted surface's plane",
                             param="direction")  # fmt: skip
        t = (self.height(q0[:, 0], q0[:, 1]) - q0[:, 2]) / d[2]
        for _ in range(iterations):
            q = q0 + t[:, None] * d
            g = q[:, 2] - self.height(q[:, 0], q[:, 1])
            fu, fv = self.derivatives(q[:, 0], q[:, 1])
            dg = d[2] - fu * d[0] - fv * d[1]
            step = g / np.where(np.abs(dg) > 1e-9, dg, 1e-9)
            t -= step
            if np.all(np.abs(step) < 1e-12):
                break
        uv = (q0 + t[:, None] * d)[:, :2]
        inside = np.all((uv >= self.lower - 1e-9) & (uv <= self.upper + 1e-9), axis=1)
        return Projection(self.point(uv), self.normal(uv), uv, inside)


def fit_frame(points: np.ndarray, up=(0.0, 0.0, 1.0)) -> np.ndarray:
    """The principal-axes frame (4, 4) of points (N, 3): w = smallest axis on the side of
    ``up``, u = the mesh x axis in the plane (y if x is nearly normal to it)."""
    p = np.asarray(points, dtype=float)
    c = p.mean(axis=0)
    _, vecs = np.linalg.eigh(np.cov((p - c).T))
    w = vecs[:, 0]
    if w @ np.asarray(up, float) < 0.0:
        w = -w
    ref = np.array([1.0, 0.0, 0.0]) if abs(w[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = ref - (ref @ w) * w
    u /= np.linalg.norm(u)
    t = np.eye(4)
    t[:3, :3] = np.column_stack([u, np.cross(w, u), w])
    t[:3, 3] = c
    return t


def _knots(lo: float, hi: float, spacing: float) -> np.ndarray:
    n = max(round((hi - lo) / spacing), 1)
    return np.linspace(lo, hi, n + 1)[1:-1]


def fit_surface(points: np.ndarray, *, voxel: float = 0.01, knot_spacing: float = 0.1,
                up=(0.0, 0.0, 1.0)) -> SurfaceFit:  # fmt: skip
    """Sec. 2.3.1: down-sample a cloud and fit the B-spline surface.

    Args:
        points: (N, 3) cloud in the mesh frame [m].
        voxel: down-sampling voxel edge [m] (0: none).
        knot_spacing: interior knot spacing of the spline [m].
        up: the side the normals point to (towards the camera).

    Raises:
        InputError: fewer than 16 points after down-sampling, or a degenerate
            (collinear) cloud.
    """
    knot_spacing = require_finite("knot_spacing", knot_spacing, lo=1e-3)
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    p = p[np.all(np.isfinite(p), axis=1)]
    if voxel > 0.0 and len(p):
        p = voxel_downsample(p, voxel)
    if len(p) < _MIN_POINTS:
        raise InputError(f"too few cloud points for a surface fit ({len(p)} < {_MIN_POINTS})",
                         param="cloud")  # fmt: skip
    t = fit_frame(p, up)
    q = (p - t[:3, 3]) @ t[:3, :3]
    lo, hi = q[:, :2].min(axis=0), q[:, :2].max(axis=0)
    if np.any(hi - lo < 1e-6):
        raise InputError("the cloud is degenerate (collinear points)", param="cloud")
    spacing = knot_spacing
    spline = None
    for _ in range(6):  # coarser knots until the least-squares system is well posed
        tx, ty = _knots(lo[0], hi[0], spacing), _knots(lo[1], hi[1], spacing)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            try:
                spline = LSQBivariateSpline(q[:, 0], q[:, 1], q[:, 2], tx, ty, kx=3, ky=3,
                                            bbox=[lo[0], hi[0], lo[1], hi[1]])  # fmt: skip
                break
            except (UserWarning, RuntimeWarning, ValueError) as exc:
                logger.debug("B-spline fit with knots every %.3f m failed: %s", spacing, exc)
                spacing *= 1.6
    if spline is None:
        raise InputError("the B-spline surface fit failed (too sparse a cloud)", param="cloud")
    res = spline.ev(q[:, 0], q[:, 1]) - q[:, 2]
    rms = float(math.sqrt(np.mean(res * res)))
    logger.debug("surface fit: %d points, knots every %.3f m, rms %.2e m", len(p), spacing, rms)
    return SurfaceFit(t, spline, lo, hi, len(p), rms)

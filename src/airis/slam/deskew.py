"""Motion compensation (deskew) of a lidar sweep (paper Sec. 3.4, IMU-based deskew).

Each point of a skewed sweep is measured in the sensor frame of its own firing instant t.
Given the sensor motion as ``T_ref_sensor(t)`` (the sensor pose at t in the sensor frame at
the reference time, e.g. from IMU propagation, Eq. 2), the deskewed point is

    p_ref = T_ref_sensor(t) @ p_sensor(t).

The motion is evaluated on ``n_slices + 1`` evenly spaced times spanning the sweep and
interpolated per point (translation linearly, rotation to second order inside a slice, which
equals slerp to < 1e-6 rad at walking rates), as LIO-SAM does with its IMU queue;
``n_slices=None`` evaluates it at every point's time (exact).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.spatial.transform import Rotation

from airis.errors import InputError

__all__ = ["deskew", "transform"]


def transform(points: np.ndarray, T: np.ndarray) -> np.ndarray:
    """Apply a 4x4 pose (or a stack (N, 4, 4), one per point) to (N, 3) points."""
    p = np.asarray(points, dtype=np.float64)
    T = np.asarray(T, dtype=np.float64)
    if T.ndim == 2:
        return p @ T[:3, :3].T + T[:3, 3]
    return np.einsum("nij,nj->ni", T[:, :3, :3], p) + T[:, :3, 3]


def _xyz(points) -> np.ndarray:
    if getattr(points, "dtype", None) is not None and points.dtype.names is not None:
        return np.stack([points["x"], points["y"], points["z"]], axis=-1).astype(np.float64)
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 3:
        raise InputError(f"points must be (N, 3) or structured, got shape {p.shape}")
    return p


def deskew(
    points,
    times,
    motion: Callable[[np.ndarray], np.ndarray],
    n_slices: int | None = 20,
) -> np.ndarray:
    """Express a skewed sweep in the sensor frame at the reference time.

    Args:
        points: structured array with x, y, z (``POINT_DTYPE``) or (N, 3) float, each point
            in the sensor frame at its own time.
        times: (N,) point times [s], on whatever clock ``motion`` takes (absolute or relative).
        motion: ``motion(t (K,)) -> (K, 4, 4)`` ``T_ref_sensor(t)``.
        n_slices: number of interpolation intervals spanning ``[min(times), max(times)]``;
            None evaluates ``motion`` at every point (exact, slower).

    Returns:
        (N, 3) float64 points in the reference sensor frame.
    """
    p = _xyz(points)
    t = np.asarray(times, dtype=np.float64).reshape(-1)
    if t.size != p.shape[0]:
        raise InputError(f"times has {t.size} entries for {p.shape[0]} points", param="times")
    if p.shape[0] == 0:
        return p.copy()
    if not np.all(np.isfinite(t)):
        raise InputError("point times must be finite", param="times")
    if n_slices is None:
        return transform(p, np.asarray(motion(t), dtype=np.float64))
    if int(n_slices) < 1:
        raise InputError("n_slices must be >= 1", param="n_slices")
    n = int(n_slices)
    t0, t1 = float(t.min()), float(t.max())
    if t1 <= t0:
        return transform(p, np.asarray(motion(np.array([t0])), dtype=np.float64)[0])
    knots = np.linspace(t0, t1, n + 1)
    T = np.asarray(motion(knots), dtype=np.float64)
    if T.shape != (n + 1, 4, 4):
        raise ValueError(f"motion returned shape {T.shape}, expected {(n + 1, 4, 4)}")
    # slice of each point and its fraction in it
    u = (t - t0) / (t1 - t0) * n
    k = np.minimum(u.astype(np.int64), n - 1)
    f = u - k
    # rotation across each slice as a rotation vector; inside a slice the rotation is
    # R_k Exp(a), a = f w_k, to second order R_k (I + [a]x + [a]x² / 2): the slice's angle
    # is a few mrad, so the error |a|³ / 6 is far below 1e-6 rad; the per-point work is two
    # cross products
    R = T[:, :3, :3]
    w = Rotation.from_matrix(np.einsum("kji,kjl->kil", R[:-1], R[1:])).as_rotvec()
    a = w[k] * f[:, None]
    ap = np.cross(a, p)
    q = p + ap + 0.5 * np.cross(a, ap)
    rotated = np.einsum("nij,nj->ni", R[k], q)
    trans = T[k, :3, 3] * (1.0 - f)[:, None] + T[k + 1, :3, 3] * f[:, None]
    return rotated + trans

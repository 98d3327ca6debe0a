"""A spinning multi-beam lidar (VLP-16 per ERRATA 05) simulated against any ray caster.

**Geometry.** Ring k has elevation ``elevations_deg[k]`` (VLP-16: −15 + 2k°, k = 0..15,
ERRATA: the paper's "15°" vertical resolution is a typo). Column c of a sweep stamped
``stamp`` fires all rings at t_c = stamp + c / (columns · rate_hz) (1800 columns, 0.2° at
10 Hz, ERRATA: not the paper's 0.4°) at azimuth 2π c / columns, counter-clockwise from +x.
Every column is cast from the lidar pose at its own firing instant, and every return is
given in the lidar frame of that instant (a skewed sweep, as a real sensor delivers it):
p = r · (cos e cos a, cos e sin a, sin e).

**Returns.** A ray's measured range is r = d + N(0, σ) along the beam (σ 0.015 m). A ray
returns nothing when it misses, with probability ``dropout`` (1 %), when the incidence
angle between the beam and the surface normal exceeds ``max_incidence_deg`` (85°), or when
r falls outside [min_range, max_range] (0.4–100 m). Intensity is a Lambertian return with
an inverse-range fall-off beyond ``intensity_ref_range``:
I = intensity_scale · cos(incidence) / max(1, r / intensity_ref_range) (≤ 100).

**Points.** ``POINT_DTYPE`` fields x y z intensity ring time, ``time`` = t_c − stamp; the
points are in firing order (column-major: column 0 rings 0..15, column 1, ...).

**Ray casters** are duck-typed (:class:`RayCaster`): ``cast(origins (N, 3), directions
(N, 3) unit, times (N,) | None, max_range) -> hits`` with ``hits.distance`` (N,) (inf on a
miss) and ``hits.normal`` (N, 3) (unit, facing the ray origin).
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from airis.core.checks import require_finite, require_int
from airis.core.pointcloud import POINT_DTYPE
from airis.errors import InputError

__all__ = [
    "POINT_DTYPE",
    "VLP16_ELEVATIONS_DEG",
    "LidarModel",
    "RayCaster",
    "Sweep",
    "column_times",
    "ring_and_column",
    "simulate_sweep",
]


#: VLP-16 ring elevations, ring k at −15 + 2k degrees (ERRATA 05)
VLP16_ELEVATIONS_DEG: tuple[float, ...] = tuple(-15.0 + 2.0 * k for k in range(16))


class RayCaster(Protocol):
    """What :func:`simulate_sweep` needs of a ray caster (``airis.core.raycast.RayCaster``)."""

    def cast(
        self,
        origins: np.ndarray,
        directions: np.ndarray,
        times: np.ndarray | None,
        max_range: float,
    ) -> Any:
        """Hits with ``distance`` (N,) (inf on a miss) and ``normal`` (N, 3) facing the origin."""
        ...


@dataclass(frozen=True)
class LidarModel:
    """A spinning lidar's beams, timing and return model (defaults: a Velodyne VLP-16).

    Attributes:
        rings: number of beams.
        elevations_deg: elevation of each ring, strictly increasing (rings,) [deg].
        columns: firings per revolution.
        rate_hz: revolutions per second [Hz].
        min_range: shortest return [m].
        max_range: longest return [m].
        range_sigma: range noise std along the beam [m].
        dropout: probability that a ray returns nothing [-].
        max_incidence_deg: no return past this angle between beam and surface normal [deg].
        intensity_scale: intensity of a head-on return within ``intensity_ref_range`` [-].
        intensity_ref_range: range beyond which intensity falls off as 1/r [m].
    """

    rings: int = 16
    elevations_deg: tuple[float, ...] = VLP16_ELEVATIONS_DEG
    columns: int = 1800
    rate_hz: float = 10.0
    min_range: float = 0.4
    max_range: float = 100.0
    range_sigma: float = 0.015
    dropout: float = 0.01
    max_incidence_deg: float = 85.0
    intensity_scale: float = 100.0
    intensity_ref_range: float = 10.0

    def __post_init__(self) -> None:
        require_int("lidar.rings", self.rings, lo=1, hi=65535)
        elev = tuple(
            require_finite("lidar.elevations_deg", e, lo=-90.0, hi=90.0)
            for e in self.elevations_deg
        )
        object.__setattr__(self, "elevations_deg", elev)
        if len(elev) != self.rings:
            raise InputError(
                f"needs {self.rings} values (one per ring), got {len(elev)}",
                param="lidar.elevations_deg",
            )
        if any(b <= a for a, b in itertools.pairwise(elev)):
            raise InputError("must be strictly increasing", param="lidar.elevations_deg")
        require_int("lidar.columns", self.columns, lo=1)
        require_finite("lidar.rate_hz", self.rate_hz, lo=0.0, lo_open=True)
        require_finite("lidar.min_range", self.min_range, lo=0.0)
        require_finite("lidar.max_range", self.max_range, lo=self.min_range, lo_open=True)
        require_finite("lidar.range_sigma", self.range_sigma, lo=0.0)
        require_finite("lidar.dropout", self.dropout, lo=0.0, hi=1.0)
        require_finite("lidar.max_incidence_deg", self.max_incidence_deg, lo=0.0, hi=90.0)
        require_finite("lidar.intensity_scale", self.intensity_scale, lo=0.0)
        require_finite("lidar.intensity_ref_range", self.intensity_ref_range, lo=0.0, lo_open=True)

    @property
    def column_dt(self) -> float:
        """Time between two columns [s]."""
        return 1.0 / (self.columns * self.rate_hz)

    @property
    def sweep_duration(self) -> float:
        """Time of one revolution [s]."""
        return 1.0 / self.rate_hz

    @property
    def n_rays(self) -> int:
        """Rays per sweep."""
        return self.rings * self.columns

    def directions(self) -> np.ndarray:
        """Unit beam directions in the lidar frame (columns, rings, 3), read-only."""
        return _directions(self.rings, self.elevations_deg, self.columns)


@functools.lru_cache(maxsize=8)
def _directions(rings: int, elevations_deg: tuple[float, ...], columns: int) -> np.ndarray:
    el = np.radians(np.asarray(elevations_deg, dtype=float))
    az = 2.0 * np.pi * np.arange(columns) / columns
    ce, se = np.cos(el), np.sin(el)
    d = np.empty((columns, rings, 3))
    d[..., 0] = np.cos(az)[:, None] * ce
    d[..., 1] = np.sin(az)[:, None] * ce
    d[..., 2] = se
    d.setflags(write=False)
    return d


@functools.lru_cache(maxsize=8)
def _ray_fields(rings: int, columns: int, column_dt: float) -> tuple[np.ndarray, np.ndarray]:
    # ring index and firing time after the stamp of every ray, in firing order
    ring = np.tile(np.arange(rings, dtype=np.uint16), columns)
    time = np.repeat(np.arange(columns) * column_dt, rings).astype(np.float32)
    ring.setflags(write=False)
    time.setflags(write=False)
    return ring, time


@dataclass(frozen=True, eq=False)
class Sweep:
    """One lidar revolution.

    Attributes:
        topic: source topic, e.g. ``/lidar_201/points``.
        stamp: time of column 0 [s].
        points: ``POINT_DTYPE`` records in the lidar frame at each point's firing instant.
        arrival: when the sweep reaches the consumer [s]; ``None`` means ``stamp``.
    """

    topic: str
    stamp: float
    points: np.ndarray
    arrival: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "stamp", float(self.stamp))
        if self.arrival is None:
            object.__setattr__(self, "arrival", self.stamp)
        else:
            object.__setattr__(self, "arrival", float(self.arrival))

    def with_arrival(self, arrival: float) -> Sweep:
        """The same sweep arriving at ``arrival`` [s]."""
        return dataclasses.replace(self, arrival=arrival)


def column_times(stamp: float, model: LidarModel) -> np.ndarray:
    """Firing times of all columns of the sweep stamped ``stamp`` (columns,) [s]."""
    return stamp + np.arange(model.columns) * model.column_dt


def _poses(T_world_lidar_at: Callable, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    out = T_world_lidar_at(times)
    if isinstance(out, tuple):
        R, p = out
        R = np.asarray(R, dtype=float)
        p = np.asarray(p, dtype=float)
    else:
        T = np.asarray(out, dtype=float)
        R, p = T[..., :3, :3], T[..., :3, 3]
    n = times.shape[0]
    if R.shape != (n, 3, 3) or p.shape != (n, 3):
        raise ValueError(f"the pose callable must return ({n}, 4, 4) or ((n, 3, 3), (n, 3))")
    return R, p


def simulate_sweep(
    caster: RayCaster,
    T_world_lidar_at: Callable[[np.ndarray], Any],
    stamp: float,
    model: LidarModel,
    rng: np.random.Generator | None,
    topic: str = "",
    *,
    T_body_lidar: np.ndarray | None = None,
    noise: bool = True,
) -> Sweep:
    """Simulate one revolution fired from the moving sensor.

    Args:
        caster: the scene's ray caster (:class:`RayCaster`).
        T_world_lidar_at: times (N,) [s] → poses (N, 4, 4) or (R (N, 3, 3), p (N, 3)),
            e.g. :meth:`airis.core.pose_spline.PoseSpline.matrices`; evaluated once per
            column.
        stamp: time of column 0 [s].
        model: beams, timing and return model.
        rng: generator for range noise and dropout (may be None when ``noise`` is
            False).
        topic: topic of the sweep.
        T_body_lidar: when given (4, 4), the callable gives the body (e.g. L1) pose and
            the lidar sits at ``T_body_lidar`` on it (e.g. ``T_L1_L2``, Eq. 5–6).
        noise: range noise and dropout (False: exact ranges, every valid hit returns).

    Returns:
        The sweep; points in the lidar frame of each point's firing instant.

    Raises:
        ValueError: ``noise`` without ``rng``, or a pose callable of the wrong shape.
    """
    times = column_times(stamp, model)
    R, p = _poses(T_world_lidar_at, times)
    if T_body_lidar is not None:
        T_bl = np.asarray(T_body_lidar, dtype=float)
        p = p + R @ T_bl[:3, 3]
        R = R @ T_bl[:3, :3]
    d_local = model.directions()  # (columns, rings, 3)
    rings = model.rings
    # rays from the pose of each column's firing instant (skew)
    dirs = np.matmul(d_local, R.transpose(0, 2, 1)).reshape(-1, 3)
    origins = np.repeat(p, rings, axis=0)
    ray_times = np.repeat(times, rings)
    hits = caster.cast(origins, dirs, ray_times, model.max_range)
    dist = np.asarray(hits.distance, dtype=float)
    normal = np.asarray(hits.normal, dtype=float)
    n = dist.shape[0]
    # returns: noise along the beam, dropout, incidence and range cuts
    if noise:
        if rng is None:
            raise ValueError("a noisy sweep needs a seeded rng")
        r = dist + model.range_sigma * rng.standard_normal(n)
        keep = rng.random(n) >= model.dropout
    else:
        r = dist
        keep = np.ones(n, dtype=bool)
    with np.errstate(invalid="ignore"):
        cos_inc = -np.einsum("ij,ij->i", dirs, normal)
        # (a miss has r = inf and fails the range test)
        keep &= cos_inc >= math.cos(math.radians(model.max_incidence_deg))
        keep &= r >= model.min_range
        keep &= r <= model.max_range
    idx = np.flatnonzero(keep)
    r_k = r[idx]
    pts = np.empty(idx.size, dtype=POINT_DTYPE)
    # the point in the lidar frame of its own firing instant: r · beam direction
    xyz = d_local.reshape(-1, 3)[idx] * r_k[:, None]
    pts["x"] = xyz[:, 0]
    pts["y"] = xyz[:, 1]
    pts["z"] = xyz[:, 2]
    pts["intensity"] = (
        model.intensity_scale * cos_inc[idx] / np.maximum(1.0, r_k / model.intensity_ref_range)
    )
    ring_of_ray, time_of_ray = _ray_fields(rings, model.columns, model.column_dt)
    pts["ring"] = ring_of_ray[idx]
    pts["time"] = time_of_ray[idx]
    return Sweep(topic, stamp, pts)


def ring_and_column(
    points: np.ndarray, model: LidarModel | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Range-image row and column of points given in the lidar frame.

    For clouds without a ``ring`` field: the ring is the nearest of the model's
    elevations to the point's elevation, the column round(azimuth / (2π / columns)) mod
    columns (azimuth counter-clockwise from +x).

    Args:
        points: ``POINT_DTYPE``-like records with x y z, or an (N, 3) array [m].
        model: the lidar (default: VLP-16).

    Returns:
        ring (N,) uint16 and column (N,) int64.
    """
    model = LidarModel() if model is None else model
    if points.dtype.names is not None:
        x = points["x"].astype(float)
        y = points["y"].astype(float)
        z = points["z"].astype(float)
    else:
        pts = np.asarray(points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 3:
            raise ValueError(f"points must have shape (N, 3), got {pts.shape}")
        x, y, z = pts[:, 0], pts[:, 1], pts[:, 2]
    el = np.degrees(np.arctan2(z, np.hypot(x, y)))
    elev = np.asarray(model.elevations_deg)
    mid = 0.5 * (elev[1:] + elev[:-1])
    ring = np.searchsorted(mid, el).astype(np.uint16)
    step = 2.0 * np.pi / model.columns
    col = np.rint(np.arctan2(y, x) / step).astype(np.int64) % model.columns
    return ring, col

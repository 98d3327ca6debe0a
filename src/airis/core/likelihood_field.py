"""The likelihood-field laser model of ROS ``amcl`` for paper 03 (Ribeiro et al., CHARMIE):
the sensor model of the AMCL localisation the robot runs on its omni base (issue 14, item 5).

The field holds, per map cell, the distance ``d`` [m] from the cell's centre to the nearest
occupied cell's centre (occupancy >= 65, map_saver's occupied threshold; unknown cells are
not obstacles), capped at ``max_dist`` (ROS ``laser_likelihood_max_dist``, 2.0 m): ROS's
``map_update_cspace`` grows it by brushfire, here it is the exact
``scipy.ndimage.distance_transform_edt``.

For a particle pose, every used beam ``(r, a)`` ends at the map-frame point
``T_map_base · T_base_laser · r (cos a, sin a)``; with ``d`` the field at the endpoint's
cell (``max_dist`` outside the map) the beam's probability is

    p = z_hit · exp(−d² / (2 σ_hit²)) + z_rand / range_max                      (ROS amcl)

and the scan's weight combines the beams:

* ``combine="ros"`` (default): ROS's ad-hoc cube sum, ``w = 1 + Σ p³`` (the ``1`` is
  ROS's starting value of the sum; :meth:`LikelihoodField.log_likelihood` returns
  ``log w``);
* ``combine="product"``: the textbook independent-beam product, ``log w = Σ log p``.

Beams follow ROS's rules: of ``N`` beams every ``step = max(1, (N − 1) // (max_beams − 1))``-th
is used, starting at beam 0 (so up to ``max_beams + 1`` beams, as ROS); of those, a non-finite
range, one ``>= range_max`` (ROS's max-range readings, which this model skips) or one
``<= range_min`` (ROS maps these to ``range_max``, hence also skipped) contributes nothing.
(ROS skips a reading of exactly ``range_max`` too, which the URG-04LX scan log of issue 14
counts as a return: a measure-zero difference, kept as ROS has it.)
Paper 03 gives no sensor-model equations (ERRATA 03 lists no choice here): the model and its
defaults are ROS ``amcl``'s (``laser_sigma_hit`` 0.2, ``laser_z_hit`` 0.95,
``laser_z_rand`` 0.05) with the URG-04LX's 5.6 m range.

Example:
    >>> import numpy as np
    >>> from airis.core.occupancy_grid import grid_from_rectangles
    >>> g = grid_from_rectangles((4.0, 4.0), 0.1, [(3.0, 0.0, 3.1, 4.0)])
    >>> lf = LikelihoodField.from_grid(g)
    >>> round(float(lf.distance_at(np.array([[2.05, 2.05]]))[0]), 3)
    1.0
    >>> poses = np.array([[2.0, 2.0, 0.0], [1.5, 2.0, 0.0]])
    >>> ll = lf.log_likelihood(poses, np.array([1.05]), np.array([0.0]))
    >>> bool(ll[0] > ll[1])
    True
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numba import njit
from scipy.ndimage import distance_transform_edt

from airis.core.checks import require_choice, require_finite, require_int
from airis.core.occupancy_grid import OccupancyGrid
from airis.errors import InputError

__all__ = ["COMBINES", "OCCUPIED_MIN", "LikelihoodField", "beam_indices"]

#: occupancy values at or above this are obstacles (map_saver's occupied threshold, 0.65)
OCCUPIED_MIN = 65
COMBINES = ("ros", "product")


def beam_indices(n_beams: int, max_beams: int) -> np.ndarray:
    """The beams ROS amcl uses of a scan of ``n_beams``: every ``step``-th from beam 0, with
    ``step = max(1, (n_beams − 1) // (max_beams − 1))`` (integer division, as ROS).

    Example:
        >>> beam_indices(667, 60)[:3].tolist(), len(beam_indices(667, 60))
        ([0, 11, 22], 61)
    """
    max_beams = require_int("max_beams", max_beams, lo=2)
    step = max(1, (int(n_beams) - 1) // (max_beams - 1))
    return np.arange(0, int(n_beams), step)


@njit(cache=True)
def _log_likelihood_kernel(
    poses, off, ranges, cos_a, sin_a, table, outside, ox, oy, res, cube, out
):
    """out[m] = log(1 + Σ table) (cube) or Σ table (product) over the beams' endpoint cells,
    ``table`` holding p³ or log p per cell (``outside`` off the map)."""
    h, w = table.shape
    n = ranges.shape[0]
    inv = 1.0 / res
    for m in range(poses.shape[0]):
        c, s = math.cos(poses[m, 2]), math.sin(poses[m, 2])
        lx = poses[m, 0] + c * off[0] - s * off[1] - ox
        ly = poses[m, 1] + s * off[0] + c * off[1] - oy
        cl, sl = math.cos(poses[m, 2] + off[2]), math.sin(poses[m, 2] + off[2])
        acc = 1.0 if cube else 0.0
        for k in range(n):
            ca = cl * cos_a[k] - sl * sin_a[k]  # cos(yaw_laser + a_k)
            sa = sl * cos_a[k] + cl * sin_a[k]
            fx = math.floor((lx + ranges[k] * ca) * inv)
            fy = math.floor((ly + ranges[k] * sa) * inv)
            if fx < 0 or fy < 0 or fx >= w or fy >= h:
                acc += outside
            else:
                acc += table[int(fy), int(fx)]
        out[m] = math.log(acc) if cube else acc


@dataclass(frozen=True)
class LikelihoodField:
    """The distance field of a map and the ROS likelihood-field beam model.

    Attributes:
        distance: (H, W) float64 distance [m] from each cell's centre to the nearest
            occupied cell's centre, capped at ``max_dist``; rows y-up like the grid.
        resolution: [m/cell].
        origin: (x, y, yaw) of cell (0, 0)'s lower-left corner [m, m, rad].
        max_dist: cap of the field and the value outside the map [m].
        sigma_hit: σ of the hit Gaussian [m].
        z_hit: weight of the hit term.
        z_rand: weight of the uniform term (divided by ``range_max``).
        range_max: ranges at or beyond are max-range readings, skipped [m].
        range_min: ranges below are no returns, skipped [m].
    """

    distance: np.ndarray
    resolution: float
    origin: tuple[float, float, float]
    max_dist: float = 2.0
    sigma_hit: float = 0.2
    z_hit: float = 0.95
    z_rand: float = 0.05
    range_max: float = 5.6
    range_min: float = 0.02

    def __post_init__(self):
        d = np.ascontiguousarray(self.distance, dtype=np.float64)
        if d.ndim != 2 or d.size == 0:
            raise ValueError(f"distance must be a non-empty 2-D array, got shape {d.shape}")
        object.__setattr__(self, "distance", d)
        require_finite("resolution", self.resolution, lo=0.0, lo_open=True)
        require_finite("max_dist", self.max_dist, lo=0.0, lo_open=True)
        require_finite("sigma_hit", self.sigma_hit, lo=0.0, lo_open=True)
        require_finite("z_hit", self.z_hit, lo=0.0, hi=1.0)
        require_finite("z_rand", self.z_rand, lo=0.0, hi=1.0)
        require_finite("range_max", self.range_max, lo=0.0, lo_open=True)
        require_finite("range_min", self.range_min, lo=0.0, hi=self.range_max, hi_open=True)
        if self.z_hit + self.z_rand <= 0.0:
            raise InputError("must be > 0 together with z_rand", param="z_hit")
        object.__setattr__(self, "origin", tuple(float(v) for v in self.origin))
        # per-cell beam probability p(d) (ROS), cubed and logged once for the kernel
        p = self.beam_probability(d)
        object.__setattr__(self, "_p3", np.ascontiguousarray(p**3))
        object.__setattr__(self, "_logp", np.ascontiguousarray(np.log(p)))
        p_out = float(self.beam_probability(np.array(self.max_dist)))
        object.__setattr__(self, "_outside", (p_out**3, math.log(p_out)))

    @classmethod
    def from_grid(
        cls,
        grid: OccupancyGrid,
        *,
        max_dist: float = 2.0,
        sigma_hit: float = 0.2,
        z_hit: float = 0.95,
        z_rand: float = 0.05,
        range_max: float = 5.6,
        range_min: float = 0.02,
    ) -> LikelihoodField:
        """The field of ``grid``: Euclidean distance transform of its occupied cells
        (occupancy >= 65) in metres, capped at ``max_dist`` [m] (a map with no occupied
        cell is ``max_dist`` everywhere)."""
        max_dist = require_finite("max_dist", max_dist, lo=0.0, lo_open=True)
        occupied = grid.occupancy >= OCCUPIED_MIN
        if occupied.any():
            d = distance_transform_edt(~occupied) * grid.resolution
            d = np.minimum(d, max_dist)
        else:
            d = np.full(grid.shape, max_dist)
        return cls(
            d, grid.resolution, grid.origin, max_dist, sigma_hit, z_hit, z_rand, range_max,
            range_min,
        )  # fmt: skip

    def beam_probability(self, d: np.ndarray) -> np.ndarray:
        """p = z_hit · exp(−d² / (2 σ_hit²)) + z_rand / range_max for distances ``d`` [m]."""
        d = np.asarray(d, float)
        return self.z_hit * np.exp(-(d * d) / (2.0 * self.sigma_hit**2)) + (
            self.z_rand / self.range_max
        )

    def distance_at(self, xy: np.ndarray) -> np.ndarray:
        """The field at map-frame points ``xy`` (..., 2) [m]: the value of the cell holding
        each point, ``max_dist`` outside the map."""
        xy = np.asarray(xy, float)
        ij = np.floor((xy - np.asarray(self.origin[:2])) / self.resolution).astype(np.int64)
        h, w = self.distance.shape
        ix, iy = ij[..., 0], ij[..., 1]
        inside = (ix >= 0) & (ix < w) & (iy >= 0) & (iy < h)
        out = np.full(xy.shape[:-1], self.max_dist)
        out[inside] = self.distance[iy[inside], ix[inside]]
        return out

    def used_beams(
        self, ranges: np.ndarray, angles: np.ndarray, max_beams: int = 60
    ) -> tuple[np.ndarray, np.ndarray]:
        """The (ranges, angles) that enter the model: ROS's every-``step``-th beam
        (:func:`beam_indices`), less non-finite, ``>= range_max`` and ``<= range_min`` ones."""
        ranges = np.asarray(ranges, float).ravel()
        angles = np.asarray(angles, float).ravel()
        if ranges.shape != angles.shape:
            raise ValueError(f"ranges {ranges.shape} and angles {angles.shape} differ")
        idx = beam_indices(ranges.size, max_beams)
        r, a = ranges[idx], angles[idx]
        with np.errstate(invalid="ignore"):
            ok = np.isfinite(r) & np.isfinite(a) & (r < self.range_max) & (r > self.range_min)
        return np.ascontiguousarray(r[ok]), np.ascontiguousarray(a[ok])

    def log_likelihood(
        self,
        poses: np.ndarray,
        ranges: np.ndarray,
        angles: np.ndarray,
        *,
        max_beams: int = 60,
        sensor_offset: Sequence[float] = (0.0, 0.0, 0.0),
        combine: Literal["ros", "product"] = "ros",
    ) -> np.ndarray:
        """The log weight of each pose given one scan.

        Args:
            poses: (M, 3) base poses (x, y, yaw) in the map frame [m, m, rad].
            ranges: (N,) ranges [m]; non-finite or out of [range_min, range_max) is no return.
            angles: (N,) beam bearings in the laser frame [rad].
            max_beams: ROS ``laser_max_beams`` (>= 2).
            sensor_offset: T_base_laser as (x, y, yaw) [m, m, rad].
            combine: ``"ros"``: log(1 + Σ p³); ``"product"``: Σ log p.

        Returns:
            (M,) log weights (0 for ``"ros"`` or ``"product"`` when no beam is used).
        """
        combine = require_choice("combine", combine, COMBINES)
        poses = np.ascontiguousarray(np.asarray(poses, float).reshape(-1, 3))
        off = np.asarray(sensor_offset, float)
        if off.shape != (3,):
            raise ValueError(f"sensor_offset must be (x, y, yaw), got shape {off.shape}")
        r, a = self.used_beams(ranges, angles, max_beams)
        out = np.empty(poses.shape[0])
        cube = combine == "ros"
        _log_likelihood_kernel(
            poses, off, r, np.cos(a), np.sin(a), self._p3 if cube else self._logp,
            self._outside[0 if cube else 1], self.origin[0], self.origin[1], self.resolution,
            cube, out,
        )  # fmt: skip
        return out

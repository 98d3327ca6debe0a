"""A planar (2-D) lidar simulated over an occupancy grid: the Hokuyo URG-04LX-UG01 of
paper 03 (Ribeiro et al., CHARMIE, Sec. 2.3 sensors, Sec. 2.4 self-localisation (AMCL) and
obstacle detection within 1.50 m), as issue 14 specifies it: 240° field of view, 0.36°
steps, 0.02–5.6 m, ±30 mm up to 1 m then ±3 % of the range, 10 Hz. The paper gives no
sensor model; ERRATA 03 lists nothing about the lidar.

**Beams.** ``N = floor(fov / angle_step + 1e-9) + 1`` beams lie evenly from −fov/2 to
+fov/2 counter-clockwise, both ends included (``np.linspace``), so the spacing is
``fov / (N - 1)``, never finer than ``angle_step``: 240° at 0.36° gives N = 667 at
0.36036°. This is exactly the scan-log layout of issue 14 ("N beams evenly from −fov/2 to
+fov/2"); :meth:`LidarModel.with_beams` builds the model of a log with N columns. Beam
angles are in the sensor frame (relative to the pose's yaw), like ``LaserScan``. (The real
sensor has 683 steps of 360°/1024 over 240°: ``with_beams(683)`` if you want those.)

**Cast.** A beam from (x, y) along θ = yaw + angle returns the first distance s ≥ 0 at
which it touches an obstacle: an occupied cell (occupancy ≥ ``occupied_threshold``, 65 as
``map_saver``; unknown -1 is free unless ``unknown_is_obstacle``, and then the map's
outside is an obstacle too, otherwise it is empty space), found by exact grid traversal
(Amanatides–Woo DDA; each crossing t = (boundary − start) · (1/d) is computed afresh, so
no error accumulates) in a numba kernel, or a circle (x, y, radius) of ``circles`` (people, moving
obstacles), by the analytic ray–circle root. A sensor inside an occupied cell or a circle
sees s = 0 (below ``range_min``: no return). Cells are half-open, [i, i+1) in both axes:
a ray running exactly along a cell's lower (left) edge hits it, along its upper (right) edge
it does not, and a ray exactly through a corner passes between the diagonal cells.

**Returns (ERRATA-style choice: our reading of the datasheet).** The datasheet's "±30 mm"
and "±3 %" are accuracy bounds, not standard deviations. We take the bound
b(s) = ``accuracy_abs`` (0.03 m) for s ≤ ``accuracy_knee`` (1 m), else ``accuracy_rel`` · s
(3 %), continuous at 1 m, and draw the error e around the true range s as

* ``noise="gaussian"`` (default): e ~ N(0, σ²), σ = ``sigma_fraction`` · b(s) (0.5: the
  bound is 2σ, 95 % of the errors of an untruncated Gaussian), and with
  ``bound="truncate"`` (default) drawn from the Gaussian truncated to ±b (inverse CDF, no
  point mass), ``"clip"`` clipped to ±b, ``"none"`` unbounded;
* ``noise="uniform"``: e ~ U(−b, b) (the literal reading of "±");
* ``noise="none"``: e = 0.

Then, with probability ``dropout`` (0), a return is lost. The measured range r = s + e is
returned only when ``range_min ≤ r ≤ range_max``; every other beam, and every beam that
hits nothing within ``range_max`` (or nothing at all), reads ``np.inf`` (no return; the
scan log's rule: a non-finite range or one outside [0.02, 5.6] is no return). Noise and
dropout are applied only when an ``rng`` is given; without one a cast is exact. The whole
scan is cast from one pose (no sweep skew over the 0.1 s period).

Example:
    >>> from airis.core.occupancy_grid import grid_from_rectangles
    >>> model = LidarModel()
    >>> model.beams, round(math.degrees(model.angles()[0]), 6)
    (667, -120.0)
    >>> grid = grid_from_rectangles((4.0, 2.0), 0.05, [(3.0, 0.0, 4.0, 2.0)])
    >>> scan = cast(grid, (1.0, 1.0, 0.0), model)
    >>> float(scan.ranges[333]), bool(np.isinf(scan.ranges[0]))
    (2.0, True)
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Literal, NamedTuple

import numpy as np
from numba import njit
from numpy.typing import ArrayLike
from scipy.special import ndtr, ndtri

from airis.core.checks import require_choice, require_finite, require_int, require_size
from airis.errors import InputError

__all__ = [
    "LidarModel",
    "Scan",
    "cast",
    "cast_many",
    "occupied_mask",
    "scan_points",
]

NOISE_MODELS = ("gaussian", "uniform", "none")
BOUND_MODES = ("truncate", "clip", "none")
#: occupancy at or above which a cell is an obstacle (``map_saver``'s occupied threshold)
OCCUPIED_THRESHOLD = 65
#: the most beams one model may have, and the most ranges one cast_many call may return
_MAX_BEAMS = 1_000_000
_MAX_RANGES = 50_000_000


@dataclass(frozen=True)
class LidarModel:
    """A planar scanning lidar (Hokuyo URG-04LX-UG01 defaults, issue 14).

    Attributes:
        fov: field of view [rad], in (0, 2π]; beams from −fov/2 to +fov/2.
        angle_step: nominal angular step [rad]; N = floor(fov / angle_step + 1e-9) + 1.
        range_min: shortest return [m].
        range_max: longest return [m].
        noise: "gaussian", "uniform" or "none" (module docstring).
        sigma_fraction: Gaussian σ as a fraction of the accuracy bound b(s) [-].
        bound: what happens to a Gaussian error beyond ±b(s): "truncate" (redrawn from the
            truncated Gaussian), "clip" (set to ±b) or "none".
        accuracy_abs: accuracy bound up to ``accuracy_knee`` [m].
        accuracy_rel: accuracy bound beyond it, as a fraction of the range [-].
        accuracy_knee: range where the bound turns relative [m].
        rate_hz: scans per second [Hz].
        dropout: probability that a return is lost [-].
    """

    fov: float = math.radians(240.0)
    angle_step: float = math.radians(0.36)
    range_min: float = 0.02
    range_max: float = 5.6
    noise: Literal["gaussian", "uniform", "none"] = "gaussian"
    sigma_fraction: float = 0.5
    bound: Literal["truncate", "clip", "none"] = "truncate"
    accuracy_abs: float = 0.03
    accuracy_rel: float = 0.03
    accuracy_knee: float = 1.0
    rate_hz: float = 10.0
    dropout: float = 0.0

    def __post_init__(self) -> None:
        require_finite("lidar.fov", self.fov, lo=0.0, hi=2.0 * math.pi, lo_open=True)
        require_finite("lidar.angle_step", self.angle_step, lo=0.0, hi=self.fov, lo_open=True)
        require_size("lidar.angle_step", self.fov / self.angle_step, limit=_MAX_BEAMS, what="beams")
        require_finite("lidar.range_min", self.range_min, lo=0.0)
        require_finite("lidar.range_max", self.range_max, lo=self.range_min, lo_open=True)
        require_choice("lidar.noise", self.noise, NOISE_MODELS)
        require_finite("lidar.sigma_fraction", self.sigma_fraction, lo=0.0, lo_open=True)
        require_choice("lidar.bound", self.bound, BOUND_MODES)
        require_finite("lidar.accuracy_abs", self.accuracy_abs, lo=0.0)
        require_finite("lidar.accuracy_rel", self.accuracy_rel, lo=0.0)
        require_finite("lidar.accuracy_knee", self.accuracy_knee, lo=0.0)
        require_finite("lidar.rate_hz", self.rate_hz, lo=0.0, lo_open=True)
        require_finite("lidar.dropout", self.dropout, lo=0.0, hi=1.0)

    @property
    def beams(self) -> int:
        """N = floor(fov / angle_step + 1e-9) + 1 (667 for the defaults)."""
        return math.floor(self.fov / self.angle_step + 1e-9) + 1

    @property
    def angle_increment(self) -> float:
        """The actual spacing fov / (N - 1) [rad] (≥ ``angle_step``)."""
        return self.fov / (self.beams - 1)

    @property
    def period(self) -> float:
        """Time between two scans 1 / rate_hz [s]."""
        return 1.0 / self.rate_hz

    def angles(self) -> np.ndarray:
        """Beam angles (N,) [rad] in the sensor frame, −fov/2 first, counter-clockwise,
        +fov/2 last."""
        half = 0.5 * self.fov
        return np.linspace(-half, half, self.beams)

    def with_beams(self, n: int) -> LidarModel:
        """This model with exactly ``n`` beams over the same fov (a scan log's N columns)."""
        n = require_int("lidar.beams", n, lo=2, hi=_MAX_BEAMS)
        return dataclasses.replace(self, angle_step=self.fov / (n - 1))

    def accuracy(self, s: ArrayLike) -> np.ndarray:
        """The accuracy bound b(s) [m] at true ranges ``s`` [m]."""
        s = np.asarray(s, float)
        return np.where(s <= self.accuracy_knee, self.accuracy_abs, self.accuracy_rel * s)

    def sigma(self, s: ArrayLike) -> np.ndarray:
        """Standard deviation [m] of the range error at true ranges ``s`` [m] (before any
        truncation or clipping; b/√3 for uniform noise, 0 for none)."""
        b = self.accuracy(s)
        if self.noise == "gaussian":
            return self.sigma_fraction * b
        if self.noise == "uniform":
            return b / math.sqrt(3.0)
        return np.zeros_like(b)


class Scan(NamedTuple):
    """One planar scan.

    Attributes:
        ranges: (N,) measured ranges [m]; ``np.inf`` where there is no return.
        angles: (N,) beam angles [rad] in the sensor frame (relative to the pose's yaw).
    """

    ranges: np.ndarray
    angles: np.ndarray


def occupied_mask(
    grid, *, unknown_is_obstacle: bool = False, occupied_threshold: int = OCCUPIED_THRESHOLD
) -> np.ndarray:
    """The cells a beam stops at: (H, W) bool, rows y-up like the grid.

    Args:
        grid: an :class:`~airis.core.occupancy_grid.OccupancyGrid`.
        unknown_is_obstacle: whether unknown cells (-1) are obstacles.
        occupied_threshold: occupancy at or above which a cell is an obstacle (1..100).

    Returns:
        occupancy ≥ ``occupied_threshold`` (or -1 when ``unknown_is_obstacle``).
    """
    require_int("occupied_threshold", occupied_threshold, lo=1, hi=100)
    occ = np.asarray(grid.occupancy)
    mask = occ >= occupied_threshold
    if unknown_is_obstacle:
        mask |= occ < 0
    return np.ascontiguousarray(mask)


@njit(cache=True, inline="always")
def _grid_ray(mask, u0, v0, dx, dy, t_max, border_hit):
    """Distance in cells along unit (dx, dy) from (u0, v0) (cell units) to the first cell
    of ``mask``, inf beyond ``t_max`` cells (Amanatides–Woo)."""
    h, w = mask.shape
    ix = math.floor(u0)
    iy = math.floor(v0)
    if mask[iy, ix]:
        return 0.0
    inf = math.inf
    sx = 1 if dx > 0.0 else (-1 if dx < 0.0 else 0)
    sy = 1 if dy > 0.0 else (-1 if dy < 0.0 else 0)
    # parameter of the next vertical / horizontal cell boundary, from the start each time
    ix_dx = 1.0 / dx if sx != 0 else 0.0
    iy_dy = 1.0 / dy if sy != 0 else 0.0
    tx = ((ix + 1 if sx > 0 else ix) - u0) * ix_dx if sx != 0 else inf
    ty = ((iy + 1 if sy > 0 else iy) - v0) * iy_dy if sy != 0 else inf
    while True:
        if tx <= ty:
            t = tx
            if t > t_max:
                return inf
            ix += sx
            tx = ((ix + 1 if sx > 0 else ix) - u0) * ix_dx
        else:
            t = ty
            if t > t_max:
                return inf
            iy += sy
            ty = ((iy + 1 if sy > 0 else iy) - v0) * iy_dy
        if ix < 0 or ix >= w or iy < 0 or iy >= h:
            return t if border_hit else inf
        if mask[iy, ix]:
            return t


@njit(cache=True, inline="always")
def _circle_ray(x, y, dx, dy, cx, cy, r):
    """Distance along unit (dx, dy) from (x, y) to the circle's disc, inf on a miss; 0
    when the start is inside or on it."""
    fx = x - cx
    fy = y - cy
    c = fx * fx + fy * fy - r * r
    if c <= 0.0:
        return 0.0
    b = fx * dx + fy * dy
    if b >= 0.0:
        return math.inf  # the circle lies behind the start
    disc = b * b - c
    if disc < 0.0:
        return math.inf
    return c / (-b + math.sqrt(disc))  # the nearer root, cancellation-free


@njit(cache=True, boundscheck=False)
def _cast_kernel(mask, ox, oy, res, poses, angles, circles, range_max, border_hit, out):
    t_max = range_max / res
    for m in range(poses.shape[0]):
        x = poses[m, 0]
        y = poses[m, 1]
        yaw = poses[m, 2]
        u0 = (x - ox) / res
        v0 = (y - oy) / res
        for k in range(angles.shape[0]):
            th = yaw + angles[k]
            dx = math.cos(th)
            dy = math.sin(th)
            s = _grid_ray(mask, u0, v0, dx, dy, t_max, border_hit) * res
            for j in range(circles.shape[0]):
                sc = _circle_ray(x, y, dx, dy, circles[j, 0], circles[j, 1], circles[j, 2])
                if sc < s:
                    s = sc
            out[m, k] = s if s <= range_max else math.inf


def _poses(poses: ArrayLike, grid, name: str) -> np.ndarray:
    p = np.asarray(poses, float)
    if p.ndim != 2 or p.shape[1] != 3:
        raise InputError(f"must be (x, y, yaw) rows, got shape {p.shape}", param=name)
    if not np.isfinite(p).all():
        raise InputError("must be finite", param=name)
    ox, oy = grid.origin[0], grid.origin[1]
    u = (p[:, 0] - ox) / grid.resolution
    v = (p[:, 1] - oy) / grid.resolution
    outside = ~((u >= 0) & (u < grid.width) & (v >= 0) & (v < grid.height))
    if outside.any():
        i = int(np.argmax(outside))
        x, y = p[i, 0], p[i, 1]
        sx, sy = grid.size_xy
        where = "" if p.shape[0] == 1 else f" {i}"
        raise InputError(
            f"pose{where} ({x:g}, {y:g}) is outside the map "
            f"[{ox:g}, {ox + sx:g}) x [{oy:g}, {oy + sy:g}) m",
            param=name,
        )
    return np.ascontiguousarray(p)


def _circles(circles: ArrayLike | None) -> np.ndarray:
    if circles is None or np.size(circles) == 0:
        return np.zeros((0, 3))
    c = np.asarray(circles, float)
    if c.ndim != 2 or c.shape[1] != 3:
        raise InputError(f"must be (K, 3) rows x, y, radius, got shape {c.shape}", param="circles")
    if not np.isfinite(c).all() or (c[:, 2] <= 0.0).any():
        raise InputError("must be finite with radius > 0 [m]", param="circles")
    return np.ascontiguousarray(c)


def _exact(grid, poses, model, circles, unknown_is_obstacle, occupied_threshold):
    mask = occupied_mask(
        grid, unknown_is_obstacle=unknown_is_obstacle, occupied_threshold=occupied_threshold
    )
    angles = model.angles()
    out = np.empty((poses.shape[0], angles.size))
    ox, oy = grid.origin[0], grid.origin[1]
    border_hit = bool(unknown_is_obstacle)  # the outside of the map is unknown space
    args = (mask, ox, oy, grid.resolution, poses, angles, circles, model.range_max, border_hit)
    _cast_kernel(*args, out)
    out[out < model.range_min] = np.inf
    return out, angles


def _error(model: LidarModel, s: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Range errors e [m] at true ranges ``s`` (module docstring)."""
    if model.noise == "none":
        return np.zeros_like(s)
    b = model.accuracy(s)
    if model.noise == "uniform":
        return b * rng.uniform(-1.0, 1.0, s.shape)
    sigma = model.sigma_fraction * b
    if model.bound == "truncate":
        lo = ndtr(-1.0 / model.sigma_fraction)  # Φ(−b/σ)
        u = rng.uniform(lo, 1.0 - lo, s.shape)
        return sigma * ndtri(u)
    e = sigma * rng.standard_normal(s.shape)
    return np.clip(e, -b, b) if model.bound == "clip" else e


def cast(
    grid,
    pose: ArrayLike,
    model: LidarModel | None = None,
    *,
    circles: ArrayLike | None = None,
    rng: np.random.Generator | int | None = None,
    unknown_is_obstacle: bool = False,
    occupied_threshold: int = OCCUPIED_THRESHOLD,
) -> Scan:
    """One scan from ``pose`` over ``grid`` and ``circles``.

    Args:
        grid: an :class:`~airis.core.occupancy_grid.OccupancyGrid` (map frame, y-up).
        pose: the sensor's (x, y, yaw) in the map frame [m, m, rad].
        model: the lidar (default: :class:`LidarModel`'s URG-04LX).
        circles: (K, 3) discs x, y, radius [m] (people, moving obstacles), or None.
        rng: a generator or seed for noise and dropout; None: the exact cast.
        unknown_is_obstacle: whether unknown cells (-1), and the outside of the map, stop
            a beam.
        occupied_threshold: occupancy at or above which a cell stops a beam.

    Returns:
        The :class:`Scan`: ranges [m] (``np.inf``: no return) and sensor-frame angles.

    Raises:
        InputError: a pose outside the map (naming it) or malformed circles.
    """
    model = LidarModel() if model is None else model
    p = np.asarray(pose, float)
    if p.shape != (3,):
        raise InputError(f"must be (x, y, yaw), got shape {p.shape}", param="pose")
    poses = _poses(p[None, :], grid, "pose")
    s, angles = _exact(
        grid, poses, model, _circles(circles), unknown_is_obstacle, occupied_threshold
    )
    s = s[0]
    if rng is None:
        return Scan(s, angles)
    rng = np.random.default_rng(rng)
    hit = np.isfinite(s)
    r = np.full_like(s, np.inf)
    r[hit] = s[hit] + _error(model, s[hit], rng)
    if model.dropout > 0.0:
        r[rng.random(s.shape) < model.dropout] = np.inf
    r[(r < model.range_min) | (r > model.range_max)] = np.inf
    return Scan(r, angles)


def cast_many(
    grid,
    poses: ArrayLike,
    model: LidarModel | None = None,
    *,
    circles: ArrayLike | None = None,
    unknown_is_obstacle: bool = False,
    occupied_threshold: int = OCCUPIED_THRESHOLD,
) -> np.ndarray:
    """Exact scans (no noise) from many poses at once (particles, simulation batches).

    Args:
        grid: an :class:`~airis.core.occupancy_grid.OccupancyGrid`.
        poses: (M, 3) sensor poses (x, y, yaw) [m, m, rad].
        model: the lidar (default: the URG-04LX); its angles are ``model.angles()``.
        circles: (K, 3) discs x, y, radius [m], or None.
        unknown_is_obstacle: as in :func:`cast`.
        occupied_threshold: as in :func:`cast`.

    Returns:
        (M, N) ranges [m], row m equal to ``cast(grid, poses[m], model).ranges``.

    Raises:
        InputError: a pose outside the map (naming its index) or too many ranges.
    """
    model = LidarModel() if model is None else model
    p = np.asarray(poses, float)
    require_size("poses", p.size / 3 * model.beams, limit=_MAX_RANGES, what="ranges")
    p = _poses(p, grid, "poses")
    return _exact(grid, p, model, _circles(circles), unknown_is_obstacle, occupied_threshold)[0]


def scan_points(scan: Scan, pose: ArrayLike) -> np.ndarray:
    """Map-frame hit points (K, 2) [m] of a scan's finite returns, in beam order.

    Args:
        scan: a :class:`Scan` (ranges [m], sensor-frame angles [rad]).
        pose: the sensor's (x, y, yaw) when it was taken [m, m, rad].
    """
    x, y, yaw = (float(v) for v in np.asarray(pose, float).reshape(3))
    r = np.asarray(scan.ranges, float)
    a = np.asarray(scan.angles, float)
    keep = np.isfinite(r)
    th = yaw + a[keep]
    return np.column_stack((x + r[keep] * np.cos(th), y + r[keep] * np.sin(th)))

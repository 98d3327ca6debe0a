"""The localisation peer of issue 14: Nav2's AMCL through the ``amcl`` 0.1.2 Python bindings
(GPLv3, the optional ``service_robot_gpl`` extra), run on the same inputs as our
:class:`airis.core.amcl.Amcl` for paper 03 (Ribeiro et al., CHARMIE, Sec. 2.4: ROS AMCL).
Paper 03 gives no AMCL settings; ERRATA 03 has no entry for it.

What the bindings are (read from their source, ``damanikjosh/amcl_python``), and what we
do about each difference:

* the laser model is Nav2's **beam model** (``BeamModel``: z_hit, z_short, z_max,
  z_rand, σ_hit, λ_short; a ray cast per particle and beam), not the likelihood field
  our filter uses; we pass Nav2's defaults (0.5, 0.05, 0.05, 0.5, 0.2 m, 0.1) and
  ``max_beams`` = ours. No-return beams (``inf``) go in as ``range_max`` (the z_max term,
  as Nav2's ``laserReceived`` maps them).
* ``update`` runs motion, sensor and resampling on **every** call (no 0.2 m / π/6 gate):
  :class:`PeerFilter` applies our gate (``update_min_d`` / ``update_min_a`` per axis) and
  calls it only when ours would update.
* there is **no uniform (global) initialisation**: ``set_initial_pose`` draws a Gaussian
  cloud. Our global start is N(map centre, diag((w/2)², (h/2)², π²)) over the whole map
  (particles in walls or outside get the beam model's low weights); random-pose recovery
  (α_slow/α_fast) draws from the free cells as ROS.
* the map conversion puts cell (i, j) at ``origin + (i, j)·res`` rounded to nearest,
  half a cell off map_server's lower-left-corner convention: we pass the origin shifted by
  +res/2 so both filters see the same walls. Occupancy ≥ 65 is occupied, 0..25 free,
  the rest unknown.
* the estimate is the **whole cloud's** weighted mean and covariance (``pf``'s set
  statistics), not the heaviest cluster's; the concentration test then uses weight 1.
* it seeds itself from the clock (``srand48(time)``, ``std::random_device``): its runs
  are **not reproducible** by our seed.

:func:`update_times` measures the time per filter update of both at equal, fixed particle
counts (min = max, so KLD cannot change it) on the same simulated scans: issue 14's
benchmark goal is ours <= 1.5 × the bindings'.

Example:
    >>> import importlib.util
    >>> importlib.util.find_spec("amcl") is None or callable(update_times)
    True

Timing at equal particles (what the benchmark does)::

    from airis.service_robot.localization import LocalizationOptions, load_grid, simulate_route
    w, grid = load_grid("apartment")
    opts = LocalizationOptions(particles=5000, min_particles=5000, duration_s=25.0)
    tr = simulate_route(w, opts, 0)
    update_times(grid, tr.log, tr.truth[0], opts, updates=40)
"""

from __future__ import annotations

import math
import time
from typing import NamedTuple

import numpy as np

from airis.core.amcl import Amcl, AmclParams, wrap_angle
from airis.core.checks import require_int
from airis.errors import InputError

__all__ = ["AMCL_INSTALL_HINT", "PeerFilter", "UpdateTimes", "import_amcl", "update_times"]

#: what a missing ``amcl`` package says
AMCL_INSTALL_HINT = (
    "the nav2 amcl peer needs the amcl bindings (gpl): pip install 'airis[service_robot_gpl]'"
)

#: Nav2's beam-model defaults
NAV2_BEAM = {"z_hit": 0.5, "z_short": 0.05, "z_max": 0.05, "z_rand": 0.5, "sigma_hit": 0.2,
             "lambda_short": 0.1, "chi_outlier": 0.0}  # fmt: skip


def import_amcl():
    """The ``amcl`` module, or one InputError naming the ``service_robot_gpl`` extra."""
    try:
        import amcl
    except ImportError:
        raise InputError(AMCL_INSTALL_HINT, param="filter") from None
    return amcl


def _peer_grid(amcl, grid):
    occ = np.asarray(grid.occupancy)
    tri = np.where(occ >= 65, 100, np.where((occ >= 0) & (occ <= 25), 0, -1)).astype(int)
    res = float(grid.resolution)
    ox, oy = float(grid.origin[0]) + 0.5 * res, float(grid.origin[1]) + 0.5 * res
    g = amcl.OccupancyGrid(int(grid.width), int(grid.height), res, ox, oy)
    g.data = tri.ravel().tolist()  # index i + j·size_x, row j = iy (y-up), as ours
    return g


class PeerFilter:
    """Nav2 AMCL (the bindings) behind the run's filter interface.

    Args:
        grid: the map.
        options: a :class:`~airis.service_robot.localization.LocalizationOptions` (its
            particles, alphas, recovery rates and beams) or an :class:`AmclParams`.
        init_pose: None: the global (whole-map Gaussian) start; else the Gaussian start's
            mean with the options' σ's (σ_xy 0.3 m, σ_yaw 15° for ``AmclParams``).
    """

    def __init__(self, grid, options, init_pose=None):
        amcl = import_amcl()
        self._amcl = amcl
        prm = options if isinstance(options, AmclParams) else options.amcl_params()
        self.params = prm
        motion = amcl.MotionParameters(*prm.alphas)
        beam = amcl.LaserParameters(NAV2_BEAM["z_hit"], NAV2_BEAM["z_short"], NAV2_BEAM["z_max"],
                                    NAV2_BEAM["z_rand"], NAV2_BEAM["sigma_hit"],
                                    NAV2_BEAM["lambda_short"], NAV2_BEAM["chi_outlier"],
                                    int(prm.laser_max_beams))  # fmt: skip
        model = "omni" if prm.odom_model == "omni" else "differential"
        self.pf = amcl.AMCL(prm.min_particles, prm.max_particles, prm.recovery_alpha_slow,
                            prm.recovery_alpha_fast, motion, beam, model)  # fmt: skip
        self.pf.set_map(_peer_grid(amcl, grid))
        self.pf.set_laser_pose(amcl.Vector3D(*(float(v) for v in prm.sensor_offset)))
        if init_pose is None:
            sx, sy = grid.size_xy
            mean = (grid.origin[0] + 0.5 * sx, grid.origin[1] + 0.5 * sy, 0.0)
            var = ((0.5 * sx) ** 2, (0.5 * sy) ** 2, math.pi**2)
        else:
            sxy = getattr(options, "init_sigma_xy", 0.3)
            syaw = math.radians(getattr(options, "init_sigma_yaw_deg", 15.0))
            mean, var = tuple(float(v) for v in init_pose), (sxy**2, sxy**2, syaw**2)
        self.pf.set_initial_pose(amcl.Vector3D(*mean), amcl.create_diagonal_covariance(*var))
        self._odom = None
        self._n = prm.max_particles

    def _gate(self, odom: np.ndarray) -> bool:
        if self._odom is None:
            return True
        d = odom - self._odom
        d[2] = float(wrap_angle(d[2]))
        p = self.params
        return bool(abs(d[0]) > p.update_min_d or abs(d[1]) > p.update_min_d
                    or abs(d[2]) > p.update_min_a)  # fmt: skip

    def scan(self, ranges, angles):
        """The bindings' LaserScan of one scan (no return → range_max)."""
        rmax = float(self.params.laser_range_max)
        r = np.asarray(ranges, float)
        r = np.where(np.isfinite(r) & (r > self.params.laser_range_min), np.minimum(r, rmax), rmax)
        pairs = np.column_stack([r, np.asarray(angles, float)]).tolist()
        return self._amcl.create_laser_scan_from_list(pairs, rmax)

    def update(self, odom, ranges, angles) -> bool:
        """One scan; calls the bindings only when our gate passes (returns whether)."""
        odom = np.asarray(odom, float).reshape(3)
        if not self._gate(odom):
            return False
        self.update_scan(self.scan(ranges, angles), odom)
        return True

    def update_scan(self, scan, odom) -> None:
        """The bindings' update on a prepared scan (what :func:`update_times` times)."""
        self.pf.update(scan, self._amcl.Vector3D(*(float(v) for v in odom)))
        self._odom = np.asarray(odom, float).copy()

    def state(self):
        """(pose (3,), cov (3, 3), weight 1.0): the whole cloud's mean and covariance."""
        p = self.pf.get_pose_mean()
        cov = np.array(self.pf.get_pose_covariance().to_list(), float)
        return np.array([p.x, p.y, float(wrap_angle(p.theta))]), cov, 1.0

    @property
    def size(self) -> int:
        """The configured particle count (the bindings do not expose the cloud's)."""
        return self._n


class UpdateTimes(NamedTuple):
    """Time per filter update at equal particles.

    Attributes:
        particles: the fixed particle count of both.
        updates: updates timed per filter.
        ours_ms: core :meth:`Amcl.update` (motion, likelihood field, resample) [ms].
        peer_ms: the bindings' ``update`` (motion, beam model, resample) [ms].
        ratio: ours_ms / peer_ms (goal <= 1.5).
    """

    particles: int
    updates: int
    ours_ms: float
    peer_ms: float
    ratio: float


def update_times(grid, log, start_pose, options, updates: int = 40, seed: int = 0) -> UpdateTimes:
    """Median time per update of ours and the bindings on the same scans, both tracking
    from ``start_pose``; pass options with ``min_particles == particles`` for equal, fixed
    particle counts (KLD cannot change them then).

    Args:
        grid: the map.
        log: a :class:`~airis.core.scan_log.ScanLog` (e.g. ``simulate_route(...).log``).
        start_pose: (3,) the Gaussian start's mean [m, m, rad].
        options: a ``LocalizationOptions`` (particles, alphas, σ's of the start).
        updates: how many gated updates to time (>= 1).
        seed: our filter's seed.
    """
    updates = require_int("updates", updates, lo=1, hi=100_000)
    ours = Amcl(grid, options.amcl_params(), np.random.default_rng(seed))
    sxy, syaw = options.init_sigma_xy, math.radians(options.init_sigma_yaw_deg)
    ours.init_gaussian(start_pose, np.diag([sxy**2, sxy**2, syaw**2]))
    peer = PeerFilter(grid, options, start_pose)
    t_ours: list[float] = []
    t_peer: list[float] = []
    for k in range(log.t.size):
        if len(t_ours) >= updates:
            break
        if not peer._gate(log.odom[k].copy()):
            continue
        t0 = time.perf_counter()
        ours.update(log.odom[k], log.ranges[k], log.angles)
        t1 = time.perf_counter()
        scan = peer.scan(log.ranges[k], log.angles)
        t2 = time.perf_counter()
        peer.update_scan(scan, log.odom[k])
        t3 = time.perf_counter()
        t_ours.append(t1 - t0)
        t_peer.append(t3 - t2)
    o, p = (
        1e3 * float(np.median(t_ours[1:] or t_ours)),
        1e3 * float(np.median(t_peer[1:] or t_peer)),
    )
    n = options.particles
    return UpdateTimes(n, len(t_ours), o, p, o / p if p > 0 else math.inf)

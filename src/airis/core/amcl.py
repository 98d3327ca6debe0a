"""Adaptive Monte-Carlo localisation as ROS ``amcl`` runs it, for paper 03 (Ribeiro et al.,
CHARMIE): the robot localises its omni base with ROS AMCL on the apartment map (issue 14,
item 5). Paper 03 prints no AMCL equations or settings, and ERRATA 03 has no entry for it:
the algorithm and every default below are ROS ``amcl``'s (ROS 1 navigation, ``amcl`` node
and ``pf`` library; where nav2_amcl differs the choice is named).

One filter update (:meth:`Amcl.update`), as ``amcl_node``'s ``laserReceived``:

1. Gate: the odometry delta since the last *filter* update, ``Δ = (Δx, Δy, Δθ)`` in the
   odom frame, must have ``|Δx| > update_min_d`` or ``|Δy| > update_min_d`` or
   ``|Δθ| > update_min_a`` (per axis, as ROS); the first scan after an init always updates
   (sensor only).
2. Motion: every particle is moved by the odometry model, ``"omni"`` (nav2 / ROS
   "omni-corrected") with ``δt = √(Δx² + Δy²)``, ``δr = Δθ``, bearing
   ``b = wrap(atan2(Δy, Δx) − θ_odom) + θ_particle`` and

       σ_t = √(α3 δt² + α1 δr²),  σ_r = √(α4 δt² + α2 δr²),  σ_s = √(α1 δr² + α5 δt²)
       t̂ = δt + N(0, σ_t²), r̂ = δr + N(0, σ_r²), ŝ = N(0, σ_s²)
       x += t̂ cos b + ŝ sin b,   y += t̂ sin b − ŝ cos b,   θ += r̂

   or ``"diff"`` (ROS "diff-corrected": rot1, trans, rot2 with the σ's above taken as square
   roots, rotation noise measured to the nearer of forward/backward).
3. Sensor: ``w_i ← w_i · p(z | x_i)`` with the likelihood field
   (:mod:`airis.core.likelihood_field`, ROS's cube sum by default), normalised. The running
   averages ``w_slow += α_slow (w_avg − w_slow)``, ``w_fast += α_fast (w_avg − w_fast)``
   (first value: ``w_avg``) use ROS's ``w_avg = Σ w̄_i p_i / M`` (``w̄`` the normalised
   weights before this scan, ``M`` the particle count). Probabilistic Robotics (Table 8.3)
   has no ``/ M`` there; kept as ROS has it (a cloud that KLD lets grow, as a lost one does,
   looks less likely still). The averages are kept in logs so the ``"product"`` model
   cannot underflow.
4. Resample every ``resample_interval``-th update (nav2's 1; ROS 1 uses 2): with
   ``w_diff = max(0, 1 − w_fast / w_slow)`` each new particle is, with probability
   ``w_diff``, a random pose (a free cell's centre, uniform yaw, as ROS's uniform pose
   generator), else a draw from the old set; after an injection both averages restart,
   as in ROS. Draws are low-variance (systematic) over ``max_particles`` slots taken in a
   random order (ROS 1 draws multinomially; any prefix of the shuffled systematic sample
   is an unbiased sample, so KLD may stop anywhere). KLD sampling (Fox 2003) stops at the
   first count ``n`` with ``n > n(k)``, ``k`` the occupied bins of a (0.5 m, 0.5 m, 10°)
   histogram (ROS's kd-tree cell), where

       n(k) = ⌈(k − 1)/(2 ε) · (1 − 2/(9(k − 1)) + √(2/(9(k − 1))) · z)³⌉

   clipped to [min_particles, max_particles] and ``max_particles`` for ``k <= 1``;
   ``z = kld_z`` enters as is (ROS's 0.99; see :func:`kld_limit`).
**Extensions beyond ROS** (ours; every default above is ROS's, each is off by default):
``recovery_average="mean"`` drops ROS's ``/ M`` (Probabilistic Robotics Table 8.3);
``recovery_reset=False`` keeps the averages after an injection (Table 8.3's Augmented MCL:
injection goes on while ``w_fast < w_slow``); ``recovery_max_share`` caps ``w_diff``;
``recovery_injection="scan"`` draws each injected pose as the best, by the current scan's
product-model score, of ``injection_candidates`` uniform free-cell poses (sensor
resetting, Lenser & Veloso 2000); ``global_candidates = K > 1`` lets the first scan after
:meth:`Amcl.init_uniform` pick the cloud, the best ``max_particles`` of ``K ·
max_particles`` uniform poses by the same score.

5. Estimate (:meth:`Amcl.estimate`): particles are clustered as ROS does (occupied
   histogram bins joined with their 26 neighbours; here also across the ±180° yaw seam) and
   the heaviest cluster gives the pose: weighted mean x, y and the circular mean of yaw.
   Its covariance is the full weighted covariance of (x, y, wrapped yaw residual); ROS
   reports the x-y block and −2 ln R for yaw with zero cross terms.
   :meth:`Amcl.hypotheses` lists every cluster, heaviest first.

Frames: poses (x, y, yaw) in the map frame [m, m, rad]; ``odom_pose`` in the odom frame;
the laser sits at ``sensor_offset`` = T_base_laser. Yaw of particles is kept in [−π, π).

Example:
    >>> import numpy as np
    >>> kld_limit(np.array([1, 2, 50]), 0.01, 0.99, 100, 5000).tolist()
    [5000, 100, 2936]
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, NamedTuple

import numpy as np
from scipy.ndimage import label
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from airis.core.checks import require_choice, require_finite, require_finite_vector, require_int
from airis.core.likelihood_field import COMBINES, LikelihoodField
from airis.core.occupancy_grid import OccupancyGrid
from airis.errors import InputError

__all__ = [
    "BIN_SIZE",
    "INJECTIONS",
    "ODOM_MODELS",
    "RECOVERY_AVERAGES",
    "Amcl",
    "AmclParams",
    "Estimate",
    "Hypothesis",
    "kld_limit",
    "sample_motion",
    "wrap_angle",
]

ODOM_MODELS = ("omni", "diff")
#: how the running averages' sample mean is formed (``"ros"``: Σ w̄ p / M; ``"mean"``: Σ w̄ p)
RECOVERY_AVERAGES = ("ros", "mean")
#: where injected random poses come from (``"uniform"``: ROS; ``"scan"``: ours)
INJECTIONS = ("uniform", "scan")
#: ROS pf_kdtree's histogram cell (x [m], y [m], yaw [rad]) for KLD sampling and clustering
BIN_SIZE = (0.5, 0.5, math.radians(10.0))
_YAW_BINS = 36
#: occupancy values a random pose may start in (map_saver's free band)
_FREE_MAX = 25


def wrap_angle(a):
    """Angles wrapped to [−π, π) [rad]."""
    return (np.asarray(a, float) + math.pi) % (2.0 * math.pi) - math.pi


@dataclass(frozen=True)
class AmclParams:
    """AMCL settings, named and defaulted as ROS ``amcl``'s parameters.

    Attributes:
        min_particles: KLD lower bound (ROS 1 100; nav2 500).
        max_particles: KLD upper bound and the size of a fresh cloud (ROS 1 5000; nav2 2000).
        kld_err: ε, the KL error bound (0.01).
        kld_z: z of the bound, used as is (0.99).
        update_min_d: translation gate per odom axis [m] (0.2).
        update_min_a: rotation gate [rad] (π/6).
        resample_interval: resample every n-th filter update (nav2 1; ROS 1 2).
        recovery_alpha_slow: α_slow (0.0: off; e.g. 0.001).
        recovery_alpha_fast: α_fast (0.0: off; e.g. 0.1). As ROS resets both averages
            after each injection, one drop of the mean likelihood from A to a injects at
            most α_fast · (1 − a/A) of the cloud: in the tests' room 0.1 recovered 2 of 6
            seeded kidnaps within 105 updates, 0.5 all six.
        recovery_average: the sample mean the averages follow: ``"ros"`` (Σ w̄_i p_i / M,
            ROS) or ``"mean"`` (Σ w̄_i p_i, Probabilistic Robotics Table 8.3; ours).
        recovery_reset: restart both averages after an injection (ROS: True). False is
            Table 8.3's Augmented MCL: injection goes on while w_fast < w_slow (ours).
        recovery_injection: ``"uniform"`` (ROS: free cell, uniform yaw) or ``"scan"``
            (ours, sensor-resetting style, Lenser & Veloso 2000): draw
            ``injection_candidates`` × as many uniform poses, score them with the
            current scan by the product model (Σ log p, sharper than the cube sum) and
            keep the best-scoring ones.
        recovery_max_share: the most of a resampled cloud injected at once (1.0: ROS, no
            cap; ours e.g. 0.1, so that a brief drop, as a person walking through the scan
            makes, cannot replace most of a well-placed cloud).
        injection_candidates: candidates per injected pose of ``"scan"`` (10).
        global_candidates: ``1`` (ROS): :meth:`Amcl.init_uniform` draws ``max_particles``
            uniform poses. ``K > 1`` (ours, sensor resetting at the start): the first scan
            picks the cloud, the ``max_particles`` best of ``K · max_particles`` uniform
            poses by the product-model score (then weighted by the model as usual).
        odom_model: ``"omni"`` (the omni base's; ROS default ``"diff"``) or ``"diff"``.
        odom_alpha1: rotation noise from rotation (0.2).
        odom_alpha2: rotation noise from translation (0.2).
        odom_alpha3: translation noise from translation (0.2).
        odom_alpha4: translation noise from rotation (0.2).
        odom_alpha5: strafe noise from translation, omni only (0.2).
        laser_max_beams: beams used per scan (nav2 60; ROS 1 30).
        laser_sigma_hit: σ_hit [m] (0.2).
        laser_z_hit: z_hit (0.95).
        laser_z_rand: z_rand (0.05).
        laser_likelihood_max_dist: cap of the distance field [m] (2.0).
        laser_range_max: max-range readings at or beyond, skipped [m] (URG-04LX 5.6).
        laser_range_min: readings below are no returns [m] (URG-04LX 0.02).
        laser_combine: ``"ros"`` (1 + Σ p³, ROS ``likelihood_field``) or ``"product"``
            (Σ log p, the textbook field; ROS ``likelihood_field_prob`` without beam skip).
        sensor_offset: T_base_laser (x, y, yaw) [m, m, rad].
    """

    min_particles: int = 100
    max_particles: int = 5000
    kld_err: float = 0.01
    kld_z: float = 0.99
    update_min_d: float = 0.2
    update_min_a: float = math.pi / 6.0
    resample_interval: int = 1
    recovery_alpha_slow: float = 0.0
    recovery_alpha_fast: float = 0.0
    recovery_average: Literal["ros", "mean"] = "ros"
    recovery_reset: bool = True
    recovery_injection: Literal["uniform", "scan"] = "uniform"
    recovery_max_share: float = 1.0
    injection_candidates: int = 10
    global_candidates: int = 1
    odom_model: Literal["omni", "diff"] = "omni"
    odom_alpha1: float = 0.2
    odom_alpha2: float = 0.2
    odom_alpha3: float = 0.2
    odom_alpha4: float = 0.2
    odom_alpha5: float = 0.2
    laser_max_beams: int = 60
    laser_sigma_hit: float = 0.2
    laser_z_hit: float = 0.95
    laser_z_rand: float = 0.05
    laser_likelihood_max_dist: float = 2.0
    laser_range_max: float = 5.6
    laser_range_min: float = 0.02
    laser_combine: Literal["ros", "product"] = "ros"
    sensor_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self):
        lo = require_int("min_particles", self.min_particles, lo=1, hi=10_000_000)
        require_int("max_particles", self.max_particles, lo=lo, hi=10_000_000)
        require_finite("kld_err", self.kld_err, lo=0.0, lo_open=True)
        require_finite("kld_z", self.kld_z, lo=0.0)
        require_finite("update_min_d", self.update_min_d, lo=0.0)
        require_finite("update_min_a", self.update_min_a, lo=0.0)
        require_int("resample_interval", self.resample_interval, lo=1)
        require_finite("recovery_alpha_slow", self.recovery_alpha_slow, lo=0.0, hi=1.0)
        require_finite("recovery_alpha_fast", self.recovery_alpha_fast, lo=0.0, hi=1.0)
        require_choice("recovery_average", self.recovery_average, RECOVERY_AVERAGES)
        if not isinstance(self.recovery_reset, bool):
            raise InputError("must be true or false", param="recovery_reset")
        require_choice("recovery_injection", self.recovery_injection, INJECTIONS)
        require_finite("recovery_max_share", self.recovery_max_share, lo=0.0, hi=1.0)
        require_int("injection_candidates", self.injection_candidates, lo=1, hi=1000)
        require_int("global_candidates", self.global_candidates, lo=1, hi=1000)
        require_choice("odom_model", self.odom_model, ODOM_MODELS)
        for k in range(1, 6):
            require_finite(f"odom_alpha{k}", getattr(self, f"odom_alpha{k}"), lo=0.0)
        require_int("laser_max_beams", self.laser_max_beams, lo=2)
        require_finite("laser_sigma_hit", self.laser_sigma_hit, lo=0.0, lo_open=True)
        require_finite("laser_z_hit", self.laser_z_hit, lo=0.0, hi=1.0)
        require_finite("laser_z_rand", self.laser_z_rand, lo=0.0, hi=1.0)
        require_finite(
            "laser_likelihood_max_dist", self.laser_likelihood_max_dist, lo=0.0, lo_open=True
        )
        rmax = require_finite("laser_range_max", self.laser_range_max, lo=0.0, lo_open=True)
        require_finite("laser_range_min", self.laser_range_min, lo=0.0, hi=rmax, hi_open=True)
        require_choice("laser_combine", self.laser_combine, COMBINES)
        off = require_finite_vector("sensor_offset", self.sensor_offset, size=3)
        object.__setattr__(self, "sensor_offset", off)

    @property
    def alphas(self) -> tuple[float, float, float, float, float]:
        """(α1, …, α5)."""
        return tuple(getattr(self, f"odom_alpha{k}") for k in range(1, 6))


class Estimate(NamedTuple):
    """The filter's pose estimate (the heaviest hypothesis).

    Attributes:
        pose: (3,) x, y, yaw [m, m, rad].
        cov: (3, 3) weighted covariance [m², m·rad, rad²].
    """

    pose: np.ndarray
    cov: np.ndarray


class Hypothesis(NamedTuple):
    """One particle cluster (ROS's pose hypothesis).

    Attributes:
        weight: the cluster's share of the total weight (0..1).
        pose: (3,) weighted mean x, y and circular-mean yaw [m, m, rad].
        cov: (3, 3) weighted covariance of (x, y, wrapped yaw residual).
        count: particles in the cluster.
    """

    weight: float
    pose: np.ndarray
    cov: np.ndarray
    count: int


def kld_limit(k, err: float, z: float, min_particles: int, max_particles: int) -> np.ndarray:
    """ROS's KLD-sampling bound n(k) for ``k`` occupied histogram bins (Fox 2003, the
    Wilson–Hilferty form of χ²_{k−1}/(2ε)), clipped to [min, max]; ``max`` for k <= 1.

    ``z`` is used as is: ROS's ``kld_z`` 0.99 is the z value, not a probability.
    """
    k = np.asarray(k, np.int64)
    km1 = np.maximum(k - 1, 1).astype(float)
    b = 2.0 / (9.0 * km1)
    x = 1.0 - b + np.sqrt(b) * z
    n = np.ceil(km1 / (2.0 * err) * x**3)
    n = np.clip(n, min_particles, max_particles).astype(np.int64)
    return np.where(k <= 1, max_particles, n)


def sample_motion(
    particles: np.ndarray,
    odom_old: np.ndarray,
    odom_new: np.ndarray,
    alphas,
    model: str,
    rng: np.random.Generator,
) -> np.ndarray:
    """Particles moved by ROS's odometry model for the odometry step old → new.

    Args:
        particles: (M, 3) map-frame poses [m, m, rad].
        odom_old: (3,) odometry pose at the last filter update [m, m, rad].
        odom_new: (3,) odometry pose now.
        alphas: (α1, …, α5).
        model: ``"omni"`` or ``"diff"``.
        rng: the random generator.

    Returns:
        (M, 3) new poses, yaw wrapped to [−π, π).
    """
    model = require_choice("odom_model", model, ODOM_MODELS)
    a1, a2, a3, a4, a5 = (float(a) for a in alphas)
    p = np.array(particles, float, copy=True).reshape(-1, 3)
    old = np.asarray(odom_old, float)
    new = np.asarray(odom_new, float)
    dx, dy = new[0] - old[0], new[1] - old[1]
    dth = float(wrap_angle(new[2] - old[2]))
    trans = math.hypot(dx, dy)
    m = p.shape[0]
    if model == "omni":
        sd_t = math.sqrt(a3 * trans**2 + a1 * dth**2)
        sd_r = math.sqrt(a4 * trans**2 + a2 * dth**2)
        sd_s = math.sqrt(a1 * dth**2 + a5 * trans**2)
        bearing = float(wrap_angle(math.atan2(dy, dx) - old[2])) + p[:, 2]
        t_hat = trans + rng.normal(0.0, 1.0, m) * sd_t
        r_hat = dth + rng.normal(0.0, 1.0, m) * sd_r
        s_hat = rng.normal(0.0, 1.0, m) * sd_s
        cb, sb = np.cos(bearing), np.sin(bearing)
        p[:, 0] += t_hat * cb + s_hat * sb
        p[:, 1] += t_hat * sb - s_hat * cb
        p[:, 2] += r_hat
    else:
        rot1 = 0.0 if trans < 0.01 else float(wrap_angle(math.atan2(dy, dx) - old[2]))
        rot2 = float(wrap_angle(dth - rot1))
        n1 = min(abs(rot1), abs(float(wrap_angle(rot1 - math.pi))))
        n2 = min(abs(rot2), abs(float(wrap_angle(rot2 - math.pi))))
        sd1 = math.sqrt(a1 * n1**2 + a2 * trans**2)
        sd_t = math.sqrt(a3 * trans**2 + a4 * n1**2 + a4 * n2**2)
        sd2 = math.sqrt(a1 * n2**2 + a2 * trans**2)
        r1 = wrap_angle(rot1 - rng.normal(0.0, 1.0, m) * sd1)
        t_hat = trans - rng.normal(0.0, 1.0, m) * sd_t
        r2 = wrap_angle(rot2 - rng.normal(0.0, 1.0, m) * sd2)
        p[:, 0] += t_hat * np.cos(p[:, 2] + r1)
        p[:, 1] += t_hat * np.sin(p[:, 2] + r1)
        p[:, 2] += r1 + r2
    p[:, 2] = wrap_angle(p[:, 2])
    return p


def _bin_keys(poses: np.ndarray) -> np.ndarray:
    """(M, 3) int64 histogram bins (kx, ky, kyaw), kyaw in 0..35."""
    k = np.empty((poses.shape[0], 3), np.int64)
    k[:, 0] = np.floor(poses[:, 0] / BIN_SIZE[0])
    k[:, 1] = np.floor(poses[:, 1] / BIN_SIZE[1])
    k[:, 2] = np.floor((poses[:, 2] + math.pi) / BIN_SIZE[2]).astype(np.int64) % _YAW_BINS
    return k


def _bin_ids(keys: np.ndarray) -> np.ndarray:
    """One int64 per bin (equal iff the bins are equal)."""
    kx = keys[:, 0] - keys[:, 0].min()
    ky = keys[:, 1] - keys[:, 1].min()
    return (kx * (int(ky.max()) + 1) + ky) * _YAW_BINS + keys[:, 2]


def _clusters(keys: np.ndarray) -> np.ndarray:
    """Cluster label (0..C−1) per particle: occupied bins joined to their 26 neighbours,
    yaw wrapping around."""
    kx = keys[:, 0] - keys[:, 0].min()
    ky = keys[:, 1] - keys[:, 1].min()
    occ = np.zeros((int(kx.max()) + 1, int(ky.max()) + 1, _YAW_BINS + 1), bool)
    occ[kx, ky, keys[:, 2]] = True
    occ[..., _YAW_BINS] = occ[..., 0]  # layer 36 repeats layer 0: the seam's neighbours
    lab, n = label(occ, structure=np.ones((3, 3, 3), bool))
    a, b = lab[..., 0].ravel(), lab[..., _YAW_BINS].ravel()
    ok = a > 0
    graph = coo_matrix((np.ones(int(ok.sum())), (a[ok] - 1, b[ok] - 1)), shape=(n, n))
    _, comp = connected_components(graph, directed=False)
    return comp[lab[kx, ky, keys[:, 2]] - 1]


class Amcl:
    """The particle filter (see the module docstring for the steps).

    Args:
        grid: the map.
        params: the settings.
        rng: the random generator (the filter is reproducible given its seed).

    Attributes:
        particles: (M, 3) map-frame poses [m, m, rad].
        weights: (M,) normalised weights.
    """

    def __init__(self, grid: OccupancyGrid, params: AmclParams, rng: np.random.Generator):
        self.grid = grid
        self.params = params
        self.rng = rng
        self.field = LikelihoodField.from_grid(
            grid,
            max_dist=params.laser_likelihood_max_dist,
            sigma_hit=params.laser_sigma_hit,
            z_hit=params.laser_z_hit,
            z_rand=params.laser_z_rand,
            range_max=params.laser_range_max,
            range_min=params.laser_range_min,
        )
        occ = grid.occupancy
        iy, ix = np.nonzero((occ >= 0) & (occ <= _FREE_MAX))
        if ix.size == 0:
            raise InputError("the map has no free cell", param="map")
        self._free_xy = grid.cell_center(np.stack([ix, iy], axis=1))
        self.particles = np.zeros((0, 3))
        self.weights = np.zeros(0)
        self._odom: np.ndarray | None = None
        self._log_w_slow: float | None = None
        self._log_w_fast: float | None = None
        self._resample_count = 0
        self._scan: tuple[np.ndarray, np.ndarray] | None = None
        self._pick_on_scan = False

    def _reset(self, particles: np.ndarray) -> None:
        particles[:, 2] = wrap_angle(particles[:, 2])
        self.particles = particles
        self.weights = np.full(particles.shape[0], 1.0 / particles.shape[0])
        self._odom = None
        self._log_w_slow = self._log_w_fast = None
        self._resample_count = 0
        self._pick_on_scan = False

    def random_poses(self, n: int) -> np.ndarray:
        """``n`` poses at free cells' centres with uniform yaw (ROS's uniform generator)."""
        i = self.rng.integers(0, self._free_xy.shape[0], n)
        yaw = self.rng.uniform(-math.pi, math.pi, n)
        return np.column_stack([self._free_xy[i], yaw])

    def injected_poses(self, n: int) -> np.ndarray:
        """``n`` recovery poses: :meth:`random_poses` (``"uniform"``) or, with ``"scan"``,
        the ``n`` best of ``injection_candidates · n`` random poses under the last scan's
        product-model log likelihood (ties broken by draw order)."""
        prm = self.params
        if prm.recovery_injection == "uniform" or self._scan is None:
            return self.random_poses(n)
        return self._best_of(self.random_poses(n * prm.injection_candidates), *self._scan, n)

    def _best_of(self, cand: np.ndarray, ranges, angles, n: int) -> np.ndarray:
        """The ``n`` candidates of the highest product-model score for the scan."""
        prm = self.params
        ll = self.field.log_likelihood(
            cand, ranges, angles, max_beams=prm.laser_max_beams,
            sensor_offset=prm.sensor_offset, combine="product",
        )  # fmt: skip
        return np.ascontiguousarray(cand[np.argsort(-ll, kind="stable")[:n]])

    def init_gaussian(self, pose, cov) -> None:
        """A fresh cloud of ``max_particles`` drawn from N(pose, cov).

        Args:
            pose: (3,) mean x, y, yaw [m, m, rad].
            cov: (3, 3) symmetric positive semi-definite covariance.
        """
        mean = np.asarray(require_finite_vector("pose", pose, size=3))
        cov = np.asarray(cov, float)
        if cov.shape != (3, 3) or not np.all(np.isfinite(cov)) or not np.allclose(cov, cov.T):
            raise InputError("must be a symmetric finite 3 x 3 matrix", param="cov")
        evals, evecs = np.linalg.eigh(cov)
        if evals.min() < -1e-12 * max(1.0, evals.max()):
            raise InputError("must be positive semi-definite", param="cov")
        z = self.rng.normal(size=(self.params.max_particles, 3)) * np.sqrt(np.maximum(evals, 0))
        self._reset(mean + z @ evecs.T)

    def init_uniform(self) -> None:
        """Global localisation: ``max_particles`` random poses over the free cells."""
        self._reset(self.random_poses(self.params.max_particles))
        self._pick_on_scan = self.params.global_candidates > 1

    def update(self, odom_pose, ranges: np.ndarray, angles: np.ndarray) -> bool:
        """One scan with its odometry pose; returns whether the filter updated.

        Args:
            odom_pose: (3,) odometry pose (x, y, yaw) in the odom frame [m, m, rad].
            ranges: (N,) ranges [m] (non-finite or out of range: no return).
            angles: (N,) bearings in the laser frame [rad].
        """
        if self.particles.shape[0] == 0:
            raise ValueError("initialise the filter first (init_gaussian or init_uniform)")
        prm = self.params
        odom = np.asarray(odom_pose, float).reshape(3)
        if self._odom is not None:
            d = odom - self._odom
            d[2] = wrap_angle(d[2])
            if not (
                abs(d[0]) > prm.update_min_d
                or abs(d[1]) > prm.update_min_d
                or abs(d[2]) > prm.update_min_a
            ):
                return False
            self.particles = sample_motion(
                self.particles, self._odom, odom, prm.alphas, prm.odom_model, self.rng
            )
        self._odom = odom.copy()
        if self._pick_on_scan:  # global_candidates > 1: the first scan picks the cloud
            self._pick_on_scan = False
            self.particles = self._best_of(
                self.random_poses(prm.max_particles * prm.global_candidates),
                ranges, angles, prm.max_particles,
            )  # fmt: skip
        self._sensor_update(ranges, angles)
        self._resample_count += 1
        if self._resample_count % prm.resample_interval == 0:
            self._resample()
        return True

    def _sensor_update(self, ranges, angles) -> None:
        prm = self.params
        self._scan = (ranges, angles)
        ll = self.field.log_likelihood(
            self.particles,
            ranges,
            angles,
            max_beams=prm.laser_max_beams,
            sensor_offset=prm.sensor_offset,
            combine=prm.laser_combine,
        )
        with np.errstate(divide="ignore"):
            logw = np.log(self.weights) + ll
        top = float(logw.max())
        w = np.exp(logw - top)
        total = float(w.sum())
        self.weights = w / total
        log_avg = top + math.log(total)  # log(Σ w̄_i p_i)
        if prm.recovery_average == "ros":
            log_avg -= math.log(w.size)  # / M, as ROS
        self._log_w_slow = _running(self._log_w_slow, log_avg, prm.recovery_alpha_slow)
        self._log_w_fast = _running(self._log_w_fast, log_avg, prm.recovery_alpha_fast)

    def w_diff(self) -> float:
        """The random-pose share of the next resampling, max(0, 1 − w_fast / w_slow),
        capped at ``recovery_max_share``."""
        if self._log_w_slow is None or self._log_w_fast is None:
            return 0.0
        w = max(0.0, 1.0 - math.exp(self._log_w_fast - self._log_w_slow))
        return min(w, self.params.recovery_max_share)

    def _resample(self) -> None:
        prm = self.params
        n_max = prm.max_particles
        w_diff = self.w_diff()
        # low-variance draws of n_max slots, taken in a random order
        cdf = np.cumsum(self.weights)
        u = (self.rng.random() + np.arange(n_max)) / n_max * cdf[-1]
        idx = np.minimum(np.searchsorted(cdf, u, side="right"), cdf.size - 1)
        new = self.particles[idx[self.rng.permutation(n_max)]]
        inject = self.rng.random(n_max) < w_diff
        if inject.any():
            new[inject] = self.injected_poses(int(inject.sum()))
        # KLD: the first count n with n > n(k_n)
        ids = _bin_ids(_bin_keys(new))
        first = np.zeros(n_max, bool)
        first[np.unique(ids, return_index=True)[1]] = True
        k = np.cumsum(first)
        limit = kld_limit(k, prm.kld_err, prm.kld_z, prm.min_particles, n_max)
        over = np.nonzero(np.arange(1, n_max + 1) > limit)[0]
        n = int(over[0]) + 1 if over.size else n_max
        self.particles = np.ascontiguousarray(new[:n])
        self.weights = np.full(n, 1.0 / n)
        if w_diff > 0.0 and prm.recovery_reset:
            self._log_w_slow = self._log_w_fast = None

    def hypotheses(self) -> list[Hypothesis]:
        """The particle clusters, heaviest first."""
        if self.particles.shape[0] == 0:
            raise ValueError("initialise the filter first (init_gaussian or init_uniform)")
        p, w = self.particles, self.weights
        lab = _clusters(_bin_keys(p))
        cw = np.bincount(lab, weights=w)
        out = []
        for c in np.argsort(-cw, kind="stable"):
            sel = lab == c
            ps, ws = p[sel], w[sel] / cw[c]
            yaw = math.atan2(float(ws @ np.sin(ps[:, 2])), float(ws @ np.cos(ps[:, 2])))
            mean = np.array([ws @ ps[:, 0], ws @ ps[:, 1], yaw])
            r = ps - mean
            r[:, 2] = wrap_angle(r[:, 2])
            cov = (r * ws[:, None]).T @ r
            out.append(Hypothesis(float(cw[c] / cw.sum()), mean, cov, int(sel.sum())))
        return out

    def estimate(self) -> Estimate:
        """The heaviest cluster's weighted mean pose and covariance (as ROS publishes)."""
        best = self.hypotheses()[0]
        return Estimate(best.pose, best.cov)


def _running(log_prev: float | None, log_avg: float, alpha: float) -> float:
    """log of prev + α (avg − prev), prev = avg when unset."""
    if log_prev is None or alpha == 0.0:
        return log_avg if log_prev is None else log_prev
    if alpha == 1.0:
        return log_avg
    return float(np.logaddexp(math.log1p(-alpha) + log_prev, math.log(alpha) + log_avg))

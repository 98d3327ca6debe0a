"""AMCL localisation runs for paper 03 (Ribeiro et al., CHARMIE, Sec. 2.4: the robot
localises itself on the map with ROS AMCL from its URG-04LX lidar and wheel odometry;
issue 14, item 5). The filter is :class:`airis.core.amcl.Amcl` (ROS ``amcl``, every step
and default named there); this module feeds it and scores it. Paper 03 prints no
localisation experiment, settings or accuracy, and ERRATA 03 has no entry for it: the
runs, the convergence rule and the defaults below are ours (issue 14's "Must show").

**Simulated run** (:func:`simulate_route`): in a world (``apartment``, ``nursing_home`` or
a world YAML) the robot drives legs between random places of the map inflated by
``inflation_m`` (0.27 m, the base's circumradius; :meth:`World.free_mask`), each leg an
8-connected A* route (:func:`airis.core.grid_search.grid_search`), the next goal drawn
reachable and at least ``min_leg_m`` (3 m) away; it follows a carrot ``lookahead_m``
(0.3 m) ahead at ``speed`` (0.4 m/s), turning its yaw toward the direction of travel at
up to ``max_turn_rate`` (1 rad/s), integrated by the omni base's exact SE(2) step
(:func:`airis.service_robot.omni_base.integrate`) every lidar period (0.1 s, 10 Hz).
Odometry: each 0.1 s body increment corrupted by the omni odometry model with
``sim_odom_scale`` (2) times the filter's α1–α5 (``t̂ = δt + N(σ_t²)``,
``r̂ = δr + N(σ_r²)``, strafe ``ŝ = N(σ_s²)``, σ's as
:func:`airis.core.amcl.sample_motion`) and chained: the drive's noise is not the filter's
own model. Drawn per step, the drift over a filter update (0.2 m, about five steps) is
about 2/√5 ≈ 0.9 of what the filter assumes for it. Scans:
:func:`airis.core.lidar2d.cast` with the URG-04LX model (noise as there), optionally
with walking people (:class:`airis.service_robot.people.WalkingPeople`, unknown to the
map). A kidnapping (``kidnap_at_s`` > 0) teleports the robot at that time to a random
place at least ``min_leg_m`` away; the odometry does not see it.

**Filter** (:func:`localize`): one :meth:`Amcl.update` per scan (the filter gates on
0.2 m / π/6 itself), started from a uniform cloud over the free cells (``init="global"``)
or from N(start, diag(σ_xy², σ_xy², σ_yaw²)) (``"gaussian"``). After each filter update
the estimate is the heaviest cluster's pose (:meth:`Amcl.hypotheses`); between updates it
is carried by odometry (estimate ⊕ odom_update⁻¹ ⊕ odom_now, ROS's map→odom transform),
so there is one estimate per scan.

**Convergence** (our definitions):

* *concentrated*: the heaviest cluster holds at least ``spread_weight`` (0.8) of the
  weight, the square root of the largest eigenvalue of its x-y covariance is at most
  ``spread_xy_m`` (0.25 m) and its yaw standard deviation at most ``spread_yaw_deg`` (10°);
* simulated: *converged* at the first scan from which, for at least ``hold_s`` (2 s), the
  filter is concentrated and the estimate lies within ``converge_xy_m`` (0.5 m) and
  ``converge_yaw_deg`` (15°) of the truth at every scan; ``converged_at_s`` is that scan's
  time since the start;
* from a log (no truth): the same with the concentration test alone.

``position_rmse_m`` / ``yaw_rmse_deg`` are over the scans from convergence to the end (to
the kidnapping when there is one). A kidnapped run is *recovered* when, counted from the
kidnapping, the convergence rule holds again within ``recover_within_s`` (30 s).

**Defaults that differ from ROS** (measured in this module's tests and the report of
issue 14): odometry α1–α5 = 0.01 (ROS 0.2: with 0.2 the filter did not converge in 6
seeded apartment runs, with 0.05 RMSE was 0.09–0.14 m, with 0.02 0.06–0.08 m and 2.1–2.9°,
with 0.01 0.05–0.06 m and 1.5–2.2°); ``recovery_alpha_slow`` 0.001 and ``recovery_alpha_fast``
0.5 (ROS 0, 0 i.e. off; nav2's example 0.1: with 0.1 a kidnapping is rarely recovered as
ROS resets both averages after each injection); ``min_particles`` 500 (nav2's),
``particles`` (max) 5000 (ROS 1's).

**Our extensions** (:data:`OURS`, :meth:`LocalizationOptions.ours`; the defaults stay ROS
AMCL's algorithm and likelihood-field model): ``laser_combine="product"`` (the textbook
likelihood field, Σ log p, instead of ROS's cube sum 1 + Σ p³, which is so flat that in
the nursing home's look-alike rooms wrong hypotheses keep their weight for tens of
seconds), ``recovery_average="mean"``, ``recovery_reset=False`` and
``recovery_injection="scan"`` (:mod:`airis.core.amcl`: Augmented MCL without ROS's
``/ M`` and resets, each injected pose the best of 20 uniform ones by the scan), and
``laser_max_beams`` 120 (ROS 60). Measured (uniform start, 60 s at 0.4 m/s, no people, the
drive's odometry noise twice the filter's): ``ours`` converged within 30 s in 40/40
(apartment) and 40/40 (nursing home) runs of seeds 0-39, pooled RMSE 0.045 / 0.044 m and
1.0 / 1.0°; kidnapping at 30 s recovered in 20/20 and 20/20 (seeds 0-19); ROS's algorithm
(``LocalizationOptions()``) 15/20 and 14/20 within 30 s, 0.078 / 0.067 m, 2.6 / 2.1°,
kidnapping 2/20 and 2/20. (With 60 beams ``ours`` had 20/20 and 18/20.) Nav2's AMCL
(:mod:`.amcl_peer`, same drives before the noise scale, 5000/500 particles, seeds 0-9):
from the Gaussian start 0.043 / 0.042 m and 1.5 / 1.4° (``ours`` 0.035 / 0.034 m,
0.8 / 0.7°); from its whole-map start 9/10 and 3/10 within 30 s (``ours`` 10/10, 10/10).
**Caveat**: with two walking people (unknown to the map) ``ours`` loses a converged track
for seconds at a time (RMSE 1-2 m over seeds 0-9): a person's occlusion costs a few nats
per beam under the product model, w_fast falls, injection erodes the cloud. Neither a cap
on the injected share, nor ROS's resets, nor ROS's beam skipping fixed it (tried); the ROS
defaults with people: 9/10 and 6/10 within 30 s, RMSE 0.065 / 0.056 m, 2.0°. With ROS's
resets kept (``recovery_reset=True``) ``ours`` measured 20/20 and 17/20 global, 20/20 and
15/20 kidnap (the same without resets made the ROS cube-sum filter lose a converged track
in tests/core/test_amcl.py's room).

:func:`run_localization` is the top-level, picklable, seeded trial function over a
frozen :class:`LocalizationJob` (for :func:`airis.core.executor.make_executor`); its
:class:`LocalizationResult` holds floats, lists and None only.

Example:
    >>> r = run_localization(LocalizationJob(options=LocalizationOptions(
    ...     init="gaussian", particles=500, duration_s=6.0), seed=1))
    >>> r.converged, len(r.estimates) == 61, r.position_rmse_m < 0.2
    (True, True, True)
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal, NamedTuple, Protocol

import numpy as np

from airis.core.amcl import Amcl, AmclParams, wrap_angle
from airis.core.checks import require_choice, require_finite, require_int, require_seed
from airis.core.grid_search import grid_search
from airis.core.lidar2d import LidarModel, cast
from airis.core.occupancy_grid import OccupancyGrid
from airis.core.scan_log import ScanLog
from airis.errors import InfeasibleError, InputError
from airis.service_robot.omni_base import integrate
from airis.service_robot.people import WalkingPeople

logger = logging.getLogger(__name__)

__all__ = [
    "FILTERS",
    "INITS",
    "OURS",
    "LocalizationJob",
    "LocalizationOptions",
    "LocalizationResult",
    "SimTrace",
    "held_from",
    "load_grid",
    "localize",
    "run_localization",
    "simulate_route",
]

INITS = ("global", "gaussian")
#: ``"ours"``: core Amcl; ``"nav2"``: the Nav2 AMCL bindings (:mod:`.amcl_peer`, GPL)
FILTERS = ("ours", "nav2")


#: our extensions beyond ROS AMCL (:meth:`LocalizationOptions.ours`; module docstring)
OURS = {
    "laser_combine": "product",
    "recovery_average": "mean",
    "recovery_reset": False,
    "recovery_injection": "scan",
    "injection_candidates": 20,
    "laser_max_beams": 120,
}


@dataclass(frozen=True)
class LocalizationOptions:
    """Settings of a localisation run (module docstring; ROS names where ROS has one).

    Attributes:
        particles: AMCL ``max_particles`` (``--particles``; 5000).
        min_particles: AMCL ``min_particles`` (500).
        init: ``"global"`` (uniform cloud) or ``"gaussian"`` (around the start).
        init_sigma_xy: σ of the Gaussian start, x and y [m] (0.3).
        init_sigma_yaw_deg: σ of the Gaussian start, yaw [deg] (15).
        odom_alpha1..odom_alpha5: odometry model noise, filter and simulator (0.01).
        recovery_alpha_slow: α_slow (0.001).
        recovery_alpha_fast: α_fast (0.5).
        laser_max_beams: beams per sensor update (60).
        speed: driving speed [m/s] (0.4).
        duration_s: simulated time [s] (60).
        people: walking people in the simulation (0).
        kidnap_at_s: teleport time [s] (0: none).
        recover_within_s: a kidnapping counts as recovered within this [s] (30).
        inflation_m: map inflation for routes and start poses [m] (0.27).
        min_leg_m: least straight distance of a leg (and a kidnap jump) [m] (3).
        lookahead_m: carrot distance [m] (0.3).
        max_turn_rate: yaw rate limit [rad/s] (1).
        lidar_fov_deg: field of view of a scan log's beams [deg] (240).
        converge_xy_m: position error bound of convergence [m] (0.5).
        converge_yaw_deg: yaw error bound of convergence [deg] (15).
        spread_xy_m: cluster spread bound, √λ_max of the x-y covariance [m] (0.25).
        spread_yaw_deg: cluster yaw σ bound [deg] (10).
        spread_weight: least weight share of the heaviest cluster (0.8).
        hold_s: how long the rule must hold [s] (2).
        sim_odom_scale: the simulated odometry's α1–α5 are this times the filter's (2): the
            drive's noise is not the filter's own model.
    """

    particles: int = 5000
    min_particles: int = 500
    init: Literal["global", "gaussian"] = "global"
    init_sigma_xy: float = 0.3
    init_sigma_yaw_deg: float = 15.0
    odom_alpha1: float = 0.01
    odom_alpha2: float = 0.01
    odom_alpha3: float = 0.01
    odom_alpha4: float = 0.01
    odom_alpha5: float = 0.01
    recovery_alpha_slow: float = 0.001
    recovery_alpha_fast: float = 0.5
    recovery_average: Literal["ros", "mean"] = "ros"
    recovery_reset: bool = True
    recovery_injection: Literal["uniform", "scan"] = "uniform"
    recovery_max_share: float = 1.0
    injection_candidates: int = 10
    global_candidates: int = 1
    laser_max_beams: int = 60
    laser_sigma_hit: float = 0.2
    laser_z_hit: float = 0.95
    laser_z_rand: float = 0.05
    laser_combine: Literal["ros", "product"] = "ros"
    speed: float = 0.4
    duration_s: float = 60.0
    people: int = 0
    kidnap_at_s: float = 0.0
    recover_within_s: float = 30.0
    inflation_m: float = 0.27
    min_leg_m: float = 3.0
    lookahead_m: float = 0.3
    max_turn_rate: float = 1.0
    lidar_fov_deg: float = 240.0
    converge_xy_m: float = 0.5
    converge_yaw_deg: float = 15.0
    spread_xy_m: float = 0.25
    spread_yaw_deg: float = 10.0
    spread_weight: float = 0.8
    hold_s: float = 2.0
    sim_odom_scale: float = 2.0

    def __post_init__(self):
        lo = require_int("min_particles", self.min_particles, lo=1, hi=1_000_000)
        require_int("particles", self.particles, lo=lo, hi=1_000_000)
        require_choice("init", self.init, INITS)
        require_finite("init_sigma_xy", self.init_sigma_xy, lo=0.0)
        require_finite("init_sigma_yaw_deg", self.init_sigma_yaw_deg, lo=0.0)
        for k in range(1, 6):
            require_finite(f"odom_alpha{k}", getattr(self, f"odom_alpha{k}"), lo=0.0, hi=10.0)
        require_finite("recovery_alpha_slow", self.recovery_alpha_slow, lo=0.0, hi=1.0)
        require_finite("recovery_alpha_fast", self.recovery_alpha_fast, lo=0.0, hi=1.0)
        require_int("laser_max_beams", self.laser_max_beams, lo=2)
        require_finite("speed", self.speed, lo=0.0, hi=5.0, lo_open=True)
        require_finite("duration_s", self.duration_s, lo=0.0, hi=86_400.0, lo_open=True)
        require_int("people", self.people, lo=0, hi=100)
        require_finite("kidnap_at_s", self.kidnap_at_s, lo=0.0)
        require_finite("recover_within_s", self.recover_within_s, lo=0.0, lo_open=True)
        require_finite("inflation_m", self.inflation_m, lo=0.0)
        require_finite("min_leg_m", self.min_leg_m, lo=0.0)
        require_finite("lookahead_m", self.lookahead_m, lo=0.0, lo_open=True)
        require_finite("max_turn_rate", self.max_turn_rate, lo=0.0)
        require_finite("lidar_fov_deg", self.lidar_fov_deg, lo=0.0, hi=360.0, lo_open=True)
        require_finite("converge_xy_m", self.converge_xy_m, lo=0.0, lo_open=True)
        require_finite("converge_yaw_deg", self.converge_yaw_deg, lo=0.0, lo_open=True)
        require_finite("spread_xy_m", self.spread_xy_m, lo=0.0, lo_open=True)
        require_finite("spread_yaw_deg", self.spread_yaw_deg, lo=0.0, lo_open=True)
        require_finite("spread_weight", self.spread_weight, lo=0.0, hi=1.0)
        require_finite("hold_s", self.hold_s, lo=0.0)
        require_finite("sim_odom_scale", self.sim_odom_scale, lo=0.0, hi=100.0)

    @classmethod
    def ours(cls, **overrides) -> LocalizationOptions:
        """The options with our extensions beyond ROS AMCL switched on (:data:`OURS`;
        module docstring), any field overridable.

        Example:
            >>> LocalizationOptions.ours(particles=2000).laser_combine
            'product'
        """
        return cls(**{**OURS, **overrides})

    def amcl_params(self) -> AmclParams:
        """The core filter's settings (ROS defaults otherwise)."""
        return AmclParams(
            min_particles=self.min_particles,
            max_particles=self.particles,
            recovery_alpha_slow=self.recovery_alpha_slow,
            recovery_alpha_fast=self.recovery_alpha_fast,
            odom_model="omni",
            odom_alpha1=self.odom_alpha1,
            odom_alpha2=self.odom_alpha2,
            odom_alpha3=self.odom_alpha3,
            odom_alpha4=self.odom_alpha4,
            odom_alpha5=self.odom_alpha5,
            laser_max_beams=self.laser_max_beams,
            recovery_average=self.recovery_average,
            recovery_reset=self.recovery_reset,
            recovery_injection=self.recovery_injection,
            recovery_max_share=self.recovery_max_share,
            injection_candidates=self.injection_candidates,
            global_candidates=self.global_candidates,
            laser_sigma_hit=self.laser_sigma_hit,
            laser_z_hit=self.laser_z_hit,
            laser_z_rand=self.laser_z_rand,
            laser_combine=self.laser_combine,
        )


@dataclass(frozen=True)
class LocalizationJob:
    """One seeded localisation trial (picklable).

    Attributes:
        world: ``"apartment"``, ``"nursing_home"``, a world YAML or (with ``log``) a
            map_server map YAML.
        log: a scan-log CSV or a ros bag (folder or ``.bag``) to localise in, or None
            for a simulated run.
        options: the settings.
        seed: the seed of every random draw (route, noise, filter).
        initial_pose: with ``init="gaussian"`` and a log, the start (x, y, yaw) [m, m,
            rad] (a simulated run starts at its true pose).
        filter: ``"ours"`` or ``"nav2"`` (the GPL bindings; not reproducible by seed).
        scan_topic, odom_topic: the bag topics (None: the bag's only ones).
    """

    world: str = "apartment"
    log: str | None = None
    options: LocalizationOptions = field(default_factory=LocalizationOptions)
    seed: int = 0
    initial_pose: tuple[float, float, float] | None = None
    filter: Literal["ours", "nav2"] = "ours"
    scan_topic: str | None = None
    odom_topic: str | None = None

    def __post_init__(self):
        require_seed(self.seed)
        require_choice("filter", self.filter, FILTERS)
        if self.initial_pose is not None:
            p = tuple(float(v) for v in self.initial_pose)
            if len(p) != 3 or not all(math.isfinite(v) for v in p):
                raise InputError("must be finite x,y,yaw", param="initial_pose")
            object.__setattr__(self, "initial_pose", p)


class SimTrace(NamedTuple):
    """A simulated drive: the scan log plus the truth.

    Attributes:
        log: the :class:`~airis.core.scan_log.ScanLog` (t from 0, odometry, scans).
        truth: (T, 3) true poses [m, m, rad].
        kidnap_index: the first scan after the teleport, or -1.
    """

    log: ScanLog
    truth: np.ndarray
    kidnap_index: int


class LocalizationResult(NamedTuple):
    """What one run gives (JSON-ready: floats, lists, None).

    Attributes:
        converged: whether the convergence rule held (module docstring).
        converged_at_s: time of convergence since the first scan [s], or None.
        estimates: [[t, x, y, yaw], ...], one per scan [s, m, m, rad].
        position_rmse_m: simulated: RMSE of the position after convergence [m].
        yaw_rmse_deg: simulated: RMSE of the yaw after convergence [deg].
        kidnapped_at_s: the kidnapping's time [s], or None.
        recovered: whether it was recovered in time, or None.
        recovered_at_s: recovery time after the kidnapping [s], or None.
        updates: filter updates run.
        mean_update_ms: mean wall time of a filter update (sensor + resample) [ms].
        final_particles: the cloud's size at the end.
        truth: simulated: [[t, x, y, yaw], ...]; else None.
        seed: the job's seed.
    """

    converged: bool
    converged_at_s: float | None
    estimates: list
    position_rmse_m: float | None
    yaw_rmse_deg: float | None
    kidnapped_at_s: float | None
    recovered: bool | None
    recovered_at_s: float | None
    updates: int
    mean_update_ms: float
    final_particles: int
    truth: list | None
    seed: int


# ----------------------------------------------------------------------------- maps


def load_grid(world: str):
    """(World or None, OccupancyGrid) of a shipped world name, a world YAML or a map YAML
    (one with an ``image`` key)."""
    from airis.service_robot.world import WORLDS, load_world

    if world in WORLDS:
        w = load_world(world)
        return w, w.grid
    p = Path(world)
    if p.suffix in (".yaml", ".yml") and p.is_file():
        import yaml

        from airis.core.io import read_text

        try:
            doc = yaml.safe_load(read_text(p))
        except yaml.YAMLError:
            doc = None
        if isinstance(doc, dict) and "image" in doc:
            from airis.core.occupancy_grid import read_map

            return None, read_map(p)
    w = load_world(world)
    return w, w.grid


# ----------------------------------------------------------------------------- simulator


def _compose(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a ⊕ b for planar poses (rows)."""
    c, s = np.cos(a[..., 2]), np.sin(a[..., 2])
    return np.stack(
        [a[..., 0] + c * b[..., 0] - s * b[..., 1], a[..., 1] + s * b[..., 0] + c * b[..., 1],
         wrap_angle(a[..., 2] + b[..., 2])], axis=-1)  # fmt: skip


def _between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a⁻¹ ⊕ b."""
    c, s = np.cos(a[..., 2]), np.sin(a[..., 2])
    dx, dy = b[..., 0] - a[..., 0], b[..., 1] - a[..., 1]
    return np.stack([c * dx + s * dy, -s * dx + c * dy, wrap_angle(b[..., 2] - a[..., 2])], -1)


class _Router:
    """Legs between random reachable places of the inflated map."""

    def __init__(self, world, opts: LocalizationOptions, rng: np.random.Generator):
        self.world, self.opts, self.rng = world, opts, rng
        self.grid = world.grid
        self.free = world.free_mask(opts.inflation_m)
        self.costs = np.where(self.free, 0, 254).astype(np.uint8)
        iy, ix = np.nonzero(self.free)
        if ix.size == 0:
            raise InfeasibleError(
                f"no free cell {opts.inflation_m:g} m from the walls", reason="free space"
            )
        self.cells = np.column_stack([ix, iy])
        self.centres = self.grid.cell_center(self.cells)

    def random_cell(self) -> np.ndarray:
        return self.centres[self.rng.integers(self.centres.shape[0])]

    def route(self, xy: np.ndarray) -> np.ndarray:
        """A route (K, 2) from ``xy`` to a random reachable goal >= min_leg_m away."""
        start = tuple(int(v) for v in self.grid.world_to_cell(xy))
        if not self.free[start[1], start[0]]:  # nudged off the inflated map: nearest free
            k = int(np.argmin(np.hypot(*(self.centres - xy).T)))
            start = tuple(int(v) for v in self.cells[k])
        for _ in range(200):
            g = self.random_cell()
            if math.hypot(*(g - xy)) < self.opts.min_leg_m:
                continue
            gc = tuple(int(v) for v in self.grid.world_to_cell(g))
            r = grid_search(self.costs, start, gc, move_cost=1.0, connectivity=8,
                            heuristic_weight=1.0)  # fmt: skip
            if r.found:
                return np.vstack([xy[None, :], self.grid.cell_center(r.path)])
        raise InfeasibleError(
            f"no reachable goal {self.opts.min_leg_m:g} m away in 200 draws", reason="route"
        )

    def start_pose(self) -> np.ndarray:
        for _ in range(200):
            xy = self.random_cell()
            try:
                route = self.route(xy)
            except InfeasibleError:
                continue
            d = route[min(5, len(route) - 1)] - xy
            return np.array([xy[0], xy[1], math.atan2(d[1], d[0])]), route
        raise InfeasibleError("no start with a reachable goal", reason="route")


def _odom_increment(delta: np.ndarray, alphas, rng: np.random.Generator) -> np.ndarray:
    """The body increment ``delta`` (3,) as the noisy odometry reports it (omni model)."""
    a1, a2, a3, a4, a5 = alphas
    trans = math.hypot(delta[0], delta[1])
    rot = float(delta[2])
    sd_t = math.sqrt(a3 * trans**2 + a1 * rot**2)
    sd_r = math.sqrt(a4 * trans**2 + a2 * rot**2)
    sd_s = math.sqrt(a1 * rot**2 + a5 * trans**2)
    b = math.atan2(delta[1], delta[0]) if trans > 0.0 else 0.0
    t_hat = trans + rng.normal() * sd_t
    s_hat = rng.normal() * sd_s
    return np.array(
        [t_hat * math.cos(b) + s_hat * math.sin(b), t_hat * math.sin(b) - s_hat * math.cos(b),
         rot + rng.normal() * sd_r])  # fmt: skip


def simulate_route(world, options: LocalizationOptions, seed: int) -> SimTrace:
    """Drive random legs in ``world`` (module docstring) and log odometry and scans.

    Args:
        world: a :class:`~airis.service_robot.world.World`.
        options: the settings (speed, duration, people, kidnapping, odometry alphas).
        seed: the seed (route, odometry noise, lidar noise, people).

    Returns:
        The :class:`SimTrace` (scans at 10 Hz from t = 0, ``duration_s`` long).
    """
    ss = np.random.SeedSequence(require_seed(seed))
    r_route, r_odom, r_lidar, r_people = (np.random.default_rng(s) for s in ss.spawn(4))
    opts = options
    model = LidarModel()
    dt = model.period
    router = _Router(world, opts, r_route)
    pose, route = router.start_pose()
    leg = 1
    people = None
    if opts.people:
        people = WalkingPeople(world.grid, opts.people, seed=int(r_people.integers(2**31)),
                               keep_out=[[pose[0], pose[1], 1.0]])  # fmt: skip
    alphas = tuple(opts.sim_odom_scale * a for a in opts.amcl_params().alphas)
    n = math.floor(opts.duration_s / dt + 1e-9) + 1
    kidnap_k = round(opts.kidnap_at_s / dt) if opts.kidnap_at_s > 0 else -1
    if kidnap_k >= n:
        kidnap_k = -1
    t = np.arange(n) * dt
    truth = np.empty((n, 3))
    odom = np.empty((n, 3))
    ranges = np.empty((n, model.beams))
    od = np.zeros(3)
    for k in range(n):
        if k == kidnap_k:
            for _ in range(200):
                xy = router.random_cell()
                if math.hypot(*(xy - pose[:2])) >= opts.min_leg_m:
                    break
            route = router.route(xy)
            d = route[min(5, len(route) - 1)] - xy
            pose = np.array([xy[0], xy[1], math.atan2(d[1], d[0])])
            leg = 1
        truth[k], odom[k] = pose, od
        circles = people.circles() if people is not None else None
        ranges[k] = cast(world.grid, pose, model, circles=circles, rng=r_lidar).ranges
        # drive one period toward the carrot
        while leg < len(route) - 1 and math.hypot(*(route[leg] - pose[:2])) < opts.lookahead_m:
            leg += 1
        goal_d = math.hypot(*(route[-1] - pose[:2]))
        if leg >= len(route) - 1 and goal_d < 0.1:
            route, leg = router.route(pose[:2].copy()), 1
        d = route[leg] - pose[:2]
        dist = math.hypot(d[0], d[1])
        v = min(opts.speed, dist / dt) if dist > 0 else 0.0
        vw = d / dist * v if dist > 0 else np.zeros(2)
        c, s = math.cos(pose[2]), math.sin(pose[2])
        v_body = np.array([c * vw[0] + s * vw[1], -s * vw[0] + c * vw[1], 0.0])
        if v > 1e-9:
            err = float(wrap_angle(math.atan2(d[1], d[0]) - pose[2]))
            v_body[2] = float(np.clip(2.0 * err, -opts.max_turn_rate, opts.max_turn_rate))
        new = integrate(pose, v_body, dt)
        od = _compose(od, _odom_increment(_between(pose, new), alphas, r_odom))
        pose = new
        if people is not None:
            people.step(dt, robots=((pose[0], pose[1], opts.inflation_m),))
    log = ScanLog(t, odom, ranges, model.angles())
    return SimTrace(log, truth, kidnap_k)


# ----------------------------------------------------------------------------- filter


class _Filter(Protocol):
    def update(self, odom, ranges, angles) -> bool: ...

    def state(self) -> tuple[np.ndarray, np.ndarray, float]: ...

    @property
    def size(self) -> int: ...


class _Ours:
    """core Amcl behind the run's filter interface."""

    def __init__(self, grid, opts: LocalizationOptions, rng, init_pose):
        self.amcl = Amcl(grid, opts.amcl_params(), rng)
        if init_pose is None:
            self.amcl.init_uniform()
        else:
            sxy, syaw = opts.init_sigma_xy, math.radians(opts.init_sigma_yaw_deg)
            self.amcl.init_gaussian(init_pose, np.diag([sxy**2, sxy**2, syaw**2]))

    def update(self, odom, ranges, angles) -> bool:
        return self.amcl.update(odom, ranges, angles)

    def state(self):
        h = self.amcl.hypotheses()[0]
        return h.pose, h.cov, h.weight

    @property
    def size(self) -> int:
        return int(self.amcl.particles.shape[0])


def _concentrated(cov: np.ndarray, weight: float, opts: LocalizationOptions) -> bool:
    lam = float(np.linalg.eigvalsh(cov[:2, :2])[-1])
    return bool(
        weight >= opts.spread_weight
        and math.sqrt(max(lam, 0.0)) <= opts.spread_xy_m
        and math.sqrt(max(float(cov[2, 2]), 0.0)) <= math.radians(opts.spread_yaw_deg)
    )


def held_from(ok: np.ndarray, t: np.ndarray, hold_s: float, start: int = 0) -> int | None:
    """The first index ``i >= start`` with ``ok`` true at every sample of
    [t_i, t_i + hold_s] (and the log reaching t_i + hold_s), or None.

    Example:
        >>> held_from(np.array([1, 0, 1, 1, 1, 0], bool), np.arange(6.0), 2.0)
        2
    """
    run = None
    for i in range(start, ok.size):
        if not ok[i]:
            run = None
            continue
        if run is None:
            run = i
        if t[i] - t[run] >= hold_s - 1e-9:
            return run
    return None


def localize(
    grid: OccupancyGrid,
    log: ScanLog,
    options: LocalizationOptions,
    rng: np.random.Generator,
    *,
    init_pose=None,
    filter: Literal["ours", "nav2"] = "ours",
) -> tuple[np.ndarray, np.ndarray, int, float, int]:
    """Run the filter over a log.

    Args:
        grid: the map.
        log: the scans and odometry.
        options: the settings.
        rng: the filter's generator.
        init_pose: None: the global (uniform) start; else the Gaussian start's mean.
        filter: ``"ours"`` or ``"nav2"``.

    Returns:
        (estimates (T, 3), concentrated (T,) bool, updates, mean update time [ms],
        final particle count).
    """
    if filter == "nav2":
        from airis.service_robot.amcl_peer import PeerFilter

        f: _Filter = PeerFilter(grid, options, init_pose)
    else:
        f = _Ours(grid, options, rng, init_pose)
    n = log.t.size
    est = np.empty((n, 3))
    conc = np.zeros(n, bool)
    base, base_odom, ok = None, None, False
    updates, spent = 0, 0.0
    for k in range(n):
        t0 = time.perf_counter()
        did = f.update(log.odom[k], log.ranges[k], log.angles)
        if did:
            spent += time.perf_counter() - t0
            updates += 1
            pose, cov, w = f.state()
            base, base_odom = np.asarray(pose, float), log.odom[k].copy()
            ok = _concentrated(np.asarray(cov), w, options)
        if base is None:  # the nav2 filter never updates before its first scan: mean
            pose, cov, w = f.state()
            base, base_odom = np.asarray(pose, float), log.odom[k].copy()
        est[k] = _compose(base, _between(base_odom, log.odom[k]))
        conc[k] = ok
    return est, conc, updates, 1e3 * spent / max(updates, 1), f.size


def _errors(est: np.ndarray, truth: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    pos = np.hypot(est[:, 0] - truth[:, 0], est[:, 1] - truth[:, 1])
    yaw = np.abs(wrap_angle(est[:, 2] - truth[:, 2]))
    return pos, yaw


def run_localization(job: LocalizationJob) -> LocalizationResult:
    """One seeded localisation trial: simulated (``job.log`` None) or over a log.

    Raises:
        InputError: a bad world/map, log or bag (one line naming the file).
        InfeasibleError: no route in the world (reason ``"route"``/``"free space"``).
    """
    opts = job.options
    ss = np.random.SeedSequence(job.seed)
    r_sim, r_filter = ss.spawn(2)
    world, grid = load_grid(job.world)
    if job.log is None:
        if world is None:
            raise InputError("a simulated run needs a world, not a bare map", param="world")
        trace = simulate_route(world, opts, int(r_sim.generate_state(1)[0]))
        log, truth = trace.log, trace.truth
        init = truth[0] if opts.init == "gaussian" else None
    else:
        log, truth = read_log(job.log, opts, job.scan_topic, job.odom_topic), None
        if opts.init == "gaussian" and job.initial_pose is None:
            raise InputError("init gaussian with a log needs initial_pose x,y,yaw",
                             param="initial_pose")  # fmt: skip
        init = np.array(job.initial_pose) if opts.init == "gaussian" else None
    rng = np.random.default_rng(r_filter)
    est, conc, updates, ms, size = localize(grid, log, opts, rng, init_pose=init,
                                             filter=job.filter)  # fmt: skip
    t = log.t - log.t[0]
    estimates = np.column_stack([log.t, est]).tolist()
    if truth is None:
        i = held_from(conc, t, opts.hold_s)
        return LocalizationResult(
            i is not None, None if i is None else float(t[i]), estimates, None, None, None,
            None, None, updates, ms, size, None, job.seed,
        )  # fmt: skip
    pos, yaw = _errors(est, truth)
    ok = conc & (pos <= opts.converge_xy_m) & (yaw <= math.radians(opts.converge_yaw_deg))
    kid = trace.kidnap_index
    end = kid if kid >= 0 else t.size
    i = held_from(ok[:end], t[:end], opts.hold_s)
    rmse_p = rmse_y = None
    if i is not None:
        rmse_p = float(np.sqrt(np.mean(pos[i:end] ** 2)))
        rmse_y = float(np.degrees(np.sqrt(np.mean(yaw[i:end] ** 2))))
    kidnapped_at = recovered = recovered_at = None
    if kid >= 0:
        kidnapped_at = float(t[kid])
        j = held_from(ok, t, opts.hold_s, start=kid)
        recovered_at = None if j is None else float(t[j] - t[kid])
        recovered = recovered_at is not None and recovered_at <= opts.recover_within_s
    return LocalizationResult(
        i is not None, None if i is None else float(t[i]), estimates, rmse_p, rmse_y,
        kidnapped_at, recovered, recovered_at, updates, ms, size,
        np.column_stack([log.t, truth]).tolist(), job.seed,
    )  # fmt: skip


def read_log(path: str, opts: LocalizationOptions, scan_topic=None, odom_topic=None) -> ScanLog:
    """A scan-log CSV (``.csv``) or a ros bag (anything else) as a ScanLog."""
    p = Path(path)
    if p.suffix.lower() == ".csv":
        from airis.core.scan_log import read_scan_log

        return read_scan_log(p, fov=math.radians(opts.lidar_fov_deg))
    from airis.core.bag import read_scan_bag
    from airis.core.scan_log import RANGE_MAX, RANGE_MIN

    return read_scan_bag(p, scan_topic=scan_topic, odom_topic=odom_topic,
                         range_min=RANGE_MIN, range_max=RANGE_MAX)  # fmt: skip

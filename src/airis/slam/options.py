"""The options of paper 05's SLAM runs: ``airis slam simulate`` (:class:`SimOptions`) and
``airis slam run`` (:class:`Options`).

Every field is checked at construction (:mod:`airis.core.checks`): a bad value raises
:class:`~airis.errors.InputError` with ``param=`` the field, before any work. Every value
the paper omits (ERRATA 05: window size, keyframe rule, noise values, voxel sizes, UKF
parameters) is a named field here with the value we chose.

Example:
    >>> Options(methods="hsdlio,single").methods
    ('hsdlio', 'single')
    >>> Options(gps="maybe")
    Traceback (most recent call last):
    ...
    airis.errors.InputError: gps: must be one of factor, ukf, off, got 'maybe'
"""

from __future__ import annotations

from dataclasses import dataclass, field

from airis.core.checks import require_choice, require_finite, require_int, require_seed
from airis.errors import InputError

#: every method of ``airis slam run``: the paper's system, its two ablations standing in
#: for LIO-SAM and LeGO-LOAM (not installable), and the KISS-ICP peer on L1 and the fusion
METHODS: tuple[str, ...] = ("hsdlio", "single", "lidar_only", "kiss_icp", "kiss_icp_dual")
#: the paper's comparison row each ablation stands in for
PAPER_ROLE = {"hsdlio": "HSDLIO", "single": "LIO-SAM", "lidar_only": "LeGO-LOAM"}
GPS_MODES: tuple[str, ...] = ("factor", "ukf", "off")
CURVATURES: tuple[str, ...] = ("lego", "loam", "printed")
SCENES: tuple[str, ...] = ("corridor", "stairs", "street")

#: the default topics (the paper's Fig. 4 names the lidars lidar_201 and lidar_202)
TOPIC_L1 = "/lidar_201/points"
TOPIC_L2 = "/lidar_202/points"
TOPIC_IMU = "/imu/data"
TOPIC_GPS = "/gps/fix"

#: longest simulated or processed sequence [s] (a sanity bound: 2 h)
MAX_DURATION = 7200.0


def _put(obj, name: str, value) -> None:
    object.__setattr__(obj, name, value)


def _positive(name: str, value: float, hi: float = 1e6) -> float:
    return require_finite(name, value, lo=0.0, lo_open=True, hi=hi)


def _source(name: str, value: str | None) -> str | None:
    if value is None:
        return None
    if not isinstance(value, str) or not value.strip():
        raise InputError("no file or name given", param=name)
    return value


@dataclass(frozen=True)
class SimOptions:
    """The simulator's options (issue 11, item 2): scene, seed and the sensor rig.

    Attributes:
        scene: ``corridor``, ``stairs``, ``street`` (shipped reconstructions) or a scene
            YAML file (:mod:`airis.core.scene`).
        seed: every random draw (noise, dropout, biases, arrival delays) comes from it.
        duration: simulate only the first ``duration`` s of the trajectory (``None``: all).
        x_imu: x of the IMU in the L1 frame [m] (Eq. 7, garbled in print: ERRATA 05).
        lidar2_delay: L2's sweep stamps after L1's [s] (the constant offset of Sec. 3.3.2).
        arrival_min, arrival_max: message delay after the end of a sweep [s] (uniform).
        pcd_every: write every N-th raw sweep of each lidar as PCD (0: none).
        noise: sensor noise, dropout and biases on (off: exact measurements).
        extrinsics: simulate this rig (an extrinsics YAML, :mod:`airis.slam.extrinsics`)
            instead of the paper's; its IMU pose replaces ``x_imu``.
    """

    scene: str = "corridor"
    seed: int = 0
    duration: float | None = None
    x_imu: float = -0.063
    lidar2_delay: float = 0.037
    arrival_min: float = 0.005
    arrival_max: float = 0.040
    pcd_every: int = 0
    noise: bool = True
    extrinsics: str | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.scene, str) or not self.scene.strip():
            raise InputError("no scene given", param="scene")
        _put(self, "extrinsics", _source("extrinsics", self.extrinsics))
        _put(self, "seed", require_seed(self.seed))
        if self.duration is not None:
            _put(self, "duration", _positive("duration", self.duration, MAX_DURATION))
        _put(self, "x_imu", require_finite("x_imu", self.x_imu, lo=-5.0, hi=5.0))
        _put(self, "lidar2_delay",
             require_finite("lidar2_delay", self.lidar2_delay, lo=0.0, hi=0.099))  # fmt: skip
        lo = require_finite("arrival_min", self.arrival_min, lo=0.0, hi=1.0)
        hi = require_finite("arrival_max", self.arrival_max, lo=lo, hi=1.0)
        _put(self, "arrival_min", lo)
        _put(self, "arrival_max", hi)
        _put(self, "pcd_every", require_int("pcd_every", self.pcd_every, lo=0, hi=1_000_000))
        if not isinstance(self.noise, bool):
            raise InputError(f"must be true or false, got {self.noise!r}", param="noise")


@dataclass(frozen=True)
class EstimatorOptions:
    """HSDLIO's parameters (Sec. 2-3); ERRATA 05: the paper omits most of them.

    Attributes:
        window_s: fixed-lag smoother window [s] (Eq. 8; not given: 3 s).
        segment_theta_deg: segmentation angle threshold θ [deg] (LeGO-LOAM's 60°).
        min_cluster: smallest kept segment [points] (LeGO-LOAM's 30).
        curvature: ``lego`` ((Σ(r_λ − r_τ))², LeGO-LOAM's and LIO-SAM's unnormalised form, the
            one the threshold 0.1 is made for), ``loam`` (Eq. 4 with LOAM's norm,
            |Σ(r_λ − r_τ)| / (|S| r_τ): range-independent, ~0.01 at a 90° corner, so it needs
            ``edge_threshold`` ≈ 0.005) or ``printed`` (Eq. 4 as printed, no norm).
        subimages: equal sub-images per range-image row (LeGO-LOAM's 6).
        edge_threshold: curvature threshold E_th between edge and planar points. The issue
            names 0.1 (LeGO-LOAM's); with the VLP-16's 1.5 cm range noise 0.1 lets ~4 % of
            the returns on a plain wall through as "edges" (a 2σ error of the centre point
            is enough), and those sit where the rings meet the walls, fixed to the sensor,
            which pins a corridor walk to zero motion: 0.3 (measured on the corridor, see
            the closing note of issue 11).
        degeneracy_threshold: registration directions whose eigenvalue of JᵀWJ (per unit
            weight) is below this are left to the IMU (Zhang et al.'s remapping).
        keyframe_distance: a new keyframe after this translation [m].
        keyframe_angle: ... or this rotation [rad].
        gps_min_distance: travel before GPS fixes anchor the ENU frame [m].
        lidar2_edges: register L2's edge features too. Its range-image rows run across the
            corridor, so its edges are the cross-sections' corners, sampled at the same few
            sensor-relative places in every sweep; on the corridor they pulled the walk
            back (full-lap ATE 1.33 m with them, 0.37 m without): off by default, L2 gives
            planar features (floor, ceiling, walls).
        map_tilt_sigma: the lidar map's roll and pitch against gravity as a smoother state
            with this prior sigma [rad] (not in the paper; ``None``: the map's frame is the
            smoother's world, as the first keyframe froze it).
        zero_velocity_updates: a zero-velocity factor on every scan whose IMU samples show a
            standstill (not in the paper; it makes the accelerometer bias observable while
            the rig waits, which a featureless corridor needs).
    """

    window_s: float = 3.0
    segment_theta_deg: float = 60.0
    min_cluster: int = 30
    curvature: str = "lego"
    subimages: int = 6
    edge_threshold: float = 0.3
    degeneracy_threshold: float = 0.003
    keyframe_distance: float = 0.5
    keyframe_angle: float = 0.2
    gps_min_distance: float = 10.0
    zero_velocity_updates: bool = True
    map_tilt_sigma: float | None = 0.02
    lidar2_edges: bool = False

    def __post_init__(self) -> None:
        _put(self, "window_s", require_finite("window_s", self.window_s, lo=0.2, hi=600.0))
        theta = require_finite("segment_theta_deg", self.segment_theta_deg, lo=0.0,
                               lo_open=True, hi=90.0)  # fmt: skip
        _put(self, "segment_theta_deg", theta)
        _put(self, "min_cluster", require_int("min_cluster", self.min_cluster, lo=1, hi=100_000))
        require_choice("curvature", self.curvature, CURVATURES)
        _put(self, "subimages", require_int("subimages", self.subimages, lo=1, hi=360))
        _put(self, "edge_threshold", _positive("edge_threshold", self.edge_threshold, 1e3))
        _put(self, "degeneracy_threshold", require_finite(
            "degeneracy_threshold", self.degeneracy_threshold, lo=0.0, hi=1.0))  # fmt: skip
        _put(self, "keyframe_distance", require_finite(
            "keyframe_distance", self.keyframe_distance, lo=0.0, hi=100.0))  # fmt: skip
        _put(self, "keyframe_angle", require_finite(
            "keyframe_angle", self.keyframe_angle, lo=0.0, hi=3.2))  # fmt: skip
        _put(self, "gps_min_distance", require_finite(
            "gps_min_distance", self.gps_min_distance, lo=0.0, hi=1e5))  # fmt: skip
        if self.map_tilt_sigma is not None:
            _put(self, "map_tilt_sigma", require_finite(
                "map_tilt_sigma", self.map_tilt_sigma, lo=0.0, lo_open=True, hi=1.0))  # fmt: skip
        for name in ("zero_velocity_updates", "lidar2_edges"):
            if not isinstance(getattr(self, name), bool):
                raise InputError(f"must be true or false, got {getattr(self, name)!r}",
                                 param=name)  # fmt: skip


def parse_methods(value: str | tuple[str, ...] | list[str]) -> tuple[str, ...]:
    """``"hsdlio,single"`` → ``("hsdlio", "single")``: known names, no duplicates, in the
    given order."""
    items = value.split(",") if isinstance(value, str) else list(value)
    names = [str(v).strip() for v in items if str(v).strip()]
    if not names:
        raise InputError(f"no method given (choose from {', '.join(METHODS)})", param="methods")
    out: list[str] = []
    for n in names:
        require_choice("methods", n, METHODS)
        if n not in out:
            out.append(n)
    return tuple(out)


@dataclass(frozen=True)
class Topics:
    """The bag topics of the two lidars, the IMU and the GPS (``gps`` may be absent)."""

    lidar1: str = TOPIC_L1
    lidar2: str = TOPIC_L2
    imu: str = TOPIC_IMU
    gps: str = TOPIC_GPS

    @classmethod
    def parse(cls, text: str | None) -> Topics:
        """``"L1,L2,IMU[,GPS]"`` (empty parts keep the default)."""
        if text is None:
            return cls()
        parts = [p.strip() for p in text.split(",")]
        if not 3 <= len(parts) <= 4:
            raise InputError(
                f"expected L1,L2,IMU[,GPS] topics, got {len(parts)} part(s)", param="topics"
            )
        d = cls()
        names = ("lidar1", "lidar2", "imu", "gps")
        vals = {n: (p or getattr(d, n)) for n, p in zip(names, parts, strict=False)}
        return cls(**vals)


@dataclass(frozen=True)
class Options:
    """One ``airis slam run``: the input (a simulated scene or a bag), methods and HSDLIO.

    Attributes:
        scene: simulate this scene first (``corridor``, ``stairs``, ``street`` or a YAML);
            ignored when ``bag`` is given.
        bag: a rosbag2 folder (MCAP or sqlite3) or a ROS 1 ``.bag`` instead of simulating.
        groundtruth: the reference trajectory (TUM) for a bag (a simulated scene has its
            own: refused there).
        methods: the methods to run (:data:`METHODS`), comma separated or a tuple.
        extrinsics: the rig's extrinsics YAML (default: ``extrinsics.yaml`` beside the bag or
            in its parent folder, else the paper's Eq. 5-7 values); with a scene, the
            simulated rig.
        topics: ``L1,L2,IMU[,GPS]`` topic names (default: the simulator's).
        gps: ``factor`` (GPS factors when the position covariance exceeds the fix's,
            Sec. 3.2), ``ukf`` (loosely coupled UKF) or ``off``.
        seed, duration, x_imu: the simulation's (:class:`SimOptions`).
        estimator: HSDLIO's parameters.
        fail_ate_fraction: a method "fails" above this ATE / distance (issue: 5 %).
    """

    scene: str = "corridor"
    bag: str | None = None
    groundtruth: str | None = None
    methods: tuple[str, ...] | str = METHODS
    extrinsics: str | None = None
    topics: Topics | str | None = None
    gps: str = "factor"
    seed: int = 0
    duration: float | None = None
    x_imu: float = -0.063
    estimator: EstimatorOptions = field(default_factory=EstimatorOptions)
    fail_ate_fraction: float = 0.05

    def __post_init__(self) -> None:
        if self.bag is None and (not isinstance(self.scene, str) or not self.scene.strip()):
            raise InputError("no scene given", param="scene")
        _put(self, "bag", _source("bag", self.bag))
        _put(self, "groundtruth", _source("groundtruth", self.groundtruth))
        _put(self, "extrinsics", _source("extrinsics", self.extrinsics))
        _put(self, "methods", parse_methods(self.methods))
        if not isinstance(self.topics, Topics):
            _put(self, "topics", Topics.parse(self.topics))
        require_choice("gps", self.gps, GPS_MODES)
        _put(self, "seed", require_seed(self.seed))
        if self.duration is not None:
            _put(self, "duration", _positive("duration", self.duration, MAX_DURATION))
        _put(self, "x_imu", require_finite("x_imu", self.x_imu, lo=-5.0, hi=5.0))
        if not isinstance(self.estimator, EstimatorOptions):
            raise InputError("must be EstimatorOptions", param="estimator")
        _put(self, "fail_ate_fraction",
             _positive("fail_ate_fraction", self.fail_ate_fraction, 10.0))  # fmt: skip

    @property
    def simulation(self) -> SimOptions:
        """The simulator's options of a scene run."""
        return SimOptions(scene=self.scene, seed=self.seed, duration=self.duration,
                          x_imu=self.x_imu, extrinsics=self.extrinsics)  # fmt: skip

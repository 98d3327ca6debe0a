"""The options of paper 03's CHARMIE service robot (Ribeiro et al.): navigation trials
(:class:`Options`, Sec. 2.2.3, Eqs. 1–5), localisation (:class:`LocalizeOptions`, AMCL),
arm IK (:class:`IKOptions`, Table 1), chores (:class:`TaskOptions`, Sec. 3) and speech
(:class:`SayOptions`, Sec. 2.2.4).

Every field is checked at construction (:mod:`airis.core.checks`): a bad value raises
:class:`~airis.errors.InputError` with ``param=`` the field, before any work. ERRATA 03:
σ_i is the team's R/(R + d_i) by default (``sigma="printed"``: R/d_i); the arm has 5 DOF,
the hand 16 joints (a 21-DOF arm, not 22). The paper gives no β1, β2, λ_tar, Δθ, c_v or
v_max values: each is a named field with our default (:mod:`.dynamical_system`).

Example:
    >>> Options(planner="ds").planner
    'ds'
    >>> Options(planner="rrt")
    Traceback (most recent call last):
    ...
    airis.errors.InputError: planner: must be one of ds+global, ds, astar, got 'rrt'
    >>> round(Options().ds_params().delta_theta, 4)
    0.1745
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from airis.core.checks import require_choice, require_finite, require_int, require_seed
from airis.errors import InputError

__all__ = [
    "AMCL_MODES",
    "CHORE_NAMES",
    "MAPS",
    "MOVERS",
    "PLANNERS",
    "IKOptions",
    "LocalizeOptions",
    "Options",
    "SayOptions",
    "TaskOptions",
]

#: the shipped worlds (``src/airis/data/service_robot``)
MAPS: tuple[str, ...] = ("apartment", "nursing_home")
#: ``ds+global``: Eqs. 1–5 with an A* carrot (default); ``ds``: purely reactive;
#: ``astar``: the peer, grid A* (pyastar2d) + pure pursuit replanning at 2 Hz
PLANNERS: tuple[str, ...] = ("ds+global", "ds", "astar")
SIGMAS: tuple[str, ...] = ("team", "printed")
#: ``ros``: ROS amcl as specified; ``ours``: with our extensions (:mod:`.localization`)
AMCL_MODES: tuple[str, ...] = ("ros", "ours")
#: how ``task`` simulates a chore's drives
MOVERS: tuple[str, ...] = ("grid", "sim")
#: the chores of Sec. 3, as ``airis service-robot task`` names them
CHORE_NAMES: tuple[str, ...] = (
    "carry-bag",
    "find-and-bring",
    "check-patients",
    "store-groceries",
    "clean-up",
    "follow-me",
    "lay-table",
)


def _put(obj: Any, name: str, value: Any) -> None:
    object.__setattr__(obj, name, value)


def _point(obj: Any, name: str, size: int = 2) -> None:
    v = getattr(obj, name)
    if v is None:
        return
    try:
        t = tuple(float(x) for x in v)
    except (TypeError, ValueError):
        raise InputError(f"must be {size} numbers, got {v!r}", param=name) from None
    if len(t) != size or not all(math.isfinite(x) for x in t):
        raise InputError(f"must be {size} finite numbers, got {v!r}", param=name)
    _put(obj, name, t)


def _map(obj: Any, name: str = "map") -> None:
    v = getattr(obj, name)
    if not isinstance(v, str) or not v.strip():
        raise InputError(
            f"must be {' or '.join(MAPS)} or a world/map YAML file, got {v!r}", param=name
        )


@dataclass(frozen=True)
class Options:
    """``airis service-robot navigate``: seeded navigation trials (Sec. 2.2.3).

    Attributes:
        map: ``apartment``, ``nursing_home``, a world YAML or a ROS map_server YAML.
        start: the start (x, y) [m], or None for random start–goal pairs.
        goal: the goal (x, y) [m], or None (random pairs; with ``goal_place`` a place).
        goal_place: a place of the world to drive to (its pose), instead of ``goal``.
        trials: number of trials (random pairs: reachable, ≥ ``min_distance`` apart).
        people: walking people in every trial.
        planner: one of :data:`PLANNERS`.
        sigma: Eq. 2's σ_i, ``team`` (default) or ``printed`` (ERRATA 03).
        beta1, beta2: Eq. 3's repulsion strength [1/s] and decay length [m].
        lambda_tar: Eq. 4's target attraction [1/s].
        delta_theta_deg: Eq. 2's sector angle Δθ [deg].
        c_v: the speed attractor's rate [1/s] (ours: the paper prints no equation).
        v_max: the cruise speed [m/s].
        goal_tolerance: the trial succeeds within this distance of the goal [m].
        time_limit: a trial fails after this long [s].
        min_distance: random start–goal pairs are at least this far apart [m].
        seed: the seed of pairs, people and sensor noise.
    """

    map: str = "apartment"
    start: tuple[float, float] | None = None
    goal: tuple[float, float] | None = None
    goal_place: str | None = None
    trials: int = 50
    people: int = 2
    planner: str = "ds+global"
    sigma: str = "team"
    beta1: float = 10.0
    beta2: float = 0.5
    lambda_tar: float = 1.5
    delta_theta_deg: float = 10.0
    c_v: float = 2.0
    v_max: float = 0.5
    goal_tolerance: float = 0.10
    time_limit: float = 120.0
    min_distance: float = 3.0
    seed: int = 0

    def __post_init__(self) -> None:
        _map(self)
        _point(self, "start")
        _point(self, "goal")
        if (self.start is None) != (self.goal is None and self.goal_place is None):
            raise InputError(
                "give both --start and --goal (x,y or a place), or neither for random pairs",
                param="start",
            )
        if self.goal is not None and self.goal_place is not None:
            raise InputError("give --goal as x,y or as a place, not both", param="goal")
        require_int("trials", self.trials, lo=1, hi=100_000)
        require_int("people", self.people, lo=0, hi=50)
        require_choice("planner", self.planner, PLANNERS)
        require_choice("sigma", self.sigma, SIGMAS)
        require_finite("beta1", self.beta1, lo=0.0, hi=1e4)
        require_finite("beta2", self.beta2, lo=0.0, hi=100.0, lo_open=True)
        require_finite("lambda_tar", self.lambda_tar, lo=0.0, hi=1e4, lo_open=True)
        require_finite("delta_theta_deg", self.delta_theta_deg, lo=0.0, hi=180.0, lo_open=True)
        require_finite("c_v", self.c_v, lo=0.0, hi=1e4, lo_open=True)
        require_finite("v_max", self.v_max, lo=0.0, hi=5.0, lo_open=True)
        require_finite("goal_tolerance", self.goal_tolerance, lo=0.0, lo_open=True)
        require_finite("time_limit", self.time_limit, lo=0.0, hi=1e5, lo_open=True)
        require_finite("min_distance", self.min_distance, lo=0.0)
        require_seed(self.seed)

    def ds_params(self):
        """The :class:`~airis.service_robot.dynamical_system.DSParams` of these options."""
        from airis.service_robot.dynamical_system import DSParams

        return DSParams(beta1=self.beta1, beta2=self.beta2, lambda_tar=self.lambda_tar,
                        delta_theta=math.radians(self.delta_theta_deg), sigma=self.sigma,
                        c_v=self.c_v, v_max=self.v_max)  # fmt: skip


@dataclass(frozen=True)
class LocalizeOptions:
    """``airis service-robot localize``: AMCL on a simulated drive or a recorded log.

    Attributes:
        map: as :attr:`Options.map`.
        log: a scan-log CSV or a rosbag (a ROS 2 bag folder with its metadata.yaml, or
            its .mcap / .db3 file, or a ROS 1 .bag); None simulates drives.
        particles: the most particles (KLD sampling's max_particles).
        runs: simulated drives (ignored with ``log``).
        lidar_fov_deg: the scan log's field of view [deg] (beams evenly over it).
        kidnap: simulated drives also teleport the robot once (kidnapping).
        amcl: ``ros`` (ROS amcl's models and recovery, ROS defaults but the odometry
            α1–α5, 0.01, and α_fast 0.5: :mod:`.localization`) or ``ours``
            (ROS plus our extensions: the likelihood field's product rule, scan-scored
            random-pose injection, no recovery reset; :mod:`.localization`).
        seed: the seed of the drives and of the filter.
    """

    map: str = "apartment"
    log: str | None = None
    particles: int = 5000
    runs: int = 1
    lidar_fov_deg: float = 240.0
    kidnap: bool = False
    amcl: str = "ros"
    seed: int = 0

    def __post_init__(self) -> None:
        _map(self)
        require_int("particles", self.particles, lo=10, hi=1_000_000)
        require_int("runs", self.runs, lo=1, hi=10_000)
        require_finite("lidar_fov_deg", self.lidar_fov_deg, lo=0.0, hi=360.0, lo_open=True)
        if not isinstance(self.kidnap, bool):
            raise InputError("must be true or false", param="kidnap")
        require_choice("amcl", self.amcl, AMCL_MODES)
        require_seed(self.seed)


@dataclass(frozen=True)
class IKOptions:
    """``airis service-robot ik``: Table 1's arm to targets in DH frame 0.

    Attributes:
        target: one target (x, y, z) [m], or None.
        targets: a CSV of targets (header ``x,y,z[,ax,ay,az]``), or None.
        joint_limit_deg: the symmetric joint limit [deg] (the paper's ±90°).
        seed: the seed of the IK restarts.
    """

    target: tuple[float, float, float] | None = None
    targets: str | None = None
    joint_limit_deg: float = 90.0
    seed: int = 0

    def __post_init__(self) -> None:
        _point(self, "target", 3)
        if (self.target is None) == (self.targets is None):
            raise InputError("give exactly one of --target x,y,z and --targets FILE.csv",
                             param="target")  # fmt: skip
        require_finite("joint_limit_deg", self.joint_limit_deg, lo=0.0, hi=180.0, lo_open=True)
        require_seed(self.seed)


@dataclass(frozen=True)
class TaskOptions:
    """``airis service-robot task``: randomized episodes of the chores of Sec. 3.

    Attributes:
        chores: the chores to run (:data:`CHORE_NAMES`; ``"all"`` or a comma list).
        world: as :attr:`Options.map` (a world YAML: places, objects, people); None: each
            chore's own (``nursing_home`` for check-patients, else ``apartment``).
        episodes: episodes per chore.
        recall: the perception oracle's object detection rate (the other rates:
            :class:`~airis.service_robot.perception.PerceptionRates`).
        false_positive: the perception oracle's object false-positive rate.
        mover: how the drives are simulated: ``grid`` (A* routes at cruise speed) or
            ``sim`` (closed-loop DS navigation with walking people; slower).
        people: walking people in each ``sim`` drive.
        seed: the seed of the episodes (episode k of a chore uses seed + k).
    """

    chores: tuple[str, ...] | str = CHORE_NAMES
    world: str | None = None
    episodes: int = 20
    recall: float = 0.85
    false_positive: float = 0.05
    mover: str = "grid"
    people: int = 2
    seed: int = 0

    def __post_init__(self) -> None:
        v = self.chores
        names = v.split(",") if isinstance(v, str) else list(v)
        names = [str(n).strip().lower().replace("_", "-") for n in names if str(n).strip()]
        if "all" in names:
            names = list(CHORE_NAMES)
        bad = [n for n in names if n not in CHORE_NAMES]
        if bad or not names:
            raise InputError(f"unknown chore {(bad or [''])[0]!r} "
                             f"(choose from {', '.join(CHORE_NAMES)}, all)",
                             param="chores")  # fmt: skip
        _put(self, "chores", tuple(n for n in CHORE_NAMES if n in names))
        if self.world is not None:
            _map(self, "world")
        require_int("episodes", self.episodes, lo=1, hi=100_000)
        require_finite("recall", self.recall, lo=0.0, hi=1.0, lo_open=True)
        require_finite("false_positive", self.false_positive, lo=0.0, hi=1.0, hi_open=True)
        require_choice("mover", self.mover, MOVERS)
        require_int("people", self.people, lo=0, hi=50)
        require_seed(self.seed)


@dataclass(frozen=True)
class SayOptions:
    """``airis service-robot say``: one sentence through the speech front end.

    Attributes:
        text: the recognised sentence.
        world: the world whose users, rooms, objects and places are the keywords
            (``apartment`` also has the default user names).
    """

    text: str = "CHARMIE, bring me the cup from the kitchen"
    world: str = "apartment"

    def __post_init__(self) -> None:
        if not isinstance(self.text, str):
            raise InputError("must be text", param="text")
        _map(self, "world")

"""Seeded navigation trials of paper 03's CHARMIE (Ribeiro et al., Sec. 2.2.3, Eqs. 1–5;
issue 14 "Must show": seeded trials per map with 2 walking people, success rate,
collisions, path length against the inflated-map optimum). ERRATA 03: the paper reports
no such benchmark, so the metrics below are ours.

* :func:`sample_pairs`: random start/goal pairs, seeded: both on free cells of the map
  inflated by the robot radius (:meth:`~airis.service_robot.world.World.random_free_pose`,
  the start with a uniform yaw), at least ``min_distance`` (3 m) apart in a straight
  line, and connected on that inflated map (:meth:`~airis.service_robot.route.
  RoutePlanner.optimal_length` finite). Every planner gets the same pairs for one seed.
* :class:`TrialJob` (a frozen, picklable value) and :func:`run_trial` (a top-level
  function) run one trial with :func:`~airis.service_robot.simulation.simulate`, so the
  caller maps them with :func:`airis.core.executor.make_executor`; the world and its
  route planner are built once per process (:func:`~airis.core.executor.worker_cache`).
  Trial ``i`` of seed ``s`` seeds its people and its lidar noise from
  ``SeedSequence([s, i])``: the same seed gives the same numbers.
* :func:`make_navigator`: ``ds+global`` and ``ds`` are :class:`~airis.service_robot.
  ds_navigator.DSNavigator`; ``astar`` is the peer, :class:`~airis.service_robot.
  pursuit_peer.PursuitPeer` (grid A* + pure pursuit, imported lazily) at the same v_max.
* :func:`summarize`: ``success_rate`` (successes / trials), ``collisions`` (trials that
  ended in any contact, people walking into the robot included), ``mean_time_s``,
  ``mean_path_length_m`` and ``mean_optimal_length_m`` (means over the **successful**
  trials, so the two lengths compare like with like), ``path_ratio`` (the mean over the
  successful trials of path / optimum), ``min_clearance_m`` (the smallest footprint
  clearance over all trials). The optimum is the string-pulled A* length on the inflated
  map (:meth:`~airis.service_robot.route.RoutePlanner.optimal_length`: the grid path
  shortened by line of sight, start to goal; close to the any-angle shortest path).

Example:
    >>> jobs = make_jobs("apartment", 2, people=0, seed=3)
    >>> len(jobs), jobs[0].planner, bool(np.hypot(*np.subtract(jobs[0].start[:2],
    ...                                                      jobs[0].goal)) >= 3.0)
    (2, 'ds+global', True)
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from airis.core.checks import require_choice, require_finite, require_int, require_seed
from airis.core.executor import worker_cache
from airis.core.lidar2d import occupied_mask
from airis.errors import InfeasibleError
from airis.service_robot.ds_navigator import DSNavigator, NavigatorParams
from airis.service_robot.dynamical_system import ROBOT_RADIUS, DSParams
from airis.service_robot.people import WalkingPeople
from airis.service_robot.route import RouteParams, RoutePlanner
from airis.service_robot.simulation import SimParams, simulate
from airis.service_robot.world import World, load_world

__all__ = [
    "PLANNERS",
    "NavigationSummary",
    "NavigationTrial",
    "Pair",
    "TrialJob",
    "make_jobs",
    "make_navigator",
    "run_trial",
    "sample_pairs",
    "summarize",
]

#: ``ds+global`` (DS toward an A* carrot), ``ds`` (purely reactive), ``astar`` (the peer)
PLANNERS = ("ds+global", "ds", "astar")
#: people keep this far from the robot's start when they are placed [m]
_PEOPLE_KEEP_OUT = 1.0


class Pair(NamedTuple):
    """A start/goal pair.

    Attributes:
        start: (x, y, yaw) [m, m, rad].
        goal: (x, y) [m].
        optimal_length: the string-pulled A* length on the inflated map [m].
    """

    start: tuple[float, float, float]
    goal: tuple[float, float]
    optimal_length: float


@dataclass(frozen=True)
class TrialJob:
    """One navigation trial: everything :func:`run_trial` needs (picklable).

    Attributes:
        map: a shipped world name (``apartment``, ``nursing_home``) or a world YAML path.
        planner: one of :data:`PLANNERS`.
        start: (x, y, yaw) [m, m, rad].
        goal: (x, y) [m].
        people: walking people [-].
        seed: the seed of the trial's people and lidar noise.
        index: the trial's number (with ``seed``, the seed sequence).
        ds: the :class:`~airis.service_robot.dynamical_system.DSParams`.
        nav: the :class:`~airis.service_robot.ds_navigator.NavigatorParams`.
        route: the :class:`~airis.service_robot.route.RouteParams`.
        sim: the :class:`~airis.service_robot.simulation.SimParams`.
        record_trajectory: keep the trajectory in the result.
    """

    map: str
    planner: str
    start: tuple[float, float, float]
    goal: tuple[float, float]
    people: int = 2
    seed: int = 0
    index: int = 0
    ds: DSParams = field(default_factory=DSParams)
    nav: NavigatorParams = field(default_factory=NavigatorParams)
    route: RouteParams = field(default_factory=RouteParams)
    sim: SimParams = field(default_factory=SimParams)
    record_trajectory: bool = False

    def __post_init__(self) -> None:
        require_choice("planner", self.planner, PLANNERS)
        require_int("people", self.people, lo=0, hi=50)
        require_seed(self.seed)
        require_int("index", self.index, lo=0)
        object.__setattr__(self, "start", tuple(float(v) for v in self.start))
        object.__setattr__(self, "goal", tuple(float(v) for v in self.goal))
        if len(self.start) != 3 or len(self.goal) != 2:
            raise ValueError("start must be (x, y, yaw) and goal (x, y)")
        for name, v in (("start", self.start), ("goal", self.goal)):
            for x in v:
                require_finite(name, x)


class NavigationTrial(NamedTuple):
    """One trial's result (JSON-ready), :class:`~airis.service_robot.simulation.
    TrialRecord`'s fields plus ``index``, ``planner`` and ``optimal_length_m``."""

    index: int
    planner: str
    start: list
    goal: list
    success: bool
    collided: bool
    collision: str
    approach_speed: float
    time_s: float
    path_length_m: float
    optimal_length_m: float
    min_clearance_m: float
    reason: str
    replans: int
    trajectory: list


class NavigationSummary(NamedTuple):
    """The trials' metrics (module docstring).

    Attributes:
        trials: number of trials.
        successes: trials that reached the goal.
        success_rate: successes / trials.
        collisions: trials ending in a contact (walls or people, any cause).
        wall_collisions: of those, with a wall.
        person_collisions: of those, with a person.
        robot_collisions: contacts where the robot moved toward the obstacle faster than
            0.05 m/s (``approach_speed``), i.e. not a person walking into it.
        mean_time_s: mean time of the successful trials [s].
        mean_path_length_m: mean path length of the successful trials [m].
        mean_optimal_length_m: mean inflated-map optimum of the successful trials [m].
        path_ratio: mean of path / optimum over the successful trials.
        min_clearance_m: smallest footprint clearance over all trials [m].
    """

    trials: int
    successes: int
    success_rate: float
    collisions: int
    wall_collisions: int
    person_collisions: int
    robot_collisions: int
    mean_time_s: float
    mean_path_length_m: float
    mean_optimal_length_m: float
    path_ratio: float
    min_clearance_m: float


def _world(name: str) -> World:
    return worker_cache(("service_robot.world", name), lambda: load_world(name))


def _planner(name: str, params: RouteParams) -> RoutePlanner:
    return worker_cache(
        ("service_robot.route_planner", name, params),
        lambda: RoutePlanner(_world(name).grid, params),
    )


def _mask(name: str) -> np.ndarray:
    return worker_cache(
        ("service_robot.obstacle_mask", name),
        lambda: occupied_mask(_world(name).grid, unknown_is_obstacle=True),
    )


def make_navigator(
    planner: str,
    grid,
    ds: DSParams | None = None,
    nav: NavigatorParams | None = None,
    *,
    route_planner: RoutePlanner | None = None,
):
    """The navigator of ``planner`` (:data:`PLANNERS`) on ``grid``.

    Args:
        planner: ``ds+global``, ``ds`` or ``astar``.
        grid: the map (an :class:`~airis.core.occupancy_grid.OccupancyGrid`).
        ds: the DS parameters (also the peer's v_max).
        nav: the DS navigator's parameters (ignored by the peer).
        route_planner: a prebuilt route planner of ``grid`` for ``ds+global``.

    Returns:
        A :class:`~airis.service_robot.navigator.Navigator`.
    """
    require_choice("planner", planner, PLANNERS)
    ds = DSParams() if ds is None else ds
    if planner == "astar":
        from airis.service_robot.pursuit_peer import PursuitParams, PursuitPeer

        return PursuitPeer(grid, PursuitParams(v_max=ds.v_max, robot_radius=ds.robot_radius))
    return DSNavigator(grid, ds, planner, nav=nav, planner=route_planner)


def sample_pairs(
    world: World,
    count: int,
    seed: int = 0,
    *,
    min_distance: float = 3.0,
    clearance: float = ROBOT_RADIUS,
    route_planner: RoutePlanner | None = None,
    max_draws: int = 1000,
) -> list[Pair]:
    """``count`` seeded random start/goal pairs (module docstring).

    Args:
        world: the world.
        count: number of pairs.
        seed: the seed.
        min_distance: the straight-line distance a pair spans at least [m].
        clearance: the inflation radius of the free cells [m].
        route_planner: the planner whose :meth:`optimal_length` checks reachability.
        max_draws: draws allowed per pair before giving up.

    Raises:
        InfeasibleError: no valid pair within ``max_draws`` draws (reason "no pair").
    """
    count = require_int("trials", count, lo=0, hi=1_000_000)
    min_distance = require_finite("min_distance", min_distance, lo=0.0)
    rp = route_planner or RoutePlanner(world.grid, RouteParams(robot_radius=clearance))
    rng = np.random.default_rng(require_seed(seed))
    out: list[Pair] = []
    for _ in range(count):
        for _draw in range(max_draws):
            s = world.random_free_pose(rng, clearance)
            g = world.random_free_pose(rng, clearance)[:2]
            if math.hypot(*(s[:2] - g)) < min_distance:
                continue
            try:
                length = rp.optimal_length(s[:2], g)
            except InfeasibleError:
                continue
            out.append(Pair(tuple(map(float, s)), tuple(map(float, g)), length))
            break
        else:
            raise InfeasibleError(
                f"no reachable start/goal pair {min_distance:g} m apart in {max_draws} draws",
                reason="no pair",
            )
    return out


def make_jobs(
    map: str,
    trials: int,
    planner: str = "ds+global",
    *,
    people: int = 2,
    seed: int = 0,
    ds: DSParams | None = None,
    nav: NavigatorParams | None = None,
    route: RouteParams | None = None,
    sim: SimParams | None = None,
    min_distance: float = 3.0,
    record_trajectory: bool | None = None,
) -> list[TrialJob]:
    """The :class:`TrialJob` of each of ``trials`` seeded random pairs on ``map``.

    ``record_trajectory`` defaults to True for a single trial (the CLI's ``--trials 1``).
    """
    require_choice("planner", planner, PLANNERS)
    world = _world(map)
    rp = RouteParams() if route is None else route
    pairs = sample_pairs(world, trials, seed, min_distance=min_distance,
                         route_planner=_planner(map, rp))  # fmt: skip
    keep = trials == 1 if record_trajectory is None else bool(record_trajectory)
    return [
        TrialJob(
            map=map,
            planner=planner,
            start=p.start,
            goal=p.goal,
            people=people,
            seed=seed,
            index=i,
            ds=DSParams() if ds is None else ds,
            nav=nav or NavigatorParams(),
            route=rp,
            sim=sim or SimParams(),
            record_trajectory=keep,
        )
        for i, p in enumerate(pairs)
    ]


def run_trial(job: TrialJob) -> NavigationTrial:
    """Run one :class:`TrialJob` (top-level and picklable: map it with an executor)."""
    world = _world(job.map)
    grid = world.grid
    rp = _planner(job.map, job.route)
    people_seed, lidar_seed = np.random.SeedSequence([job.seed, job.index]).generate_state(2)
    people = None
    if job.people:
        keep_out = [[job.start[0], job.start[1], job.ds.robot_radius + _PEOPLE_KEEP_OUT]]
        people = WalkingPeople(grid, job.people, seed=int(people_seed), keep_out=keep_out)
    navigator = make_navigator(job.planner, grid, job.ds, job.nav, route_planner=rp)
    sim = job.sim
    if sim.goal_tolerance != job.nav.goal_tolerance and job.planner != "astar":
        navigator = make_navigator(
            job.planner, grid, job.ds,
            dataclasses.replace(job.nav, goal_tolerance=min(sim.goal_tolerance,
                                                            job.nav.goal_tolerance)),
            route_planner=rp,
        )  # fmt: skip
    rec = simulate(grid, navigator, job.start, job.goal, people=people, params=sim,
                   seed=int(lidar_seed), record_trajectory=job.record_trajectory,
                   mask=_mask(job.map))  # fmt: skip
    try:
        optimum = rp.optimal_length(job.start[:2], job.goal)
    except (InfeasibleError, ValueError):
        optimum = math.nan
    return NavigationTrial(index=job.index, planner=job.planner,
                           optimal_length_m=float(optimum), **rec._asdict())  # fmt: skip


def summarize(trials: Sequence[NavigationTrial]) -> NavigationSummary:
    """The :class:`NavigationSummary` of ``trials`` (module docstring; NaN means where
    no trial succeeded)."""
    n = len(trials)
    ok = [t for t in trials if t.success]

    def mean(values) -> float:
        return float(np.mean(values)) if len(values) else math.nan

    return NavigationSummary(
        trials=n,
        successes=len(ok),
        success_rate=len(ok) / n if n else math.nan,
        collisions=sum(t.collided for t in trials),
        wall_collisions=sum(t.collision == "wall" for t in trials),
        person_collisions=sum(t.collision == "person" for t in trials),
        robot_collisions=sum(t.collided and t.approach_speed > 0.05 for t in trials),
        mean_time_s=mean([t.time_s for t in ok]),
        mean_path_length_m=mean([t.path_length_m for t in ok]),
        mean_optimal_length_m=mean([t.optimal_length_m for t in ok]),
        path_ratio=mean(
            [t.path_length_m / t.optimal_length_m for t in ok if t.optimal_length_m > 0]
        ),
        min_clearance_m=float(min((t.min_clearance_m for t in trials), default=math.nan)),
    )

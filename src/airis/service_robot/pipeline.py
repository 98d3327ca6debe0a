"""Paper 03's CHARMIE service robot (Ribeiro et al.) top to bottom.

* :func:`run` (``navigate``): seeded navigation trials with walking people, the
  dynamical-systems navigator of Sec. 2.2.3 (Eqs. 1–5) with an A* carrot, purely
  reactive, or the A* + pure-pursuit peer;
* :func:`localize`: ROS-style AMCL on simulated drives or a recorded scan log / rosbag;
* :func:`ik`: Table 1's arm (standard DH) to targets, LM on Pinocchio Jacobians;
* :func:`task`: the chores of Sec. 3 as state machines, randomized episodes;
* :func:`say`: speech as text (Sec. 2.2.4): wake word, slots, confirmation.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from airis.core.system import Progress, no_progress
from airis.errors import InputError
from airis.service_robot.options import (
    IKOptions,
    LocalizeOptions,
    Options,
    SayOptions,
    TaskOptions,
)
from airis.service_robot.result import IKResult, LocalizeResult, Result, SayResult, TaskResult

if TYPE_CHECKING:
    from airis.core.executor import Executor

__all__ = ["DEFAULT_TARGET", "KIDNAP_AT_S", "ik", "localize", "run", "say", "task"]

#: ``airis service-robot ik`` without a target: FK of q = (0.3, 0.4, −0.2, 0.5, 0) rad,
#: rounded to the millimetre [m]
DEFAULT_TARGET: tuple[float, float, float] = (0.493, 0.305, -0.238)
#: ``--kidnap``: the robot is teleported after this much of the drive [s]
KIDNAP_AT_S: float = 30.0


def load(name_or_path: str):
    """The world of a shipped name or a world YAML (a ROS map YAML gives a bare world)."""
    from airis.service_robot.world import load_world

    return load_world(name_or_path)


def _jobs(options: Options, world) -> list:
    """The trials' jobs: the user's start and goal (checked), or seeded random pairs; the
    trajectories are kept for the figure (the JSON has one only with a single trial)."""
    import dataclasses

    import numpy as np

    from airis.service_robot.navigation import TrialJob, make_jobs
    from airis.service_robot.route import RouteParams, RoutePlanner
    from airis.service_robot.simulation import SimParams

    ds = options.ds_params()
    sim = dataclasses.replace(SimParams(), time_limit=options.time_limit,
                              goal_tolerance=options.goal_tolerance)  # fmt: skip
    if options.start is None:
        return make_jobs(options.map, options.trials, options.planner, people=options.people,
                         seed=options.seed, ds=ds, sim=sim, min_distance=options.min_distance,
                         record_trajectory=True)  # fmt: skip
    goal = options.goal
    if goal is None:
        if not world.places:
            raise InputError(f"map {world.name!r} has no places: give --goal as x,y",
                             param="goal_place")  # fmt: skip
        try:
            goal = tuple(float(v) for v in world.place(options.goal_place).pose[:2])
        except InputError as exc:
            raise InputError(str(exc).split(": ", 1)[-1], param="goal_place") from None
    rp = RouteParams()
    planner = RoutePlanner(world.grid, rp)
    planner.optimal_length(options.start, goal)  # InputError (blocked) or no route
    sx, sy = options.start
    yaw = float(np.arctan2(goal[1] - sy, goal[0] - sx))
    return [TrialJob(map=options.map, planner=options.planner, start=(sx, sy, yaw), goal=goal,
                     people=options.people, seed=options.seed, index=i, ds=ds, route=rp,
                     sim=sim, record_trajectory=True)
            for i in range(options.trials)]  # fmt: skip


def run(options: Options, progress: Progress | None = None,
        executor: Executor | None = None) -> Result:  # fmt: skip
    """Navigation trials (Sec. 2.2.3): each job's closed-loop simulation with walking
    people, through the executor; the summary over them."""
    from airis.service_robot.navigation import run_trial, summarize

    report = progress or no_progress
    world = load(options.map)
    jobs = _jobs(options, world)
    trials = _executor(executor).map(
        run_trial, jobs, on_progress=lambda done, total: report("trials", done, total)
    )
    s = summarize(trials)

    def num(v: float, nd: int = 4):
        return None if not math.isfinite(v) else round(float(v), nd)

    rows = []
    for t in trials:
        row = {"start": [round(v, 4) for v in t.start], "goal": [round(v, 4) for v in t.goal],
               "success": bool(t.success), "collided": bool(t.collided),
               "collision": t.collision, "time_s": round(t.time_s, 3),
               "path_length_m": round(t.path_length_m, 4),
               "optimal_length_m": num(t.optimal_length_m),
               "min_clearance_m": num(t.min_clearance_m), "replans": int(t.replans),
               "reason": t.reason}  # fmt: skip
        rows.append(row)
    data: dict[str, Any] = {
        "map": world.name,
        "planner": options.planner,
        "sigma": options.sigma,
        "people": options.people,
        "success_rate": num(s.success_rate),
        "collisions": int(s.collisions),
        "wall_collisions": int(s.wall_collisions),
        "person_collisions": int(s.person_collisions),
        "mean_time_s": num(s.mean_time_s, 3),
        "mean_path_length_m": num(s.mean_path_length_m),
        "mean_optimal_length_m": num(s.mean_optimal_length_m),
        "path_ratio": num(s.path_ratio),
        "min_clearance_m": num(s.min_clearance_m),
        "trials": rows,
    }
    if len(trials) == 1:
        data["trajectory"] = [[round(v, 4) for v in p] for p in trials[0].trajectory]
    full = [dict(r, trajectory=t.trajectory) for r, t in zip(rows, trials, strict=True)]
    return Result(options, data, grid=world.grid, trials=full)


def say(options: SayOptions) -> SayResult:
    """One sentence: intent, slots fuzzy-matched to the world's keywords, confirmation."""
    from airis.service_robot.speech import DEFAULT_VOCABULARY, parse, world_vocabulary

    world = load(options.world)
    extra = DEFAULT_VOCABULARY.users if world.name == "apartment" else ()
    vocab, names = world_vocabulary(world, extra_users=extra)
    p = parse(options.text, vocab)
    data: dict[str, Any] = {
        "text": options.text,
        "world": world.name,
        "intent": p.intent,
        "slots": dict(p.slots),
        "confirm": p.confirm,
        "confidence": round(float(p.confidence), 4),
        "names": {k: names.get(v, v) for k, v in p.slots.items()},
    }
    return SayResult(options, data)


def _executor(executor: Executor | None) -> Executor:
    from airis.core.executor import InProcessExecutor

    return executor if executor is not None else InProcessExecutor()


def ik(options: IKOptions) -> IKResult:
    """Table 1's arm to each target (LM on Pinocchio Jacobians; unreachable flagged)."""
    from airis.service_robot.arm import Arm
    from airis.service_robot.ik_targets import IKTarget, read_targets, solve_targets

    arm = Arm(joint_limit=math.radians(options.joint_limit_deg))
    if options.targets is not None:
        targets = read_targets(options.targets)
    else:
        targets = [IKTarget(options.target)]
    sols = solve_targets(arm, targets, seed=options.seed)
    rows = []
    for t, sol in zip(targets, sols, strict=True):
        row = {
            "target": [float(v) for v in sol.target],
            "reachable": bool(sol.reachable),
            "q": [float(v) for v in sol.q],
            "position_error_m": float(sol.position_error_m),
        }
        if t.axis is not None:
            row["axis"] = [float(v) for v in t.axis]
        rows.append(row)
    data = {"frame": "DH frame 0", "joint_limit_deg": options.joint_limit_deg,
            "targets": len(rows), "reachable": sum(r["reachable"] for r in rows),
            "solutions": rows}  # fmt: skip
    return IKResult(options, data)


def task(options: TaskOptions, progress: Progress | None = None,
        executor: Executor | None = None) -> TaskResult:  # fmt: skip
    """Randomized episodes of each chore (episode k with seed ``seed + k``)."""
    from airis.service_robot.chores import ChoreJob, mermaid, run_chore, summarize
    from airis.service_robot.perception import PerceptionRates

    report = progress or no_progress
    rates = PerceptionRates(object_recall=options.recall,
                            object_false_positive=options.false_positive)  # fmt: skip
    world = "" if options.world is None else options.world
    if world:
        load(world)  # a bad world fails before any episode
    jobs = [ChoreJob(c, world, options.seed + k, rates, options.mover, options.people)
            for c in options.chores for k in range(options.episodes)]  # fmt: skip
    episodes = _executor(executor).map(
        run_chore, jobs, on_progress=lambda done, total: report("episodes", done, total)
    )
    chores: dict[str, Any] = {}
    worlds = set()
    for c in options.chores:
        eps = [e for e in episodes if e.chore == c]
        worlds.update(e.world for e in eps)
        s = summarize(eps)
        chores[c] = {"success_rate": round(s.success_rate, 4), "collisions": s.collisions,
                     "mean_time_s": round(s.mean_time_s, 2),
                     "states": {k: v for k, v in s.states.items() if v},
                     "unreached_states": [k for k, v in s.states.items() if not v],
                     "branches": s.branches,
                     "failures": [{"seed": e.seed, "outcome": e.outcome, "expected": e.expected,
                                   "reason": e.reason} for e in eps if not e.success]}  # fmt: skip
    data = {"world": ",".join(sorted(worlds)), "episodes": options.episodes,
            "mover": options.mover, "chores": chores}  # fmt: skip
    return TaskResult(options, data, mermaid={c: mermaid(c) for c in options.chores})


def localize(options: LocalizeOptions, progress: Progress | None = None,
        executor: Executor | None = None) -> LocalizeResult:  # fmt: skip
    """AMCL from a uniform cloud on simulated drives (``runs``) or on the user's log."""
    import dataclasses

    from airis.service_robot.localization import (
        LocalizationJob,
        LocalizationOptions,
        run_localization,
    )

    report = progress or no_progress
    base = LocalizationOptions.ours() if options.amcl == "ours" else LocalizationOptions()
    opts = dataclasses.replace(
        base,
        particles=options.particles,
        min_particles=min(base.min_particles, options.particles),
        lidar_fov_deg=options.lidar_fov_deg,
        kidnap_at_s=KIDNAP_AT_S if options.kidnap and options.log is None else 0.0,
    )
    runs = 1 if options.log is not None else options.runs
    jobs = [LocalizationJob(world=options.map, log=options.log, options=opts,
                            seed=options.seed + k) for k in range(runs)]  # fmt: skip
    results = _executor(executor).map(
        run_localization, jobs, on_progress=lambda done, total: report("drives", done, total)
    )
    first = results[0]
    data: dict[str, Any] = {
        "source": options.log if options.log is not None else f"simulated drive in {options.map}",
        "map": options.map,
        "particles": options.particles,
        "amcl": options.amcl,
        "converged": bool(first.converged),
        "converged_at_s": first.converged_at_s,
        "estimates": first.estimates,
        "updates": first.updates,
        "mean_update_ms": first.mean_update_ms,
    }
    if options.log is None:
        data["position_rmse_m"] = first.position_rmse_m
        data["yaw_rmse_deg"] = first.yaw_rmse_deg
        data["truth"] = first.truth
        if options.kidnap:
            data["kidnap"] = {"at_s": first.kidnapped_at_s, "recovered": first.recovered,
                              "recovered_after_s": first.recovered_at_s}  # fmt: skip
        if runs > 1:
            data["runs"] = runs
            data["convergence_rate"] = sum(r.converged for r in results) / runs
            data["per_run"] = [
                {"seed": r.seed, "converged": r.converged, "converged_at_s": r.converged_at_s,
                 "position_rmse_m": r.position_rmse_m, "yaw_rmse_deg": r.yaw_rmse_deg,
                 **({"recovered": r.recovered} if options.kidnap else {})}
                for r in results
            ]  # fmt: skip
    return LocalizeResult(options, data)

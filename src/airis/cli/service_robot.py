"""CHARMIE home-service robot in simulation (Ribeiro et al., paper 03): dynamical-systems
navigation with walking people, AMCL localisation from the simulator, a scan log or a
rosbag, the arm's IK, the chores as state machines and speech as text."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Annotated

import typer

from airis.cli.common import (
    AddressOpt,
    ExecutorKind,
    ExecutorOpt,
    JsonOpt,
    OutOpt,
    PlotOpt,
    SeedOpt,
    WorkersOpt,
)

#: library parameter → flag, where the flag is not ``--`` + the name with dashes
FLAGS = {"map": "--map", "goal_place": "--goal", "delta_theta_deg": "--delta-theta",
         "lidar_fov_deg": "--lidar-fov", "joint_limit_deg": "--joint-limit",
         "chores": "NAME", "text": "TEXT", "beta1": "--beta1", "beta2": "--beta2",
         "false_positive": "--false-positive"}  # fmt: skip

app = typer.Typer(
    name="service-robot",
    help=__doc__,
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)


def _handled(fn: Callable) -> Callable:
    from airis.cli.common import handle_errors

    return handle_errors(fn, flags=FLAGS)


MapOpt = Annotated[
    str,
    typer.Option("--map", help="apartment, nursing_home, or your world YAML / ROS map_server YAML"),
]
WorldOpt = Annotated[
    str, typer.Option("--world", help="apartment, nursing_home, or your world YAML")
]


def _xy(flag: str, text: str | None, size: int = 2):
    from airis.core.checks import parse_floats

    if text is None:
        return None
    return parse_floats(flag.lstrip("-"), text, size=size)


@app.command("navigate")
@_handled
def navigate_cmd(
    map_: MapOpt = "apartment",
    start: Annotated[str | None, typer.Option(help="start x,y in m (map frame)")] = None,
    goal: Annotated[
        str | None, typer.Option(help="goal x,y in m, or a place of the world (e.g. sofa)")
    ] = None,
    trials: Annotated[int, typer.Option(help="seeded trials (random pairs >= 3 m apart)")] = 50,
    people: Annotated[int, typer.Option(help="walking people in every trial")] = 2,
    planner: Annotated[
        str,
        typer.Option(
            metavar="<ds+global|ds|astar>",
            help="DS with an A* carrot, purely reactive DS, or the A* + pure-pursuit peer",
        ),
    ] = "ds+global",
    sigma: Annotated[
        str, typer.Option(metavar="<team|printed>", help="Eq. 2: R/(R+d) or the printed R/d")
    ] = "team",
    beta1: Annotated[float, typer.Option("--beta1", help="Eq. 3 repulsion strength in 1/s")] = 10.0,
    beta2: Annotated[float, typer.Option("--beta2", help="Eq. 3 decay length in m")] = 0.5,
    lambda_tar: Annotated[float, typer.Option(help="Eq. 4 target attraction in 1/s")] = 1.5,
    delta_theta: Annotated[
        float, typer.Option("--delta-theta", help="Eq. 2 sector angle in degrees")
    ] = 10.0,
    c_v: Annotated[float, typer.Option(help="speed attractor rate in 1/s")] = 2.0,
    v_max: Annotated[float, typer.Option(help="cruise speed in m/s")] = 0.5,
    time_limit: Annotated[float, typer.Option(help="a trial fails after this many s")] = 120.0,
    seed: SeedOpt = 0,
    plot: PlotOpt = None,
    out: OutOpt = None,
    executor: ExecutorOpt = ExecutorKind.local,
    workers: WorkersOpt = None,
    address: AddressOpt = None,
    json_: JsonOpt = False,
) -> None:
    """Navigation trials with walking people: the dynamical-systems navigator of
    Eqs. 1-5 (Sec. 2.2.3), purely reactive or with an A* carrot, or the A* peer.

    Prints success rate, collisions, mean time and path length against the inflated-map
    optimum; with --trials 1 the JSON also has the trajectory [[t, x, y, yaw], ...]."""
    from rich.console import Console
    from rich.table import Table

    from airis.cli.common import check_out_dir, check_plot, emit_json, executor_for
    from airis.cli.progress import StageProgress
    from airis.service_robot.options import Options
    from airis.service_robot.pipeline import run

    check_out_dir(out)
    target = check_plot(plot)
    goal_xy, goal_place = None, None
    if goal is not None and "," in goal:
        goal_xy = _xy("--goal", goal)
    elif goal is not None:  # a place of the world
        goal_place = goal.strip()
    options = Options(map=map_, start=_xy("--start", start), goal=goal_xy, goal_place=goal_place,
                      trials=trials, people=people, planner=planner, sigma=sigma, beta1=beta1,
                      beta2=beta2, lambda_tar=lambda_tar, delta_theta_deg=delta_theta, c_v=c_v,
                      v_max=v_max, time_limit=time_limit, seed=seed)  # fmt: skip
    with (
        executor_for(executor, workers, address) as ex,
        StageProgress("service-robot navigate", quiet=json_) as prog,
    ):
        res = run(options, executor=ex, progress=prog)
    if target is not None:
        res = res.with_plots(target.path)
    if out is not None:
        res.write(out)
    d = res.to_json()
    if json_:
        emit_json(d)
        return
    t = Table(title=f"{d['map']}: {d['planner']} (sigma {options.sigma}), {len(d['trials'])} "
                    f"trials, {options.people} people")  # fmt: skip
    for c in ("success", "collisions", "mean time (s)", "mean path (m)", "optimum (m)",
              "min clearance (m)"):  # fmt: skip
        t.add_column(c, justify="right")
    t.add_row(f"{100 * d['success_rate']:.1f} %", str(d["collisions"]), f"{d['mean_time_s']:.1f}",
              f"{d['mean_path_length_m']:.2f}", f"{d['mean_optimal_length_m']:.2f}",
              f"{d['min_clearance_m']:.3f}")  # fmt: skip
    Console().print(t)
    failed = [tr for tr in d["trials"] if not tr["success"]]
    for tr in failed[:5]:
        typer.echo(f"failed: {tr['start'][:2]} -> {tr['goal']}: {tr.get('reason', '')}")
    for p in res.plots:
        typer.echo(f"plot: {p}")


@app.command("localize")
@_handled
def localize_cmd(
    map_: MapOpt = "apartment",
    log: Annotated[
        Path | None,
        typer.Option(help="scan log CSV (t,odom_x,odom_y,odom_yaw,r_0..) or a rosbag"),
    ] = None,
    particles: Annotated[int, typer.Option(help="the most particles (KLD sampling)")] = 5000,
    runs: Annotated[int, typer.Option(help="simulated drives (without --log)")] = 1,
    lidar_fov: Annotated[
        float, typer.Option("--lidar-fov", help="the scan log's field of view in degrees")
    ] = 240.0,
    kidnap: Annotated[
        bool, typer.Option("--kidnap", help="simulated drives also teleport the robot once")
    ] = False,
    amcl: Annotated[
        str,
        typer.Option(
            metavar="<ros|ours>",
            help="ROS amcl's algorithm (our odometry alphas), or with our extensions "
            "(product likelihood, scan-scored injection)",
        ),
    ] = "ros",
    seed: SeedOpt = 0,
    out: OutOpt = None,
    executor: ExecutorOpt = ExecutorKind.local,
    workers: WorkersOpt = None,
    address: AddressOpt = None,
    json_: JsonOpt = False,
) -> None:
    """AMCL as in ROS (KLD sampling, omni odometry model, likelihood field, recovery)
    from a uniform cloud, on a simulated drive or your scan log / rosbag.

    The JSON has converged, converged_at_s and one estimate [t, x, y, yaw] per scan;
    simulated drives also position_rmse_m and yaw_rmse_deg after convergence."""
    from airis.cli.common import check_out_dir, emit_json, executor_for
    from airis.cli.progress import StageProgress
    from airis.service_robot.options import LocalizeOptions
    from airis.service_robot.pipeline import localize

    check_out_dir(out)
    options = LocalizeOptions(map=map_, log=None if log is None else str(log),
                              particles=particles, runs=runs, lidar_fov_deg=lidar_fov,
                              kidnap=kidnap, amcl=amcl, seed=seed)  # fmt: skip
    with (
        executor_for(executor, workers, address) as ex,
        StageProgress("service-robot localize", quiet=json_) as prog,
    ):
        res = localize(options, executor=ex, progress=prog)
    if out is not None:
        res.write(out)
    d = res.to_json()
    if json_:
        emit_json(d)
        return
    at = d["converged_at_s"]
    typer.echo(f"{d['source']}: {len(d['estimates'])} scans, converged "
               f"{'yes' if d['converged'] else 'no'}"
               + ("" if at is None else f" at {at:.1f} s"))  # fmt: skip
    if "position_rmse_m" in d:
        typer.echo(f"after convergence: position RMSE {d['position_rmse_m']:.3f} m, "
                   f"yaw RMSE {d['yaw_rmse_deg']:.2f} deg")  # fmt: skip
    if d.get("runs", 1) > 1:
        typer.echo(f"{d['runs']} drives: converged in {100 * d['convergence_rate']:.0f} %")
    if d.get("kidnap"):
        k = d["kidnap"]
        typer.echo(f"kidnapping: recovered {'yes' if k['recovered'] else 'no'}")
    if d["estimates"]:
        t, x, y, yaw = d["estimates"][-1]
        typer.echo(f"last estimate at {t:.1f} s: x {x:.3f} m, y {y:.3f} m, yaw {yaw:.3f} rad")


@app.command("ik")
@_handled
def ik_cmd(
    target: Annotated[str | None, typer.Option(help="one target x,y,z in m (DH frame 0)")] = None,
    targets: Annotated[
        Path | None, typer.Option(help="targets CSV, header x,y,z[,ax,ay,az]")
    ] = None,
    joint_limit: Annotated[
        float, typer.Option("--joint-limit", help="symmetric joint limit in degrees")
    ] = 90.0,
    seed: SeedOpt = 0,
    out: OutOpt = None,
    json_: JsonOpt = False,
) -> None:
    """Table 1's arm (standard DH) to each target: LM on Pinocchio Jacobians, on the
    frame-5 origin and, with ax,ay,az, the forearm axis; unreachable targets flagged.

    Without --target or --targets a shipped reachable target is solved."""
    from rich.console import Console
    from rich.table import Table

    from airis.cli.common import check_out_dir, emit_json
    from airis.service_robot.options import IKOptions
    from airis.service_robot.pipeline import DEFAULT_TARGET, ik

    check_out_dir(out)
    xyz = _xy("--target", target, 3)
    if xyz is None and targets is None:
        xyz = DEFAULT_TARGET
    options = IKOptions(target=xyz, targets=None if targets is None else str(targets),
                        joint_limit_deg=joint_limit, seed=seed)  # fmt: skip
    res = ik(options)
    if out is not None:
        res.write(out)
    d = res.to_json()
    if json_:
        emit_json(d)
        return
    t = Table(title=f"{len(d['solutions'])} targets, {d['reachable']} reachable")
    for c in ("target (m)", "reachable", "q (deg)", "error (m)"):
        t.add_column(c, justify="right")
    for s in d["solutions"][:50]:
        q = "" if s["q"] is None else ", ".join(f"{57.29577951308232 * v:.1f}" for v in s["q"])
        t.add_row(", ".join(f"{v:.3f}" for v in s["target"][:3]), "yes" if s["reachable"] else "no",
                  q, f"{s['position_error_m']:.2e}")  # fmt: skip
    Console().print(t)


@app.command("task")
@_handled
def task_cmd(
    name: Annotated[
        str, typer.Argument(help="a chore (carry-bag, find-and-bring, ...) or all")
    ] = "all",
    world: Annotated[
        str | None,
        typer.Option(
            "--world",
            help="your world YAML, apartment or nursing_home; each chore's own when not given",
        ),
    ] = None,
    episodes: Annotated[int, typer.Option(help="randomized episodes per chore")] = 20,
    recall: Annotated[float, typer.Option(help="the perception oracle's object recall")] = 0.85,
    false_positive: Annotated[
        float, typer.Option("--false-positive", help="the perception oracle's false-positive rate")
    ] = 0.05,
    mover: Annotated[
        str,
        typer.Option(
            metavar="<grid|sim>",
            help="drives as A* routes at cruise speed, or closed-loop DS navigation with "
            "walking people (slower)",
        ),
    ] = "grid",
    people: Annotated[int, typer.Option(help="walking people in each sim drive")] = 2,
    seed: SeedOpt = 0,
    out: OutOpt = None,
    executor: ExecutorOpt = ExecutorKind.local,
    workers: WorkersOpt = None,
    address: AddressOpt = None,
    json_: JsonOpt = False,
) -> None:
    """The chores as state machines (transitions; Mermaid in --out) in randomized
    episodes: success rate, collisions, mean time and the states reached (Sec. 3)."""
    from rich.console import Console
    from rich.table import Table

    from airis.cli.common import check_out_dir, emit_json, executor_for
    from airis.cli.progress import StageProgress
    from airis.service_robot.options import TaskOptions
    from airis.service_robot.pipeline import task

    check_out_dir(out)
    options = TaskOptions(chores=name, world=world, episodes=episodes, recall=recall,
                          false_positive=false_positive, mover=mover, people=people,
                          seed=seed)  # fmt: skip
    with (
        executor_for(executor, workers, address) as ex,
        StageProgress("service-robot task", quiet=json_) as prog,
    ):
        res = task(options, executor=ex, progress=prog)
    if out is not None:
        res.write(out)
    d = res.to_json()
    if json_:
        emit_json(d)
        return
    t = Table(title=f"{d['world']}: {options.episodes} episodes per chore")
    for c in ("chore", "success", "collisions", "mean time (s)", "states reached"):
        t.add_column(c, justify="left" if c == "chore" else "right")
    for n, v in d["chores"].items():
        t.add_row(n, f"{100 * v['success_rate']:.0f} %", str(v["collisions"]),
                  f"{v['mean_time_s']:.1f}", str(len(v["states"])))  # fmt: skip
    Console().print(t)


@app.command("say")
@_handled
def say_cmd(
    text: Annotated[
        str, typer.Argument(help="the recognised sentence (starting with CHARMIE)")
    ] = "CHARMIE, bring me the cup from the kitchen",
    world: WorldOpt = "apartment",
    json_: JsonOpt = False,
) -> None:
    """Speech as text: the wake word, keyword slots fuzzy-matched to the world's users,
    rooms, objects and places, and the confirmation question (Sec. 2.2.4)."""
    from airis.cli.common import emit_json
    from airis.service_robot.options import SayOptions
    from airis.service_robot.pipeline import say

    res = say(SayOptions(text=text, world=world))
    d = res.to_json()
    if json_:
        emit_json(d)
        return
    typer.echo(f"intent: {d['intent']} (confidence {d['confidence']:.2f})")
    for k, v in d["slots"].items():
        typer.echo(f"{k}: {v}")
    if d["confirm"]:
        typer.echo(f"robot: {d['confirm']}")

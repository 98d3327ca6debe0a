"""Find the robot base location with the least joint wear along a tool trajectory
(Kot et al., paper 12). Runs on the shipped run A1 with no arguments."""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer


class Search(StrEnum):
    grid = "grid"
    cmaes = "cmaes"


class ExecutorKind(StrEnum):
    local = "local"
    ray = "ray"
    inprocess = "inprocess"


def placement(
    robot: Annotated[
        str, typer.Option(help="robot: ur3, ur5 or ur10 (example-robot-data)")
    ] = "ur3",
    trajectory: Annotated[
        str, typer.Option(help="run A1..E2, a TUM file (t tx ty tz qx qy qz qw) or a path YAML")
    ] = "A1",
    cell: Annotated[Path | None, typer.Option(help="cell YAML with obstacle boxes")] = None,
    step: Annotated[float, typer.Option(help="grid spacing [m]")] = 0.03,
    search: Annotated[Search, typer.Option(help="grid (the paper) or cmaes")] = Search.grid,
    region: Annotated[
        str | None, typer.Option(help="xmin,xmax,ymin,ymax,zmin,zmax [m] (default: reach)")
    ] = None,
    executor: Annotated[ExecutorKind, typer.Option(help="where to evaluate")] = ExecutorKind.local,
    address: Annotated[
        str | None, typer.Option(help="Ray cluster address (with --executor ray)")
    ] = None,
    workers: Annotated[int | None, typer.Option(help="local worker processes")] = None,
    speed: Annotated[float | None, typer.Option(help="tool speed for a path YAML [m/s]")] = None,
    dt: Annotated[
        float | None, typer.Option(help="sampling step for runs and path YAMLs [s] (0.01)")
    ] = None,
    accel: Annotated[
        float | None,
        typer.Option(help="peak tool acceleration for runs and path YAMLs [m/s^2] (1.0)"),
    ] = None,
    budget: Annotated[int, typer.Option(help="CMA-ES evaluation budget")] = 300,
    seed: Annotated[int, typer.Option(help="CMA-ES seed")] = 0,
    velocity_limits: Annotated[
        str,
        typer.Option(
            help="ratings (paper Table 1) or urdf (example-robot-data's ur3 URDF carries "
            "other limits: 2.16-3.2 rad/s)"
        ),
    ] = "ratings",
    plot: Annotated[Path | None, typer.Option(help="write the f_f heatmap PNG here")] = None,
    out: Annotated[
        Path | None, typer.Option(help="run folder: result.json, config.json, plots")
    ] = None,
    json_: Annotated[bool, typer.Option("--json", help="print a JSON result")] = False,
) -> None:
    from rich.console import Console
    from rich.table import Table

    from airis.core.cell import default_cell, load_cell
    from airis.core.executor import make_executor
    from airis.core.results import dumps, write_json
    from airis.errors import InputError
    from airis.placement.evaluate import PlacementOptions, PlacementProblem
    from airis.placement.scenarios import resolve_trajectory
    from airis.placement.search import Region
    from airis.placement.wear import ratings_for

    err = Console(stderr=True)
    if velocity_limits not in ("ratings", "urdf"):
        raise InputError(f"--velocity-limits must be ratings or urdf, got {velocity_limits!r}")
    if robot not in ("ur3", "ur5", "ur10"):
        raise InputError(f"--robot must be one of ur3, ur5, ur10, got {robot!r}")
    check_outputs(plot=plot, out=out)
    traj = resolve_trajectory(trajectory, speed=speed, dt=dt, accel=accel)
    the_cell = load_cell(cell) if cell is not None else default_cell()
    problem = PlacementProblem(
        robot=robot,
        trajectory=traj,
        cell=the_cell,
        ratings=ratings_for(robot),
        options=PlacementOptions(velocity_limits=velocity_limits),  # type: ignore[arg-type]
    )
    reg = Region.parse(region) if region else None
    config = {
        "robot": robot,
        "trajectory": trajectory,
        "samples": traj.n,
        "duration_s": traj.duration,
        "cell": the_cell.to_dict(),
        "step": step,
        "search": search.value,
        "region": region,
        "executor": executor.value,
        "workers": workers,
        "budget": budget,
        "seed": seed,
        "velocity_limits": velocity_limits,
        "dt": dt,
        "accel": accel,
        "speed": speed,
    }
    ex = make_executor(executor.value, workers=workers, address=address)
    from airis.cli.progress import progress_bar

    with ex, progress_bar(err, quiet=json_) as prog:
        task = prog.add_task(f"{search.value} {traj.name}", total=None)

        def progress_cb(done: int, total: int) -> None:
            prog.update(task, completed=done, total=total)

        res = _run(search, problem, step, reg, ex, budget, seed, progress_cb)
    summary = res.to_dict()
    summary["trajectory"] = traj.name
    summary["robot"] = robot
    if plot is not None or out is not None:
        from airis.placement.plot import plot_heatmap

        if plot is not None:
            plot_heatmap(res, plot, traj.positions, title=f"{traj.name}: f_f over valid bases")
        if out is not None:
            plot_heatmap(res, out / "heatmap.png", traj.positions, title=traj.name)
    if out is not None:
        write_json(out / "config.json", config)
        write_json(out / "result.json", summary)
    if json_:
        typer.echo(dumps(summary))
        return
    con = Console()
    t = Table(title=f"placement of {robot} for {traj.name} ({search.value})")
    t.add_column("quantity")
    t.add_column("value", justify="right")
    b = summary["best"]
    rows = [
        ("candidates", f"{summary['candidates']}"),
        ("valid locations n", f"{summary['valid']}"),
        ("best base [m]", ", ".join(f"{v:.3f}" for v in b["base"])),
        ("f_f best", f"{b['f_f']:.4f}"),
        ("f_f worst", f"{summary['worst']['f_f']:.4f}"),
        ("f_f average", f"{summary['average_f_f']:.4f}"),
        ("imp_W^B", f"{summary['imp_W_B']:.1f} %"),
        ("imp_A^B", f"{summary['imp_A_B']:.1f} %"),
        ("q_start best [rad]", ", ".join(f"{v:.3f}" for v in b["q_start"])),
        ("wear w_j best", ", ".join(f"{v:.4f}" for v in b["wear"])),
        ("time", f"{summary['elapsed_s']:.1f} s"),
    ]
    for k, v in rows:
        t.add_row(k, v)
    con.print(t)


def check_outputs(*, plot: Path | None = None, out: Path | None = None) -> None:
    """Fail before any work when an output path cannot be written."""
    from airis.errors import InputError

    if plot is not None and (plot.is_dir() or not plot.parent.is_dir()):
        raise InputError("--plot must be a file in an existing folder", path=plot)
    if out is not None and out.exists() and not out.is_dir():
        raise InputError("--out must be a folder, not a file", path=out)


def _run(search, problem, step, reg, ex, budget, seed, cb):
    from airis.placement.search import cmaes_search, grid_search

    if search.value == "grid":
        return grid_search(problem, step=step, region=reg, executor=ex, on_progress=cb)
    return cmaes_search(
        problem, step=step, region=reg, executor=ex, budget=budget, seed=seed, on_progress=cb
    )

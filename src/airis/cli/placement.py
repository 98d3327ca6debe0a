"""Find the robot base location with the least joint wear along a tool trajectory
(Kot et al., paper 12). Runs on the shipped run A1 with no arguments."""

from __future__ import annotations

from enum import StrEnum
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


class Search(StrEnum):
    grid = "grid"
    cmaes = "cmaes"


def command(
    robot: Annotated[
        str, typer.Option(help="robot: ur3, ur5 or ur10 (example-robot-data)")
    ] = "ur3",
    trajectory: Annotated[
        str, typer.Option(help="run A1..E2, a TUM file (t tx ty tz qx qy qz qw) or a path YAML")
    ] = "A1",
    cell: Annotated[
        Path | None, typer.Option(help="cell YAML with the obstacles (boxes, planes, meshes)")
    ] = None,
    step: Annotated[float, typer.Option(help="grid spacing (m)")] = 0.03,
    search: Annotated[Search, typer.Option(help="grid (the paper) or cmaes")] = Search.grid,
    region: Annotated[
        str | None,
        typer.Option(help="xmin,xmax,ymin,ymax,zmin,zmax (m); default: all bases within reach"),
    ] = None,
    executor: ExecutorOpt = ExecutorKind.local,
    address: AddressOpt = None,
    workers: WorkersOpt = None,
    speed: Annotated[
        float | None, typer.Option(help="tool speed for a path YAML (m/s); default 0.1")
    ] = None,
    dt: Annotated[
        float | None, typer.Option(help="sampling step for runs and path YAMLs (s); default 0.01")
    ] = None,
    accel: Annotated[
        float | None,
        typer.Option(help="peak tool acceleration for runs and path YAMLs (m/s^2); default 1.0"),
    ] = None,
    budget: Annotated[int, typer.Option(help="CMA-ES evaluation budget")] = 300,
    seed: SeedOpt = 0,
    velocity_limits: Annotated[
        str,
        typer.Option(
            help="ratings (paper Table 1) or urdf (example-robot-data's ur3 URDF carries "
            "other limits: 2.16-3.2 rad/s)"
        ),
    ] = "ratings",
    plot: PlotOpt = None,
    out: OutOpt = None,
    json_: JsonOpt = False,
) -> None:
    from airis.cli.common import check_out_dir, check_plot, emit_json, executor_for
    from airis.cli.progress import StageProgress
    from airis.core.checks import parse_floats
    from airis.placement import pipeline
    from airis.placement.options import Options

    options = Options(
        robot=robot,
        trajectory=trajectory,
        cell=cell,
        step=step,
        search=search.value,
        region=None if region is None else parse_floats("region", region, size=6),
        budget=budget,
        seed=seed,
        velocity_limits=velocity_limits,
        speed=speed,
        dt=dt,
        accel=accel,
    )
    target = check_plot(plot)
    check_out_dir(out)
    with (
        executor_for(executor, workers, address) as ex,
        StageProgress("placement", quiet=json_) as prog,
    ):
        result = pipeline.run(options, progress=prog, executor=ex)
    if target is not None:
        result.plot(target.file("heatmap.png"))
    if out is not None:
        result.write(out)
    if json_:
        emit_json(result.to_json())
        return
    _print_table(result.to_json(), options)


def _print_table(summary: dict, options) -> None:
    from rich.console import Console
    from rich.table import Table

    t = Table(title=f"placement of {options.robot} for {summary['trajectory']} ({options.search})")
    t.add_column("quantity")
    t.add_column("value", justify="right")
    b = summary["best"]
    rows = [
        ("candidates", f"{summary['candidates']}"),
        ("valid locations n", f"{summary['valid']}"),
        ("best base (m)", ", ".join(f"{v:.3f}" for v in b["base"])),
        ("f_f best", f"{b['f_f']:.4f}"),
        ("f_f worst", f"{summary['worst']['f_f']:.4f}"),
        ("f_f average", f"{summary['average_f_f']:.4f}"),
        ("imp_W^B", f"{summary['imp_W_B']:.1f} %"),
        ("imp_A^B", f"{summary['imp_A_B']:.1f} %"),
        ("q_start best (rad)", ", ".join(f"{v:.3f}" for v in b["q_start"])),
        ("wear w_j best", ", ".join(f"{v:.4f}" for v in b["wear"])),
        ("time", f"{summary['elapsed_s']:.1f} s"),
    ]
    for k, v in rows:
        t.add_row(k, v)
    Console().print(t)

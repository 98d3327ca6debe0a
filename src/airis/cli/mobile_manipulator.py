"""Plan a mobile manipulator's motion along an end-effector task with manipulability
maximization, joint limits and self-collision avoidance (Leoro & Hsiao, paper 01).
Runs the paper's Lissajous task with no arguments."""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer


class ObjectiveName(StrEnum):
    mm = "mm"
    arm = "arm"
    system = "system"
    linear = "linear"


class Controller(StrEnum):
    paper = "paper"
    qp = "qp"


class Base(StrEnum):
    differential = "differential"
    omni = "omni"


class SelfCollision(StrEnum):
    paper = "paper"
    coal = "coal"
    none = "none"


def mobile_manipulator(
    trajectory: Annotated[
        str, typer.Option(help="lissajous, ellipse, or a TUM pose file (uniform time stamps)")
    ] = "lissajous",
    start: Annotated[
        str | None,
        typer.Option(help="10 values x_p,y_p,theta_p,z_pj,q_a1..q_a6 [m, rad] (paper's start)"),
    ] = None,
    objective: Annotated[ObjectiveName, typer.Option(help="manipulability objective F")] = (
        ObjectiveName.mm
    ),
    controller: Annotated[
        Controller, typer.Option(help="paper: the paper's law; qp: QP resolved-rate baseline")
    ] = Controller.paper,
    base: Annotated[Base, typer.Option(help="platform kind")] = Base.differential,
    arm: Annotated[
        str, typer.Option(help="itri (paper's lift + UR5), ur5 (URDF), or a URDF file")
    ] = "itri",
    ee_frame: Annotated[
        str | None, typer.Option(help="end-effector frame of a URDF arm (default tool0)")
    ] = None,
    self_collision: Annotated[
        SelfCollision | None,
        typer.Option(
            help="paper pairs, coal body-to-platform distances, or none "
            "(default: paper for itri, coal for a URDF arm)"
        ),
    ] = None,
    a_zpj: Annotated[
        float, typer.Option(help="lift DH offset a [m] (+0.011 fits the paper's starts)")
    ] = 0.011,
    out: Annotated[Path | None, typer.Option(help="write t, q, u per step as CSV")] = None,
    plot: Annotated[
        Path | None, typer.Option(help="folder for run.png and replay.html (3-D replay)")
    ] = None,
    json_: Annotated[bool, typer.Option("--json", help="print a JSON result")] = False,
) -> None:
    from rich.console import Console
    from rich.table import Table

    from airis.core.results import atomic_write, dumps
    from airis.errors import InputError
    from airis.mobile_manipulation.run import RobotSpec, parse_start, run, scenario, summary

    if out is not None and (out.is_dir() or not out.parent.is_dir()):
        raise InputError("--out must be a file in an existing folder", path=out)
    if plot is not None and plot.exists() and not plot.is_dir():
        raise InputError("--plot must be a folder", path=plot)
    spec = RobotSpec(arm=arm, base=base.value, a_zpj=a_zpj, ee_frame=ee_frame)
    robot = spec.build()
    q_start = parse_start(start, robot.nq) if start is not None else None
    sc = scenario(trajectory, q_start, spec=spec)
    mode = self_collision.value if self_collision is not None else None
    from airis.cli.progress import progress_bar

    with progress_bar(Console(stderr=True), quiet=json_) as prog:
        task = prog.add_task(f"{sc.name} ({controller.value})", total=len(sc.task.t))

        def cb(done: int, total: int) -> None:
            prog.update(task, completed=done)

        res = run(sc, objective.value, controller.value, mode, on_progress=cb)  # type: ignore[arg-type]
    result = summary(sc, res)
    result["objective"] = objective.value
    result["controller"] = controller.value
    if plot is not None:
        from airis.mobile_manipulation.plot import plot_run, write_replay_html

        plot.mkdir(parents=True, exist_ok=True)
        label = f"{sc.name}: {controller.value} controller, F = {objective.value}"
        result["plots"] = [
            str(plot_run(sc, res, plot / "run.png", label)),
            str(write_replay_html(sc, res, plot / "replay.html", label)),
        ]
    if out is not None:
        import numpy as np

        header = "t," + ",".join(f"q{i}" for i in range(res.q.shape[1]))
        header += "," + ",".join(f"u{i}" for i in range(res.u.shape[1]))
        with atomic_write(out) as fh:
            np.savetxt(fh, np.column_stack([res.t, res.q, res.u]), delimiter=",",
                       header=header, comments="", fmt="%.10g")  # fmt: skip
    if json_:
        typer.echo(dumps(result))
    else:
        t = Table(title=f"{sc.name}: {controller.value} controller, objective {objective.value}")
        t.add_column("quantity")
        t.add_column("value", justify="right")
        rows = [
            ("steps", str(result["steps"])),
            ("feasible", "yes" if result["feasible"] else f"no: {result['failure']}"),
            ("max position error (m)", f"{result['max_position_error']:.2e}"),
            ("max orientation error", f"{result['max_orientation_error']:.2e}"),
            ("limit violations", str(result["limit_violations"])),
            ("Omega_a initial/final/min", _triple(result, "omega_a")),
            ("Omega_p+a initial/final/min", _triple(result, "omega_pa")),
            ("min self-collision distance (m)", _num(result["min_self_collision_distance"])),
            ("min joint-limit margin", f"{result['min_limit_margin']:.4f} "
             f"({result['min_limit_margin_joint']})"),
            ("max |u| / u_max", f"{result['max_input_ratio']:.3f}"),
            ("us per control step", f"{result['us_per_step']:.0f}"),
        ]  # fmt: skip
        for k, v in rows:
            t.add_row(k, v)
        Console().print(t)
    if not result["feasible"]:
        raise typer.Exit(1)


def _num(x: float | None) -> str:
    return "-" if x is None else f"{x:.4f}"


def _triple(result: dict, key: str) -> str:
    return " / ".join(f"{result[k][key]:.3f}" for k in ("initial", "final", "min"))

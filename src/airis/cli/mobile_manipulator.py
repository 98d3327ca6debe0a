"""Plan a mobile manipulator's motion along an end-effector task with manipulability
maximization, joint limits and self-collision avoidance (Leoro & Hsiao, paper 01).
Runs the paper's Lissajous task with no arguments."""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer

from airis.cli.common import JsonOpt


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


def command(
    trajectory: Annotated[
        str, typer.Option(help="lissajous, ellipse, or a TUM pose file (uniform time stamps)")
    ] = "lissajous",
    start: Annotated[
        str | None,
        typer.Option(
            help="start configuration x_p,y_p,theta_p,z_pj,q_a1..q_a6 in m and rad "
            "(a URDF arm: x_p,y_p,theta_p,q_arm...; default: the paper's start)"
        ),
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
        str | None, typer.Option(help="end-effector frame of a URDF arm (tool0 if not given)")
    ] = None,
    self_collision: Annotated[
        SelfCollision | None,
        typer.Option(
            help="paper pairs, coal body-to-platform distances, or none "
            "(if not given: paper for itri, coal for a URDF arm)"
        ),
    ] = None,
    a_zpj: Annotated[
        float, typer.Option(help="lift DH offset a in m (+0.011 fits the paper's starts)")
    ] = 0.011,
    out: Annotated[
        Path | None,
        typer.Option(
            help="run folder (config.json, result.json, joints.csv); a path ending "
            "in .csv writes only the joint CSV (t, q, u per step) there"
        ),
    ] = None,
    plot: Annotated[
        Path | None,
        typer.Option(
            help="folder for run.png and replay.html (a 3-D replay); a path ending in .png "
            "writes only run.png's figure there"
        ),
    ] = None,
    json_: JsonOpt = False,
) -> None:
    from rich.console import Console
    from rich.table import Table

    from airis.cli.common import check_out_dir, check_output_file, check_plot, emit_json
    from airis.cli.progress import StageProgress
    from airis.errors import InfeasibleError
    from airis.mobile_manipulation import pipeline
    from airis.mobile_manipulation.options import Options, parse_start

    # every output path and option is checked before any work
    csv = out is not None and out.suffix.lower() == ".csv"
    if csv:
        check_output_file(out, "--out", suffixes=(".csv",))
    else:
        check_out_dir(out)
    plot_target = check_plot(plot)
    options = Options(
        trajectory=trajectory,
        start=parse_start(start) if start is not None else None,
        objective=objective.value,
        controller=controller.value,
        base=base.value,
        arm=arm,
        ee_frame=ee_frame,
        self_collision=self_collision.value if self_collision is not None else None,
        a_zpj=a_zpj,
    )  # type: ignore[arg-type]
    with StageProgress(f"mobile-manipulator ({controller.value})", quiet=json_) as prog:
        result = pipeline.run(options, progress=prog)
    if not result.feasible:  # issue 3: --json still prints the run (feasible false, failure)
        if json_:
            emit_json(result.to_json())
        raise InfeasibleError(f"infeasible: {result.plan.failure}", reason="infeasible")
    if plot_target is not None:
        result.write_plots(plot_target.path)
    if out is not None:
        if csv:
            result.write_csv(out)
        else:
            result.write(out)
    doc = result.to_json()
    if json_:
        emit_json(doc)
        return
    t = Table(title=f"{doc['trajectory']}: {controller.value} controller, objective "
              f"{objective.value}")  # fmt: skip
    t.add_column("quantity")
    t.add_column("value", justify="right")
    rows = [
        ("steps", str(doc["steps"])),
        ("feasible", "yes" if doc["feasible"] else f"no: {doc['failure']}"),
        ("max position error (m)", f"{doc['max_position_error']:.2e}"),
        ("max orientation error", f"{doc['max_orientation_error']:.2e}"),
        ("limit violations", str(doc["limit_violations"])),
        ("Omega_a initial/final/min", _triple(doc, "omega_a")),
        ("Omega_p+a initial/final/min", _triple(doc, "omega_pa")),
        ("min self-collision distance (m)", _num(doc["min_self_collision_distance"])),
        ("min joint-limit margin", f"{doc['min_limit_margin']:.4f} "
         f"({doc['min_limit_margin_joint']})"),
        ("max |u| / u_max", f"{doc['max_input_ratio']:.3f}"),
        ("us per control step", f"{doc['us_per_step']:.0f}"),
    ]  # fmt: skip
    for k, v in rows:
        t.add_row(k, v)
    Console().print(t)


def _num(x: float | None) -> str:
    return "-" if x is None else f"{x:.4f}"


def _triple(result: dict, key: str) -> str:
    return " / ".join(f"{result[k][key]:.3f}" for k in ("initial", "final", "min"))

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
    controller: Annotated[Controller, typer.Option(help="the paper's law")] = Controller.paper,
    a_zpj: Annotated[
        float, typer.Option(help="lift DH offset a [m] (+0.011 fits the paper's starts)")
    ] = 0.011,
    out: Annotated[Path | None, typer.Option(help="write t, q, u per step as CSV")] = None,
    json_: Annotated[bool, typer.Option("--json", help="print a JSON result")] = False,
) -> None:
    from rich.console import Console
    from rich.table import Table

    from airis.core.results import atomic_write, dumps
    from airis.errors import InputError
    from airis.mobile_manipulation.run import parse_start, run, scenario, summary

    if out is not None and (out.is_dir() or not out.parent.is_dir()):
        raise InputError("--out must be a file in an existing folder", path=out)
    q_start = parse_start(start) if start is not None else None
    sc = scenario(trajectory, q_start, a_zpj=a_zpj)
    res = run(sc, objective.value)  # type: ignore[arg-type]
    result = summary(sc, res)
    result["objective"] = objective.value
    result["controller"] = controller.value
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
        t = Table(title=f"{sc.name}: objective {objective.value}")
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
            ("us per control step", f"{result['us_per_step']:.0f}"),
        ]  # fmt: skip
        for k, v in rows:
            t.add_row(k, v)
        Console().print(t)
    if not result["feasible"]:
        raise typer.Exit(1)


def _triple(result: dict, key: str) -> str:
    return " / ".join(f"{result[k][key]:.3f}" for k in ("initial", "final", "min"))

"""Plan the spray painting of a large object with a UR5 on a three-axis platform, from a
mesh to a robot program (Wang et al., paper 04). Runs the shipped car's roof with no
arguments."""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer


class SolverName(StrEnum):
    ga = "ga"
    ortools = "ortools"
    two_opt = "2opt"


def paint(
    mesh: Annotated[str, typer.Option(help="car (shipped) or an STL file (ASCII/binary)")] = "car",
    region: Annotated[
        str | None,
        typer.Option(help="z>Z [mm], box:x0,y0,z0,x1,y1,z1 or normal:DEG (default: z>1000)"),
    ] = None,
    radius: Annotated[float, typer.Option(help="spray circle radius r [mm]")] = 50.0,
    coverage: Annotated[float, typer.Option(help="required overlap p (Eq. 6)")] = 0.4,
    formula: Annotated[str, typer.Option(help="Eq. 6: exact (ERRATA) or printed")] = "exact",
    solver: Annotated[SolverName, typer.Option(help="tour solver for the program")] = (
        SolverName.ga
    ),
    compare: Annotated[
        bool, typer.Option(help="also run the other two solvers on the same zones")
    ] = True,
    seed: Annotated[int, typer.Option(help="GA seed")] = 0,
    program: Annotated[Path | None, typer.Option(help="write the robot program CSV")] = None,
    plot: Annotated[Path | None, typer.Option(help="folder for the PNG plots")] = None,
    json_: Annotated[bool, typer.Option("--json", help="print a JSON result")] = False,
) -> None:
    from dataclasses import replace

    from rich.console import Console
    from rich.table import Table

    from airis.cli.progress import progress_bar
    from airis.core.results import dumps
    from airis.errors import InputError
    from airis.painting.mesh import DEFAULT_ROOF, load_mesh, parse_region
    from airis.painting.pipeline import PaintOptions, paint, write_program

    if program is not None and (program.is_dir() or not program.parent.is_dir()):
        raise InputError("--program must be a file in an existing folder", path=program)
    if plot is not None and plot.exists() and not plot.is_dir():
        raise InputError("--plot must be a folder", path=plot)
    if formula not in ("exact", "printed"):
        raise InputError(f"--formula must be exact or printed, got {formula!r}")
    spec = DEFAULT_ROOF if region is None else parse_region(region)
    m = load_mesh(mesh)
    opt = PaintOptions(radius=radius, coverage=coverage, formula=formula,  # type: ignore[arg-type]
                       solver=solver.value, compare_solvers=compare)  # type: ignore[arg-type]  # fmt: skip
    opt = replace(opt, ga=replace(opt.ga, seed=seed))
    stages = ["region", "fill", "compress", "poses", "partition", "tours", "ik", "check",
              "thickness"]  # fmt: skip
    with progress_bar(Console(stderr=True), quiet=json_) as prog:
        task = prog.add_task("paint", total=len(stages))
        res = paint(m, spec, opt, on_stage=lambda s: prog.update(task, advance=1,
                                                                   description=s))  # fmt: skip
    out = res.summary()
    out["mesh"] = mesh
    out["region"] = str(spec)
    out["solver"] = solver.value
    if plot is not None:
        from airis.painting.plot import plot_all

        plot.mkdir(parents=True, exist_ok=True)
        out["plots"] = [str(p) for p in plot_all(res, plot)]
    if program is not None:
        out["program"] = str(write_program(res, program))
    if json_:
        typer.echo(dumps(out))
        return
    t = Table(title=f"paint {mesh} ({spec}), solver {solver.value}")
    t.add_column("quantity")
    t.add_column("value", justify="right")
    tours = ", ".join(f"{k} {v / 1000:.1f} m" for k, v in res.tour_length_mm.items())
    th = res.thickness
    for k, v in (
        ("surface points / compressed", f"{res.surface_points} / {res.compressed_points}"),
        ("spacing d (mm)", f"{res.spacing:.1f}"),
        ("zones (platform stops)", str(len(res.stops))),
        ("platform order", " ".join(f"C{i + 1}" for i in res.platform_order)),
        ("max position error (mm)", f"{res.max_position_error_mm:.2f}"),
        ("max spray-axis error (deg)", f"{res.max_axis_error_deg:.2f}"),
        ("targets solved by SQP", str(res.sqp_targets)),
        ("spray path length", tours),
        ("coverage: largest gap (mm)", f"{res.coverage_gap_mm:.1f} (radius {radius:g})"),
        ("thickness mean/min/max, CV", f"{th['mean']:.2f}/{th['min']:.2f}/{th['max']:.2f}, "
                                       f"{th['cv']:.3f}"),
        ("runtime (s)", f"{res.runtime_s:.1f}"),
    ):  # fmt: skip
        t.add_row(k, v)
    Console().print(t)

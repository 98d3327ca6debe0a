"""Plan the spray painting of a large object with a UR5 on a three-axis platform, from a
mesh to a robot program (Wang et al., paper 04). Runs the shipped car's roof with no
arguments."""

from __future__ import annotations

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

#: library parameters whose flag is not ``--`` + the name with dashes
FLAGS = {
    "compare_solvers": "--compare",
    "ga_seconds_per_1000": "--ga-time",
    "ortools_time_s": "--ortools-time",
}


def command(
    mesh: Annotated[str, typer.Option(help="car (shipped) or an STL file (ASCII/binary)")] = "car",
    region: Annotated[
        str | None,
        typer.Option(help="z>Z [mm], box:x0,y0,z0,x1,y1,z1 or normal:DEG; default z>1000"),
    ] = None,
    radius: Annotated[float, typer.Option(help="spray circle radius r [mm]")] = 50.0,
    coverage: Annotated[float, typer.Option(help="required overlap p (Eq. 6)")] = 0.4,
    formula: Annotated[str, typer.Option(help="Eq. 6: exact (ERRATA) or printed")] = "exact",
    fill: Annotated[str, typer.Option(help="triangle filling: linear or dfs (Sec. 2.2)")] = (
        "linear"
    ),
    solver: Annotated[str, typer.Option(help="tour solver for the program: ga, ortools, 2opt")] = (
        "ga"
    ),
    compare: Annotated[
        bool, typer.Option(help="also run the other two solvers on the same zones")
    ] = True,
    ga_time: Annotated[
        float, typer.Option(help="GA time per zone, seconds per 1000 targets (at least 1 s)")
    ] = 2.0,
    ga_generations: Annotated[
        int | None,
        typer.Option(help="run exactly N GA generations per zone instead (reproducible)"),
    ] = None,
    ortools_time: Annotated[float, typer.Option(help="OR-Tools time per zone (s)")] = 2.0,
    metric: Annotated[
        str, typer.Option(help="platform-stop order distance: euclidean, manhattan, chebyshev")
    ] = "euclidean",
    deposition: Annotated[
        str, typer.Option(help="thickness footprint model: gaussian or beta")
    ] = "gaussian",
    seed: SeedOpt = 0,
    program: Annotated[Path | None, typer.Option(help="write the robot program CSV")] = None,
    plot: PlotOpt = None,
    out: OutOpt = None,
    workers: WorkersOpt = None,
    executor: ExecutorOpt = ExecutorKind.local,
    address: AddressOpt = None,
    json_: JsonOpt = False,
) -> None:
    from rich.console import Console
    from rich.table import Table

    from airis.cli.common import (
        check_out_dir,
        check_output_file,
        check_plot,
        emit_json,
        executor_for,
    )
    from airis.cli.progress import StageProgress
    from airis.painting.mesh import DEFAULT_ROOF, parse_region
    from airis.painting.options import Options
    from airis.painting.pipeline import run

    opt = Options(
        mesh=mesh,
        region=DEFAULT_ROOF if region is None else parse_region(region),
        radius=radius,
        coverage=coverage,
        formula=formula,  # type: ignore[arg-type]
        fill=fill,  # type: ignore[arg-type]
        solver=solver,  # type: ignore[arg-type]
        compare_solvers=compare,
        seed=seed,
        ga_seconds_per_1000=ga_time,
        ga_generations=ga_generations,
        ortools_time_s=ortools_time,
        metric=metric,  # type: ignore[arg-type]
        deposition=deposition,  # type: ignore[arg-type]
    )
    check_output_file(program, "--program")
    target = check_plot(plot)
    check_out_dir(out)
    with executor_for(executor, workers, address) as ex, StageProgress("paint", quiet=json_) as p:
        res = run(opt, progress=p, executor=ex)
    if target is not None:
        res.plot_paths = res.write_plots(target.path)
    if program is not None:
        res.program_path = res.write_program(program)
    if out is not None:
        res.write(out)
    if json_:
        emit_json(res.to_json())
        return
    t = Table(title=f"paint {mesh} ({opt.region}), solver {opt.solver}")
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

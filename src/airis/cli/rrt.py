"""Plan 2-D paths with RRT and smooth them by post-triangular processing and midpoint
interpolation (Kang, Choi & Jung, paper 06), against the visibility-graph optimum and,
optionally, OMPL. Runs the paper's map 1 with no arguments."""

from __future__ import annotations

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

#: Options fields whose flag is not ``--`` + the field name
FLAGS = {"epsilons": "--epsilon"}


def command(
    map_: Annotated[
        str, typer.Option("--map", help="map1, map2, map3, map4 or a map file (YAML/JSON)")
    ] = "map1",
    epsilon: Annotated[
        str, typer.Option(help="midpoint-interpolation thresholds ε in px, comma separated")
    ] = "50,30,10",
    trials: Annotated[int, typer.Option(help="trials (the paper: 100)")] = 100,
    seed: SeedOpt = 0,
    step: Annotated[float, typer.Option(help="RRT step λ in px")] = 30.0,
    max_samples: Annotated[int, typer.Option(help="RRT sample budget per trial")] = 20000,
    baseline: Annotated[
        str, typer.Option(metavar="<none|ompl>", help="peer baseline: none or ompl")
    ] = "none",
    ompl_time: Annotated[
        float, typer.Option(help="OMPL time limit per solve in s (RRT* uses all of it)")
    ] = 0.5,
    plot: PlotOpt = None,
    out: OutOpt = None,
    executor: ExecutorOpt = ExecutorKind.inprocess,
    workers: WorkersOpt = None,
    address: AddressOpt = None,
    json_: JsonOpt = False,
) -> None:
    from rich.console import Console
    from rich.table import Table

    from airis.cli.common import check_out_dir, check_plot, emit_json, executor_for
    from airis.cli.progress import StageProgress
    from airis.planning.options import Options
    from airis.planning.pipeline import run
    from airis.planning.result import FIGURE

    # every input and output is checked before any work
    options = Options(
        map=map_,
        epsilons=epsilon,
        trials=trials,
        seed=seed,
        step=step,
        max_samples=max_samples,
        baseline=baseline,
        ompl_time=ompl_time,
    )
    target = check_plot(plot)
    check_out_dir(out)
    with executor_for(executor, workers, address) as ex, StageProgress("rrt", quiet=json_) as prog:
        res = run(options, progress=prog, executor=ex)
    if target is not None:
        res = res.with_plot(target.file(FIGURE))
    if out is not None:
        res.write(out)
    if json_:
        emit_json(res.to_json())
    else:
        t = Table(title=f"{res.map_name}: {res.trials} trials, optimum {res.optimal_length:.1f} px")
        for col in ("method", "mean length", "% of RRT", "x optimum", "plan (ms)",
                    "post median (ms)", "success"):  # fmt: skip
            t.add_column(
                col, justify="left" if col == "method" else "right", no_wrap=col == "method"
            )
        for key, s in res.methods.items():
            t.add_row(
                key,
                f"{s.mean_length:.1f}",
                f"{100 * s.length_fraction_of_rrt:.1f}",
                f"{s.fraction_of_optimum:.3f}",
                f"{s.mean_time_ms:.1f}",
                f"{s.median_postprocess_ms:.2f}",
                f"{100 * s.success_rate:.0f} %",
            )
        Console().print(t)
    rate = res.methods["rrt"].success_rate
    if rate < 1.0:
        fails = round((1 - rate) * res.trials)
        typer.echo(
            f"warning: RRT found no path in {fails} of {res.trials} trials within "
            f"{options.max_samples} samples",
            err=True,
        )

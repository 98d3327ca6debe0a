"""Plan 2-D paths with RRT and smooth them by post-triangular processing and midpoint
interpolation (Kang, Choi & Jung, paper 06), against the visibility-graph optimum and,
optionally, OMPL. Runs the paper's map 1 with no arguments."""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer


class Baseline(StrEnum):
    none = "none"
    ompl = "ompl"


def rrt(
    map_: Annotated[
        str, typer.Option("--map", help="map1, map2, map3, map4 or a map file (YAML/JSON)")
    ] = "map1",
    epsilon: Annotated[
        str, typer.Option(help="midpoint-interpolation thresholds ε [px], comma separated")
    ] = "50,30,10",
    trials: Annotated[int, typer.Option(help="trials (the paper: 100)")] = 100,
    seed: Annotated[int, typer.Option(help="base seed; trial i uses seed + i")] = 0,
    step: Annotated[float, typer.Option(help="RRT step λ [px]")] = 30.0,
    max_samples: Annotated[int, typer.Option(help="RRT sample budget per trial")] = 20000,
    baseline: Annotated[Baseline, typer.Option(help="peer baseline")] = Baseline.none,
    ompl_time: Annotated[
        float, typer.Option(help="OMPL time limit per solve [s] (RRT* uses all of it)")
    ] = 0.5,
    plot: Annotated[
        Path | None, typer.Option(help="PNG of the map, one trial's tree, paths, optimum")
    ] = None,
    json_: Annotated[bool, typer.Option("--json", help="print a JSON result")] = False,
) -> None:
    import numpy as np
    from rich.console import Console
    from rich.table import Table

    from airis.cli.progress import progress_bar
    from airis.core.polygon_map import resolve_map
    from airis.core.results import dumps
    from airis.errors import InputError
    from airis.planning.experiment import run_trials
    from airis.planning.rrt import RRTOptions

    try:
        eps = [float(x) for x in epsilon.split(",") if x.strip()]
    except ValueError:
        raise InputError(f"--epsilon: not numbers: {epsilon!r}") from None
    if trials < 1:
        raise InputError(f"--trials must be >= 1, got {trials}")
    if not (np.isfinite(step) and step > 0) or max_samples < 1:
        raise InputError("--step must be positive and --max-samples >= 1")
    if plot is not None and (plot.is_dir() or not plot.parent.is_dir()):
        raise InputError("--plot must be a file in an existing folder", path=plot)
    m = resolve_map(map_)
    options = RRTOptions(step=step, max_samples=max_samples)
    err = Console(stderr=True)
    with progress_bar(err, quiet=json_) as prog:
        task = prog.add_task(f"rrt {m.name}", total=trials)
        res = run_trials(
            m,
            epsilons=eps,
            trials=trials,
            seed=seed,
            options=options,
            baseline=None if baseline == Baseline.none else baseline.value,
            progress=lambda done: prog.update(task, completed=done),
            ompl_time_limit=ompl_time,
        )
    data = res.to_json()
    out: dict = {}
    for key, stats in data["methods"].items():
        stats["optimal_length"] = data["optimal_length"]
        if stats.get("path") is None:
            stats.pop("path", None)  # paths only with --trials 1
        out[key] = stats
    out.update(
        map=m.name,
        trials=res.trials,
        seed=res.seed,
        epsilons=list(res.epsilons),
        optimal_length=data["optimal_length"],
        rrt_samples_mean=data["rrt_samples_mean"],
        options=data["options"],
    )
    if plot is not None:
        from airis.planning.plot import plot_trial

        out["plot"] = str(plot_trial(m, options, seed, res.epsilons, plot))
    if json_:
        typer.echo(dumps(out))
    else:
        t = Table(title=f"{m.name}: {res.trials} trials, optimum {res.optimal_length:.1f} px")
        for col in ("method", "mean length", "% of RRT", "x optimum", "plan ms",
                    "post ms (median)", "success"):  # fmt: skip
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
    if res.methods["rrt"].success_rate < 1.0:
        fails = round((1 - res.methods["rrt"].success_rate) * res.trials)
        typer.echo(
            f"warning: RRT found no path in {fails} of {res.trials} trials within "
            f"{max_samples} samples",
            err=True,
        )

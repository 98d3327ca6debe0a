"""Run every system's paper experiment on the shipped defaults and write one HTML
report (paper value, our value, peer value, plots) plus results.json."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer


def reproduce(
    out: Annotated[Path, typer.Option(help="output folder")] = Path("airis-out"),
    runs: Annotated[
        str, typer.Option(help="placement runs, comma separated (default all ten)")
    ] = "A1,A2,B1,B2,C1,C2,D1,D2,E1,E2",
    step: Annotated[float, typer.Option(help="placement grid spacing [m]")] = 0.03,
    executor: Annotated[str, typer.Option(help="local, ray or inprocess")] = "local",
    address: Annotated[str | None, typer.Option(help="Ray address")] = None,
    workers: Annotated[int | None, typer.Option(help="local worker processes")] = None,
    systems: Annotated[
        str, typer.Option(help="systems to reproduce, comma separated")
    ] = "placement,mobile_manipulation,planning,painting,bigraphs",
    rrt_trials: Annotated[int, typer.Option(help="RRT trials per map (the paper: 100)")] = 100,
    json_: Annotated[bool, typer.Option("--json", help="print the JSON summary")] = False,
) -> None:
    from rich.console import Console

    from airis.cli.placement import check_outputs
    from airis.cli.progress import progress_bar
    from airis.core.executor import make_executor
    from airis.core.report import Report
    from airis.core.results import dumps, write_json
    from airis.errors import InputError
    from airis.placement.reproduce import add_to_report, run_placement_experiment
    from airis.placement.scenarios import RUNS

    check_outputs(out=out)
    known = ("placement", "mobile_manipulation", "planning", "painting", "bigraphs")
    wanted = [x.strip() for x in systems.split(",") if x.strip()]
    unknown = [x for x in wanted if x not in known]
    if unknown or not wanted:
        raise InputError(
            f"--systems: unknown {unknown or systems!r}; choose from {', '.join(known)}"
        )
    chosen = tuple(r.strip().upper() for r in runs.split(",") if r.strip())
    if not chosen:
        raise InputError(f"--runs: no run given; choose from {', '.join(RUNS)}")
    bad = [r for r in chosen if r not in RUNS]
    if bad:
        raise InputError(f"--runs: unknown run(s) {bad}; choose from {', '.join(RUNS)}")
    err = Console(stderr=True)
    report = Report("airis: reproduction of the book's experiments")
    summary: dict = {}
    if "placement" in wanted:
        with (
            make_executor(executor, workers=workers, address=address) as ex,
            progress_bar(err, quiet=json_) as prog,
        ):
            task = prog.add_task("placement", total=None)

            def cb(run: str, done: int, total: int) -> None:
                prog.update(task, description=f"placement {run}", completed=done, total=total)

            outcomes = run_placement_experiment(chosen, step=step, executor=ex, on_progress=cb)
        summary["placement"] = add_to_report(report, outcomes, out / "figures")
    if "mobile_manipulation" in wanted:
        from airis.mobile_manipulation.reproduce import add_to_report as add_mm

        summary["mobile_manipulation"] = add_mm(report, out / "figures")
    if "planning" in wanted:
        from airis.planning.reproduce import add_to_report as add_rrt
        from airis.planning.reproduce import run_planning_experiment

        if rrt_trials < 1:
            raise InputError(f"--rrt-trials must be >= 1, got {rrt_trials}")
        with progress_bar(err, quiet=json_) as prog:
            task = prog.add_task("rrt", total=rrt_trials)

            def rrt_cb(name: str, done: int, total: int) -> None:
                prog.update(task, description=f"rrt {name}", completed=done, total=total)

            results = run_planning_experiment(rrt_trials, on_progress=rrt_cb)
        summary["planning"] = add_rrt(report, results, out / "figures")
    if "painting" in wanted:
        from airis.painting.reproduce import add_to_report as add_paint

        summary["painting"] = add_paint(report, out / "figures")
    if "bigraphs" in wanted:
        from airis.bigraphs.reproduce import add_to_report as add_big

        summary["bigraphs"] = add_big(report, out / "figures")
    write_json(out / "results.json", summary)
    path = report.write(out / "report.html")
    if json_:
        typer.echo(dumps(summary))
    else:
        Console().print(f"report: {path}  results: {out / 'results.json'}")

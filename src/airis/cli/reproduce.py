"""Run every registered system's paper experiment and write one HTML report (paper value,
ours, peer's, plots) plus results.json. Quick by default (minutes; each section says
what it reduced); --full runs the papers' scale."""

from __future__ import annotations

import time
import traceback
from pathlib import Path
from typing import Annotated, Any

import typer

from airis.cli.common import AddressOpt, ExecutorKind, ExecutorOpt, JsonOpt, WorkersOpt

#: reproduce parameters whose flag is not ``--`` + the name
FLAGS = {"trials": "--rrt-trials"}


def _systems(text: str | None):
    from airis.errors import InputError
    from airis.systems import get, registered

    if text is None:
        return registered()
    names = [x.strip() for x in text.split(",") if x.strip()]
    if not names:
        raise InputError("no system given", param="systems")
    chosen = []
    for n in names:  # each system once, in the order given
        info = get(n)
        if info not in chosen:
            chosen.append(info)
    return chosen


def _params(runs: str | None, step: float | None, rrt_trials: int | None, chosen) -> dict:
    """The system-specific parameters as each system's ``reproduce.check`` takes them."""
    from airis.errors import InputError

    params: dict[str, dict[str, Any]] = {"placement": {}, "planning": {}}
    if runs is not None:
        params["placement"]["runs"] = tuple(r.strip() for r in runs.split(",") if r.strip())
    if step is not None:
        params["placement"]["step"] = step
    if rrt_trials is not None:
        params["planning"]["trials"] = rrt_trials
    names = {info.name for info in chosen}
    for system, given in params.items():
        if given and system not in names:
            flags = ", ".join(FLAGS.get(k, f"--{k}") for k in given)
            raise InputError(f"{flags} given but {system} is not among the systems to run")
    return params


def _relative_paths(doc: Any, base: Path) -> Any:
    """Figure paths in ``doc`` made relative to ``base`` (the folder of results.json)."""
    if isinstance(doc, dict):
        return {k: _relative_paths(v, base) for k, v in doc.items()}
    if isinstance(doc, list):
        return [_relative_paths(v, base) for v in doc]
    if isinstance(doc, str) and doc.endswith((".png", ".html", ".csv", ".json", ".dot")):
        p = Path(doc)
        try:
            return str(p.resolve().relative_to(base.resolve()))
        except (ValueError, OSError):
            return doc
    return doc


def reproduce(
    out: Annotated[Path, typer.Option(help="output folder")] = Path("airis-out"),
    full: Annotated[bool, typer.Option("--full", help="the papers' scale (hours)")] = False,
    systems: Annotated[
        str | None, typer.Option(help="systems to reproduce, comma separated (see --list)")
    ] = None,
    list_: Annotated[bool, typer.Option("--list", help="list the systems and exit")] = False,
    runs: Annotated[
        str | None, typer.Option(help="placement runs, comma separated (A1..E2)")
    ] = None,
    step: Annotated[float | None, typer.Option(help="placement grid spacing [m]")] = None,
    rrt_trials: Annotated[
        int | None, typer.Option(help="RRT trials per map (the paper: 100)")
    ] = None,
    executor: ExecutorOpt = ExecutorKind.local,
    address: AddressOpt = None,
    workers: WorkersOpt = None,
    json_: JsonOpt = False,
) -> None:
    from rich.console import Console
    from rich.table import Table

    from airis.cli.common import check_out_dir, emit_json, executor_for
    from airis.cli.progress import StageProgress
    from airis.core.report import Report
    from airis.core.results import write_json
    from airis.core.system import Section, render_section
    from airis.errors import AirisError
    from airis.systems import SYSTEMS

    if list_:
        if json_:
            emit_json([s.__dict__ for s in SYSTEMS])
            return
        t = Table(title="airis systems")
        for col in ("paper", "system", "command", "status", "title"):
            t.add_column(col)
        for s in SYSTEMS:
            t.add_row(s.paper, s.name, s.command or "-", s.status, s.title)
        Console().print(t)
        return
    # every option is checked before the first system starts
    chosen = _systems(systems)
    params = _params(runs, step, rrt_trials, chosen)
    budget = "full" if full else "quick"
    for info in chosen:  # each system checks its own parameters (grid sizes, trials, ...)
        mod = info.module("reproduce")
        if hasattr(mod, "check"):
            mod.check(budget, **params.get(info.name, {}))
    check_out_dir(out)
    report = Report(f"airis: reproduction of the book's experiments ({budget})")
    sections: list[Section] = []
    err = Console(stderr=True)
    t_all = time.perf_counter()
    with executor_for(executor, workers, address) as ex:
        for info in chosen:
            t0 = time.perf_counter()
            title = f"Paper {info.paper}: {info.title}"
            with StageProgress(info.name, quiet=json_, log_lines=True) as prog:
                try:
                    mod = info.module("reproduce")
                    sec = mod.section(
                        budget,
                        executor=ex,
                        out=out / "figures",
                        progress=prog,
                        **params.get(info.name, {}),
                    )
                except AirisError as exc:
                    sec = Section(info.name, title, budget, error=str(exc))
                except Exception as exc:
                    sec = Section(info.name, title, budget, error=f"{type(exc).__name__}: {exc}")
                    err.print(traceback.format_exc(), markup=False, highlight=False)
            sec.elapsed_s = time.perf_counter() - t0
            sections.append(sec)
            state = f"failed: {sec.error}" if sec.error else "ok"
            if not json_:
                err.print(f"airis reproduce: {info.name} {state} ({sec.elapsed_s:.0f} s)",
                          markup=False, highlight=False)  # fmt: skip
    report.heading("Systems")
    rows = [
        [info.paper, s.system, s.budget, round(s.elapsed_s, 1), "failed" if s.error else "ok"]
        for info, s in zip(chosen, sections, strict=True)
    ]
    report.table(["paper", "system", "budget", "time [s]", "status"], rows)
    for sec in sections:
        render_section(report, sec)
    summary: dict[str, Any] = {s.system: _relative_paths(s.summary, out) for s in sections}
    summary["reproduce"] = {
        "budget": budget,
        "elapsed_s": time.perf_counter() - t_all,
        "systems": {
            s.system: {"elapsed_s": s.elapsed_s, "error": s.error, "reduced": s.reduced}
            for s in sections
        },
    }
    write_json(out / "results.json", summary)
    path = report.write(out / "report.html")
    failed = [s.system for s in sections if s.error]
    if json_:
        emit_json(summary)
    else:
        Console().print(f"report: {path}  results: {out / 'results.json'}", markup=False)
    if failed:
        typer.echo(f"error: {len(failed)} system(s) failed: {', '.join(failed)}", err=True)
        raise typer.Exit(1)

"""Tracking bigraphical reactive systems for multi-agent missions (Cybulski & Zieliński,
paper 13): explore a model's transition system, plan walks to a goal with the strategies of
Table 22, and verify a walk with the four phases of Sec. 2.5. FILE is a ``.big`` file or a
shipped model: intro, example1, example1_fixed, example2, warehouse, warehouse3."""

from __future__ import annotations

import json
import time
import tracemalloc
from collections.abc import Callable
from pathlib import Path
from typing import Annotated

import typer

#: shipped models (``airis/data/bigraphs/<name>.big``)
MODELS = ("intro", "example1", "example1_fixed", "example2", "warehouse", "warehouse3")

app = typer.Typer(
    name="bigraph",
    help=__doc__,
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)


def _handled(fn: Callable) -> Callable:
    """:func:`airis.cli.common.handle_errors` for the commands of this group."""
    from airis.cli.common import handle_errors

    return handle_errors(fn)


def model_path(name: str) -> Path:
    """The ``.big`` file of a shipped model name, or ``name`` as a path.

    Raises:
        InputError: neither a shipped model nor an existing file.
    """
    from importlib import resources

    from airis.errors import InputError

    if name in MODELS:
        return Path(str(resources.files("airis") / "data" / "bigraphs" / f"{name}.big"))
    p = Path(name)
    if not p.is_file():
        raise InputError(f"no model {name!r}: give a .big file or one of {', '.join(MODELS)}")
    return p


def _load(name: str):
    from airis.bigraphs.parser import load_brs

    return load_brs(model_path(name))


def _explore(brs, max_states: int):
    from airis.bigraphs.tts import explore

    tracemalloc.start()
    t0 = time.perf_counter()
    try:
        tts = explore(brs, max_states=max_states)
        runtime = time.perf_counter() - t0
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    return tts, runtime, peak / 2**20


def _patterns(brs, names: list[str] | None) -> list:
    from airis.bigraphs.planning import named_pattern

    return [named_pattern(brs, n) for n in names or []]


Json = Annotated[bool, typer.Option("--json", help="print a JSON result")]
MaxStates = Annotated[int, typer.Option(help="stop exploring beyond this many states")]
Forbid = Annotated[
    list[str] | None,
    typer.Option(help="forbidden pattern (a bigraph name of the model); repeatable"),
]
MaxTime = Annotated[int | None, typer.Option(help="longest admissible mission time T")]
ModelFile = Annotated[
    str, typer.Argument(help="a .big file or a shipped model name (default: intro)")
]


def _prepare(file: str, forbid, max_states: int, sync: str):
    """Check ``--sync``, load the model, its forbidden patterns and its TTS (plan, verify)."""
    from airis.errors import InputError

    if sync not in ("agents", "equal", "wait"):
        raise InputError(f"--sync must be agents, equal or wait, got {sync!r}")
    brs = _load(file)
    forbidden = _patterns(brs, forbid)
    tts, runtime, _ = _explore(brs, max_states)
    return brs, forbidden, tts, runtime


@app.command("explore")
@_handled
def explore_cmd(
    file: ModelFile = "intro",
    max_states: MaxStates = 100_000,
    json_: Json = False,
) -> None:
    """Build the tracking transition system; report its size, time and peak memory."""
    from rich.console import Console
    from rich.table import Table

    brs = _load(file)
    tts, runtime, peak = _explore(brs, max_states)
    out = {
        "model": str(model_path(file)),
        "states": len(tts.states),
        "transitions": len(tts.transitions),
        "objects": {str(k): v for k, v in tts.objects.items()},
        "agents": list(tts.agents),
        "truncated": tts.truncated,
        "runtime_s": runtime,
        "states_per_s": len(tts.states) / runtime if runtime > 0 else float("inf"),
        "peak_memory_mb": peak,
    }
    if json_:
        typer.echo(json.dumps(out, indent=1))
        return
    table = Table(title=f"TTS of {Path(out['model']).name}")
    for col in ("states", "transitions", "objects", "truncated", "runtime [s]", "peak [MB]"):
        table.add_column(col)
    table.add_row(str(out["states"]), str(out["transitions"]), str(len(tts.objects)),
                  str(tts.truncated), f"{runtime:.3f}", f"{peak:.1f}")  # fmt: skip
    Console().print(table)


@app.command("plan")
@_handled
def plan_cmd(
    file: ModelFile = "intro",
    goal: Annotated[
        str | None,
        typer.Option(
            help="goal: a bigraph name of the model, an expression, or s<id> "
            "(default for intro: s2)"
        ),
    ] = None,
    strategy: Annotated[
        str,
        typer.Option(help="first, first-n, best-n, up-to-l, first-n-up-to-l, best-n-up-to-l"),
    ] = "first",
    n: Annotated[int, typer.Option(help="N: courses kept per state and step")] = 500,
    l: Annotated[int, typer.Option(help="L: longest walk searched")] = 50,
    max_time: MaxTime = None,
    forbid: Forbid = None,
    sync: Annotated[
        str,
        typer.Option(
            help="agents (cooperating agents at one time, passive objects wait), "
            "equal (every participant at one time) or wait"
        ),
    ] = "agents",
    max_states: MaxStates = 100_000,
    show: Annotated[int, typer.Option(help="walks listed (all in --json)")] = 10,
    gantt: Annotated[Path | None, typer.Option(help="Gantt PNG of the first walk")] = None,
    json_: Json = False,
) -> None:
    """Find walks to the goal (Table 22's strategies, Sec. 3.3's requirements)."""
    from rich.console import Console
    from rich.table import Table

    from airis.bigraphs.planning import SearchStats, find_walks, goal_states, parse_strategy
    from airis.errors import InfeasibleError, InputError

    strat = parse_strategy(strategy)
    if goal is None:
        if file != "intro":
            raise InputError("--goal is required: a bigraph name of the model, an expression, "
                             "or s<id>")  # fmt: skip
        goal = "s2"
    brs, forbidden, tts, t_explore = _prepare(file, forbid, max_states, sync)
    goals = goal_states(tts, goal, brs=brs)
    stats = SearchStats()
    tracemalloc.start()
    t0 = time.perf_counter()
    try:
        walks = find_walks(tts, goals, strat, n=n, l=l, max_time=max_time, forbidden=forbidden,
                           sync=sync, brs=brs, stats=stats)  # type: ignore[arg-type]  # fmt: skip
        t_plan = time.perf_counter() - t0
        peak = tracemalloc.get_traced_memory()[1] / 2**20
    finally:
        tracemalloc.stop()
    if not walks:
        raise InfeasibleError(
            f"no walk to {goal} within {l} steps ({strat.value}"
            + (f", mission time <= {max_time}" if max_time is not None else "")
            + ")",
            reason="no-walk",
        )
    if gantt is not None:
        from airis.bigraphs.gantt import plot_gantt

        plot_gantt(walks[0], tts, gantt)
    out = {
        "model": str(model_path(file)),
        "states": len(tts.states),
        "transitions": len(tts.transitions),
        "goal_states": sorted(goals),
        "strategy": strat.value,
        "n": n,
        "l": l,
        "max_time": max_time,
        "explore_s": t_explore,
        "plan_s": t_plan,
        "peak_memory_mb": peak,
        "steps": stats.steps,
        "count": len(walks),
        "lengths": sorted({w.length for w in walks}),
        "min_mission_time": min(w.mission_time for w in walks),
        "walks": [w.as_dict() for w in walks],
    }
    if json_:
        typer.echo(json.dumps(out, indent=1))
        return
    table = Table(title=f"{len(walks)} walk(s) to {goal} ({strat.title})")
    for col in ("#", "length", "mission time", "E", "walk"):
        table.add_column(col)
    for k, w in enumerate(walks[:show]):
        table.add_row(str(k), str(w.length), str(w.mission_time), f"{w.score:.3f}",
                      ",".join(w.labels))  # fmt: skip
    Console().print(table)


@app.command("verify")
@_handled
def verify_cmd(
    file: ModelFile = "intro",
    walk: Annotated[
        str | None,
        typer.Option(
            help="comma-separated transition functions (f1,f4) or rule names (r1,r1: the "
            "first transition of that rule from the current state; default for intro: f1,f4)"
        ),
    ] = None,
    max_time: MaxTime = None,
    forbid: Forbid = None,
    sync: Annotated[
        str,
        typer.Option(
            help="agents (cooperating agents at one time, passive objects wait), "
            "equal (every participant at one time) or wait"
        ),
    ] = "agents",
    max_states: MaxStates = 100_000,
    gantt: Annotated[Path | None, typer.Option(help="write the Gantt chart PNG here")] = None,
    states_png: Annotated[
        Path | None, typer.Option("--states", help="write the states at each time d here")
    ] = None,
    json_: Json = False,
) -> None:
    """Run the four verification phases on a walk; exit 1 on a model error."""
    from rich.console import Console
    from rich.table import Table

    from airis.bigraphs.planning import parse_walk
    from airis.bigraphs.verify import RequirementError, verify_walk
    from airis.errors import InputError

    if walk is None:
        if file != "intro":
            raise InputError("--walk is required: transition functions (f1,f4) or rule names")
        walk = "f1,f4"
    brs, forbidden, tts, _ = _prepare(file, forbid, max_states, sync)
    w = parse_walk(tts, walk, sync)  # type: ignore[arg-type]
    res = verify_walk(brs, tts, w, forbidden=forbidden, max_time=max_time)
    failure = res.error
    if failure is not None:
        raise failure
    if gantt is not None:
        from airis.bigraphs.gantt import plot_gantt

        plot_gantt(w, tts, gantt)
    if states_png is not None:
        from airis.bigraphs.gantt import plot_states

        plot_states(res.states_at_time, states_png)
    out = {
        "model": str(model_path(file)),
        "walk": list(w.labels),
        "rules": list(w.rules),
        "length": w.length,
        "mission_time": w.mission_time,
        "ok": res.ok,
        "states_at_time": [s.as_dict() for s in res.states_at_time],
        "violations": [
            {"d": v.d, "requirement": v.requirement, "detail": v.detail} for v in res.violations
        ],
    }
    if json_:
        typer.echo(json.dumps(out, indent=1))
    else:
        table = Table(title=f"states at each time d ({','.join(w.labels)})")
        for col in ("d", "SAT", "state", "UIs"):
            table.add_column(col)
        for s in res.states_at_time:
            table.add_row(str(s.d), " ".join(f"({o},{t})" for o, t in s.sat), str(s.state),
                          " ".join(f"{u}:{v}" for u, v in sorted(s.ui_map.items())))  # fmt: skip
        Console().print(table)
    if res.violations:
        raise RequirementError(res.violations)

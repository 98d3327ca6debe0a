"""Tracking bigraphical reactive systems for multi-agent missions (Cybulski & Zieliński,
paper 13): explore a model's transition system, plan walks to a goal with the strategies of
Table 22, and verify a walk with the four phases of Sec. 2.5. FILE is a .big file or a
shipped model: intro, example1, example1_fixed, example2, warehouse, warehouse3."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Annotated

import typer

from airis.cli.common import JsonOpt, OutOpt

#: Options fields whose flag is not ``--`` + the name with dashes
FLAGS = {"states_png": "--states", "model": "FILE"}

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

    return handle_errors(fn, flags=FLAGS)


MaxStates = Annotated[int, typer.Option(help="stop exploring beyond this many states")]
Forbid = Annotated[
    list[str] | None,
    typer.Option(help="forbidden pattern (a bigraph name of the model); repeatable"),
]
MaxTime = Annotated[int | None, typer.Option(help="longest admissible mission time T")]
ModelFile = Annotated[str, typer.Argument(help="a .big file or a shipped model name")]
Sync = Annotated[
    str,
    typer.Option(
        help="agents (cooperating agents at one time, passive objects wait), "
        "equal (every participant at one time) or wait"
    ),
]
Memory = Annotated[
    bool,
    typer.Option(
        "--memory/--no-memory",
        help="measure the peak memory (tracemalloc) in a second, traced run (the reported "
        "times come from the untraced run); --no-memory skips it",
    ),
]


def _run(opts, json_: bool):
    """The pipeline, with a progress bar on a terminal."""
    from airis.bigraphs.pipeline import run
    from airis.cli.progress import StageProgress

    with StageProgress(f"bigraph {opts.command}", quiet=json_) as prog:
        return run(opts, progress=prog)


def _outputs(result, out: Path | None, gantt: Path | None = None, states: Path | None = None):
    """The pictures asked for and the run folder."""
    if gantt is not None:
        result.plot_gantt(gantt)
    if states is not None:
        result.plot_states(states)
    if out is not None:
        result.write(out)


def _check(out: Path | None, **files: Path | None) -> None:
    """Every output path, before any work."""
    from airis.cli.common import check_out_dir, check_output_file

    check_out_dir(out)
    for flag, path in files.items():
        check_output_file(path, f"--{flag}")


@app.command("explore")
@_handled
def explore_cmd(
    file: ModelFile = "intro",
    max_states: MaxStates = 100_000,
    memory: Memory = True,
    out: OutOpt = None,
    json_: JsonOpt = False,
) -> None:
    """Build the tracking transition system; report its size and run time (and, with
    its peak memory from a second, traced run)."""
    from rich.console import Console
    from rich.table import Table

    from airis.bigraphs.options import Options
    from airis.cli.common import emit_json

    _check(out)
    opts = Options(model=file, command="explore", max_states=max_states, memory=memory)
    result = _run(opts, json_)
    _outputs(result, out)
    d = result.to_json()
    if json_:
        emit_json(d)
        return
    table = Table(title=f"TTS of {Path(d['model']).name}")
    for col in ("states", "transitions", "objects", "truncated", "runtime (s)", "peak (MB)"):
        table.add_column(col)
    peak = "-" if d["peak_memory_mb"] is None else f"{d['peak_memory_mb']:.1f}"
    table.add_row(str(d["states"]), str(d["transitions"]), str(len(d["objects"])),
                  str(d["truncated"]), f"{d['runtime_s']:.3f}", peak)  # fmt: skip
    Console().print(table)


@app.command("plan")
@_handled
def plan_cmd(
    file: ModelFile = "intro",
    goal: Annotated[
        str | None,
        typer.Option(
            help="goal: a bigraph name of the model, an expression, or s<id> (for intro: s2)"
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
    sync: Sync = "agents",
    max_states: MaxStates = 100_000,
    show: Annotated[int, typer.Option(help="walks listed (all in --json)")] = 10,
    gantt: Annotated[Path | None, typer.Option(help="Gantt PNG of the first walk")] = None,
    memory: Memory = True,
    out: OutOpt = None,
    json_: JsonOpt = False,
) -> None:
    """Find walks to the goal with the strategies of Table 22 and the requirements of
    section 3.3."""
    from rich.console import Console
    from rich.table import Table

    from airis.bigraphs.options import Options
    from airis.bigraphs.search import Strategy
    from airis.cli.common import emit_json

    _check(out, gantt=gantt)
    opts = Options(model=file, command="plan", goal=goal, strategy=strategy, n=n, l=l,
                   max_time=max_time, forbid=tuple(forbid or ()), sync=sync,  # type: ignore[arg-type]
                   max_states=max_states, show=show, memory=memory, gantt=gantt)  # fmt: skip
    result = _run(opts, json_)
    _outputs(result, out, gantt=gantt)
    d = result.to_json()
    if json_:
        emit_json(d)
        return
    table = Table(title=f"{d['count']} walk(s) to {opts.goal} ({Strategy(d['strategy']).title})")
    for col in ("#", "length", "mission time", "E", "walk"):
        table.add_column(col)
    for k, w in enumerate(result.walks[:show]):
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
            "first transition of that rule from the current state; for intro: f1,f4)"
        ),
    ] = None,
    max_time: MaxTime = None,
    forbid: Forbid = None,
    sync: Sync = "agents",
    max_states: MaxStates = 100_000,
    gantt: Annotated[Path | None, typer.Option(help="write the Gantt chart PNG here")] = None,
    states_png: Annotated[
        Path | None, typer.Option("--states", help="write the states at each time d here")
    ] = None,
    out: OutOpt = None,
    json_: JsonOpt = False,
) -> None:
    """Run the four verification phases on a walk; exit 1 on a model error or a broken
    requirement."""
    from rich.console import Console
    from rich.table import Table

    from airis.bigraphs.options import Options
    from airis.cli.common import emit_json

    _check(out, gantt=gantt, states=states_png)
    opts = Options(model=file, command="verify", walk=walk, max_time=max_time,
                   forbid=tuple(forbid or ()), sync=sync, max_states=max_states,  # type: ignore[arg-type]
                   gantt=gantt, states_png=states_png)  # fmt: skip
    result = _run(opts, json_)
    _outputs(result, out, gantt=gantt, states=states_png)
    if json_:
        emit_json(result.to_json())
    else:
        w = result.walks[0]
        table = Table(title=f"states at each time d ({','.join(w.labels)})")
        for col in ("d", "SAT", "state", "UIs"):
            table.add_column(col)
        for s in result.verification.states_at_time:  # type: ignore[union-attr]
            table.add_row(str(s.d), " ".join(f"({o},{t})" for o, t in s.sat), str(s.state),
                          " ".join(f"{u}:{v}" for u, v in sorted(s.ui_map.items())))  # fmt: skip
        Console().print(table)
    failure = result.requirement_error()
    if failure is not None:
        raise failure

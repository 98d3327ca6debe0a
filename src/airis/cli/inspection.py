"""Wind-blade inspection with an autonomous mobile manipulator (Engemann et al., paper 02):
zone costmaps with right-hand A*/Dijkstra on a shipped hall or your ROS map + zones YAML,
Tables 1-2 over ten halls, and the surface-orthogonal inspection mission of a blade-tip
mould (or your mesh)."""

from __future__ import annotations

from collections.abc import Callable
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

#: library parameter → flag, where the flag is not ``--`` + the name with dashes
FLAGS = {"planners": "--planner", "tuples": "--tuples", "map": "--map", "zones": "--zones",
         "halls": "--hall", "algorithm1": "--algorithm1", "mesh": "--mesh",
         "d_rpf": "--d-rpf", "d_pfw": "--d-pfw", "tool_offset_m": "--tool-offset",
         "mount_xyz": "--mount"}  # fmt: skip

app = typer.Typer(
    name="inspection",
    help=__doc__,
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)


def _handled(fn: Callable) -> Callable:
    from airis.cli.common import handle_errors

    return handle_errors(fn, flags=FLAGS)


HallOpt = Annotated[
    str, typer.Option(help="a shipped hall, hall01..hall10, or a hall YAML (see the data README)")
]
PlannerOpt = Annotated[
    str,
    typer.Option(
        "--planner", help="astar, dijkstra, astar_zone, dijkstra_zone, a comma list, or all"
    ),
]
TrafficOpt = Annotated[
    str, typer.Option(metavar="<right|left>", help="right- or left-hand driving in corridors")
]
GuardOpt = Annotated[
    float, typer.Option("--guard-rail", help="guard-rail band width inside corridors in m")
]
MoveCostOpt = Annotated[float, typer.Option("--move-cost", help="Omega_mv of Eq. 3")]
ConnOpt = Annotated[int, typer.Option(help="4 or 8 neighbours")]
HeurOpt = Annotated[
    float,
    typer.Option("--heuristic-weight", help="A* heuristic weight (1: admissible for A*)"),
]
LethalOpt = Annotated[
    int, typer.Option("--lethal-threshold", help="no planner enters a cell of this cost or more")
]
UnknownOpt = Annotated[
    bool, typer.Option("--allow-unknown", help="unknown cells (255) may be crossed")
]
Alg1Opt = Annotated[
    str,
    typer.Option(
        "--algorithm1",
        metavar="<map|printed>",
        help="handedness in the map frame, or the paper's printed indices (left-hand)",
    ),
]


def _point(flag: str, text: str | None) -> tuple[float, float] | None:
    from airis.core.checks import parse_floats

    if text is None:
        return None
    return parse_floats(flag.lstrip("-"), text, size=2)  # type: ignore[return-value]


def _plan_options(hall, map_, zones, start, goal, tuples, planner, traffic, guard_rail,
                  move_cost, connectivity, heuristic_weight, lethal_threshold,
                  allow_unknown, algorithm1):  # fmt: skip
    from airis.errors import InputError
    from airis.inspection.options import CostmapOptions, PlanOptions

    if tuples is not None and tuples != "all":
        raise InputError(f"must be 'all', got {tuples!r}", param="tuples")
    return PlanOptions(
        hall=hall, map=None if map_ is None else str(map_),
        zones=None if zones is None else str(zones), start=_point("--start", start),
        goal=_point("--goal", goal), tuples=tuples == "all", planners=planner, traffic=traffic,
        algorithm1=algorithm1, move_cost=move_cost, connectivity=connectivity,
        heuristic_weight=heuristic_weight, lethal_threshold=lethal_threshold,
        allow_unknown=allow_unknown, costmap=CostmapOptions(guard_rail=guard_rail),
    )  # fmt: skip


@app.command("plan")
@_handled
def plan_cmd(
    hall: HallOpt = "hall01",
    map_: Annotated[
        Path | None, typer.Option("--map", help="your ROS map_server YAML (its PGM beside it)")
    ] = None,
    zones: Annotated[
        Path | None, typer.Option(help="your zones YAML: corridor/restricted/station/prohibition")
    ] = None,
    start: Annotated[str | None, typer.Option(help="start x,y in m (map frame)")] = None,
    goal: Annotated[str | None, typer.Option(help="goal x,y in m (map frame)")] = None,
    tuples: Annotated[
        str | None, typer.Option(metavar="all", help="all: the hall's ten start-goal tuples")
    ] = None,
    planner: PlannerOpt = "all",
    traffic: TrafficOpt = "right",
    guard_rail: GuardOpt = 0.5,
    move_cost: MoveCostOpt = 50.0,
    connectivity: ConnOpt = 4,
    heuristic_weight: HeurOpt = 1.0,
    lethal_threshold: LethalOpt = 250,
    allow_unknown: UnknownOpt = False,
    algorithm1: Alg1Opt = "map",
    costmap_out: Annotated[
        Path | None,
        typer.Option("--costmap-out", help="write the master costmap: P5 PGM + map_server YAML"),
    ] = None,
    plot: PlotOpt = None,
    out: OutOpt = None,
    json_: JsonOpt = False,
) -> None:
    """Plan on the zone costmap: one query, or a hall's tuples with aMSE against the
    right-hand reference (Sec. 2.1-2.2, Eq. 5).

    With --tuples all, --json lists every tuple's planners (path, cost, expanded cells,
    time, length, aMSE) under "tuples" and their means under "planners" and "amse_m2"."""
    from rich.console import Console
    from rich.table import Table

    from airis.cli.common import check_out_dir, check_output_file, check_plot, emit_json
    from airis.cli.progress import StageProgress
    from airis.inspection.pipeline import plan

    check_out_dir(out)
    target = check_plot(plot)
    pgm = None
    if costmap_out is not None:  # the PGM and its YAML, both checked before any work
        pgm = check_output_file(costmap_out, "--costmap-out", suffixes=(".pgm", ".yaml"))
        for sibling in (pgm.with_suffix(".pgm"), pgm.with_suffix(".yaml")):
            check_output_file(sibling, "--costmap-out")
    options = _plan_options(hall, map_, zones, start, goal, tuples, planner, traffic, guard_rail,
                            move_cost, connectivity, heuristic_weight, lethal_threshold,
                            allow_unknown, algorithm1)  # fmt: skip
    with StageProgress("inspection plan", quiet=json_) as prog:
        res = plan(options, progress=prog, keep_potential=target is not None)
    if target is not None:
        res = res.with_plots(target.path)
    if pgm is not None:
        res.write_costmap(Path(pgm).with_suffix(".yaml"))
    if out is not None:
        res.write(out)
    d = res.to_json()
    if json_:
        emit_json(d)
        return
    where = d["hall"] or str(map_)
    if options.tuples:
        title = f"{where}: {len(d['tuples'])} tuples, traffic {options.traffic} (means)"
    else:
        title = (f"{where}: ({d['start'][0]:g}, {d['start'][1]:g}) -> "
                 f"({d['goal'][0]:g}, {d['goal'][1]:g}), traffic {options.traffic}")  # fmt: skip
    t = Table(title=title)
    cols = ["planner", "cost", "expanded cells", "time (ms)", "length (m)"]
    first = next(iter(d["planners"].values()))
    if "amse_m2" in first:
        cols.append("aMSE (m²)")
    for c in cols:
        t.add_column(c, justify="left" if c == "planner" else "right")
    for name, v in d["planners"].items():
        cells = [name, f"{v['cost']:.1f}", f"{v['expanded_cells']:.0f}", f"{v['time_ms']:.1f}",
                 f"{v['length_m']:.2f}"]  # fmt: skip
        if "amse_m2" in v:
            cells.append(f"{v['amse_m2']:.3f}")
        t.add_row(*cells)
    Console().print(t)
    for p in res.plots:
        typer.echo(f"plot: {p}")


@app.command("table")
@_handled
def table_cmd(
    hall: Annotated[
        str, typer.Option(help="halls to run: all, or a comma list of hall01..hall10")
    ] = "all",
    traffic: TrafficOpt = "right",
    guard_rail: GuardOpt = 0.5,
    move_cost: MoveCostOpt = 50.0,
    heuristic_weight: HeurOpt = 1.0,
    no_peers: Annotated[
        bool, typer.Option("--no-peers", help="skip pyastar2d, scikit-image MCP and csgraph")
    ] = False,
    out: OutOpt = None,
    executor: ExecutorOpt = ExecutorKind.local,
    workers: WorkersOpt = None,
    address: AddressOpt = None,
    json_: JsonOpt = False,
) -> None:
    """Tables 1-2: the four planners over the halls' start-goal tuples, ours beside the
    paper's and the peers' (Sec. 3.1)."""
    from rich.console import Console
    from rich.table import Table

    from airis.cli.common import check_out_dir, emit_json, executor_for
    from airis.cli.progress import StageProgress
    from airis.inspection.options import HALLS, CostmapOptions, PlanOptions, TableOptions
    from airis.inspection.paper import GROUPS, TABLE_1, TABLE_2
    from airis.inspection.pipeline import table

    check_out_dir(out)
    halls = HALLS if hall.strip().lower() == "all" else hall
    plan_opts = PlanOptions(tuples=True, traffic=traffic, move_cost=move_cost,
                            heuristic_weight=heuristic_weight,
                            costmap=CostmapOptions(guard_rail=guard_rail))  # fmt: skip
    options = TableOptions(halls=halls, plan=plan_opts, peers=not no_peers, oracle=not no_peers)
    with (
        executor_for(executor, workers, address) as ex,
        StageProgress("inspection table", quiet=json_) as prog,
    ):
        res = table(options, executor=ex, progress=prog)
    if out is not None:
        res.write(out)
    d = res.to_json()
    if json_:
        emit_json(d)
        return
    t = Table(title=f"Table 1: {d['tuples']} tuples in {len(d['halls'])} halls (paper / ours)")
    for c in ("planner", "aMSE (m²)", "time (ms)", "expanded cells", "length (m)"):
        t.add_column(c, justify="left" if c == "planner" else "right")
    for name, v in d["table1"].items():
        p = TABLE_1[name]
        t.add_row(name, f"{p['amse_m2']:.2f} / {v['amse_m2']:.3f}",
                  f"{p['time_ms']:.1f} / {v['time_ms']:.1f}",
                  f"{p['expanded_cells']:,.0f} / {v['expanded_cells']:,.0f}",
                  f"{p['length_m']:.2f} / {v['length_m']:.2f}")  # fmt: skip
    Console().print(t)
    t2 = Table(title="Table 2: expanded cells per metre of path (paper / ours)")
    t2.add_column("planner")
    for g in GROUPS:
        t2.add_column(f"T_{g}", justify="right")
    for name, v in d["table2"].items():
        t2.add_row(name, *(f"{TABLE_2[name][g]:,.0f} / {v[g]:,.0f}" for g in GROUPS))
    Console().print(t2)
    if d["peers"]:
        pr = d["peers"]
        typer.echo(f"peers (median ms): pyastar2d {pr['pyastar2d_median_ms']:.1f}, "
                   f"MCP {pr['mcp_median_ms']:.1f}; A*/pyastar2d "
                   f"{pr.get('astar_over_pyastar2d', float('nan')):.2f}, Dijkstra/MCP "
                   f"{pr.get('dijkstra_over_mcp', float('nan')):.2f}")  # fmt: skip
    if d["oracle"]:
        o = d["oracle"]
        typer.echo(f"csgraph oracle over {o['tuples']} tuples: Dijkstra max rel. error "
                   f"{o.get('dijkstra_max_rel_error', float('nan')):.2e}, A* "
                   f"{o.get('astar_max_rel_error', float('nan')):.2e}")  # fmt: skip


@app.command("mission")
@_handled
def mission_cmd(
    mesh: Annotated[
        str, typer.Option(help="blade_tip (shipped) or your mesh: STL, OBJ or PLY (floor z = 0)")
    ] = "blade_tip",
    cloud: Annotated[
        Path | None,
        typer.Option(help="your workpiece cloud (PCD or PLY, mesh frame) instead of the camera"),
    ] = None,
    standoff: Annotated[float, typer.Option(help="sensor-to-surface distance in m")] = 0.1,
    spacing: Annotated[float, typer.Option(help="waypoint grid spacing in m")] = 0.05,
    workspace: Annotated[
        str, typer.Option(help="workspace box x,y,z in m (the robot base frame)")
    ] = "0.45,0.7,0.1",
    noise: Annotated[float, typer.Option(help="RGB-D range noise sigma in m")] = 0.001,
    tour: Annotated[
        str,
        typer.Option(metavar="<christofides|christofides+2opt|lkh>", help="waypoint order"),
    ] = "christofides+2opt",
    d_rpf: Annotated[
        float, typer.Option("--d-rpf", help="Eq. 6: robot base to platform front in m")
    ] = 0.3,
    d_pfw: Annotated[
        float, typer.Option("--d-pfw", help="Eq. 6: platform front to workpiece in m")
    ] = 0.15,
    mount: Annotated[
        str, typer.Option(help="UR5 base x,y,z in the platform frame in m")
    ] = "0,0,0.76",
    tool_offset: Annotated[
        float, typer.Option("--tool-offset", help="sensor along tool0 z in m")
    ] = 0.1,
    program: Annotated[
        Path | None, typer.Option(help="write the robot program CSV (one row per waypoint)")
    ] = None,
    log: Annotated[
        Path | None, typer.Option(help="write the state machine's log (JSON lines)")
    ] = None,
    seed: SeedOpt = 0,
    plot: PlotOpt = None,
    out: OutOpt = None,
    json_: JsonOpt = False,
) -> None:
    """The blade-tip inspection end to end: workspace box, Algorithm 3's subsegments and
    stops, then per stop the RGB-D cloud, B-spline surface, surface-orthogonal waypoints,
    tour and UR5 program, run by the nested state machine (Sec. 2.3-2.4, 3.2)."""
    from rich.console import Console
    from rich.table import Table

    from airis.cli.common import check_out_dir, check_output_file, check_plot, emit_json
    from airis.cli.progress import StageProgress
    from airis.core.checks import parse_floats
    from airis.inspection.options import Options
    from airis.inspection.pipeline import run

    check_out_dir(out)
    target = check_plot(plot)
    check_output_file(program, "--program", suffixes=(".csv",))
    check_output_file(log, "--log", suffixes=(".jsonl", ".json", ".log"))
    options = Options(mesh=mesh, cloud=None if cloud is None else str(cloud), standoff=standoff,
                      spacing=spacing, workspace=parse_floats("workspace", workspace, size=3),
                      noise=noise, tour=tour, seed=seed, d_rpf=d_rpf, d_pfw=d_pfw,
                      mount_xyz=parse_floats("mount", mount, size=3),
                      tool_offset_m=tool_offset)  # fmt: skip
    with StageProgress("inspection mission", quiet=json_) as prog:
        res = run(options, progress=prog)
    if target is not None:
        res = res.with_plots(target.path)
    if program is not None:
        res.write_program(program)
    if log is not None:
        res.write_log(log)
    if out is not None:
        res.write(out)
    d = res.to_json()
    if json_:
        emit_json(d)
        return
    t = Table(title=f"{d['mesh']}: {d['segments']} subsegments, {d['waypoints']} waypoints, "
                    f"coverage {100 * d['coverage']:.1f} %")  # fmt: skip
    for c in ("segment", "side", "platform x, y, theta", "waypoints", "tour (m)"):
        t.add_column(c, justify="left" if c in ("side",) else "right")
    for s in d["stops"]:
        x, y, th = s["pose"]
        t.add_row(str(s["segment"]), s["side"], f"{x:.3f}, {y:.3f}, {th:.2f}",
                  str(s["waypoints"]), f"{s['tour_length_m'][d['tour']]:.3f}")  # fmt: skip
    Console().print(t)
    ws = d["workspace_analysis"]
    typer.echo(f"workspace analysis: box {' x '.join(f'{v:g}' for v in ws['box_m'])} m, "
               f"max_reach {ws['max_reach_m']:.3f} m (Eq. 6); used box "
               f"{' x '.join(f'{v:g}' for v in d['workspace_box_m'])} m")  # fmt: skip
    typer.echo(f"accuracy on the true mesh: standoff error <= "
               f"{1e3 * d['max_standoff_error_m']:.2f} mm, normal error <= "
               f"{d['max_normal_error_deg']:.2f} deg; mission time "
               f"{d['mission_time_s']:.0f} s (simulated)")  # fmt: skip
    typer.echo("tour length (m): " + ", ".join(f"{k} {v:.3f}"
                                              for k, v in d["tour_length_m"].items()))  # fmt: skip
    for p in res.plots:
        typer.echo(f"plot: {p}")

"""Reproduction of Engemann et al.'s experiments (paper 02) for ``airis reproduce``:
Tables 1-2 (the four planners over ten synthetic halls' start-goal tuples, ours beside the
paper's and the peers'), Fig. 6/12-style path and potential plots, and the blade-tip
mission of Sec. 3.2 (workspace box, segmentation, coverage, waypoint accuracy, tours).

Budgets: both run all ten halls' 100 tuples with the peers and the csgraph oracle on every
tuple (under a minute); ``full`` runs the mission with three camera-noise seeds instead of
one.
"""

from __future__ import annotations

import logging
from pathlib import Path

from airis.core.checks import require_choice
from airis.core.executor import Executor, InProcessExecutor
from airis.core.report import Report
from airis.core.system import BUDGETS, Budget, Progress, Section, no_progress
from airis.inspection.options import Options, PlanOptions, TableOptions
from airis.inspection.paper import GROUPS, TABLE_1, TABLE_2, WORKSPACE_BOX_M

log = logging.getLogger(__name__)

TITLE = (
    "Paper 02: wind-blade inspection with an autonomous mobile manipulator "
    "(Engemann, Cönen, Dawar, Du & Kallweit)"
)
#: the mission's camera-noise seeds (``full``; ``quick`` runs the first)
MISSION_SEEDS = (0, 1, 2)


def _f(v, spec: str = ".2f") -> str:
    return "–" if v is None else format(v, spec)


def _table_section(body: Report, budget: Budget, ex: Executor, report: Progress) -> dict:
    from airis.inspection.pipeline import table

    def stage(st: str, done: int, total: int | None) -> None:
        report("halls", done, total)

    summary: dict = {}
    res = table(TableOptions(), executor=ex, progress=stage)
    oracle = res.oracle
    d = res.to_json()
    body.table(
        ["planner", "paper aMSE (m²)", "ours aMSE (m²)", "paper time (ms)", "ours time (ms)",
         "paper expanded", "ours expanded", "paper length (m)", "ours length (m)"],
        [[n, _f(TABLE_1[n]["amse_m2"]), _f(v["amse_m2"], ".3f"), _f(TABLE_1[n]["time_ms"], ".1f"),
          _f(v["time_ms"], ".1f"), f"{TABLE_1[n]['expanded_cells']:,.0f}",
          f"{v['expanded_cells']:,.0f}", _f(TABLE_1[n]["length_m"]), _f(v["length_m"])]
         for n, v in d["table1"].items()],
        caption=f"Table 1: {len(res.rows)} tuples in {len(d['halls'])} halls "
        "(paper: Gazebo halls, ROS planners; ours: synthetic halls, compiled kernel)",
    )  # fmt: skip
    body.table(
        ["planner", *(f"T_{g} paper / ours" for g in GROUPS)],
        [[n, *(f"{TABLE_2[n][g]:,.0f} / {v[g]:,.0f}" for g in GROUPS)]
         for n, v in d["table2"].items()],
        caption="Table 2: expanded cells per metre of path",
    )  # fmt: skip
    inc = d["length_increase"]
    body.paragraph(
        "Zone paths are longer than the default planners' by "
        + ", ".join(f"{k} {100 * v:+.1f} %" for k, v in inc.items())
        + " (paper: +14 %)."
    )
    pr = d["peers"]
    if pr:
        body.table(
            ["", "ours A*", "pyastar2d", "ours Dijkstra", "scikit-image MCP", "A* / pyastar2d",
             "Dijkstra / MCP"],
            [["median query (ms)", _f(pr["median_time_ms"].get("astar"), ".1f"),
              _f(pr["pyastar2d_median_ms"], ".1f"), _f(pr["median_time_ms"].get("dijkstra"), ".1f"),
              _f(pr["mcp_median_ms"], ".1f"), _f(pr.get("astar_over_pyastar2d")),
              _f(pr.get("dijkstra_over_mcp"))]],
            caption="peers on the same weights M + Ω_mv (4-connected), same run",
        )  # fmt: skip
    if oracle:
        body.paragraph(
            f"csgraph oracle over {oracle['tuples']} tuples: Dijkstra's cost max relative "
            f"error {oracle.get('dijkstra_max_rel_error', float('nan')):.1e}, A*'s "
            f"{oracle.get('astar_max_rel_error', float('nan')):.1e}."
        )
    summary.update({"table1": d["table1"], "table2": d["table2"], "length_increase": inc,
                    "peers": pr, "oracle": oracle})  # fmt: skip
    return summary


def section(
    budget: Budget = "quick",
    executor: Executor | None = None,
    out: Path | None = None,
    progress: Progress | None = None,
) -> Section:
    """Tables 1-2, Fig. 6/12's counterparts and the blade-tip mission.

    Args:
        budget: ``quick`` or ``full`` (see the module docstring).
        executor: where the halls run.
        out: the folder for the figures (none drawn when ``None``).
        progress: ``progress(stage, done, total)``.
    """
    require_choice("budget", budget, BUDGETS)
    report = progress or no_progress
    ex = executor if executor is not None else InProcessExecutor()
    seeds = MISSION_SEEDS if budget == "full" else MISSION_SEEDS[:1]
    reduced = [] if budget == "full" else [
        f"the mission with 1 camera-noise seed (full: {len(MISSION_SEEDS)})"]  # fmt: skip
    body = Report("")
    body.paragraph(
        "The paper's ten Gazebo halls and hand-annotated paths are not published. Ours are "
        "ten seeded synthetic 60 × 60 m halls at 0.05 m (data/inspection/hall01..10.yaml) "
        "with ten start-goal tuples each, two per group; the references are generated: the "
        "right-hand lane (centres of the corridor cells next to the right-hand guard rail) "
        "along the corridor tree, joined perpendicularly to start and goal. aMSE is Eq. 5 "
        "in m² (ERRATA 02). Ω_mv = 50 (ROS global_planner's neutral cost), 4-connected."
    )
    summary = _table_section(body, budget, ex, report)
    if out is not None:
        from airis.inspection.pipeline import plan

        res = plan(PlanOptions(hall="hall01"), keep_potential=True)
        for png in res.with_plots(Path(out) / "inspection_plan").plots:
            body.image(png, f"hall01, first tuple: {png.stem}")
    summary["mission"] = _mission_section(body, out, report, seeds)
    return Section("inspection", TITLE, budget, reduced=reduced, body=body, summary=summary)


def _mission_section(body: Report, out: Path | None, report: Progress,
                     seeds: tuple[int, ...]) -> dict:  # fmt: skip
    from airis.inspection.pipeline import run

    runs = [run(Options(seed=s), progress=lambda st, d, t: report(f"mission {st}", d, t))
            for s in seeds]  # fmt: skip
    res = runs[0]
    d = res.to_json()
    worst_s = max(r.to_json()["max_standoff_error_m"] for r in runs)
    worst_n = max(r.to_json()["max_normal_error_deg"] for r in runs)
    ws = d["workspace_analysis"]
    body.table(
        ["", "paper", "ours"],
        [["workspace box from the analysis (m)", " × ".join(f"{v:g}" for v in WORKSPACE_BOX_M),
          " × ".join(f"{v:g}" for v in ws["box_m"])],
         ["workspace box used (m)", " × ".join(f"{v:g}" for v in WORKSPACE_BOX_M),
          " × ".join(f"{v:g}" for v in d["workspace_box_m"])],
         ["max_reach (m, Eq. 6)", "–", _f(ws["max_reach_m"], ".3f")],
         ["subsegments", "–", str(d["segments"])],
         ["waypoints", "–", str(d["waypoints"])],
         ["coverage", "middle not covered", f"{100 * d['coverage']:.1f} %"],
         [f"max standoff error (mm), {len(seeds)} seed(s)", "–", _f(1e3 * worst_s, ".2f")],
         [f"max normal error (°), {len(seeds)} seed(s)", "–", _f(worst_n, ".2f")],
         ["program rows through Pinocchio FK (m)", "–",
          f"{d['max_fk_position_error_m']:.1e}"],
         *[[f"tour length {k} (m)", "–", _f(v, ".3f")] for k, v in d["tour_length_m"].items()],
         ["mission time (s, simulated)", "–", _f(d["mission_time_s"], ".0f")]],
        caption="Sec. 3.2: the blade-tip mould (2.0 × 0.8 × 0.9 m), σ = 1 mm camera noise",
    )  # fmt: skip
    if out is not None:
        for png in res.with_plots(Path(out) / "inspection_mission").plots:
            body.image(png, f"mission: {png.stem}")
    keys = ("segments", "waypoints", "coverage", "tour_length_m", "mission_time_s")
    return {**{k: d[k] for k in keys}, "max_standoff_error_m": worst_s,
            "max_normal_error_deg": worst_n, "seeds": list(seeds)}  # fmt: skip

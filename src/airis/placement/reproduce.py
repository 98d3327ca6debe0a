"""Reproduction of Kot et al.'s experiment (paper 12, Table 2 and Figs. 5-8).

Runs the grid search on the ten shipped runs A1 ... E2, and CMA-ES beside it, and
fills the placement section of the HTML report: our Table 2 next to the paper's, the
f_f heatmaps (Fig. 6), the box plot (Fig. 5), best-vs-worst wear bars (Fig. 7), the
joint-3 power traces (Fig. 8) and a MuJoCo cross-check of the torques. The paper's
trajectories are not published (ERRATA 12), so the numbers can agree only in kind: the
report says where they fall outside the paper's ranges and why.

``full``: all ten runs on the paper's grid s = 0.03 m (about 30 min on 2 cores).
``quick``: all ten runs on a grid of s = 0.09 m (27 times fewer candidates).
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from airis.core.checks import require_choice, require_size
from airis.core.executor import Executor, InProcessExecutor
from airis.core.report import Report
from airis.core.system import BUDGETS, Budget, Progress, Section
from airis.errors import InputError
from airis.placement import pipeline
from airis.placement.evaluate import PlacementProblem, evaluator_for
from airis.placement.options import MAX_GRID_POINTS, Options, grid_size
from airis.placement.paper import PAPER_IMP_A, PAPER_IMP_W, PAPER_TABLE2
from airis.placement.plot import plot_boxplot, plot_heatmap, plot_joint_trace, plot_wear_bars
from airis.placement.scenarios import RUNS, run_trajectory
from airis.placement.search import PlacementResult, default_region

logger = logging.getLogger(__name__)

PAPER_STEP = 0.03  #: the paper's grid spacing s [m] (Sec. 2.2)
QUICK_STEP = 0.09  #: the quick budget's grid spacing [m]
CMAES_FRACTION = 0.1  #: CMA-ES gets this fraction of the grid's evaluations (at least 40)
TITLE = "Paper 12: robot placement for minimum joint wear (Kot et al.)"


@dataclass
class RunOutcome:
    run: str
    grid: PlacementResult
    cmaes: PlacementResult | None
    grid_s: float
    cmaes_s: float


def run_experiment(
    runs: tuple[str, ...] = RUNS,
    *,
    step: float = PAPER_STEP,
    executor: Executor | None = None,
    cmaes_budget_fraction: float = CMAES_FRACTION,
    seed: int = 0,
    progress: Progress | None = None,
) -> list[RunOutcome]:
    """Grid (and CMA-ES with the given fraction of the grid's evaluations) per run,
    each through :func:`airis.placement.pipeline.run`."""
    out = []
    for run in runs:
        t0 = time.perf_counter()
        grid = pipeline.run(Options(trajectory=run, step=step), progress, executor).search
        t1 = time.perf_counter()
        budget = max(40, int(cmaes_budget_fraction * grid.candidates))
        opts = Options(trajectory=run, step=step, search="cmaes", budget=budget, seed=seed)
        cm = pipeline.run(opts, progress, executor).search
        t2 = time.perf_counter()
        out.append(RunOutcome(run, grid, cm, t1 - t0, t2 - t1))
        logger.info("%s: grid %.1f s, cmaes %.1f s", run, t1 - t0, t2 - t1)
    return out


def check(
    budget: Budget = "quick", runs: tuple[str, ...] | None = None, step: float | None = None
) -> tuple[tuple[str, ...], float]:
    """Check the reproduction's parameters before any work: every run, the spacing, and
    each run's grid size (bounded before allocation). Returns (runs, spacing).

    Raises:
        InputError: an unknown run, a bad spacing or a grid too large (``param`` names it).
    """
    require_choice("budget", budget, BUDGETS)
    chosen = tuple(r.upper() for r in runs) if runs is not None else RUNS
    bad = [r for r in chosen if r not in RUNS]
    if bad or not chosen:
        what = f"unknown run(s) {bad}" if bad else "no run given"
        raise InputError(f"{what}; choose from {', '.join(RUNS)}", param="runs")
    spacing = step if step is not None else (PAPER_STEP if budget == "full" else QUICK_STEP)
    for run in chosen:  # every run and the spacing checked before the first grid
        options = Options(trajectory=run, step=spacing)
        region = default_region(pipeline.problem_for(options), spacing)
        require_size("step", grid_size(tuple(region.lo), tuple(region.hi), spacing),
                     limit=MAX_GRID_POINTS, what="grid points (use a larger --step)")  # fmt: skip
    return chosen, spacing


def section(
    budget: Budget = "quick",
    executor: Executor | None = None,
    out: Path = Path("airis-out/figures/placement"),
    progress: Progress | None = None,
    runs: tuple[str, ...] | None = None,
    step: float | None = None,
) -> Section:
    """The placement part of ``airis reproduce``.

    Args:
        budget: ``full``: the ten runs on the paper's grid (s = 0.03 m); ``quick``: the
            ten runs on s = 0.09 m.
        executor: where the candidates are evaluated (default: this process).
        out: folder for the figures.
        progress: ``progress(stage, done, total)``.
        runs: the runs to reproduce (default: all ten).
        step: grid spacing [m] (default: the budget's).

    Returns:
        The section; ``summary[run]`` holds ``paper``, ``ours`` (the grid's JSON),
        ``cmaes``, ``grid_seconds``, ``cmaes_seconds`` (and ``mujoco_check`` for A1, B1).
    """
    chosen, spacing = check(budget, runs=runs, step=step)
    reduced = []
    if len(chosen) < len(RUNS):
        reduced.append(f"runs {', '.join(chosen)} of the paper's ten (A1 ... E2)")
    if spacing != PAPER_STEP:
        factor = (spacing / PAPER_STEP) ** 3
        reduced.append(
            f"grid spacing s = {spacing:g} m instead of the paper's {PAPER_STEP:g} m "
            f"(about {factor:.3g} times fewer candidates per run)"
        )
    ex = executor or InProcessExecutor()
    outcomes = run_experiment(chosen, step=spacing, executor=ex, progress=progress)
    body = Report(TITLE)
    summary = add_to_report(body, outcomes, Path(out), spacing)
    return Section("placement", TITLE, budget, reduced=reduced, body=body, summary=summary)


def _within(v: float, lo: float, hi: float) -> bool:
    return lo <= v <= hi


def add_to_report(
    report: Report, outcomes: list[RunOutcome], figdir: Path, step: float = PAPER_STEP
) -> dict:
    """Append the placement section to ``report``; returns the JSON summary."""
    figdir.mkdir(parents=True, exist_ok=True)
    report.paragraph(
        "UR3 (example-robot-data ur3_robot.urdf), torques by Pinocchio RNEA, ratings of "
        f"the paper's Table 1, 3-D grid s = {step:g} m (the paper: 0.03 m), every "
        "continuous analytic-IK branch evaluated and the least-wear one kept. The paper's "
        "five paths exist only as a picture (Fig. 3), so ours are new paths in the same "
        "spirit (lines, arcs, corners, dwells, re-orientation): compare the kind of "
        "result, not the digits."
    )
    rows = []
    summary: dict = {}
    for o in outcomes:
        d = o.grid.to_dict()
        p = PAPER_TABLE2[o.run]
        c = o.cmaes.to_dict() if o.cmaes else None
        rows.append(
            [
                o.run,
                p[0],
                d["valid"],
                p[1],
                d["best"]["f_f"],
                p[2],
                d["worst"]["f_f"],
                p[3],
                d["average_f_f"],
                p[4],
                d["imp_W_B"],
                p[5],
                d["imp_A_B"],
                c["best"]["f_f"] if c else float("nan"),
                f"{c['candidates']}/{d['candidates']}" if c else "-",
                o.grid_s,
            ]
        )
        summary[o.run] = {
            "paper": dict(
                zip(["n", "f_f_B", "f_f_W", "f_f_A", "imp_W_B", "imp_A_B"], p, strict=True)
            ),
            "ours": d,
            "cmaes": c,
            "grid_seconds": o.grid_s,
            "cmaes_seconds": o.cmaes_s,
        }
    report.table(
        [
            "run",
            "n paper",
            "n ours",
            "f_f^B paper",
            "f_f^B ours",
            "f_f^W paper",
            "f_f^W ours",
            "f_f^A paper",
            "f_f^A ours",
            "imp_W^B paper %",
            "imp_W^B ours %",
            "imp_A^B paper %",
            "imp_A^B ours %",
            "f_f^B CMA-ES",
            "CMA-ES evals/grid",
            "grid time (s)",
        ],
        rows,
        caption="Table 2: paper vs airis (grid) and airis CMA-ES",
    )
    imp_a = [s["ours"]["imp_A_B"] for s in summary.values()]
    imp_w = [s["ours"]["imp_W_B"] for s in summary.values()]
    out_a = [r for r, v in zip(summary, imp_a, strict=True) if not _within(v, *PAPER_IMP_A)]
    out_w = [r for r, v in zip(summary, imp_w, strict=True) if not _within(v, *PAPER_IMP_W)]
    msg = (
        f"Our imp_A^B ranges {min(imp_a):.1f}-{max(imp_a):.1f} % (paper 22-53.1 %), "
        f"imp_W^B {min(imp_w):.1f}-{max(imp_w):.1f} % (paper 51.0-80.3 %; the Discussion's "
        "54 % contradicts Table 2, ERRATA 12). "
    )
    if out_a or out_w:
        msg += (
            f"Outside the paper's ranges: imp_A^B {', '.join(out_a) or 'none'}; imp_W^B "
            f"{', '.join(out_w) or 'none'}. Why: (1) the paper's trajectories are not "
            "published, ours are other paths; (2) our best f_f is several times lower than "
            "the paper's: our joint velocities are exact derivatives of the analytic IK, while "
            "the paper reports noise in CoppeliaSim's simulated ω (its Sec. 5), and noise adds "
            "|τ·noise| to every location's W, lifting the floor f_f^B most and compressing "
            "the improvements; (3) we keep the least-wear IK branch at every location, the "
            "paper's seeded pseudo-inverse IK followed one; (4) RNEA on the URDF's inertias "
            "is not CoppeliaSim/Bullet's model (the paper measured real/simulated f_f = "
            "0.745 ± 0.126)."
        )
    else:
        msg += "All runs fall inside the paper's ranges."
    report.paragraph(msg, note=True)
    same_n = [
        r[:1]
        for r in summary
        if r.endswith("1")
        and r[0] + "2" in summary
        and summary[r]["ours"]["valid"] == summary[r[0] + "2"]["ours"]["valid"]
    ]
    if same_n:
        report.paragraph(
            f"Paths {', '.join(same_n)} have the same number of valid locations at 0.1 and "
            "0.2 m/s: on our paths the joint velocity limits (Table 1) never bind at 0.2 m/s "
            "where the arm can reach at all, unlike the paper's A and D paths."
        )
    cm_ok = [
        s["cmaes"]["best"]["f_f"] <= 1.01 * s["ours"]["best"]["f_f"]
        for s in summary.values()
        if s["cmaes"]
    ]
    ratios = [
        s["cmaes"]["candidates"] / s["ours"]["candidates"] for s in summary.values() if s["cmaes"]
    ]
    if ratios:
        report.paragraph(
            f"CMA-ES reached the grid's best f_f within 1 % in {sum(cm_ok)}/{len(cm_ok)} runs, "
            f"with {100 * min(ratios):.1f}-{100 * max(ratios):.1f} % of the grid's evaluations "
            "(it searches continuous positions, so it can beat the grid's lattice)."
        )
    results = {o.run: o.grid for o in outcomes}
    report.image(plot_boxplot(results, figdir / "placement_boxplot.png"), "f_f box plot")
    for o in outcomes:
        traj = run_trajectory(o.run)
        png = plot_heatmap(
            o.grid,
            figdir / f"placement_heatmap_{o.run}.png",
            traj.positions,
            title=f"{o.run}: f_f over valid base locations",
        )
        report.image(png, f"heatmap {o.run}")
    for o in outcomes:
        if o.run not in ("A1", "B1"):
            continue
        report.image(
            plot_wear_bars(
                o.grid, figdir / f"placement_wear_{o.run}.png", title=f"{o.run}: w_j best vs worst"
            ),
            f"wear {o.run}",
        )
        problem = pipeline.problem_for(Options(trajectory=o.run, step=step))
        ev = evaluator_for(problem)
        _, tb = ev.evaluate(o.grid.best.base, trace=True)
        _, tw = ev.evaluate(o.grid.worst.base, trace=True)
        report.image(
            plot_joint_trace(
                tb,
                tw,
                figdir / f"placement_joint3_{o.run}.png",
                title=f"{o.run}: joint 3, best vs worst",
            ),
            "joint 3",
        )
        summary[o.run]["mujoco_check"] = mujoco_crosscheck(problem, tb)
    checks = [(r, s["mujoco_check"]) for r, s in summary.items() if s.get("mujoco_check")]
    if checks:
        report.table(
            ["run (best location)", "max |τ_Pinocchio − τ_MuJoCo| / max(1, |τ|)"],
            [[r, c["max_rel_diff"]] for r, c in checks],
            caption="Peer check of the dynamics: Pinocchio RNEA vs MuJoCo mj_inverse, "
            "same URDF, same joint trajectory",
        )
    times = [s["grid_seconds"] for s in summary.values()]
    report.paragraph(
        f"Grid search time per run at s = {step:g} m: {min(times):.0f}-{max(times):.0f} s on "
        "this machine "
        "(goal: the A1 grid in at most 60 s on 2 cores; the paper needed a custom C++ "
        "kinematic pre-filter plus CoppeliaSim, whose run time it does not report)."
    )
    return summary


def mujoco_crosscheck(problem: PlacementProblem, trace) -> dict | None:
    """Max relative difference between our RNEA torques and MuJoCo's inverse dynamics on
    the chosen branch (None if the ``validation`` extra is missing)."""
    try:
        from airis.placement.validation import mujoco_inverse_dynamics
    except ImportError:
        return None
    try:
        tau_mj = mujoco_inverse_dynamics(problem.urdf_path(), trace.q, trace.qd, trace.qdd)
    except ImportError:
        return None
    scale = np.maximum(1.0, np.abs(trace.tau))
    return {"max_rel_diff": float(np.max(np.abs(tau_mj - trace.tau) / scale))}

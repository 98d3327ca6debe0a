"""Reproduction of Leoro & Hsiao's experiments (paper 01) for ``airis reproduce``: the
Lissajous (Sec. 5.4) and ellipse (Sec. 5.5) runs, the Fig. 9 objective comparison, and the
QP resolved-rate peer baseline on the same tasks, with 3-D replays beside the report.

The seven runs are independent and go through the executor. The quick budget is the
paper's scale: all seven runs take about half a minute on 2 cores, so nothing is reduced.
"""

from __future__ import annotations

import html
from pathlib import Path

from airis.core.checks import require_choice
from airis.core.executor import Executor, InProcessExecutor
from airis.core.report import Report
from airis.core.system import BUDGETS, Budget, Progress, Section, no_progress
from airis.mobile_manipulation.loop import PlanResult
from airis.mobile_manipulation.options import Options
from airis.mobile_manipulation.pipeline import run
from airis.mobile_manipulation.plot import plot_fig9, plot_run, write_replay_html
from airis.mobile_manipulation.result import summary
from airis.mobile_manipulation.scenario import scenario

TITLE = "Paper 01: mobile-manipulator planning with manipulability (Leoro & Hsiao)"
#: The paper's statements the report compares against.
PAPER = {
    "lissajous": "experiment: position error < 2e-3 m, orientation error < 1.5e-3; both "
    "manipulabilities end above their start values",
    "ellipse": "experiment: position error < 1.5e-3 m, orientation error < 1e-3",
    "fig9": "Ω̂_a alone fails (decay after t = 44 s); Ω̂_p+a succeeds with a poor arm "
    "manipulability; the linear mix keeps the arm but ends it below its start; only Ω_MM "
    "ends with both measures above their start values",
}
#: The runs: summary key → options (the Fig. 9 objectives on the Lissajous task).
RUNS: dict[str, Options] = {
    "lissajous": Options("lissajous"),
    "lissajous_qp": Options("lissajous", controller="qp"),
    "lissajous_arm": Options("lissajous", objective="arm"),
    "lissajous_system": Options("lissajous", objective="system"),
    "lissajous_linear": Options("lissajous", objective="linear"),
    "ellipse": Options("ellipse"),
    "ellipse_qp": Options("ellipse", controller="qp"),
}
FIG9 = {"Ω_MM": "lissajous", "Ω̂_a": "lissajous_arm", "Ω̂_p+a": "lissajous_system",
        "linear": "lissajous_linear"}  # fmt: skip


def run_plan(options: Options) -> PlanResult:
    """One run's records (module level, so that executors can ship it to a worker)."""
    return run(options).plan


def section(
    budget: Budget = "quick",
    executor: Executor | None = None,
    out: str | Path = Path("airis-out/figures"),
    progress: Progress | None = None,
) -> Section:
    """The paper-01 section of the report; the figures go into ``out``."""
    require_choice("budget", budget, BUDGETS)
    progress = progress or no_progress
    figdir = Path(out)
    figdir.mkdir(parents=True, exist_ok=True)
    sec = Section("mobile_manipulation", TITLE, budget)  # quick = full: nothing reduced
    ex = executor or InProcessExecutor()
    names = list(RUNS)
    plans = dict(zip(names, ex.map(run_plan, [RUNS[n] for n in names], chunksize=1,
                                   on_progress=lambda d, n: progress("runs", d, n)),
                     strict=True))  # fmt: skip
    scs = {n: scenario("lissajous" if n.startswith("lissajous") else "ellipse") for n in names}
    sec.summary = {n: summary(scs[n], plans[n]) for n in names}
    _fill(sec.body, sec.summary, plans, scs, figdir)
    return sec


def _fill(report: Report, out: dict, plans: dict, scs: dict, figdir: Path) -> None:
    report.paragraph(
        "ITRI 10-DOF mobile manipulator (Table 1, lift offset a = +0.011 m, which reproduces "
        "the paper's start poses; ERRATA 01), the paper's law with K_P = 10, K_O = 20, "
        "α_s = 3, t_b = 0.2 t_f, t_s = 0.02 s, simulated at the kinematic level."
    )
    rows = []
    for name in ("lissajous", "ellipse"):
        s, sc, res = out[name], scs[name], plans[name]
        rows.append([
            name, PAPER[name], "yes" if s["feasible"] else "no", s["max_position_error"],
            s["max_orientation_error"], s["limit_violations"],
            f"{s['initial']['omega_a']:.3f} → {s['final']['omega_a']:.3f}",
            f"{s['initial']['omega_pa']:.3f} → {s['final']['omega_pa']:.3f}", s["us_per_step"],
        ])  # fmt: skip
        report.image(plot_run(sc, res, figdir / f"mm_{name}.png", f"{name}, F = Ω_MM"), name)
        replay = write_replay_html(sc, res, figdir / f"mm_{name}_replay.html",
                                   f"{name}, paper law")  # fmt: skip
        # the report lies in the folder above the figures (out/report.html, out/figures/)
        rel = html.escape(f"{figdir.name}/{replay.name}")
        report.paragraph(f'3-D replay: <a href="{rel}">{rel}</a>', raw=True)
    report.table(
        ["task", "paper", "feasible", "max pos. err. (m)", "max orient. err.", "violations",
         "Ω̂_a start → end", "Ω̂_p+a start → end", "µs/step"],
        rows,
        caption="Paper-01 tasks with F = Ω_MM (kinematic simulation)",
    )  # fmt: skip
    baseline = [(n, out[n], out[f"{n}_qp"]) for n in ("lissajous", "ellipse")]
    qrows = []
    for name, s, q in baseline:
        for label, r in (("paper law", s), ("QP baseline", q)):
            qrows.append([
                name, label, "yes" if r["feasible"] else "no", r["max_position_error"],
                r["max_orientation_error"], r["limit_violations"], r["min"]["omega_a"],
                r["min"]["omega_pa"], r["final"]["omega_mm"], r["min_limit_margin"],
                r["min_self_collision_distance"], r["us_per_step"],
            ])  # fmt: skip
    report.table(
        ["task", "controller", "feasible", "max pos. err. (m)", "max orient. err.",
         "violations", "min Ω̂_a", "min Ω̂_p+a", "final Ω_MM", "min limit margin",
         "min self-collision d (m)", "µs/step"],
        qrows,
        caption="Peer baseline: QP resolved-rate control (qpsolvers/daqp; joint position "
        "dampers, velocity bounds and self-collision dampers as constraints, the same Ω_MM "
        "gradient in the cost, the same task law) against the paper's weighted "
        "pseudo-inverse",
    )  # fmt: skip
    worst = max(max(a["max_position_error"], b["max_position_error"]) for _, a, b in baseline)
    viol = sum(a["limit_violations"] + b["limit_violations"] for _, a, b in baseline)
    qp_ms = max(b["qp_median_ms"] for _, _, b in baseline)
    margins = ", ".join(
        f"{n}: paper {a['min_limit_margin']:.4f} ({a['min_limit_margin_joint']}), "
        f"QP {b['min_limit_margin']:.4f} ({b['min_limit_margin_joint']})"
        for n, a, b in baseline
    )
    report.paragraph(
        f"Both controllers track within {worst:.1e} m with {viol} limit violations in all. "
        f"Joint-limit margins (m or rad): {margins}; the QP lets a joint run up to its "
        "damper's stop distance, the paper's weights slow it earlier. The µs/step of both are "
        f"dominated by the manipulability gradients they share; the QP solve itself takes "
        f"{qp_ms:.3f} ms (median).",
        note=True,
    )
    lis = scs["lissajous"]
    fig9 = {label: plans[key] for label, key in FIG9.items()}
    f9 = [
        [
            label,
            "yes" if r.feasible else f"no (t = {r.t[-1]:.1f} s)",
            f"{r.omega_a[0] / lis.omega_a_max:.3f} → {r.omega_a[-1] / lis.omega_a_max:.3f}",
            f"{r.omega_pa[0] / lis.omega_pa_max:.3f} → {r.omega_pa[-1] / lis.omega_pa_max:.3f}",
        ]
        for label, r in fig9.items()
    ]
    report.table(["objective F", "completes", "Ω̂_a start → end", "Ω̂_p+a start → end"], f9,
                 caption="Fig. 9: objective comparison on the Lissajous task")  # fmt: skip
    report.paragraph(
        f"Paper: {PAPER['fig9']}. Ours: Ω̂_a fails, near the paper's time; Ω̂_p+a completes "
        "with the arm's manipulability collapsing; Ω_MM ends highest on both measures. With "
        "the start-consistent lift offset the linear mix also ends slightly above its start "
        "(with Table 1's printed a = −0.049 it ends below, as in the paper: see "
        "tests/mobile_manipulation/test_planner.py).",
        note=True,
    )
    report.image(plot_fig9(fig9, lis.omega_a_max, lis.omega_pa_max, figdir / "mm_fig9.png"),
                 "Fig. 9")  # fmt: skip

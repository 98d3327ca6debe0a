"""Reproduction of Kang, Choi & Jung's experiment (paper 06, Tables 2-5) for ``airis
reproduce``: on each of the four reconstructed maps, 100 trials of RRT (λ = 30 px) and the
proposed post-processing at ε = 50, 30, 10 px beside the paper's lengths, times and
percentages of RRT, the visibility-graph optimum, and OMPL's RRT / RRT-Connect / RRT* with
PathSimplifier as the peer (when OMPL is installed).

Budgets: ``full`` runs the paper's 100 trials per map and OMPL on all of them; ``quick``
runs the same 100 trials of our method (about a second per map) and OMPL on the first
:data:`QUICK_OMPL_TRIALS` of them (RRT* alone takes its whole time limit per solve).
"""

from __future__ import annotations

import logging
from pathlib import Path

from airis.core.checks import require_choice, require_int
from airis.core.executor import Executor, InProcessExecutor
from airis.core.report import Report
from airis.core.system import BUDGETS, Budget, Progress, Section, no_progress
from airis.errors import InfeasibleError
from airis.planning.ompl_baseline import ompl_available
from airis.planning.options import MAX_TRIALS, Options
from airis.planning.paper import ERRATA_NOTE, PAPER_METHODS, PAPER_TABLES
from airis.planning.pipeline import run
from airis.planning.polygon_map import MAP_NAMES
from airis.planning.result import Result
from airis.planning.trials import method_key

log = logging.getLogger(__name__)

TITLE = (
    "Paper 06: RRT with post-triangular processing and midpoint interpolation (Kang, Choi & Jung)"
)
#: trials per map of the paper
PAPER_TRIALS = 100
#: trials per map that also run the OMPL planners in the quick budget
QUICK_OMPL_TRIALS = 20
#: OMPL planning time limit per solve [s]
OMPL_TIME = 0.2

#: labels of the rows of Tables 2-5
LABELS = {"rrt": "RRT", "post_triangular": "post triangular only",
          "midpoint_eps50": "proposed (ε 50)", "midpoint_eps30": "proposed (ε 30)",
          "midpoint_eps10": "proposed (ε 10)"}  # fmt: skip


def check(budget: Budget = "quick", trials: int | None = None) -> int:
    """Check the reproduction's parameters before any work; returns the trials per map."""
    require_choice("budget", budget, BUDGETS)
    return PAPER_TRIALS if trials is None else require_int("trials", trials, lo=1, hi=MAX_TRIALS)


def section(
    budget: Budget = "quick",
    executor: Executor | None = None,
    out: Path | None = None,
    progress: Progress | None = None,
    trials: int | None = None,
) -> Section:
    """Tables 2-5 on the four shipped maps, with figures ``rrt_<map>.png`` in ``out``.

    Args:
        budget: ``quick`` (OMPL on the first 20 trials) or ``full`` (the paper's scale).
        executor: where the trials run (default: in this process).
        out: the folder for the figures (none drawn when ``None``).
        progress: ``progress(stage, done, total)``, one stage per map.
        trials: trials per map instead of the paper's 100.
    """
    n = check(budget, trials=trials)
    report = progress or no_progress
    has_ompl = ompl_available()
    ompl_trials = min(n, QUICK_OMPL_TRIALS) if budget == "quick" else n
    reduced = []
    if n != PAPER_TRIALS:
        reduced.append(f"{n} trials per map instead of the paper's {PAPER_TRIALS}")
    if has_ompl and ompl_trials < n:
        reduced.append(f"OMPL peers on the first {ompl_trials} of the {n} trials per map "
                       f"(full: all {n})")  # fmt: skip
    ex = executor if executor is not None else InProcessExecutor()
    results: dict[str, Result] = {}
    for name in MAP_NAMES:
        options = Options(map=name, trials=n, seed=0, baseline="ompl" if has_ompl else "none",
                          ompl_time=OMPL_TIME, ompl_trials=ompl_trials)  # fmt: skip

        def stage(st: str, done: int, total: int | None, name: str = name) -> None:
            if st == "trials":  # one progress stage per map
                report(name, done, total)

        results[name] = run(options, progress=stage, executor=ex)
    body = Report("")
    summary = _fill(body, results, out, n, has_ompl)
    return Section("planning", TITLE, budget, reduced=reduced,
                   body=body, summary=summary)  # fmt: skip


def _row(label: str, s, paper: dict | None) -> list:
    return [
        label,
        paper["length_px"] if paper else "–",
        f"{paper['length_pct']} %" if paper else "–",
        f"{s.mean_length:.0f}",
        f"{100 * s.length_fraction_of_rrt:.1f} %",
        f"{s.fraction_of_optimum:.3f}",
        paper["time_ms"] if paper else "–",
        f"{s.mean_time_ms + s.mean_postprocess_ms:.1f}",
        f"{s.median_postprocess_ms:.2f}",
        f"{100 * s.success_rate:.0f} %",
    ]


def _fill(report: Report, results: dict[str, Result], out: Path | None, n: int,
          has_ompl: bool) -> dict:  # fmt: skip
    """The section's tables, figures and notes; returns its ``results.json`` summary."""
    report.paragraph(
        "Four 600×600 px maps rebuilt with the characters the paper describes (1: low "
        "probability of a solution, 2: general, 3: circles as 50-gons, 4: narrow passage; "
        "the paper's maps exist only as figures, see src/airis/data/planning/README.md). "
        f"λ = 30 px, first complete path, {n} trials per map. {ERRATA_NOTE}"
    )
    if not has_ompl:
        report.paragraph(
            "OMPL is not installed (pip install 'airis[planning]'): no OMPL peer rows.",
            note=True,
        )
    summary: dict = {}
    k = next(iter(results.values())).options.n_ompl_trials if results else 0
    ompl_note = f", over the first {k} of the {n} trials" if 0 < k < n else ""
    for i, (name, res) in enumerate(results.items()):
        paper = PAPER_TABLES[name]
        rows = []
        for key in ("rrt", "post_triangular", *(method_key(e) for e in res.epsilons)):
            p = paper.get(key) if key in PAPER_METHODS else None
            rows.append(_row(LABELS.get(key, key), res.methods[key], p))
        for key, s in res.methods.items():
            if key.startswith("ompl_"):
                rows.append(_row(f"peer: OMPL {key[5:]}", s, None))
        report.table(
            ["method", "paper length (px)", "paper % of RRT", "our length (px)",
             "our % of RRT", "× optimum", "paper time (ms)", "our time (ms)",
             "our post-processing median (ms)", "success"],
            rows,
            caption=f"{name} (Table {2 + i}): visibility-graph optimum "
            f"{res.optimal_length:.0f} px; OMPL rows: % of our RRT's length of the same "
            f"trial index{ompl_note}",
        )  # fmt: skip
        summary[name] = res.summary()
        if out is not None:
            try:
                png = res.with_plot(Path(out) / f"rrt_{name}.png").plot_path
                report.image(png, name)
                summary[name]["plot"] = str(png)
            except InfeasibleError:
                report.paragraph(f"{name}: trial 0 found no path; no figure.", note=True)
    eps10 = {n_: r.methods["midpoint_eps10"] for n_, r in results.items()
             if "midpoint_eps10" in r.methods}  # fmt: skip
    if eps10:
        parts = [
            f"{n_}: {100 * s.length_fraction_of_rrt:.0f} % of RRT (paper "
            f"{PAPER_TABLES[n_]['midpoint_eps10']['length_pct']} %), {s.fraction_of_optimum:.3f}× "
            f"the optimum, post-processing median {s.median_postprocess_ms:.2f} ms"
            for n_, s in eps10.items()
        ]
        report.paragraph(
            "ε = 10 px: " + "; ".join(parts) + ". The fraction of RRT depends on how far the "
            "raw RRT path is from the optimum on each map, which the reconstructions can only "
            "approximate; the distance to the exact optimum is the map-independent measure.",
            note=True,
        )
    return summary

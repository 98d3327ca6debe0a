"""Reproduction of Kang, Choi & Jung's experiment (paper 06, Tables 2-5) for the HTML
report: on each of the four reconstructed maps, 100 trials of RRT (λ = 30 px) and the
proposed post-processing at ε = 50, 30, 10 px beside the paper's lengths, times and
percentages of RRT, the visibility-graph optimum, and OMPL's RRT / RRT-Connect / RRT* with
PathSimplifier as the peer."""

from __future__ import annotations

import logging
from collections.abc import Callable
from pathlib import Path

from airis.core.polygon_map import MAP_NAMES, resolve_map
from airis.core.report import Report
from airis.errors import InfeasibleError
from airis.planning.experiment import method_key, run_trials
from airis.planning.paper import ERRATA_NOTE, PAPER_METHODS, PAPER_TABLES
from airis.planning.plot import plot_trial

log = logging.getLogger(__name__)

#: labels of the rows of Tables 2-5
LABELS = {"rrt": "RRT", "post_triangular": "post triangular only",
          "midpoint_eps50": "proposed (ε 50)", "midpoint_eps30": "proposed (ε 30)",
          "midpoint_eps10": "proposed (ε 10)"}  # fmt: skip


def _ompl_available() -> bool:
    try:
        import ompl  # noqa: F401
    except ImportError:
        return False
    return True


def run_planning_experiment(
    trials: int = 100,
    *,
    seed: int = 0,
    ompl_time_limit: float = 0.2,
    on_progress: Callable[[str, int, int], None] | None = None,
) -> dict:
    """Tables 2-5 on the shipped maps; returns map name → :class:`TrialsResult`."""
    baseline = "ompl" if _ompl_available() else None
    out = {}
    for name in MAP_NAMES:
        m = resolve_map(name)

        def cb(done: int, name: str = name) -> None:
            if on_progress is not None:
                on_progress(name, done, trials)

        out[name] = run_trials(m, trials=trials, seed=seed, baseline=baseline, progress=cb,
                               ompl_time_limit=ompl_time_limit)  # fmt: skip
    return out


def add_to_report(report: Report, results: dict, figdir: Path) -> dict:
    """Append the paper-06 section; returns its JSON summary."""
    figdir.mkdir(parents=True, exist_ok=True)
    report.heading("RRT with post-triangular processing and midpoint interpolation "
                   "(Kang, Choi & Jung, paper 06)")  # fmt: skip
    report.paragraph(
        "Four 600×600 px maps rebuilt with the characters the paper describes (1: low "
        "probability of a solution, 2: general, 3: circles as 50-gons, 4: narrow passage; "
        "the paper's maps exist only as figures, see src/airis/data/planning/README.md). "
        f"λ = 30 px, first complete path, 100 trials per map. {ERRATA_NOTE}"
    )
    summary: dict = {}
    for name, res in results.items():
        paper = PAPER_TABLES[name]
        rows = []
        for key in ("rrt", "post_triangular", *(method_key(e) for e in res.epsilons)):
            s = res.methods[key]
            p = paper.get(key) if key in PAPER_METHODS else None
            rows.append([
                LABELS.get(key, key),
                p["length_px"] if p else "–",
                f"{p['length_pct']} %" if p else "–",
                f"{s.mean_length:.0f}",
                f"{100 * s.length_fraction_of_rrt:.1f} %",
                f"{s.fraction_of_optimum:.3f}",
                p["time_ms"] if p else "–",
                f"{s.mean_time_ms + s.mean_postprocess_ms:.1f}",
                f"{s.median_postprocess_ms:.2f}",
                f"{100 * s.success_rate:.0f} %",
            ])  # fmt: skip
        for key, s in res.methods.items():
            if not key.startswith("ompl_"):
                continue
            rows.append([
                f"peer: OMPL {key[5:]}", "–", "–", f"{s.mean_length:.0f}",
                f"{100 * s.length_fraction_of_rrt:.1f} %", f"{s.fraction_of_optimum:.3f}", "–",
                f"{s.mean_time_ms + s.mean_postprocess_ms:.1f}",
                f"{s.median_postprocess_ms:.2f}", f"{100 * s.success_rate:.0f} %",
            ])  # fmt: skip
        report.table(
            ["method", "paper length [px]", "paper % of RRT", "our length [px]",
             "our % of RRT", "× optimum", "paper time [ms]", "our time [ms]",
             "our post-processing median [ms]", "success"],
            rows,
            caption=f"{name} (Table {2 + list(results).index(name)}): visibility-graph "
            f"optimum {res.optimal_length:.0f} px; OMPL rows: % of our RRT's length of the "
            "same trial index",
        )  # fmt: skip
        try:
            png = plot_trial(resolve_map(name), res.options, res.seed, res.epsilons,
                             figdir / f"rrt_{name}.png")  # fmt: skip
            report.image(png, name)
        except InfeasibleError:
            report.paragraph(f"{name}: trial 0 found no path; no figure.", note=True)
        summary[name] = res.to_json()
    eps10 = {
        n: r.methods["midpoint_eps10"] for n, r in results.items() if "midpoint_eps10" in r.methods
    }
    if eps10:
        parts = [
            f"{n}: {100 * s.length_fraction_of_rrt:.0f} % of RRT (paper "
            f"{PAPER_TABLES[n]['midpoint_eps10']['length_pct']} %), {s.fraction_of_optimum:.3f}× "
            f"the optimum, post-processing median {s.median_postprocess_ms:.2f} ms"
            for n, s in eps10.items()
        ]
        report.paragraph(
            "ε = 10 px: " + "; ".join(parts) + ". The fraction of RRT depends on how far the "
            "raw RRT path is from the optimum on each map, which the reconstructions can only "
            "approximate; the distance to the exact optimum is the map-independent measure.",
            note=True,
        )
    return summary

"""Reproduction of Xiao et al.'s experiments (paper 05, Tables 1-3) for ``airis
reproduce``: the closure error (Eq. 10) of HSDLIO, LIO-SAM and LeGO-LOAM beside ours on
simulated reconstructions of the corridor, the stairs and the street (the data are
private, ERRATA 05), with ``hsdlio`` ↔ HSDLIO, ``single`` (L1 + IMU) ↔ LIO-SAM,
``lidar_only`` (L1) ↔ LeGO-LOAM, and KISS-ICP (L1 and the fused cloud) as the peer.

Budgets: ``full`` runs the three scenes with three seeds each and all five methods and
reports the medians; ``quick`` runs one lap of the corridor with seed 0 and the paper's three
rows plus KISS-ICP on the fused cloud.
"""

from __future__ import annotations

import logging
import math
from pathlib import Path

import numpy as np

from airis.core.checks import require_choice
from airis.core.executor import Executor, InProcessExecutor
from airis.core.report import Report
from airis.core.system import BUDGETS, Budget, Progress, Section, no_progress
from airis.errors import InputError
from airis.slam.options import METHODS, PAPER_ROLE, SCENES, Options
from airis.slam.paper import PAPER_TABLES, TABLE_OF
from airis.slam.pipeline import run

log = logging.getLogger(__name__)

TITLE = "Paper 05: dual-lidar inertial SLAM, HSDLIO (Xiao, Yu, Liu, Qu & Ma)"
FULL_SEEDS = (0, 1, 2)
QUICK_SCENES = ("corridor",)
QUICK_SEEDS = (0,)
#: the quick budget's methods (full: all of METHODS)
QUICK_METHODS = ("hsdlio", "single", "lidar_only", "kiss_icp_dual")
_KEYS = ("x_o", "y_o", "z_o", "rte", "ate_rmse", "ate_z_rmse", "rpe_trans_m",
         "map_completeness", "map_error_p95", "realtime_factor")  # fmt: skip


def check(budget: Budget = "quick", scenes: tuple[str, ...] | None = None) -> tuple[str, ...]:
    """Check the reproduction's parameters before any work; returns the scenes."""
    require_choice("budget", budget, BUDGETS)
    if scenes is None:
        return QUICK_SCENES if budget == "quick" else SCENES
    for s in scenes:
        if s not in SCENES:
            raise InputError(f"unknown scene {s!r} (choose from {', '.join(SCENES)})",
                             param="scenes")  # fmt: skip
    return tuple(scenes)


def _median(values: list) -> float | None:
    v = [x for x in values if x is not None and math.isfinite(x)]
    return float(np.median(v)) if v else None


def _fmt(v, spec: str = ".3f") -> str:
    return "–" if v is None else format(v, spec)


def section(
    budget: Budget = "quick",
    executor: Executor | None = None,
    out: Path | None = None,
    progress: Progress | None = None,
    scenes: tuple[str, ...] | None = None,
) -> Section:
    """Tables 1-3 beside ours, with the trajectory figures in ``out``.

    Args:
        budget: ``quick`` (the corridor, seed 0) or ``full`` (three scenes × three seeds).
        executor: where the methods run.
        out: the folder for the figures (none drawn when ``None``).
        progress: ``progress(stage, done, total)``, one stage per scene.
        scenes: the scenes instead of the budget's.
    """
    names = check(budget, scenes)
    seeds = QUICK_SEEDS if budget == "quick" else FULL_SEEDS
    report = progress or no_progress
    ex = executor if executor is not None else InProcessExecutor()
    reduced = []
    methods = QUICK_METHODS if budget == "quick" else METHODS
    if budget == "quick":
        reduced.append(f"scenes {', '.join(names)} only (full: corridor, stairs, street)")
        reduced.append("one seed (full: the median of three)")
        reduced.append("KISS-ICP on the fused cloud only (full: also on L1 alone)")
    body = Report("")
    body.paragraph(
        "The paper's data are private (ERRATA 05): the three scenes are reconstructions "
        "(src/airis/data/slam/README.md) run through our simulator (two skewed VLP-16 sweeps "
        "per 100 ms, a 200 Hz IMU, a 5 Hz GPS on the street). RTE is Eq. 10's start-to-end "
        "distance after one loop; ATE is SE(3)-aligned (evo_ape -a), RPE over 1 m. The "
        "ablations stand in for the paper's peers (LIO-SAM and LeGO-LOAM are not "
        "installable); KISS-ICP is the open peer."
    )
    summary: dict = {}
    for name in names:
        runs = []
        for k, seed in enumerate(seeds):

            def stage(st: str, done: int, total: int | None, _k=k, _n=name) -> None:
                if st == "methods":
                    report(f"{_n} seed {seeds[_k]}", done, total)

            res = run(Options(scene=name, seed=seed, methods=methods), progress=stage,
                      executor=ex)  # fmt: skip
            runs.append(res)
        med = {m: {key: _median([r.figures[m].get(key) for r in runs]) for key in _KEYS}
               for m in methods}  # fmt: skip
        fails = {m: sum(bool(r.figures[m]["failed"]) for r in runs) for m in methods}
        rows = []
        paper = PAPER_TABLES[name]
        for m in methods:
            role = PAPER_ROLE.get(m)
            p = paper.get(role) if role else None
            f = med[m]
            status = f"fail {fails[m]}/{len(runs)}" if fails[m] else "ok"
            rows.append([
                f"{m}" + (f" ↔ {role}" if role else " (peer)"),
                "Fail" if role and p is None else ("–" if p is None else _fmt(p.get("z_o"))),
                "Fail" if role and p is None else ("–" if p is None else _fmt(p.get("rte"))),
                _fmt(f["x_o"]), _fmt(f["y_o"]), _fmt(f["z_o"]), _fmt(f["rte"]),
                _fmt(f["ate_rmse"]), _fmt(f["rpe_trans_m"]), _fmt(f["map_completeness"], ".2f"),
                _fmt(f["realtime_factor"], ".2f"), status,
            ])  # fmt: skip
        body.table(
            ["method ↔ paper", "paper z_o (m)", "paper RTE (m)", "x_o", "y_o", "z_o", "RTE",
             "ATE (m)", "RPE (m / 1 m)", "floor+ceiling complete", "× real time", "status"],
            rows,
            caption=f"{name} (Table {TABLE_OF[name]}): "
            f"{'median of ' + str(len(runs)) + ' seeds' if len(runs) > 1 else 'seed 0'}, "
            f"{runs[0].log.distance:.0f} m in {runs[0].log.duration:.0f} s",
        )  # fmt: skip
        summary[name] = {"methods": med, "failed": fails, "seeds": list(seeds),
                         "distance_m": runs[0].log.distance,
                         "duration_s": runs[0].log.duration}  # fmt: skip
        if out is not None:
            folder = Path(out) / f"slam_{name}"
            png = runs[0].with_plots(folder).plots
            for p_ in png:
                body.image(p_, f"{name}: {p_.stem}")
            summary[name]["plots"] = [str(p_) for p_ in png]
    return Section("slam", TITLE, budget, reduced=reduced, body=body, summary=summary)

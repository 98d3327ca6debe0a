"""Reproduction of Wang et al.'s car-roof experiment (paper 04) for ``airis reproduce``: the
workspace cylinder (Eq. 13), the spray spacing (Eq. 6), the partition (Eq. 30, Table 2),
the pose errors of the program (Figs. 33-34), the tour solvers, and the thickness map.

``full`` runs the default pipeline (the paper's GA driving the program, OR-Tools and
nearest neighbour + 2-opt on the same zones); ``quick`` runs the GA alone at half its
time budget (the whole roof, every table but the solver comparison).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from airis.core.checks import require_choice
from airis.core.executor import Executor
from airis.core.system import BUDGETS, Budget, Progress, Section
from airis.painting.coverage import spacing
from airis.painting.options import Options
from airis.painting.pipeline import run
from airis.painting.platform import TABLE2_CENTRES_XY
from airis.painting.workspace import workspace_cylinder

#: the paper's figures (Secs. 4 and 6)
PAPER = {"theta": -0.54, "radius": 727.0, "height": 602.0, "envelope": (2635.0, 1959.0),
         "circles": (3, 2), "h1": 980.0, "stops": 6, "position_tol_mm": 5.0,
         "axis_tol_deg": 5.0}  # fmt: skip
TITLE = "Paper 04: spray painting large objects with a nine-axis UR5"
#: the quick budget's GA time per zone, per 1000 targets [s] (the default: 2)
QUICK_GA_SECONDS_PER_1000 = 1.0


def budget_options(budget: Budget) -> tuple[Options, list[str]]:
    """The options of the section and what the budget reduces against the full run."""
    if budget == "full":
        return Options(), []
    opt = Options(compare_solvers=False, ga_seconds_per_1000=QUICK_GA_SECONDS_PER_1000)
    reduced = [
        "the GA alone: no OR-Tools / nearest-neighbour + 2-opt comparison on the same zones",
        f"GA time {QUICK_GA_SECONDS_PER_1000:g} s per 1000 targets per zone instead of "
        f"{Options().ga_seconds_per_1000:g} s",
    ]
    return opt, reduced


def _corner_frame(xy: np.ndarray, rect) -> np.ndarray:
    """Stops in the rectangle frame, origin at its corner, width along x and length along y
    (Table 2's axes)."""
    uv = rect.to_local(xy)
    uv = uv + np.array([rect.length, rect.width]) / 2
    return np.column_stack([uv[:, 1], uv[:, 0]])


def section(
    budget: Budget = "quick",
    executor: Executor | None = None,
    out: Path = Path("airis-out/figures/painting"),
    progress: Progress | None = None,
    **params,
) -> Section:
    """The paper-04 section of the report; its summary keeps the keys of ``results.json``
    (the ``--json`` keys of ``airis paint`` plus ``cylinder`` and ``paper``).

    Args:
        budget: ``quick`` (the GA alone, half its time) or ``full`` (three solvers).
        executor: where the zones' tours run.
        out: the folder for the figures.
        progress: ``progress(stage, done, total)``.
        **params: :class:`~airis.painting.options.Options` fields to override.
    """
    require_choice("budget", budget, BUDGETS)
    opt, reduced = budget_options(budget)
    if params:
        opt = replace(opt, **params)
    sec = Section("painting", TITLE, budget, reduced=reduced)
    report = sec.body
    report.paragraph(
        "Synthetic car body (a reconstruction: the paper's car is not published; roof region "
        "z > 1000 mm whose envelope is sized to the paper's 2635 × 1959 mm), r = 50 mm, "
        "p = 0.4, Table 1's DH as printed, T_tool = Trans(5.5, 94.5, 165.5), "
        "T_dis = Trans(0, 0, 113) mm, tolerances 5 mm / 5°."
    )
    cyl = workspace_cylinder(opt.reach)
    res = run(opt, progress=progress, executor=executor)
    part = res.partition
    rect = part.rectangle
    solvers = " + ".join(res.tour_length_mm)
    rows = [
        ["cylinder θ (rad) (Eq. 13)", PAPER["theta"], f"{cyl.theta:.3f}"],
        ["cylinder radius (mm)", PAPER["radius"], f"{cyl.radius:.1f}"],
        ["cylinder height (mm)", PAPER["height"], f"{cyl.height:.1f}"],
        ["spacing d, printed Eq. 6 (mm)", "–", f"{spacing(50, 0.4, 'printed'):.1f}"],
        ["spacing d, exact overlap (mm) (ERRATA)", "–", f"{res.spacing:.1f}"],
        ["roof envelope (mm)", "2635 × 1959", f"{rect.length:.0f} × {rect.width:.0f}"],
        ["circles per axis (Eq. 30)", "3 × 2", f"{part.cover.n_long} × {part.cover.n_short}"],
        [
            "h1, equal split of the width (Eq. 30) (mm)",
            PAPER["h1"],
            f"{rect.width / part.cover.n_short:.0f}",
        ],
        ["h1 chosen by the partition search (mm)", "–", f"{part.cover.h[0]:.0f}"],
        ["platform stops", PAPER["stops"], len(res.stops)],
        ["max position error (mm)", "≤ 5 (Fig. 33)", f"{res.max_position_error_mm:.2f}"],
        ["max axis error (deg)", "≤ 5 (Fig. 34)", f"{res.max_axis_error_deg:.2f}"],
        ["targets by SQP (non-recommended)", "–", res.sqp_targets],
        ["surface / compressed points", "–", f"{res.surface_points} / {res.compressed_points}"],
        [f"pipeline runtime (s) ({solvers})", "–", f"{res.runtime_s:.1f}"],
    ]
    cap = "Paper 04: workspace, partition, program accuracy"
    report.table(["quantity", "paper", "ours"], rows, caption=cap)
    ours = _corner_frame(res.stops[:, :2], rect)
    n = min(len(ours), len(TABLE2_CENTRES_XY))
    crow = [[f"C{i + 1}", f"({TABLE2_CENTRES_XY[i, 0]:.0f}, {TABLE2_CENTRES_XY[i, 1]:.0f})",
             f"({ours[i, 0]:.0f}, {ours[i, 1]:.0f})"] for i in range(n)]  # fmt: skip
    report.table(["stop", "paper (Table 2) (mm)", "ours, envelope-corner frame (mm)"], crow,
                 caption="Platform stops; ours in the envelope rectangle's frame with the "
                 "width along x and the length along y, as Table 2's axes appear")  # fmt: skip
    ref = res.tour_length_mm.get("ortools")
    trow = [[k, f"{v / 1000:.2f}", f"{v / ref:.3f}" if ref else "–"]
            for k, v in res.tour_length_mm.items()]  # fmt: skip
    cap = ("Spray-path length over the zones (GA: the paper's operators, seeded and with "
           f"local search; OR-Tools: guided local search, {opt.ortools_time_s:g} s per "
           "zone)")  # fmt: skip
    report.table(["solver", "spray path (m)", "÷ OR-Tools"], trow, caption=cap)
    th = res.thickness
    report.paragraph(
        f"Film thickness (Gaussian footprint, model units; the paper has no thickness "
        f"numbers): mean {th['mean']:.2f}, min {th['min']:.2f}, max {th['max']:.2f}, CV "
        f"{th['cv']:.3f}. The platform order "
        + " ".join(f"C{i + 1}" for i in res.platform_order)
        + " is optimal for the Euclidean distance from (0, 0) by enumeration (ERRATA 04: the "
        "paper's C1 C2 C3 C6 C5 C4 is not optimal under any of the metrics it could mean).",
        note=True,
    )
    if progress is not None:
        progress("plots", 0, None)
    pngs = res.write_plots(Path(out))
    for png in pngs:
        report.image(png, png.stem)
    s = res.to_json()
    s["cylinder"] = {"theta": cyl.theta, "radius": cyl.radius, "height": cyl.height}
    s["paper"] = PAPER
    s["figures"] = [str(p) for p in pngs]
    sec.summary = s
    return sec

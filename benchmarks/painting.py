"""Painting benchmark (paper 04): the whole pipeline on the shipped car roof with each stage's
time (goal: ≤ 60 s on 2 cores with the GA driving the program), and the GA's spray tours
against the strong solvers on the same zones (goal: within 2 % of the strongest).

Strong solvers: OR-Tools (guided local search, ``--ortools-time`` per zone) and, when the
``elkai`` package is installed, LKH-3 (``--lkh``, several seconds to a minute per zone); the
ratio is to the best of them per zone. Run: ``python benchmarks/painting.py [--lkh]
[--ortools-time 10] [--zones N] [--json OUT]``.
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import replace

import numpy as np

from airis.painting.options import Options
from airis.painting.pipeline import run
from airis.painting.tours import distance_matrix, ga_tsp, nn_2opt_tsp, ortools_tsp, tour_length


def lkh_open_path(points: np.ndarray, runs: int = 1) -> float:
    """LKH-3 (elkai) open-path length via a zero-cost dummy node."""
    import elkai

    D = np.pad(distance_matrix(points), ((0, 1), (0, 1)))
    cyc = elkai.DistanceMatrix(np.rint(D * 100).astype(int).tolist()).solve_tsp(runs=runs)
    cyc = cyc[:-1] if cyc[0] == cyc[-1] else cyc
    n = len(points)
    order = np.roll(np.array(cyc), -cyc.index(n) - 1)[:-1]
    return tour_length(points, order)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ortools-time", type=float, default=10.0, help="per zone [s]")
    ap.add_argument("--lkh", action="store_true", help="also run LKH-3 (elkai) per zone")
    ap.add_argument("--json", default=None)
    ap.add_argument("--zones", type=int, default=None, help="compare on the first N zones only")
    args = ap.parse_args()
    t0 = time.perf_counter()
    res = run(Options(compare_solvers=False))
    wall = time.perf_counter() - t0
    print(
        f"pipeline (GA drives the program): {wall:.1f} s (goal <= 60 s); {res.compressed_points} "
        f"targets, {len(res.stops)} zones, {res.sqp_targets} by SQP"
    )
    for k, v in res.stage_s.items():
        print(f"  {k:10s} {v:7.2f} s")
    P = res.program
    rows = []
    opt = Options()
    for z in res.platform_order[: args.zones]:
        pts = P[P[:, 0] == z, 10:13]
        t = time.perf_counter()
        ga_opt = replace(opt.ga, time_limit_s=opt.ga_budget_s(len(pts)))  # as the pipeline does
        ga = ga_tsp(pts, ga_opt, np.random.default_rng(opt.seed + z)).length
        t_ga = time.perf_counter() - t
        t = time.perf_counter()
        orl = ortools_tsp(pts, args.ortools_time).length
        t_or = time.perf_counter() - t
        two = nn_2opt_tsp(pts).length
        lkh = lkh_open_path(pts) if args.lkh else float("nan")
        best = np.nanmin([orl, lkh])
        rows.append({"zone": int(z), "points": len(pts), "ga": ga, "ga_s": t_ga,
                     "ortools": orl, "ortools_s": t_or, "2opt": two, "lkh": lkh,
                     "ga_over_best": ga / best})  # fmt: skip
        print(f"zone C{z + 1}: {len(pts)} pts  GA {ga / 1000:.2f} m ({t_ga:.1f} s)  OR-Tools "
              f"{orl / 1000:.2f} m ({t_or:.1f} s)  2-opt {two / 1000:.2f} m  LKH "
              f"{lkh / 1000:.2f} m  GA/best {ga / best:.4f} (goal <= 1.02)")  # fmt: skip
    worst = max(r["ga_over_best"] for r in rows)
    print(f"GA / strongest solver, worst zone: {worst:.4f}")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump({"pipeline_s": wall, "stages": res.stage_s, "zones": rows}, fh, indent=2)


if __name__ == "__main__":
    main()

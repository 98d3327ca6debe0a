"""Inspection benchmark (paper 02, Engemann et al.): query times of the four zone-costmap
planners on the shipped 1200 × 1200 halls, against pyastar2d (C++ A*) and scikit-image's
``graph.MCP`` (Cython Dijkstra) on the same weights M + Ω_mv in the same run, and the
mission's stages.

* **queries**: every tuple of the chosen halls, each planner warmed up once on the hall,
  then timed per query; median and p10-p90 per planner (goal: median <= 50 ms, all four).
* **peers**: pyastar2d's ``astar_path`` and MCP's ``find_costs`` (stopped at the goal) on
  the same queries and weights; ratios ours / peer of the medians (goals: A* <= 1.5x
  pyastar2d, Dijkstra <= 1.0x MCP); the costs are compared (equal optima).
* **mission**: the default blade-tip mission's wall time per stage.

Run: ``python benchmarks/inspection.py [--quick] [--halls hall01,hall02] [--json out.json]``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

from airis.inspection.hall import load_hall
from airis.inspection.layers import build_costmap
from airis.inspection.options import HALLS, PLANNERS, PlanOptions
from airis.inspection.peer import mcp, pyastar2d, weights
from airis.inspection.planners import Planners

GOALS = {"median_query_ms": 50.0, "astar_over_pyastar2d": 1.5, "dijkstra_over_mcp": 1.0}


def _stats(ms: list[float]) -> dict[str, float]:
    a = np.asarray(ms)
    return {"median_ms": float(np.median(a)), "p10_ms": float(np.percentile(a, 10)),
            "p90_ms": float(np.percentile(a, 90)), "n": len(a)}  # fmt: skip


def bench_queries(halls: list[str]) -> dict:
    """Every tuple of ``halls``: our four planners and the two peers, same weights."""
    opts = PlanOptions(tuples=True)
    times: dict[str, list[float]] = {n: [] for n in (*PLANNERS, "pyastar2d", "mcp")}
    cost_gap = 0.0
    for name in halls:
        hall = load_hall(name)
        cm = build_costmap(hall.grid, hall.zones, opts.costmap)
        pl = Planners(cm, opts)
        w = weights(cm.costs, opts.move_cost, opts.lethal_threshold)
        t0 = hall.tuples[0]
        for p in PLANNERS:  # warm-up (JIT, buffers, lane tables)
            pl.run(p, t0.start, t0.goal)
        s0, g0 = pl.cell(t0.start, "start"), pl.cell(t0.goal, "goal")
        pyastar2d(w, s0, g0)
        mcp(w, s0, g0)
        for t in hall.tuples:
            s, g = pl.cell(t.start, "start"), pl.cell(t.goal, "goal")
            costs = {}
            for p in PLANNERS:
                r = pl.run(p, t.start, t.goal)
                times[p].append(r.time_ms)
                costs[p] = r.search.cost
            a = pyastar2d(w, s, g)
            m = mcp(w, s, g)
            times["pyastar2d"].append(a.time_ms)
            times["mcp"].append(m.time_ms)
            ref = costs["dijkstra"]
            cost_gap = max(cost_gap, abs(a.cost - ref) / ref, abs(m.cost - ref) / ref,
                           abs(costs["astar"] - ref) / ref)  # fmt: skip
    stats = {k: _stats(v) for k, v in times.items()}
    ratios = {
        "astar_over_pyastar2d": stats["astar"]["median_ms"] / stats["pyastar2d"]["median_ms"],
        "dijkstra_over_mcp": stats["dijkstra"]["median_ms"] / stats["mcp"]["median_ms"],
    }
    return {"stats": stats, "ratios": ratios, "max_rel_cost_gap": cost_gap,
            "worst_median_ms": max(stats[p]["median_ms"] for p in PLANNERS)}  # fmt: skip


def bench_mission() -> dict:
    from airis.inspection.options import Options
    from airis.inspection.pipeline import run

    t0 = time.perf_counter()
    res = run(Options())
    wall = time.perf_counter() - t0
    d = res.to_json()
    stages: dict[str, float] = {}  # wall time per state, summed over its attempts and stops
    for r in res.records:
        if r.get("event") == "exit" and r["path"].count("/") >= 1:
            stages[r["path"]] = stages.get(r["path"], 0.0) + r["duration_s"]
    return {"wall_s": wall, "stages_s": stages, "waypoints": d["waypoints"],
            "segments": d["segments"]}  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="two halls, no mission")
    ap.add_argument("--halls", help="comma list of halls (default: all ten; --quick: two)")
    ap.add_argument("--json", help="write the results to this JSON file")
    a = ap.parse_args(argv)
    halls = a.halls.split(",") if a.halls else list(HALLS[:2] if a.quick else HALLS)
    out = {"halls": halls, "queries": bench_queries(halls), "goals": GOALS}
    if not a.quick:
        out["mission"] = bench_mission()
    q = out["queries"]
    print(f"{'planner':<15}{'median ms':>10}{'p10':>8}{'p90':>8}")
    for k, s in q["stats"].items():
        print(f"{k:<15}{s['median_ms']:>10.2f}{s['p10_ms']:>8.2f}{s['p90_ms']:>8.2f}")
    r = q["ratios"]
    print(f"A* / pyastar2d {r['astar_over_pyastar2d']:.2f} (goal <= 1.5), Dijkstra / MCP "
          f"{r['dijkstra_over_mcp']:.2f} (goal <= 1.0); worst median "
          f"{q['worst_median_ms']:.1f} ms (goal <= 50); max cost gap "
          f"{q['max_rel_cost_gap']:.1e}")  # fmt: skip
    if "mission" in out:
        m = out["mission"]
        print(f"mission: {m['wall_s']:.1f} s, {m['segments']} segments, "
              f"{m['waypoints']} waypoints")  # fmt: skip
        for path, sec in m["stages_s"].items():
            print(f"  {path:<40}{sec:8.3f} s")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(out, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())

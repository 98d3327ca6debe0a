"""Bigraph benchmark (paper 13): state-space exploration rate and the memory of the walk
search at N = 500, against the paper's figures, as ratios.

* exploration: states per second of ``airis bigraph explore`` (:func:`airis.bigraphs.pipeline.run`,
  its untraced ``runtime_s``) on each model (median of ``--repeats`` after one warm-up run);
* walk search: :func:`airis.bigraphs.search.find_walks` with "first N found", N = 500, on
  the warehouse until the first walks (15 steps in the paper) are found: run time (median,
  without tracing) and tracemalloc peak (one traced run). The paper's multi-threaded F# tool
  peaked at about 700 MB before its 15-step walks were found (Sec. 3.4); our goal is at most
  70 MB, i.e. a ratio <= 0.1.

Run: ``python benchmarks/bigraphs.py [--models intro,example2,warehouse] [--big]
[--repeats 3] [--n 500] [--json out.json]``; ``--quick``: intro and example2, one repeat,
no walk search (a few seconds).
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import time
import tracemalloc

from airis.bigraphs.goals import goal_states
from airis.bigraphs.options import Options
from airis.bigraphs.parser import load_brs, model_path
from airis.bigraphs.pipeline import run
from airis.bigraphs.reproduce import PAPER, warehouse_goal
from airis.bigraphs.search import SearchStats, find_walks
from airis.bigraphs.tts import explore

PAPER_MEMORY_MB = PAPER["memory_mb_n500"]
GOAL_MEMORY_MB = 70.0


def bench_explore(name: str, repeats: int) -> dict:
    options = Options(model=name, command="explore")
    run(options)  # warm-up
    times = []
    for _ in range(repeats):
        d = run(options).to_json()
        times.append(d["runtime_s"])
    med = statistics.median(times)
    out = {
        "states": d["states"],
        "transitions": d["transitions"],
        "median_s": med,
        "min_s": min(times),
        "max_s": max(times),
        "states_per_s": d["states"] / med,
        "transitions_per_s": d["transitions"] / med,
    }
    if name in ("warehouse", "warehouse3"):
        ps, pt = PAPER[name]
        out["states_ratio_to_paper"] = d["states"] / ps
        out["transitions_ratio_to_paper"] = d["transitions"] / pt
    return out


def bench_search(name: str, n: int, repeats: int) -> dict:
    brs = load_brs(model_path(name))
    tts = explore(brs)
    goal = goal_states(tts, warehouse_goal(brs), brs)
    find_walks(tts, goal, "first-n", n=n, l=25)  # warm-up
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        walks = find_walks(tts, goal, "first-n", n=n, l=25)
        times.append(time.perf_counter() - t0)
    stats = SearchStats()
    tracemalloc.start()
    try:
        walks = find_walks(tts, goal, "first-n", n=n, l=25, stats=stats)
        peak = tracemalloc.get_traced_memory()[1] / 2**20
    finally:
        tracemalloc.stop()
    return {
        "n": n,
        "walks": len(walks),
        "lengths": sorted({w.length for w in walks}),
        "mission_times": sorted({w.mission_time for w in walks}),
        "steps": stats.steps,
        "courses_per_step": stats.courses,
        "median_s": statistics.median(times),
        "min_s": min(times),
        "max_s": max(times),
        "peak_memory_mb": peak,
        "paper_peak_memory_mb": PAPER_MEMORY_MB,
        "memory_ratio_to_paper": peak / PAPER_MEMORY_MB,
        "goal_memory_mb": GOAL_MEMORY_MB,
        "meets_goal": peak <= GOAL_MEMORY_MB,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--models", default="intro,example2,warehouse")
    ap.add_argument("--big", action="store_true", help="also the three-robot warehouse")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--n", type=int, default=500)
    ap.add_argument("--json", default=None, help="write the results here")
    ap.add_argument("--quick", action="store_true", help="intro and example2, one repeat")
    args = ap.parse_args()
    if args.quick:
        args.models, args.repeats, args.big = "intro,example2", 1, False
    models = [m.strip() for m in args.models.split(",") if m.strip()]
    if args.big and "warehouse3" not in models:
        models.append("warehouse3")
    out: dict = {"explore": {}, "search": {}}
    for m in models:
        r = out["explore"][m] = bench_explore(m, args.repeats)
        line = (f"explore {m:11s} {r['states']:6d} states {r['transitions']:7d} transitions "
                f"{r['median_s']:8.3f} s  {r['states_per_s']:9.0f} states/s")  # fmt: skip
        if "states_ratio_to_paper" in r:
            line += (f"  ours/paper: states {r['states_ratio_to_paper']:.2f}, transitions "
                     f"{r['transitions_ratio_to_paper']:.2f}")  # fmt: skip
        print(line)
    if "warehouse" in models:
        s = out["search"]["warehouse"] = bench_search("warehouse", args.n, args.repeats)
        print(f"search  warehouse first-n N={s['n']}: {s['walks']} walks of length "
              f"{s['lengths']}, mission times {s['mission_times']}, {s['median_s']:.3f} s, "
              f"peak {s['peak_memory_mb']:.1f} MB; ours/paper memory "
              f"{s['memory_ratio_to_paper']:.4f} (goal <= {GOAL_MEMORY_MB / PAPER_MEMORY_MB:.2f}: "
              f"{'met' if s['meets_goal'] else 'NOT met'})")  # fmt: skip
    out["max_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"process max RSS {out['max_rss_mb']:.0f} MB")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(out, fh, indent=1)


if __name__ == "__main__":
    main()

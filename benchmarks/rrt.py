"""RRT benchmark (paper 06): our RRT and post-processor against OMPL, as ratios in the same run.

For each map, trial ``i`` uses seed ``i`` for both sides:
    * planning time of our first-solution RRT (λ = 30 px) vs OMPL's RRT (range 30, first exact
      solution), goal: ours at most 2x OMPL's median. Ours runs twice: with the paper's goal
      bias 0 and with OMPL's default 0.05 (OMPL only reaches the exact goal state through
      goal-biased samples, so it cannot run with 0); the second is the like-for-like ratio;
    * length of our RRT path after the paper's post-processing (Algorithms 3-5, ε = 10 px, on
      the raw path) vs OMPL's RRT path after ``reduceVertices + partialShortcutPath`` and after
      ``simplifyMax``, with the post-processing vs simplification times. "At equal time" reads
      OMPL's time-length line between its two simplifiers at our post-processing time (clipped
      to its ends); goal: ours shorter or equal;
    * OMPL's RRT-Connect first-solution time, and the visibility-graph optimum, for context;
    * the whole experiment (``pipeline.run``, the one way every caller runs it) in this process
      against the same trials on ``--workers`` local worker processes (same results).

OMPL calls back into Python for every state and motion check (the same exact
:class:`MapCollision` checks as ours); one profiled run per map reports the share of OMPL's time
spent inside those callbacks, i.e. how much of OMPL's time is Python rather than C++.

Each side is warmed up first; medians, quartiles and success rates are printed and written.

Run: ``python benchmarks/rrt.py [--maps map1,map2,map3,map4] [--trials 20] [--workers 2]
[--json out.json]``.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import numpy as np

from airis.core.executor import LocalExecutor
from airis.planning.collision import MapCollision
from airis.planning.ompl_baseline import ompl_plan, ompl_plan_profiled
from airis.planning.options import Options
from airis.planning.pipeline import run
from airis.planning.polygon_map import resolve_map
from airis.planning.postprocess import midpoint_interpolation, path_length
from airis.planning.rrt import RRTOptions, rrt_map
from airis.planning.visibility import shortest_path

STEP = 30.0
EPSILON = 10.0
OMPL_GOAL_BIAS = 0.05  #: OMPL's default for RRT; the paper's RRT has none


def stats(xs: list[float]) -> dict:
    """Median, quartiles and count of the finite values of ``xs``."""
    v = [x for x in xs if np.isfinite(x)]
    if not v:
        return {"median": float("nan"), "q1": float("nan"), "q3": float("nan"), "n": 0}
    q = statistics.quantiles(v, n=4) if len(v) >= 2 else [v[0], v[0], v[0]]
    return {"median": statistics.median(v), "q1": q[0], "q3": q[2], "n": len(v)}


def ours(m, col, seed: int, options: RRTOptions) -> dict:
    """Our RRT, then the paper's post-processing (Algorithms 3-5) of the raw path."""
    t0 = time.perf_counter()
    res = rrt_map(m, options, np.random.default_rng(seed), collision=col)
    t_plan = time.perf_counter() - t0
    if not res.success:
        return {"success": False, "plan_ms": 1e3 * t_plan}
    t0 = time.perf_counter()
    smooth = midpoint_interpolation(
        res.path, col.segment_free, EPSILON, segments_free=col.segments_free
    )
    t_post = time.perf_counter() - t0
    assert col.path_free(smooth)
    return {
        "success": True,
        "plan_ms": 1e3 * t_plan,
        "post_ms": 1e3 * t_post,
        "samples": res.samples,
        "raw_length": float(path_length(res.path)),
        "length": float(path_length(smooth)),
    }


def ompl(m, planner: str, seed: int, simplify: str, time_limit: float) -> dict:
    r = ompl_plan(m, planner, step=STEP, time_limit=time_limit, seed=seed, simplify=simplify)
    out = {"success": r.success, "plan_ms": r.time_ms, "simplify_ms": r.simplify_ms}
    if r.success:
        out["length"] = float(path_length(r.path))
    return out


def bench_map(name: str, trials: int, warmup: int, time_limit: float, max_samples: int) -> dict:
    """All measurements for one map; prints them and returns the row."""
    m = resolve_map(name)
    col = MapCollision(m)
    options = RRTOptions(step=STEP, max_samples=max_samples)  # the paper's: no goal bias
    biased = RRTOptions(step=STEP, max_samples=max_samples, goal_bias=OMPL_GOAL_BIAS)
    optimum = shortest_path(m).length
    for s in range(warmup):
        ours(m, col, 10_000 + s, options)
        ompl(m, "rrt", 10_000 + s, "simplify_max", time_limit)
        ours(m, col, 10_000 + s, biased)
    keys = ("ours", "ours_biased", "rrt", "rrt_reduce_shortcut", "rrt_simplify_max", "rrtconnect")
    runs: dict[str, list[dict]] = {k: [] for k in keys}
    for seed in range(trials):
        runs["ours"].append(ours(m, col, seed, options))
        runs["ours_biased"].append(ours(m, col, seed, biased))
        runs["rrt"].append(ompl(m, "rrt", seed, "none", time_limit))
        runs["rrt_reduce_shortcut"].append(ompl(m, "rrt", seed, "reduce_shortcut", time_limit))
        runs["rrt_simplify_max"].append(ompl(m, "rrt", seed, "simplify_max", time_limit))
        runs["rrtconnect"].append(ompl(m, "rrtconnect", seed, "none", time_limit))
    _, prof = ompl_plan_profiled(m, "rrt", step=STEP, time_limit=time_limit, seed=0)

    def col_of(key: str, field: str) -> dict:
        return stats([r.get(field, float("nan")) for r in runs[key] if r["success"]])

    row: dict = {"map": name, "trials": trials, "optimum_length": optimum}
    for key, rs in runs.items():
        row[key] = {
            "success_rate": sum(r["success"] for r in rs) / len(rs),
            **{f: col_of(key, f) for f in ("plan_ms", "post_ms", "simplify_ms", "length")},
        }
        if key.startswith("ours"):
            row[key]["raw_length"] = col_of(key, "raw_length")
            row[key]["samples"] = col_of(key, "samples")
    med = {k: {f: v["median"] for f, v in row[k].items() if isinstance(v, dict)} for k in runs}
    # OMPL's time-length frontier between its two simplifiers, read at our post-processing time
    (t_rs, l_rs), (t_sm, l_sm) = (
        (med[k]["simplify_ms"], med[k]["length"])
        for k in ("rrt_reduce_shortcut", "rrt_simplify_max")
    )
    w = float(np.clip((med["ours"]["post_ms"] - t_rs) / (t_sm - t_rs), 0.0, 1.0))
    frontier = l_rs + w * (l_sm - l_rs)
    row["ratios"] = {
        "plan_time_ours_over_ompl_rrt": med["ours"]["plan_ms"] / med["rrt"]["plan_ms"],
        "plan_time_ours_biased_over_ompl_rrt": med["ours_biased"]["plan_ms"]
        / med["rrt"]["plan_ms"],
        "length_ours_over_ompl_at_equal_time": med["ours"]["length"] / frontier,
        "length_ours_over_reduce_shortcut": med["ours"]["length"]
        / med["rrt_reduce_shortcut"]["length"],
        "length_ours_over_simplify_max": med["ours"]["length"] / med["rrt_simplify_max"]["length"],
        "post_time_ours_over_reduce_shortcut": med["ours"]["post_ms"]
        / med["rrt_reduce_shortcut"]["simplify_ms"],
        "post_time_ours_over_simplify_max": med["ours"]["post_ms"]
        / med["rrt_simplify_max"]["simplify_ms"],
        "length_ours_over_optimum": med["ours"]["length"] / optimum,
        "raw_length_ours_over_ompl_rrt": med["ours"]["raw_length"] / med["rrt"]["length"],
    }
    row["ompl_python_callbacks"] = {
        "state_checks": prof.state_checks,
        "motion_checks": prof.motion_checks,
        "callback_ms": prof.callback_ms,
        "total_ms": prof.total_ms,
        "fraction": prof.callback_fraction,
    }
    print_row(row)
    return row


def bench_pipeline(names: list[str], trials: int, workers: int, repeats: int = 3) -> dict:
    """Wall time of ``pipeline.run`` per map in process vs on local workers (warm pool)."""
    rows = {}
    with LocalExecutor(workers) as ex:
        for name in names:
            opts = Options(map=name, trials=trials)
            run(opts)
            run(opts, executor=ex)  # warm up: imports, the workers' collision checkers
            walls: dict[str, list[float]] = {"inprocess": [], "local": []}
            for _ in range(repeats):
                for kind, executor in (("inprocess", None), ("local", ex)):
                    t0 = time.perf_counter()
                    run(opts, executor=executor)
                    walls[kind].append(time.perf_counter() - t0)
            row = {k: stats(v) for k, v in walls.items()}
            row["ratio_local_over_inprocess"] = row["local"]["median"] / row["inprocess"]["median"]
            print(
                f"pipeline.run {name}, {trials} trials: in process {_fmt(row['inprocess'], 1e3)}"
                f" ms, {workers} workers {_fmt(row['local'], 1e3)} ms "
                f"(ratio {row['ratio_local_over_inprocess']:.2f})"
            )
            rows[name] = row
    return rows


def _fmt(s: dict, scale: float = 1.0) -> str:
    return f"{scale * s['median']:8.1f} [{scale * s['q1']:7.1f}, {scale * s['q3']:7.1f}]"


def print_row(row: dict) -> None:
    print(
        f"== {row['map']} ({row['trials']} trials; median [q1, q3]; optimum "
        f"{row['optimum_length']:.1f} px) =="
    )
    print(
        f"{'':28s} {'success':>7s} {'plan [ms]':>26s} {'post/simplify [ms]':>26s} "
        f"{'length [px]':>26s}"
    )
    labels = {
        "ours": "airis RRT + midpoint (ε=10)",
        "ours_biased": "  same, goal bias 0.05",
        "rrt": "OMPL RRT",
        "rrt_reduce_shortcut": "OMPL RRT + reduce+shortcut",
        "rrt_simplify_max": "OMPL RRT + simplifyMax",
        "rrtconnect": "OMPL RRT-Connect",
    }
    for key, label in labels.items():
        r = row[key]
        post = r["post_ms"] if key.startswith("ours") else r["simplify_ms"]
        print(
            f"{label:28s} {100 * r['success_rate']:6.0f}% {_fmt(r['plan_ms'])} {_fmt(post)} "
            f"{_fmt(r['length'])}"
        )
    q = row["ratios"]
    cb = row["ompl_python_callbacks"]
    print(
        f"planning time ours/OMPL RRT: {q['plan_time_ours_over_ompl_rrt']:.2f}x with the paper's "
        f"goal bias 0, {q['plan_time_ours_biased_over_ompl_rrt']:.2f}x with OMPL's 0.05 "
        f"(goal <= 2); raw length ours/OMPL: {q['raw_length_ours_over_ompl_rrt']:.2f}"
    )
    print(
        f"length ours/reduce+shortcut: {q['length_ours_over_reduce_shortcut']:.3f} at "
        f"{q['post_time_ours_over_reduce_shortcut']:.2f}x the time; ours/simplifyMax: "
        f"{q['length_ours_over_simplify_max']:.3f} at {q['post_time_ours_over_simplify_max']:.2f}x "
        f"the time; ours/OMPL frontier at equal time: "
        f"{q['length_ours_over_ompl_at_equal_time']:.3f}; ours/optimum: "
        f"{q['length_ours_over_optimum']:.3f}"
    )
    print(
        f"OMPL RRT in Python callbacks: {100 * cb['fraction']:.0f}% of {cb['total_ms']:.1f} ms "
        f"({cb['motion_checks']} motion + {cb['state_checks']} state checks)"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps", default="map1,map2,map3,map4")
    ap.add_argument("--trials", type=int, default=20)
    ap.add_argument("--warmup", type=int, default=2)
    ap.add_argument("--time-limit", type=float, default=30.0, help="OMPL budget per run [s]")
    ap.add_argument("--max-samples", type=int, default=20000, help="our RRT's sample budget")
    ap.add_argument("--workers", type=int, default=2, help="workers of the pipeline row")
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    maps = args.maps.split(",")
    report = {
        "step": STEP,
        "epsilon": EPSILON,
        "maps": {
            name: bench_map(name, args.trials, args.warmup, args.time_limit, args.max_samples)
            for name in maps
        },
        "pipeline": bench_pipeline(maps, args.trials, args.workers),
    }
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(report, fh, indent=2)


if __name__ == "__main__":
    main()

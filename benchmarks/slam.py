"""SLAM benchmark (paper 05): HSDLIO's speed against KISS-ICP's on the same fused sweeps,
and the simulator's, as ratios measured in one run.

For each scene (default: the three shipped ones, each in full):
    * the simulator: seconds of data per second of wall time in one process and on two
      local worker processes (goal: >= 5x real time) and rays per second;
    * ``hsdlio``: realtime factor (duration / processing, goal >= 1.0 on 2 cores), median
      and p95 ms per scan, and the mean ms per scan of each stage (predict, deskew,
      features, registration, smoother, map);
    * ``kiss_icp_dual``: KISS-ICP 1.3 on the fused cloud (L1 + L2 by Eq. 5, its own deskew
      model): median ms per scan; the ratio hsdlio / KISS-ICP (goal <= 3x);
    * the accuracy of both (ATE, RTE) next to the speed, so a faster setting that breaks the
      result shows.

Everything runs in this process, one method after the other on the same log (the machine's
two cores are then shared by nothing else). KISS-ICP uses its own threads (TBB).

Run: ``python benchmarks/slam.py [--scenes corridor,stairs,street] [--duration S]
[--seed 0] [--json out.json]``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

from airis.core.executor import LocalExecutor
from airis.slam.options import SCENES, Options, SimOptions
from airis.slam.pipeline import run
from airis.slam.simulate import simulate_log

GOALS = {"hsdlio_realtime_factor": 1.0, "simulator_realtime_factor": 5.0,
         "hsdlio_over_kiss_ms": 3.0}  # fmt: skip


def bench_scene(scene: str, duration: float | None, seed: int) -> dict:
    t0 = time.perf_counter()
    log, timing = simulate_log(SimOptions(scene=scene, seed=seed, duration=duration))
    sim_wall = time.perf_counter() - t0
    with LocalExecutor(2) as ex:  # the same sweeps on two worker processes
        t1 = time.perf_counter()
        _, timing2 = simulate_log(SimOptions(scene=scene, seed=seed, duration=duration),
                                  executor=ex)  # fmt: skip
        sim2_wall = time.perf_counter() - t1
    opts = Options(scene=scene, seed=seed, duration=duration, methods="hsdlio,kiss_icp_dual")
    res = run(opts, log=log)
    h = res.figures["hsdlio"]
    k = res.figures["kiss_icp_dual"]
    ratio = h["ms_per_scan"]["median"] / k["ms_per_scan"]["median"]
    return {
        "scene": scene,
        "duration_s": log.duration + 0.1,
        "scans": len(log.sweeps1),
        "simulator": {"realtime_factor": timing["realtime_factor"],
                      "rays_per_s": timing["rays_per_s"], "wall_s": sim_wall,
                      "realtime_factor_2_workers": timing2["realtime_factor"],
                      "wall_s_2_workers": sim2_wall},
        "hsdlio": {"realtime_factor": h["realtime_factor"], "ms_per_scan": h["ms_per_scan"],
                   "stage_ms": h["stage_ms"], "ate_rmse": h["ate_rmse"], "rte": h["rte"]},
        "kiss_icp_dual": {"realtime_factor": k["realtime_factor"],
                          "ms_per_scan": k["ms_per_scan"], "ate_rmse": k["ate_rmse"],
                          "rte": k["rte"]},
        "hsdlio_over_kiss_ms": ratio,
    }  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenes", default=",".join(SCENES))
    ap.add_argument("--duration", type=float, default=None)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    rows = []
    for scene in [s.strip() for s in a.scenes.split(",") if s.strip()]:
        r = bench_scene(scene, a.duration, a.seed)
        rows.append(r)
        h, k, s = r["hsdlio"], r["kiss_icp_dual"], r["simulator"]
        stages = ", ".join(f"{n} {v:.1f}" for n, v in h["stage_ms"].items())
        print(f"{scene}: {r['scans']} scans ({r['duration_s']:.0f} s)\n"
              f"  simulator {s['realtime_factor']:.1f}x real time in one process, "
              f"{s['realtime_factor_2_workers']:.1f}x on 2 workers (goal >= 5), "
              f"{s['rays_per_s'] / 1e6:.2f} Mrays/s\n"
              f"  hsdlio {h['realtime_factor']:.2f}x real time (goal >= 1), "
              f"{h['ms_per_scan']['median']:.1f} ms/scan median, "
              f"p95 {h['ms_per_scan']['p95']:.1f}; stages (ms/scan): {stages}\n"
              f"  kiss_icp_dual {k['ms_per_scan']['median']:.1f} ms/scan median; "
              f"hsdlio / kiss {r['hsdlio_over_kiss_ms']:.2f}x (goal <= 3)\n"
              f"  ATE hsdlio {h['ate_rmse']:.3f} m, kiss_icp_dual {k['ate_rmse']:.3f} m; "
              f"RTE {h['rte']:.3f} / {k['rte']:.3f} m")  # fmt: skip
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"goals": GOALS, "scenes": rows}, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())

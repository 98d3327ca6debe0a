"""Service-robot benchmark (paper 03, Ribeiro et al., CHARMIE): speed against the peers
in one run, as ratios.

* **control**: one DS control period (the virtual obstacle map, Eqs. 1–5 and the safety
  layer: :meth:`DSNavigator.command`) against one A* replan of the peer (its costmap with
  the scan's hits and ``pyastar2d``), on the same scans along a drive (goal: the DS step
  costs less than the replan);
* **amcl**: one AMCL update of ours (core ``Amcl``) against Nav2's AMCL through the
  ``amcl`` bindings at equal, fixed particles on the same scans (goal: ours ≤ 1.5×);
* **simulation**: 50 navigation trials with 2 walking people on 2 worker processes
  (goals: ≥ 20× real time, ≤ 60 s wall).

Run: ``python benchmarks/service_robot.py [--quick] [--json out.json]``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time

import numpy as np

GOALS = {"ds_over_replan": 1.0, "amcl_ours_over_bindings": 1.5, "sim_real_time_factor": 20.0,
         "trials_50_wall_s": 60.0}  # fmt: skip


def bench_control(steps: int) -> dict:
    """DS navigator periods vs peer replans on the same poses and scans."""
    from airis.core.lidar2d import LidarModel, cast, scan_points
    from airis.service_robot.ds_navigator import DSNavigator
    from airis.service_robot.navigation import sample_pairs
    from airis.service_robot.omni_base import integrate
    from airis.service_robot.pursuit_peer import PursuitPeer
    from airis.service_robot.world import load_world

    world = load_world("apartment")
    pair = sample_pairs(world, 1, seed=0)[0]
    ds = DSNavigator(world.grid)
    peer = PursuitPeer(world.grid)
    start, goal = np.asarray(pair.start), np.asarray(pair.goal)
    ds.reset(start, goal)
    peer.reset(start, goal)
    model = LidarModel()
    rng = np.random.default_rng(0)
    pose = start.copy()
    t_ds, t_peer = [], []
    for k in range(steps):
        scan = cast(world.grid, pose, model, rng=rng)
        pts = scan_points(scan, pose)
        t0 = time.perf_counter()
        cmd = ds.command(0.1 * k, pose, scan, pts)
        t1 = time.perf_counter()
        peer.reset(pose, goal)  # a fresh plan from here: costmap with the hits + A*
        peer.command(0.1 * k, pose, scan, pts)
        t2 = time.perf_counter()
        t_ds.append(t1 - t0)
        t_peer.append(t2 - t1)
        if cmd.status != "moving":
            break
        pose = integrate(pose, cmd.velocity, 0.1)
    ds_ms, peer_ms = 1e3 * float(np.median(t_ds[1:])), 1e3 * float(np.median(t_peer[1:]))
    return {"periods": len(t_ds), "ds_step_ms": ds_ms, "astar_replan_ms": peer_ms,
            "ds_over_replan": ds_ms / peer_ms}  # fmt: skip


def bench_amcl(particles: int, updates: int) -> dict:
    """Ours vs the Nav2 bindings per update at equal fixed particles."""
    try:
        from airis.service_robot.amcl_peer import import_amcl, update_times

        import_amcl()
    except Exception as exc:  # the GPL extra is optional
        return {"skipped": str(exc)}
    from airis.service_robot.localization import LocalizationOptions, load_grid, simulate_route

    world, grid = load_grid("apartment")
    opts = dataclasses.replace(LocalizationOptions(), particles=particles,
                               min_particles=particles)  # fmt: skip
    trace = simulate_route(world, opts, 0)
    t = update_times(grid, trace.log, np.asarray(trace.truth[0], float), opts, updates=updates)
    return {"particles": t.particles, "updates": t.updates, "ours_ms": t.ours_ms,
            "bindings_ms": t.peer_ms, "amcl_ours_over_bindings": t.ratio}  # fmt: skip


def bench_simulation(trials: int, workers: int) -> dict:
    """``trials`` navigation trials (2 people) on ``workers`` processes."""
    from airis.core.executor import make_executor
    from airis.service_robot.navigation import make_jobs, run_trial

    jobs = make_jobs("apartment", trials, "ds+global", people=2, seed=0)
    t0 = time.perf_counter()
    with make_executor("local", workers=workers) as ex:
        res = ex.map(run_trial, jobs)
    wall = time.perf_counter() - t0
    sim = float(sum(r.time_s for r in res))
    return {"trials": trials, "workers": workers, "wall_s": wall, "simulated_s": sim,
            "sim_real_time_factor": sim / wall, "trials_50_wall_s": wall * 50 / trials}  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer steps, updates and trials")
    ap.add_argument("--json", help="write the figures to this file")
    a = ap.parse_args(argv)
    out = {
        "control": bench_control(60 if a.quick else 200),
        "amcl": bench_amcl(2000, 15 if a.quick else 40),
        "amcl_5000": bench_amcl(5000, 10 if a.quick else 30),
        "simulation": bench_simulation(20 if a.quick else 50, 2),
        "goals": GOALS,
    }
    c, s = out["control"], out["simulation"]
    print(f"DS control period {c['ds_step_ms']:.2f} ms, A* replan {c['astar_replan_ms']:.2f} ms: "
          f"{c['ds_over_replan']:.2f}x (goal < {GOALS['ds_over_replan']})")  # fmt: skip
    for key in ("amcl", "amcl_5000"):
        m = out[key]
        if "skipped" in m:
            print(f"AMCL bindings not run: {m['skipped']}")
        else:
            print(f"AMCL update at {m['particles']} particles: ours {m['ours_ms']:.2f} ms, Nav2 "
                  f"bindings {m['bindings_ms']:.2f} ms: {m['amcl_ours_over_bindings']:.3f}x "
                  f"(goal <= {GOALS['amcl_ours_over_bindings']})")  # fmt: skip
    print(f"simulation: {s['trials']} trials in {s['wall_s']:.1f} s on {s['workers']} workers, "
          f"{s['sim_real_time_factor']:.0f}x real time (goal >= 20), 50 trials "
          f"{s['trials_50_wall_s']:.1f} s (goal <= 60)")  # fmt: skip
    if a.json:
        with open(a.json, "w") as f:
            json.dump(out, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Placement benchmark (paper 12): speed of one candidate evaluation, the full A1 grid,
and CMA-ES against the grid — each as a ratio to a baseline measured in the same run.

Baselines:
    * IK: our vectorized analytic UR IK vs. a per-sample damped-least-squares
      (pseudo-inverse) IK on Pinocchio, the kind of solver the paper used in CoppeliaSim;
    * dynamics: Pinocchio's batched RNEA vs. a Python loop over ``pinocchio.rnea``;
    * collision: the broad-phase batch check vs. a per-sample ``computeCollisions`` loop;
    * the full grid on the local process pool vs. the paper's 60 s goal;
    * CMA-ES: best f_f and evaluation count vs. the exhaustive grid.

Run: ``python benchmarks/placement.py [--runs A1] [--json out.json]``.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import numpy as np
import pinocchio as pin

from airis.core.executor import LocalExecutor
from airis.placement import pipeline
from airis.placement.evaluate import PlacementEvaluator
from airis.placement.options import Options
from airis.placement.search import grid_points


def timeit(fn, repeat: int = 7, warmup: int = 2) -> tuple[float, float]:
    """Median and IQR/2 of ``fn``'s wall time [s] after warm-up."""
    for _ in range(warmup):
        fn()
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    q = statistics.quantiles(ts, n=4) if len(ts) >= 4 else [min(ts), 0, max(ts)]
    return statistics.median(ts), (q[2] - q[0]) / 2


def dls_ik(robot, fid, T_targets, q0, iters=100, damping=1e-6, tol=1e-10):
    """Per-sample damped least squares IK (warm-started from the previous sample)."""
    model, data = robot.model, robot.data
    q = q0.copy()
    out = np.empty((len(T_targets), 6))
    for i, T in enumerate(T_targets):
        target = pin.SE3(T[:3, :3], T[:3, 3])
        for _ in range(iters):
            pin.forwardKinematics(model, data, q)
            M = pin.updateFramePlacement(model, data, fid)
            err = pin.log6(M.actInv(target)).vector
            if np.linalg.norm(err) < tol:
                break
            J = pin.computeFrameJacobian(model, data, q, fid, pin.ReferenceFrame.LOCAL)
            q = q + J.T @ np.linalg.solve(J @ J.T + damping * np.eye(6), err)
        out[i] = q
    return out


def bench_run(run: str, workers: int) -> dict:
    """All measurements for one run; prints them and returns the row."""
    problem = pipeline.problem_for(Options(trajectory=run))
    traj = problem.trajectory
    ev = PlacementEvaluator(problem)
    pts, _ = grid_points(problem, 0.03)
    rng = np.random.default_rng(0)
    sample = pts[rng.choice(len(pts), min(200, len(pts)), replace=False)]
    results = [ev.evaluate(b) for b in sample]
    valid = [r for r in results if r.valid]
    base = valid[0].base
    # --- components on one valid candidate
    T = ev.T_world_tool.copy()
    T[:, :3, 3] -= base
    t_ik, _ = timeit(lambda T=T: ev.kin.ik(T))
    _, trace = ev.evaluate(base, trace=True)
    fid = ev.robot.frame_id("tool0")
    n_dls = 100
    t_dls, _ = timeit(lambda: dls_ik(ev.robot, fid, T[:n_dls], trace.q[0]), repeat=3, warmup=1)
    t_dls_all = t_dls / n_dls * len(T)
    t_rnea, _ = timeit(lambda: ev.robot.rnea_batch(trace.q, trace.qd, trace.qdd))
    m, d = ev.robot.model, ev.robot.data

    def rnea_loop() -> None:
        for i in range(len(trace.q)):
            pin.rnea(m, d, trace.q[i], trace.qd[i], trace.qdd[i])

    t_rnea_loop, _ = timeit(rnea_loop, repeat=3)
    c = ev.checker
    t_col, _ = timeit(lambda: c.in_collision(trace.q, base))
    full = c._batch(trace.q, base)
    cd, gd = c.model.createData(), pin.GeometryData(c.geom)

    def col_loop() -> None:
        for i in range(full.shape[1]):
            pin.computeCollisions(c.model, cd, c.geom, gd, full[:, i], True)

    t_col_loop, _ = timeit(col_loop, repeat=3)
    t_cand, s_cand = timeit(lambda: [ev.evaluate(b) for b in sample[:50]], repeat=3)
    per_cand = t_cand / 50
    valid_bases = [r.base for r in valid[:30]]
    t_valid, _ = timeit(lambda: [ev.evaluate(b) for b in valid_bases], repeat=3)
    per_valid = t_valid / len(valid_bases)
    # --- full grid on the local pool
    with LocalExecutor(workers) as ex:
        t0 = time.perf_counter()
        grid = pipeline.run(Options(trajectory=run), executor=ex).search
        t_grid = time.perf_counter() - t0
        t0 = time.perf_counter()
        budget = int(0.1 * grid.candidates)
        opts = Options(trajectory=run, search="cmaes", budget=budget, seed=0)
        cm = pipeline.run(opts, executor=ex).search
        t_cm = time.perf_counter() - t0
    row = {
        "samples": traj.n,
        "ik_analytic_ms": 1e3 * t_ik,
        "ik_dls_ms": 1e3 * t_dls_all,
        "ik_speedup": t_dls_all / t_ik,
        "rnea_batch_ms": 1e3 * t_rnea,
        "rnea_loop_ms": 1e3 * t_rnea_loop,
        "rnea_speedup": t_rnea_loop / t_rnea,
        "collision_batch_ms": 1e3 * t_col,
        "collision_loop_ms": 1e3 * t_col_loop,
        "collision_speedup": t_col_loop / t_col,
        "candidate_evals_per_s_1core": 1.0 / per_cand,
        "valid_candidate_evals_per_s_1core": 1.0 / per_valid,
        "grid_candidates": grid.candidates,
        "grid_valid": len(grid.valid),
        "grid_s": t_grid,
        "grid_goal_s": 60.0,
        "grid_vs_goal": t_grid / 60.0,
        "grid_evals_per_s": grid.candidates / t_grid,
        "grid_best_f_f": grid.best.f_f,
        "cmaes_best_f_f": cm.best.f_f,
        "cmaes_f_f_ratio": cm.best.f_f / grid.best.f_f,
        "cmaes_evals": cm.candidates,
        "cmaes_evals_ratio": cm.candidates / grid.candidates,
        "cmaes_s": t_cm,
    }
    print(f"== {run} ({traj.n} samples) ==")
    print(
        f"IK, all 8 solutions:   {row['ik_analytic_ms']:8.2f} ms  vs per-sample DLS "
        f"{row['ik_dls_ms']:8.1f} ms  -> {row['ik_speedup']:.0f}x"
    )
    print(
        f"RNEA batch:            {row['rnea_batch_ms']:8.2f} ms  vs loop "
        f"{row['rnea_loop_ms']:8.2f} ms  -> {row['rnea_speedup']:.1f}x"
    )
    print(
        f"collision batch:       {row['collision_batch_ms']:8.2f} ms  vs loop "
        f"{row['collision_loop_ms']:8.2f} ms  -> {row['collision_speedup']:.1f}x"
    )
    print(
        f"candidate evaluations: {row['candidate_evals_per_s_1core']:8.1f} /s on one core "
        f"(median of 3 x 50 grid points, +-{s_cand / t_cand * 100:.0f} %); valid locations "
        f"only (full IK + limits + collision + dynamics on {traj.n} samples): "
        f"{row['valid_candidate_evals_per_s_1core']:.1f} /s"
    )
    print(
        f"full grid:             {grid.candidates} candidates, {len(grid.valid)} valid, "
        f"{t_grid:.1f} s on {workers} workers = {row['grid_vs_goal']:.2f} x the 60 s goal"
    )
    print(
        f"CMA-ES:                f_f {cm.best.f_f:.5f} vs grid {grid.best.f_f:.5f} "
        f"(ratio {row['cmaes_f_f_ratio']:.4f}) with {cm.candidates} evaluations = "
        f"{100 * row['cmaes_evals_ratio']:.1f} % of the grid's"
    )
    return row


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", default="A1")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    report = {run: bench_run(run, args.workers) for run in args.runs.split(",")}
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(report, fh, indent=2)


if __name__ == "__main__":
    main()

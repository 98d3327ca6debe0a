"""Reproduction of Ribeiro et al.'s CHARMIE (paper 03) for ``airis reproduce``: Fig. 11's
two obstacle scenes recomputed with both σ_i of Eq. 2, navigation trials with walking
people (the DS navigator with its A* carrot, purely reactive DS, and the A* +
pure-pursuit peer), AMCL global localisation and kidnapping (beside Nav2's AMCL
bindings), Table 1's arm (IK round trips, FK and IK beside roboticstoolbox), the chores,
speech (beside a TF-IDF + SVM peer) and Fig. 12's Q-learning curves.

ERRATA 03: the paper reports no numbers for any of these; the "target" column is issue
14's, and every scene, map and episode is a seeded reconstruction.

Budgets: ``quick`` runs 20 navigation trials per map and planner, 10 localisation drives
per map, 200 IK targets, 20 episodes per chore (3 with closed-loop drives) and one Fig. 12
seed; ``full`` runs the issue's 200 trials per map, 50 drives, 1000 IK targets, 50
episodes (both movers) and three seeds.
"""

from __future__ import annotations

import itertools
import logging
import math
import time
from pathlib import Path

import numpy as np

from airis.core.checks import require_choice
from airis.core.executor import Executor, InProcessExecutor
from airis.core.report import Report
from airis.core.system import BUDGETS, Budget, Progress, Section, no_progress
from airis.service_robot.options import (
    AMCL_MODES,
    MAPS,
    PLANNERS,
    LocalizeOptions,
    Options,
    TaskOptions,
)
from airis.service_robot.paper import ROBOT, TARGETS

log = logging.getLogger(__name__)

TITLE = "Paper 03: CHARMIE, a home-service robot (Ribeiro, Lopes, Cunha, Ribeiro & Bicho)"

#: budget → navigation trials per map and planner, localisation drives per map, IK
#: targets, episodes per chore, Fig. 12 seeds, speech utterances
SIZES = {
    "quick": {"trials": 20, "drives": 10, "ik": 200, "episodes": 20, "sim_episodes": 3,
              "fig12": (1,), "utterances": 500},
    "full": {"trials": 200, "drives": 50, "ik": 1000, "episodes": 50, "sim_episodes": 50,
             "fig12": (1, 2, 3), "utterances": 1000},
}  # fmt: skip


def _f(v, spec: str = ".2f") -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "–"
    return format(v, spec)


def _pct(v) -> str:
    return "–" if v is None else f"{100 * v:.1f} %"


def _fig11(body: Report, out: Path | None) -> dict:
    from airis.service_robot.fig11 import SCENES, scene_field

    fields = [scene_field(s, sg) for s in SCENES for sg in ("team", "printed")]
    body.table(
        ["scene", "sigma (Eq. 2)", "repellers", "stable headings (°)", "chosen heading (°)",
         "v_des (m/s)"],
        [[f.scene, f.sigma, f.repellers.psi.size,
          ", ".join(f"{math.degrees(s):.1f}" for s in f.stable),
          _f(math.degrees(f.chosen_heading), ".1f"), _f(f.v_des, ".3f")] for f in fields],
        caption="Fig. 11 recomputed: two reconstructed scenes (the paper gives no "
        "coordinates); target straight ahead in (a), beyond a wall in (b)",
    )  # fmt: skip
    if out is not None:
        from airis.service_robot.plot import draw_fig11

        body.image(draw_fig11(fields, Path(out) / "service_robot_fig11.png"), "Fig. 11")
    return {f"{f.scene}_{f.sigma}": {"stable_deg": [round(math.degrees(s), 2) for s in f.stable],
                                     "chosen_deg": round(math.degrees(f.chosen_heading), 2)}
            for f in fields}  # fmt: skip


def _navigation(body: Report, n: int, ex: Executor, out: Path | None, report: Progress) -> dict:
    from airis.service_robot.pipeline import run

    rows, summary = [], {}
    for m in MAPS:
        for p in PLANNERS:
            t0 = time.perf_counter()
            res = run(
                Options(map=m, trials=n, planner=p),
                executor=ex,
                progress=lambda st, d, t, m=m, p=p: report(f"navigate {m} {p}", d, t),
            )
            wall = time.perf_counter() - t0
            d = res.to_json()
            mp, mo = d["mean_path_length_m"], d["mean_optimal_length_m"]
            ratio = mp / mo if mp is not None and mo else None
            summary[f"{m}/{p}"] = {k: d[k] for k in (
                "success_rate", "collisions", "mean_time_s", "mean_path_length_m",
                "mean_optimal_length_m", "min_clearance_m")} | {"path_over_optimum": ratio,
                                                                "wall_s": wall}  # fmt: skip
            rows.append([m, p + (" (peer)" if p == "astar" else ""), _pct(d["success_rate"]),
                         d["collisions"], _f(d["mean_time_s"], ".1f"), _f(ratio, ".3f"),
                         _f(d["min_clearance_m"], ".3f"), _f(wall, ".1f")])  # fmt: skip
            if out is not None and p == "ds+global":
                png = res.with_plots(Path(out) / f"service_robot_{m}_trajectories.png").plots
                for x in png:
                    body.image(x, f"{m}: trajectories")
    body.table(
        [
            "map",
            "planner",
            "success",
            "collisions",
            "mean time (s)",
            "path / optimum",
            "min clearance (m)",
            "wall (s)",
        ],
        rows,
        caption=f"{n} seeded trials per map and planner, 2 walking people, goal tolerance "
        f"0.10 m (target: success ≥ {_pct(TARGETS['navigation_success_rate'])}, 0 "
        f"collisions, path ≤ {TARGETS['path_over_optimum']} × the inflated-map optimum)",
    )
    return summary


def _local_minimum(body: Report, out: Path | None) -> dict:
    """Where ``ds`` alone fails: a U open toward the robot with the goal behind its
    bottom (the repellers balance the target attractor: a stable fixed point of Eq. 5)."""
    from airis.core.occupancy_grid import grid_from_rectangles
    from airis.service_robot.ds_navigator import DSNavigator, NavigatorParams
    from airis.service_robot.simulation import SimParams, simulate

    walls = [(4.4, 1.6, 4.6, 4.4), (3.0, 1.6, 4.6, 1.8), (3.0, 4.2, 4.6, 4.4)]
    grid = grid_from_rectangles((8.0, 6.0), 0.05, walls)
    start, goal = (1.5, 3.0, 0.0), (6.5, 3.0)
    rows, summary, trials = [], {}, []
    for mode in ("ds", "ds+global"):
        nav = DSNavigator(grid, mode=mode, nav=NavigatorParams(give_up_time=12.0))
        rec = simulate(grid, nav, start, goal, params=SimParams(time_limit=60.0))
        summary[mode] = {"success": rec.success, "collided": rec.collided,
                         "time_s": rec.time_s, "reason": rec.reason}  # fmt: skip
        rows.append([mode, "yes" if rec.success else "no", "yes" if rec.collided else "no",
                     _f(rec.time_s, ".1f"), _f(rec.path_length_m), rec.reason])  # fmt: skip
        trials.append({"start": list(start), "goal": list(goal), "success": rec.success,
                       "collided": rec.collided, "trajectory": rec.trajectory})  # fmt: skip
    body.table(["planner", "reached", "collided", "time (s)", "path (m)", "end"], rows,
               caption="a local minimum: a U (1.6 × 2.8 m) open toward the robot, the goal "
               "behind its bottom; the purely reactive DS settles in front of it")  # fmt: skip
    if out is not None:
        from airis.service_robot.plot import draw_trajectories

        png = draw_trajectories(grid, trials, Path(out) / "service_robot_u_trap.png",
                                "U trap: ds (red, stuck) and ds+global")  # fmt: skip
        body.image(png, "U trap")
    return summary


def _localisation(body: Report, n: int, ex: Executor, report: Progress) -> dict:
    from airis.service_robot.pipeline import localize

    rows, summary = [], {}
    for amcl, m, kidnap in itertools.product(AMCL_MODES, MAPS, (False, True)):
        res = localize(
            LocalizeOptions(map=m, runs=n, kidnap=kidnap, amcl=amcl),
            executor=ex,
            progress=lambda st, d, t, m=m, a=amcl: report(f"localize {a} {m}", d, t),
        )
        d = res.to_json()
        one = {k: d[k] for k in ("converged", "converged_at_s", "position_rmse_m",
                                 "yaw_rmse_deg")}  # fmt: skip
        one["recovered"] = d.get("kidnap", {}).get("recovered")
        per = d.get("per_run", [one])
        conv = [r for r in per if r["converged"]]
        in_time = [r for r in conv if r["converged_at_s"] <= TARGETS["convergence_within_s"]]
        pos = [r["position_rmse_m"] for r in conv if r["position_rmse_m"] is not None]
        yaw = [r["yaw_rmse_deg"] for r in conv if r["yaw_rmse_deg"] is not None]
        rec = [r.get("recovered") for r in per] if kidnap else []
        key = f"{amcl}/{m}/{'kidnap' if kidnap else 'global'}"
        summary[key] = {
            "runs": len(per),
            "converged_within_30s": len(in_time) / len(per),
            "position_rmse_m": float(np.sqrt(np.mean(np.square(pos)))) if pos else None,
            "yaw_rmse_deg": float(np.sqrt(np.mean(np.square(yaw)))) if yaw else None,
            "worst_position_rmse_m": max(pos) if pos else None,
            "recovered": (sum(bool(r) for r in rec) / len(rec)) if rec else None,
        }
        v = summary[key]
        rows.append([amcl, m, "kidnap at 30 s" if kidnap else "global", len(per),
                     _pct(v["converged_within_30s"]), _f(v["position_rmse_m"], ".3f"),
                     _f(v["worst_position_rmse_m"], ".3f"), _f(v["yaw_rmse_deg"], ".2f"),
                     _pct(v["recovered"]) if kidnap else "–"])  # fmt: skip
    body.table(
        ["AMCL", "map", "run", "drives", "converged ≤ 30 s", "position RMSE (m)",
         "worst run (m)", "yaw RMSE (°)", "kidnap recovered"],
        rows,
        caption="AMCL from a uniform cloud on seeded 60 s drives between random places (the "
        "drive's odometry noise twice the filter's model); ros: ROS amcl's models and "
        "recovery, ROS defaults but odometry α 0.01 and α_fast 0.5, KLD 500–5000 particles; "
        "ours: with the product likelihood and scan-scored injection (target: ≥ 95 % within "
        "30 s, then ≤ 0.08 m and ≤ 2°; kidnapping recovered)",
    )  # fmt: skip
    summary["peer"] = _localisation_peer(body)
    return summary


def _localisation_peer(body: Report) -> dict:
    try:
        from airis.service_robot.amcl_peer import import_amcl

        import_amcl()
    except Exception as exc:  # the GPL extra is optional
        body.paragraph(f"Nav2 AMCL bindings not installed ({exc}); no peer row.", note=True)
        return {}
    import dataclasses

    from airis.service_robot.amcl_peer import update_times
    from airis.service_robot.localization import LocalizationOptions, load_grid, simulate_route

    world, grid = load_grid("apartment")
    opts = dataclasses.replace(LocalizationOptions(), particles=2000, min_particles=2000)
    trace = simulate_route(world, opts, 0)
    start = np.asarray(trace.truth[0], float)
    times = update_times(grid, trace.log, start, opts, updates=30, seed=0)
    body.table(
        ["particles", "updates", "ours (ms)", "Nav2 bindings (ms)", "ours / bindings"],
        [[times.particles, times.updates, _f(times.ours_ms, ".2f"), _f(times.peer_ms, ".2f"),
          _f(times.ratio, ".3f")]],
        caption="one AMCL update at equal particles, same scans (goal ≤ 1.5×; the bindings "
        "use Nav2's beam model, ours the likelihood field)",
    )  # fmt: skip
    return times._asdict()


def _arm(body: Report, n: int) -> dict:
    from airis.service_robot.arm import Arm

    arm = Arm()
    rng = np.random.default_rng(0)
    qs = rng.uniform(-arm.joint_limit, arm.joint_limit, (n, 5))
    t0 = time.perf_counter()
    errs = [arm.ik(arm.position(q), seed=k).position_error for k, q in enumerate(qs)]
    ours_ms = 1e3 * (time.perf_counter() - t0) / n
    far = [arm.ik(np.array([0.0, 0.0, 0.0]) + np.array([arm.reach + 0.1, 0, 0]))]
    summary = {"targets": n, "max_round_trip_m": float(max(errs)),
               "solved": int(sum(e <= 1e-9 for e in errs)), "ours_ms": ours_ms,
               "unreachable_flagged": not far[0].reachable}  # fmt: skip
    rows = [["ours (LM on Pinocchio Jacobians)", f"{summary['solved']}/{n}",
             f"{summary['max_round_trip_m']:.1e}", _f(ours_ms, ".2f")]]  # fmt: skip
    try:
        from airis.service_robot.arm_peer import compare_ik, fk_agreement

        fk = fk_agreement(n, 0)
        cmp = compare_ik(min(n, 200), 0)
        summary["fk_vs_roboticstoolbox"] = fk.max_abs_diff
        summary["peer"] = cmp._asdict()
        rows.append(["roboticstoolbox ikine_LM (peer)", _pct(cmp.peer_success_rate),
                     f"{cmp.peer_max_error_m:.1e}",
                     _f(1e3 * cmp.peer_mean_time_s, ".2f")])  # fmt: skip
        body.paragraph(f"FK against roboticstoolbox's DHRobot from the same table over {n} "
                       f"random q: max |ΔT| {fk.max_abs_diff:.1e} (target ≤ 1e-12).")  # fmt: skip
    except ImportError as exc:
        body.paragraph(f"roboticstoolbox not installed ({exc}); no peer row.", note=True)
    body.table(["solver", "solved to 1e-9 m", "max error (m)", "mean time (ms)"], rows,
               caption=f"Table 1's arm: IK round trips on {n} FK-made targets (position; "
               "±90° limits); a target beyond the reach is flagged unreachable: "
               f"{summary['unreachable_flagged']}")  # fmt: skip
    return summary


def _chores(body: Report, n: int, n_sim: int, ex: Executor, report: Progress) -> dict:
    from airis.service_robot.pipeline import task

    out: dict = {}
    rows = []
    for mover, count in (("grid", n), ("sim", n_sim)):
        if count < 1:
            continue
        res = task(TaskOptions(episodes=count, mover=mover), executor=ex,
                   progress=lambda st, d, t, mv=mover: report(f"chores ({mv})", d, t))  # fmt: skip
        d = res.to_json()
        for c, v in d["chores"].items():
            total = len(v["states"]) + len(v["unreached_states"])
            rows.append([c, mover, count, _pct(v["success_rate"]), v["collisions"],
                         _f(v["mean_time_s"], ".1f"), f"{len(v['states'])}/{total}",
                         ", ".join(f"{k} {c_}" for k, c_ in v["branches"].items())])  # fmt: skip
            out[f"{mover}/{c}"] = {"success_rate": v["success_rate"],
                                   "collisions": v["collisions"], "episodes": count}  # fmt: skip
    body.table(
        ["chore", "drives", "episodes", "success", "collisions", "mean time (s)",
         "states reached", "branches"],
        rows,
        caption="Sec. 3's chores in randomized episodes (target ≥ 90 %, 0 collisions); drives "
        "as A* routes at 0.4 m/s (grid) or closed-loop DS navigation with 2 walking people "
        "(sim); perception is an oracle with recall 0.85 and 5 % false positives",
    )  # fmt: skip
    return out


def _speech(body: Report, n: int) -> dict:
    from airis.service_robot.speech import parse
    from airis.service_robot.speech_peer import SvmPeer
    from airis.service_robot.utterances import generate, score

    test = generate(n, 0)
    t0 = time.perf_counter()
    ours = score(test, [parse(u.text) for u in test])
    t_ours = time.perf_counter() - t0
    peer = SvmPeer.train()
    theirs = score(test, peer.parse_many([u.text for u in test]))
    body.table(
        ["", "intent accuracy", "slot F1", "target"],
        [["ours: fuzzy keywords (rapidfuzz)", _pct(ours.intent_accuracy), _f(ours.slot_f1, ".3f"),
          "≥ 95 %, ≥ 0.9"],
         ["TF-IDF + linear SVM, exact slots (peer)", _pct(theirs.intent_accuracy),
          _f(theirs.slot_f1, ".3f"), ""]],
        caption=f"{n} synthetic utterances with ASR-like noise (misspellings, split and "
        "dropped words); the peer trains on 2000 others",
    )  # fmt: skip
    return {"ours": ours._asdict(), "peer": theirs._asdict(), "ours_ms_per_sentence":
            1e3 * t_ours / n}  # fmt: skip


def _fig12(body: Report, seeds: tuple[int, ...], ex: Executor, out: Path | None) -> dict:
    from airis.service_robot.q_learning import CurriculumJob, curriculum_job

    runs = ex.map(curriculum_job, [CurriculumJob(s) for s in seeds])
    rows = []
    summary = {}
    for c in runs:
        for k, m in enumerate(c.mazes, start=1):
            rows.append([c.seed, f"maze {k}", _f(m.transfer_episodes_to_rate, "d")
                         if k > 1 else _f(m.scratch_episodes_to_rate, "d"),
                         _f(m.scratch_episodes_to_rate, "d"),
                         "yes" if m.transfer_greedy_reached else "no",
                         "yes" if m.scratch_greedy_reached else "no"])  # fmt: skip
            summary[f"seed{c.seed}_maze{k}"] = {
                "transfer_episodes": m.transfer_episodes_to_rate,
                "scratch_episodes": m.scratch_episodes_to_rate,
                "transfer_greedy_reached": m.transfer_greedy_reached,
                "scratch_greedy_reached": m.scratch_greedy_reached}  # fmt: skip
    body.table(
        ["seed", "maze", "episodes to 30 % (transfer)", "episodes (scratch)",
         "greedy reaches (transfer)", "greedy reaches (scratch)"],
        rows,
        caption="Fig. 12: tabular Q-learning on three reconstructed mazes (lidar-sector and "
        "goal-bearing states); maze 1 learnt from scratch, mazes 2-3 with the previous "
        "Q-table (transfer) and without",
    )  # fmt: skip
    if out is not None:
        from airis.service_robot.plot import draw_fig12

        c = runs[0]
        curves = {f"maze {k}": {"transfer": m.transfer_success_rate,
                                "scratch": m.scratch_success_rate}
                  for k, m in enumerate(c.mazes, start=1)}  # fmt: skip
        body.image(draw_fig12(curves, Path(out) / "service_robot_fig12.png"), "Fig. 12")
    return summary


def section(
    budget: Budget = "quick",
    executor: Executor | None = None,
    out: Path | None = None,
    progress: Progress | None = None,
) -> Section:
    """Fig. 11-12, navigation, localisation, the arm, the chores and speech.

    Args:
        budget: ``quick`` or ``full`` (see the module docstring).
        executor: where trials, drives and episodes run.
        out: the folder for the figures (none drawn when ``None``).
        progress: ``progress(stage, done, total)``.
    """
    require_choice("budget", budget, BUDGETS)
    report = progress or no_progress
    ex = executor if executor is not None else InProcessExecutor()
    z = SIZES[budget]
    full = SIZES["full"]
    reduced = [] if budget == "full" else [
        f"{z['trials']} navigation trials per map and planner (full: {full['trials']})",
        f"{z['drives']} localisation drives per map (full: {full['drives']})",
        f"{z['ik']} IK targets (full: {full['ik']})",
        f"{z['episodes']} episodes per chore (full: {full['episodes']}), "
        f"{z['sim_episodes']} with closed-loop drives (full: {full['sim_episodes']})",
        f"{len(z['fig12'])} Fig. 12 seed (full: {len(full['fig12'])})",
    ]  # fmt: skip
    body = Report("")
    body.paragraph(
        "The paper reports no numbers for its experiments (ERRATA 03): every figure here is "
        "ours, on reconstructed worlds (data/service_robot: a 10 × 8 m apartment and a "
        "14 × 10 m nursing home at 0.05 m), with issue 14's targets beside them. Robot: "
        + "; ".join(f"{k} {v}" for k, v in ROBOT.items())
        + "."
    )
    summary: dict = {}
    summary["fig11"] = _fig11(body, out)
    summary["navigation"] = _navigation(body, z["trials"], ex, out, report)
    summary["local_minimum"] = _local_minimum(body, out)
    summary["localisation"] = _localisation(body, z["drives"], ex, report)
    summary["arm"] = _arm(body, z["ik"])
    summary["chores"] = _chores(body, z["episodes"], z["sim_episodes"], ex, report)
    summary["speech"] = _speech(body, z["utterances"])
    summary["fig12"] = _fig12(body, z["fig12"], ex, out)
    return Section("service_robot", TITLE, budget, reduced=reduced, body=body, summary=summary)

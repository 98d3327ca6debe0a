"""Paper 02's wind-blade inspection (Engemann et al.) top to bottom.

* :func:`plan`: Sec. 2.1-2.2: a map (a shipped hall, or the user's ROS map + zones YAML),
  the layered zone costmap, and A*, Dijkstra, A*_zone, Dijkstra_zone on one query or on a
  hall's ten start-goal tuples (with aMSE against the generated reference, Eq. 5);
* :func:`table`: Sec. 3.1's experiment, Tables 1-2 over the ten halls, with the peers;
* :func:`run`: Sec. 2.3-2.4 and 3.2, the mission: workspace analysis, Algorithm 3's
  segmentation and platform poses, then per stop navigation (A*_zone) and manipulation
  (RGB-D cloud, B-spline surface, surface-orthogonal waypoints, tour, IK program), run by
  the nested state machine.
"""

from __future__ import annotations

from typing import Any

from airis.core.executor import Executor, InProcessExecutor
from airis.core.system import Progress, no_progress
from airis.errors import InfeasibleError, InputError
from airis.inspection.evaluation import (
    HallJob,
    evaluate_hall,
    oracle_summary,
    peers_summary,
    table_1,
    table_2,
)
from airis.inspection.layers import build_costmap
from airis.inspection.metrics import amse
from airis.inspection.options import Options, PlanOptions, TableOptions
from airis.inspection.planners import Planners
from airis.inspection.result import PlanResult, Result, TableResult


def load_map(options: PlanOptions) -> tuple[Any, Any, Any]:
    """``(hall or None, occupancy grid, zones)`` of the options' map."""
    if options.map is not None:
        from airis.core.occupancy_grid import read_map
        from airis.inspection.zones import read_zones

        grid = read_map(options.map)
        return None, grid, read_zones(options.zones, grid)
    from airis.inspection.hall import load_hall

    hall = load_hall(options.hall)
    return hall, hall.grid, hall.zones


def plan(options: PlanOptions, progress: Progress | None = None,
         keep_potential: bool = False) -> PlanResult:  # fmt: skip
    """Sec. 2.1-2.2 on one query or a hall's tuples.

    Args:
        options: the map, the query and the planners.
        progress: ``progress(stage, done, total)``.
        keep_potential: keep each planner's potential map Φ of the (first) query for the
            figures.
    """
    from airis.inspection.reference import reference_path

    report = progress or no_progress
    hall, grid, zones = load_map(options)
    costmap = build_costmap(grid, zones, options.costmap)  # Sec. 2.1
    planners = Planners(costmap, options)
    if options.tuples:
        queries = [(t.group, t.start, t.goal) for t in hall.tuples]
    else:
        start, goal = options.start, options.goal
        if start is None:
            t = hall.tuples[0]
            start, goal = t.start, t.goal
        queries = [(None, start, goal)]
    for _, s, g in queries:  # every query checked before any search
        planners.cell(s, "start")
        planners.cell(g, "goal")
    rows = []
    potentials = {}
    total = len(queries) * len(options.planners)
    for k, (group, s, g) in enumerate(queries):
        ref = None
        if hall is not None and (options.tuples or options.start is None):
            ref = reference_path(hall.axes, s, g, traffic=options.traffic,
                                 guard_rail=options.costmap.guard_rail,
                                 resolution=grid.resolution)  # fmt: skip
        row: dict[str, Any] = {"start": [float(s[0]), float(s[1])],
                               "goal": [float(g[0]), float(g[1])], "planners": {}}  # fmt: skip
        if group is not None:
            row["group"] = group
        for j, name in enumerate(options.planners):
            r = planners.run(name, s, g, keep_potential=keep_potential and k == 0)  # Eq. 3-4
            entry = {"path": r.path_xy, "cost": round(r.search.cost, 6),
                     "potential": round(r.search.potential, 6),
                     "expanded_cells": int(r.search.expanded), "time_ms": round(r.time_ms, 3),
                     "length_m": round(r.length_m, 3)}  # fmt: skip
            if ref is not None:
                entry["amse_m2"] = round(amse(r.path_xy, ref), 5)  # Eq. 5
            row["planners"][name] = entry
            if r.search.potential_map is not None:
                potentials[name] = r.search.potential_map
            report("plan", k * len(options.planners) + j + 1, total)
        if ref is not None:
            row["reference"] = ref
        rows.append(row)
    return PlanResult(options, costmap, getattr(hall, "name", None), rows, potentials)


def table(
    options: TableOptions, executor: Executor | None = None, progress: Progress | None = None
) -> TableResult:
    """Sec. 3.1: every hall's tuples through the planners (one hall per sweep item)."""
    report = progress or no_progress
    ex = executor if executor is not None else InProcessExecutor()
    jobs = [HallJob(h, options.plan, options.peers, options.oracle) for h in options.halls]
    per_hall = ex.map(evaluate_hall, jobs,
                      on_progress=lambda done, total: report("halls", done, total))  # fmt: skip
    rows = [r for hall_rows in per_hall for r in hall_rows]
    names = options.plan.planners
    return TableResult(options, rows, table_1(rows, names), table_2(rows, names),
                       peers_summary(rows), oracle_summary(rows))  # fmt: skip


def run(
    options: Options, progress: Progress | None = None, executor: Executor | None = None
) -> Result:
    """Sec. 2.3-2.4 and 3.2: the inspection mission, run by the nested state machine.

    Args:
        options: the mesh (or cloud), standoff, spacing, workspace box, noise, tour.
        progress: ``progress(stage, done, total)``: one stage per stop.
        executor: unused (the stops run in order, as the platform drives them); taken for
            the system contract.
    """
    import numpy as np

    from airis.core.pointcloud import read_cloud, xyz
    from airis.core.raycast import RayCaster
    from airis.inspection.accuracy import waypoint_accuracy
    from airis.inspection.mission import MissionContext, build_machine
    from airis.inspection.mould import load_mesh
    from airis.inspection.program import Arm, Program, fk_errors
    from airis.inspection.workshop import build_workshop

    report = progress or no_progress
    mesh = load_mesh(options.mesh)  # the CAD model Ψ (Sec. 2.4's main input)
    cloud = None
    if options.cloud is not None:
        cloud = xyz(read_cloud(options.cloud), options.cloud)
        if len(cloud) == 0:
            raise InputError("the cloud has no points", options.cloud)
    arm = Arm(mount_xyz=options.mount_xyz, tool_offset_m=options.tool_offset_m)
    workshop = build_workshop(mesh.bounds)  # the floor the platform drives on
    costmap = build_costmap(workshop.grid, workshop.zones, options.plan.costmap)
    ctx = MissionContext(options, mesh, cloud, arm, workshop, Planners(costmap, options.plan),
                         np.random.default_rng(options.seed), caster=RayCaster(mesh))  # fmt: skip
    machine = build_machine(ctx)
    ud: dict[str, Any] = {"pose": (*workshop.dock, 0.0), "time_s": 0.0, "drive_m": 0.0,
                          "legs": []}  # fmt: skip

    def sink(line: str) -> None:
        if '"path": "main/manipulation"' in line and '"exit"' in line:
            report("stops", len(ud["stops"]), len(ud["segmentation"].subsegments))

    result = machine.run(ud, log=sink)
    if result.outcome != "succeeded":
        raise InfeasibleError(f"the mission aborted: {ud.get('error', 'a state failed')}")
    stops = ud["stops"]
    progs = [s["program"] for s in stops]
    program = Program(*(np.concatenate([getattr(p, f) for p in progs]) for f in
                        ("segment", "platform", "q", "positions", "quaternions")))  # fmt: skip
    z = np.concatenate([s["waypoint_set"].rotations[s["order"]][:, :, 2] for s in stops])
    acc = waypoint_accuracy(mesh, program.positions, z, options.standoff)
    pos_err, ang_err = fk_errors(program, arm)
    return Result(options, ud["analysis"], ud["segmentation"], stops, ud["legs"], program, acc,
                  pos_err, ang_err, float(ud["time_s"]), result.records, workshop,
                  result.outcome, mesh)  # fmt: skip

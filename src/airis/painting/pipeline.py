"""The whole paper-04 pipeline, from a mesh to a robot program (Wang et al., Secs. 2-6).

:func:`run` is the one way to run it (CLI, reproduce, benchmark and tests);
:func:`run_on_mesh` is the same on a mesh already in memory. Stages (each timed in
:attr:`Result.stage_s <airis.painting.result.Result>`):

1. region: faces of the mesh to paint (:func:`~airis.painting.mesh.select_faces`);
2. fill: surface points and outward normals (Sec. 2.2-2.3; ``fill`` is ``"linear"`` by
   default: the DFS centroid subdivision leaves the unfilled lines the paper shows in its
   Fig. 4a, up to ~66 mm wide on the car roof, which a 50 mm spray circle cannot cover);
3. compress: spacing d from the spray radius and coverage (Eq. 6, exact overlap by default)
   and voxel snapping (Eq. 7);
4. poses: target frames (Eq. 5) and their flange points (Eq. 27);
5. partition: the workspace cylinder (Eq. 13), the envelope rectangle and circle cover
   (Eqs. 28-30), the partition search and greedy zone assignment, the platform height
   (every flange point within the cylinder's height), and the platform-stop order by exact
   enumeration under ``metric`` (ERRATA 04: the paper's "Halton distance" is undefined);
6. tours: the spray sequence in each zone by ``solver`` (the paper's GA by default; OR-Tools
   and nearest-neighbour + 2-opt are run on the same zones for comparison when
   ``compare_solvers``); the zones' tours are independent and go through the executor;
7. ik: the analytic IK per zone at its stop, each solution closest to the previous joint
   vector; targets it cannot reach go to the SQP over the 6 joints and 3 platform axes
   (Eqs. 20-22, 5 mm and 5°), which may move the platform;
8. check: every program row put through Eq. 8 again (:func:`~airis.painting.nine_axis.fk`)
   against its target frame; the coverage of the region's sample points by the spray circles;
9. thickness: the film-thickness map of the program (beyond the paper,
   :mod:`airis.painting.deposition`).

Infeasibility (a region no platform stop reaches, a target neither the IK nor the SQP
reaches within tolerance) raises :class:`~airis.errors.InfeasibleError`; nothing is written.
"""

from __future__ import annotations

import logging
import time
from dataclasses import replace
from typing import NamedTuple

import numpy as np
import trimesh
from scipy.spatial import cKDTree

from airis.core.executor import Executor, InProcessExecutor
from airis.core.system import Progress, no_progress
from airis.errors import InfeasibleError
from airis.painting.coverage import compress, default_h_min
from airis.painting.deposition import thickness_map
from airis.painting.ik import ik_sequence
from airis.painting.mesh import load_mesh, select_faces
from airis.painting.nine_axis import fk, flange_positions, pose_error
from airis.painting.options import Options
from airis.painting.platform import envelope_rectangle, partition, stop_order
from airis.painting.poses import spray_frames
from airis.painting.result import Result
from airis.painting.sqp import sqp
from airis.painting.surface import fill_triangles
from airis.painting.tours import SOLVERS, TourSolver, make_solver
from airis.painting.workspace import (
    Cylinder,
    in_recommended,
    platform_height_range,
    workspace_cylinder,
)

log = logging.getLogger(__name__)

#: the stages, in order (the keys of ``Result.stage_s``)
STAGES = ("region", "fill", "compress", "poses", "partition", "tours", "ik", "check",
          "thickness")  # fmt: skip
#: Joint vector before the first target [rad] (elbow up, wrist down for a hanging arm).
Q_HOME = np.array([0.0, -np.pi / 2, np.pi / 2, -np.pi / 2, -np.pi / 2, 0.0])


def run(
    options: Options | None = None,
    progress: Progress | None = None,
    executor: Executor | None = None,
) -> Result:
    """Plan the painting of ``options.region`` of ``options.mesh`` (see module doc).

    Args:
        options: the run's options (default :class:`Options` (): the car roof).
        progress: ``progress(stage, done, total)``.
        executor: where the zones' tours run (default: in this process).

    Raises:
        InputError: an unreadable mesh, or a region that selects no faces.
        InfeasibleError: no platform stop reaches part of the region, or a target cannot be
            reached within 5 mm / 5° (reason ``"reach"``).
    """
    opt = Options() if options is None else options
    return run_on_mesh(load_mesh(opt.mesh), opt, progress, executor)


def run_on_mesh(
    mesh: trimesh.Trimesh,
    options: Options | None = None,
    progress: Progress | None = None,
    executor: Executor | None = None,
) -> Result:
    """:func:`run` on a mesh in memory (``options.mesh`` is only recorded)."""
    opt = Options() if options is None else options
    report = progress or no_progress
    stage_s: dict[str, float] = {}
    t_all = time.perf_counter()
    tic = t_all

    def lap(name: str) -> None:
        nonlocal tic
        now = time.perf_counter()
        stage_s[name] = now - tic
        tic = now
        k = STAGES.index(name) + 1
        report(STAGES[k] if k < len(STAGES) else name, k, len(STAGES))

    report(STAGES[0], 0, len(STAGES))
    # 1. the region to paint (Sec. 6.1)
    faces = select_faces(mesh, opt.region)
    lap("region")
    # 2. triangle filling and normals (Sec. 2.2-2.3, Eqs. 1-4)
    d = opt.spacing_mm()
    h_min = default_h_min(d) if opt.h_min is None else float(opt.h_min)
    sp = fill_triangles(mesh, faces, h_min, opt.fill)
    lap("fill")
    # 3. compression onto the Eq. 7 lattice at the Eq. 6 spacing
    comp = compress(sp.points, sp.normals, d)
    lap("compress")
    # 4. spray poses (Eq. 5) and their flange points (Eq. 27)
    frames = spray_frames(comp.points, comp.normals)
    flange = flange_positions(frames)
    lap("poses")
    # 5. workspace cylinder (Eq. 13), partition (Eqs. 28-30) and platform-stop order
    cyl = workspace_cylinder(opt.reach)
    t_z = platform_height(flange, cyl)
    _check_heights(flange, cyl, t_z, opt.platform_margin)
    part = partition(
        flange,
        cyl.radius,
        lambda pts, stop: in_recommended(pts, cyl, stop),
        # reachable: within the cylinder radius plus the SQP's platform travel
        in_reach=lambda pts, stop: (
            np.hypot(pts[:, 0] - stop[0], pts[:, 1] - stop[1]) <= cyl.radius + opt.platform_margin
        ),
        stop_z=t_z,
        step=opt.partition_step,
        rectangle=envelope_rectangle(comp.points[:, :2]),  # the region's envelope (Fig. 15)
    )
    order = [int(z) for z in stop_order(part.stops[:, :2], metric=opt.metric).order]
    lap("partition")
    # 6. the spray order in each zone (Sec. 5.2: the GA; the others for comparison)
    zones = {z: np.flatnonzero(part.zone_of_point == z) for z in order}
    tours, zone_tours = _zone_tours(opt, comp.points, zones, executor, report)
    lap("tours")
    # 7. joints per target: analytic IK (Sec. 4.1), else the SQP (Sec. 4.2, Eqs. 20-22)
    program, n_sqp = _program(opt, order, part.stops, zone_tours, frames, comp)
    lap("ik")
    # 8. every row through Eq. 8 again; coverage of the region's samples
    T = fk(program[:, 1:4], program[:, 4:10])
    err = pose_error(T, frames[program_index(program, comp.points)])
    gap = float(cKDTree(program[:, 10:13]).query(sp.points)[0].max())
    lap("check")
    # 9. film thickness of the program (beyond the paper)
    th = thickness_map(program[:, 10:13], program[:, 13:16], sp.points, sp.normals, opt.radius,
                       model=opt.deposition)  # fmt: skip
    lap("thickness")
    return Result(
        program=program,
        surface_points=len(sp.points),
        compressed_points=len(comp.points),
        spacing=float(d),
        stops=part.stops,
        platform_order=order,
        tour_length_mm=tours,
        max_position_error_mm=float(np.max(err.position_mm)),
        max_axis_error_deg=float(np.max(err.axis_deg)),
        sqp_targets=n_sqp,
        coverage_gap_mm=gap,
        thickness={"mean": th.mean, "min": th.min, "max": th.max, "cv": th.cv},
        stage_s=stage_s,
        runtime_s=time.perf_counter() - t_all,
        options=opt,
        samples=sp.points,
        thickness_values=th.values,
        zone_tours=zone_tours,
        region_faces=len(faces),
        partition=part,
        cylinder_radius=cyl.radius,
    )


def _zone_tours(
    opt: Options,
    points: np.ndarray,
    zones: dict[int, np.ndarray],
    executor: Executor | None,
    report: Progress,
) -> tuple[dict[str, float], dict[int, np.ndarray]]:
    """Every solver's tour of every zone (one executor task each): the total path length
    per solver [mm] and the driving solver's tour per zone (indices into ``points``)."""
    names = list(SOLVERS) if opt.compare_solvers else [opt.solver]
    ga = replace(opt.ga, generations=opt.ga_generations or opt.ga.generations)
    tasks = []
    for name in names:
        solver = make_solver(name, ga)
        for z, idx in zones.items():
            budget = opt.ga_budget_s(len(idx)) if name == "ga" else opt.ortools_time_s
            tasks.append(ZoneTask(solver, points[idx], budget, opt.seed + z))
    ex = InProcessExecutor() if executor is None else executor
    orders = ex.map(solve_zone, tasks, chunksize=1,
                    on_progress=lambda done, total: report("tours", done, total))  # fmt: skip
    lengths: dict[str, float] = {}
    zone_tours: dict[int, np.ndarray] = {}
    it = iter(orders)
    for name in names:
        total = 0.0
        for z, idx in zones.items():
            tour = idx[next(it)]
            total += _path_length(points[tour])
            if name == opt.solver:
                zone_tours[z] = tour
        lengths[name] = total
    return lengths, zone_tours


class ZoneTask(NamedTuple):
    """One zone for one solver (an executor item: picklable).

    Attributes:
        solver: the solver family with its options.
        points: (N, 3) the zone's targets [mm].
        budget: time budget [s] (None: the solver's own stop).
        seed: the solver's seed.
    """

    solver: TourSolver
    points: np.ndarray
    budget: float | None
    seed: int


def solve_zone(task: ZoneTask) -> np.ndarray:
    """The visiting order of one zone's points (a zone of fewer than 3 keeps its order)."""
    if len(task.points) < 3:
        return np.arange(len(task.points))
    return task.solver(task.points, time_limit_s=task.budget, seed=task.seed).order


def _path_length(pts: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum()) if len(pts) > 1 else 0.0


def _program(opt: Options, order, stops, zone_tours, frames, comp) -> tuple[np.ndarray, int]:
    """The program rows (zone, platform, q, target, normal) in execution order, and how
    many targets the SQP solved."""
    rows, q_prev, n_sqp = [], Q_HOME.copy(), 0
    for z in order:
        tour = zone_tours[z]
        stop = stops[z]
        seq = ik_sequence(frames[tour], stop, q_prev)
        bounds = np.column_stack([stop - opt.platform_margin, stop + opt.platform_margin])
        for i, k in enumerate(tour):
            plat, q = stop, seq.q[i]
            if not seq.reachable[i]:
                res = sqp(frames[k], stop, q_prev, bounds, options=opt.sqp)
                if not res.success:
                    p = comp.points[k]
                    raise InfeasibleError(
                        f"target {k} at ({p[0]:.0f}, {p[1]:.0f}, {p[2]:.0f}) mm cannot be "
                        f"reached within {opt.sqp.position_tol_mm:g} mm / "
                        f"{opt.sqp.axis_tol_deg:g} deg from zone {z} (IK and SQP failed)",
                        reason="reach",
                    )
                plat, q = res.platform, res.q
                n_sqp += 1
            q_prev = q
            rows.append(np.r_[z, plat, q, comp.points[k], comp.normals[k]])
    return np.array(rows), n_sqp


def platform_height(flange: np.ndarray, cylinder: Cylinder) -> float:
    """The platform height t_z [mm] that puts the most flange points within the cylinder's
    height (a sliding window over their sorted heights; the midpoint of the feasible t_z
    range of the best window). The paper paints a flat roof at one height; points outside
    the window are non-recommended and go to the SQP, which may move the platform in z."""
    z = np.sort(flange[:, 2])
    span = cylinder.height - 1e-6
    upper = np.searchsorted(z, z + span, side="right")
    best = int(np.argmax(upper - np.arange(len(z))))
    window = flange[(flange[:, 2] >= z[best]) & (flange[:, 2] <= z[best] + span)]
    lo, hi = platform_height_range(window, cylinder)
    return 0.5 * (lo + hi)


def _check_heights(flange: np.ndarray, cylinder: Cylinder, t_z: float, margin: float) -> None:
    """Raise when some flange points fit the cylinder's height at no platform height within
    ``t_z ± margin`` (the SQP's platform bounds): no stop can reach them."""
    lo0, hi0 = platform_height_range(np.zeros((1, 3)), cylinder)  # t_z range of a point at z=0
    lo, hi = lo0 + flange[:, 2], hi0 + flange[:, 2]  # the same range shifts with the point
    bad = (hi < t_z - margin) | (lo > t_z + margin)
    if bad.any():
        raise InfeasibleError(
            f"a region no platform position can reach: {int(bad.sum())} of {len(flange)} "
            f"targets need a platform height outside {t_z - margin:.0f}..{t_z + margin:.0f} mm "
            f"(the region spans {np.ptp(flange[:, 2]):.0f} mm of flange heights; the cylinder "
            f"{cylinder.height:.0f} mm)",
            reason="reach",
        )


def program_index(program: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """Index of each program row's target among ``targets`` (exact coordinates)."""
    tree = cKDTree(targets)
    dist, idx = tree.query(program[:, 10:13])
    if np.any(dist > 1e-9):
        raise ValueError("program rows whose target is not among the targets")
    return idx

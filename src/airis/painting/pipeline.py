"""The whole paper-04 pipeline, from a mesh to a robot program (Wang et al., Secs. 2-6).

Stages (each timed in :attr:`PaintResult.stage_s`):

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
   ``compare_solvers``);
7. ik: the analytic IK per zone at its stop, each solution closest to the previous joint
   vector; targets it cannot reach go to the SQP over the 6 joints and 3 platform axes
   (Eqs. 20-22, 5 mm and 5°), which may move the platform;
8. check: every program row put through Eq. 8 again (:func:`~airis.painting.kinematics.fk`)
   against its target frame; the coverage of the region's sample points by the spray circles;
9. thickness: the film-thickness map of the program (beyond the paper,
   :mod:`airis.painting.deposition`).

Infeasibility (a region no platform stop reaches, a target neither the IK nor the SQP
reaches within tolerance) raises :class:`~airis.errors.InfeasibleError`; nothing is written.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Literal

import numpy as np
from scipy.spatial import cKDTree

from airis.errors import InfeasibleError, InputError
from airis.painting import kinematics as kin
from airis.painting.coverage import compress, default_h_min, spacing
from airis.painting.deposition import thickness_map
from airis.painting.mesh import DEFAULT_ROOF, RegionSpec, select_faces
from airis.painting.platform import envelope_rectangle, partition, stop_order
from airis.painting.poses import spray_frames
from airis.painting.surface import fill_triangles
from airis.painting.tsp import GAOptions, ga_tsp, nn_2opt_tsp, ortools_tsp
from airis.painting.workspace import in_recommended, platform_height_range, workspace_cylinder

log = logging.getLogger(__name__)

Solver = Literal["ga", "ortools", "2opt"]
#: Program CSV columns (issue 5), one row per spray pose in execution order [mm, rad].
PROGRAM_COLUMNS = ("zone", "platform_x", "platform_y", "platform_z", "q1", "q2", "q3", "q4",
                   "q5", "q6", "target_x", "target_y", "target_z", "normal_x", "normal_y",
                   "normal_z")  # fmt: skip
#: Joint vector before the first target [rad] (elbow up, wrist down for a hanging arm).
Q_HOME = np.array([0.0, -np.pi / 2, np.pi / 2, -np.pi / 2, -np.pi / 2, 0.0])


@dataclass(frozen=True)
class PaintOptions:
    """Options of the pipeline (paper values where it gives them).

    Attributes:
        radius: spray circle radius r [mm] (Sec. 6: 50).
        coverage: required overlap p (Sec. 6: 0.4).
        formula: Eq. 6 as ``"exact"`` (ERRATA 04, default) or ``"printed"``.
        fill: ``"linear"`` (default, see module doc) or ``"dfs"``.
        h_min: minimum altitude of the subdivision [mm] (None: ``default_h_min(d)``).
        solver: the tour that drives the program: ``"ga"``, ``"ortools"`` or ``"2opt"``.
        compare_solvers: also run the other two solvers on the same zones.
        ga: options of the GA (its ``time_limit_s`` is replaced per zone, see below).
        ga_seconds_per_1000: the GA's time budget per zone, per 1000 targets [s] (at least
            1 s; 2 s puts the car roof's zones within 1.6 % of LKH-3).
        ortools_time_s: OR-Tools time limit per zone [s].
        metric: distance of the platform-stop order.
        partition_step: grid step of the partition search [mm].
        reach: UR5 reach for the workspace cylinder [mm] (Eq. 13: 850).
        platform_margin: SQP platform bounds around a zone's stop [mm] per axis.
        deposition: footprint model of the thickness map.
    """

    radius: float = 50.0
    coverage: float = 0.4
    formula: Literal["exact", "printed"] = "exact"
    fill: Literal["linear", "dfs"] = "linear"
    h_min: float | None = None
    solver: Solver = "ga"
    compare_solvers: bool = True
    ga: GAOptions = field(default_factory=GAOptions)
    ga_seconds_per_1000: float = 2.0
    ortools_time_s: float = 2.0
    metric: Literal["euclidean", "manhattan", "chebyshev"] = "euclidean"
    partition_step: float = 40.0
    reach: float = 850.0
    platform_margin: float = 400.0
    deposition: Literal["gaussian", "beta"] = "gaussian"

    def __post_init__(self) -> None:
        if not (self.radius > 0 and np.isfinite(self.radius)):
            raise InputError(f"--radius must be positive [mm], got {self.radius}")
        if not (0 <= self.coverage < 1):
            raise InputError(f"--coverage must be in [0, 1), got {self.coverage}")
        if self.solver not in ("ga", "ortools", "2opt"):
            raise InputError(f"--solver must be ga, ortools or 2opt, got {self.solver!r}")


@dataclass
class PaintResult:
    """Outcome of :func:`paint` (arrays in program order; mm and rad).

    Attributes:
        program: (M, 16) rows of :data:`PROGRAM_COLUMNS`.
        surface_points: number of filled surface points; compressed_points: targets M.
        spacing: d from Eq. 6 [mm].
        stops: platform stops (K, 3) [mm] in their original numbering; platform_order: the
            visiting order (indices into stops).
        tour_length_mm: total spray-path length per solver [mm].
        max_position_error_mm, max_axis_error_deg: Eq. 8 check of the program.
        sqp_targets: rows solved by the SQP (platform moved off its stop).
        coverage_gap_mm: largest distance of a region sample to its nearest target.
        thickness: mean, min, max, cv of the film-thickness map.
        stage_s: time per stage [s]; runtime_s: total [s].
    """

    program: np.ndarray
    surface_points: int
    compressed_points: int
    spacing: float
    stops: np.ndarray
    platform_order: list[int]
    tour_length_mm: dict[str, float]
    max_position_error_mm: float
    max_axis_error_deg: float
    sqp_targets: int
    coverage_gap_mm: float
    thickness: dict[str, float]
    stage_s: dict[str, float]
    runtime_s: float
    samples: np.ndarray = field(repr=False, default_factory=lambda: np.empty((0, 3)))
    thickness_values: np.ndarray = field(repr=False, default_factory=lambda: np.empty(0))
    zone_tours: dict[int, np.ndarray] = field(repr=False, default_factory=dict)
    region_faces: int = 0
    partition: object = field(repr=False, default=None)

    def summary(self) -> dict:
        """The JSON result (keys named by issue 5, plus more)."""
        return {
            "surface_points": self.surface_points,
            "compressed_points": self.compressed_points,
            "spacing_mm": self.spacing,
            "region_faces": self.region_faces,
            "zones": self.stops.tolist(),
            "platform_order": [int(i) for i in self.platform_order],
            "max_position_error_mm": self.max_position_error_mm,
            "max_axis_error_deg": self.max_axis_error_deg,
            "sqp_targets": self.sqp_targets,
            "tour_length_mm": self.tour_length_mm,
            "coverage_gap_mm": self.coverage_gap_mm,
            "thickness": self.thickness,
            "stage_s": self.stage_s,
            "runtime_s": self.runtime_s,
        }


def _tour(solver: str, pts: np.ndarray, opt: PaintOptions, seed: int) -> np.ndarray:
    if len(pts) < 3:
        return np.arange(len(pts))
    if solver == "ga":
        budget = max(1.0, opt.ga_seconds_per_1000 * len(pts) / 1000)
        ga = replace(opt.ga, time_limit_s=budget)
        return ga_tsp(pts, ga, np.random.default_rng(seed)).order
    if solver == "ortools":
        return ortools_tsp(pts, opt.ortools_time_s).order
    return nn_2opt_tsp(pts).order


def _path_length(pts: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum()) if len(pts) > 1 else 0.0


def paint(
    mesh,
    region: RegionSpec = DEFAULT_ROOF,
    options: PaintOptions | None = None,
    *,
    on_stage: Callable[[str], None] | None = None,
) -> PaintResult:
    """Run the pipeline on ``mesh`` (see module doc).

    Raises:
        InputError: the region selects no faces.
        InfeasibleError: no platform stop reaches part of the region, or a target cannot be
            reached within 5 mm / 5° (reason ``"reach"``).
    """
    opt = options or PaintOptions()
    stage_s: dict[str, float] = {}
    t_all = time.perf_counter()
    tic = t_all

    def lap(name: str) -> None:
        nonlocal tic
        now = time.perf_counter()
        stage_s[name] = now - tic
        tic = now
        if on_stage is not None:
            on_stage(name)

    faces = select_faces(mesh, region)
    lap("region")
    d = spacing(opt.radius, opt.coverage, opt.formula)
    h_min = default_h_min(d) if opt.h_min is None else float(opt.h_min)
    sp = fill_triangles(mesh, faces, h_min, opt.fill)
    lap("fill")
    comp = compress(sp.points, sp.normals, d)
    lap("compress")
    frames = spray_frames(comp.points, comp.normals)
    flange = kin.flange_positions(frames)
    lap("poses")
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
    order = stop_order(part.stops[:, :2], metric=opt.metric).order
    lap("partition")
    tours: dict[str, float] = {}
    solvers = ["ga", "ortools", "2opt"] if opt.compare_solvers else [opt.solver]
    zone_tours: dict[int, np.ndarray] = {}
    for s in solvers:
        total = 0.0
        for z in order:
            idx = np.flatnonzero(part.zone_of_point == z)
            tour = idx[_tour(s, comp.points[idx], opt, opt.ga.seed + int(z))]
            total += _path_length(comp.points[tour])
            if s == opt.solver:
                zone_tours[int(z)] = tour
        tours[s] = total
    lap("tours")
    rows, q_prev, n_sqp = [], Q_HOME.copy(), 0
    for z in order:
        tour = zone_tours[int(z)]
        stop = part.stops[z]
        seq = kin.ik_sequence(frames[tour], stop, q_prev)
        bounds = np.column_stack([stop - opt.platform_margin, stop + opt.platform_margin])
        for i, k in enumerate(tour):
            plat, q = stop, seq.q[i]
            if not seq.reachable[i]:
                res = kin.sqp(frames[k], stop, q_prev, bounds)
                if not res.success:
                    p = comp.points[k]
                    raise InfeasibleError(
                        f"target {k} at ({p[0]:.0f}, {p[1]:.0f}, {p[2]:.0f}) mm cannot be "
                        f"reached within 5 mm / 5 deg from zone {z} (IK and SQP failed)",
                        reason="reach",
                    )
                plat, q = res.platform, res.q
                n_sqp += 1
            q_prev = q
            rows.append(np.r_[z, plat, q, comp.points[k], comp.normals[k]])
    program = np.array(rows)
    lap("ik")
    T = kin.fk(program[:, 1:4], program[:, 4:10])
    err = kin.pose_error(T, frames[program_index(program, comp.points)])
    gap = float(cKDTree(program[:, 10:13]).query(sp.points)[0].max())
    lap("check")
    th = thickness_map(program[:, 10:13], program[:, 13:16], sp.points, sp.normals, opt.radius,
                       model=opt.deposition)  # fmt: skip
    lap("thickness")
    return PaintResult(
        program=program,
        surface_points=len(sp.points),
        compressed_points=len(comp.points),
        spacing=float(d),
        stops=part.stops,
        platform_order=[int(i) for i in order],
        tour_length_mm=tours,
        max_position_error_mm=float(np.max(err.position_mm)),
        max_axis_error_deg=float(np.max(err.axis_deg)),
        sqp_targets=n_sqp,
        coverage_gap_mm=gap,
        thickness={"mean": th.mean, "min": th.min, "max": th.max, "cv": th.cv},
        stage_s=stage_s,
        runtime_s=time.perf_counter() - t_all,
        samples=sp.points,
        thickness_values=th.values,
        zone_tours=zone_tours,
        region_faces=len(faces),
        partition=part,
    )


def platform_height(flange: np.ndarray, cylinder) -> float:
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


def _check_heights(flange: np.ndarray, cylinder, t_z: float, margin: float) -> None:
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


def write_program(result: PaintResult, path: str | Path) -> Path:
    """The program CSV (header :data:`PROGRAM_COLUMNS`), written atomically."""
    from airis.core.results import atomic_write

    path = Path(path)
    with atomic_write(path) as fh:
        fh.write(",".join(PROGRAM_COLUMNS) + "\n")
        for row in result.program:
            fh.write(f"{int(row[0])}," + ",".join(f"{v:.10g}" for v in row[1:]) + "\n")
    return path

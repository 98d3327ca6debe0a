"""The figures of one method's run (issue 11, "CLI and output"): the paper's closure error
(Eq. 10; "RTE" is the start-to-end distance, ERRATA 05), ATE and RPE against the ground
truth (as ``evo_ape -a`` / ``evo_rpe --delta 1 --delta_unit m``), and the map's
completeness and accuracy against the simulated scene.

* ``map_completeness``: the fraction of the scene's horizontal surfaces (floor, ceiling,
  steps: |n_z| > 0.9) within :data:`COMPLETENESS_RADIUS` of the true path and not hidden
  inside a solid that have a map point within :data:`COMPLETENESS_TOLERANCE`, with the
  map moved by the trajectory's SE(3) alignment (Figs. 7-9: the top and ground
  information the vertical lidar adds);
* ``map_error_p95``: the 95th percentile of the aligned map points' distance to the
  static scene.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from airis.core.geometry import pose_matrices
from airis.core.trajectory_metrics import ate, closure, rpe
from airis.errors import InputError
from airis.slam.estimate import Estimate
from airis.slam.sensor_log import SensorLog

__all__ = ["COMPLETENESS_RADIUS", "COMPLETENESS_TOLERANCE", "evaluate", "surface_samples"]

#: horizontal surfaces farther than this from the true path are not counted [m]
COMPLETENESS_RADIUS = 5.0
#: a surface sample counts as mapped with a map point this close [m]
COMPLETENESS_TOLERANCE = 0.10
#: surface samples per m² of the completeness measure
SAMPLES_PER_M2 = 25.0
#: the RPE's distance step [m]
RPE_DELTA_M = 1.0


def surface_samples(scene, path_xyz: np.ndarray, seed: int = 0) -> np.ndarray:
    """Points on the scene's visible horizontal surfaces near the path (completeness)."""
    import trimesh
    from scipy.spatial import cKDTree

    mesh: trimesh.Trimesh = scene.static_mesh()
    nz = np.abs(mesh.face_normals[:, 2])
    faces = np.flatnonzero(nz > 0.9)
    if faces.size == 0:
        return np.zeros((0, 3))
    sub = mesh.submesh([faces], append=True)
    n = int(min(max(sub.area * SAMPLES_PER_M2, 1), 2_000_000))
    pts, fi = trimesh.sample.sample_surface(sub, n, seed=seed)
    normals = sub.face_normals[fi]
    # near the path (horizontal distance) and not inside another solid
    tree = cKDTree(path_xyz[:, :2])
    d, _ = tree.query(pts[:, :2], k=1)
    keep = d <= COMPLETENESS_RADIUS
    pts, normals = pts[keep], normals[keep]
    if len(pts):
        hidden = scene.inside_solid(pts + 0.01 * normals)
        pts = pts[~hidden]
    return np.asarray(pts, dtype=float)


def _map_figures(est: Estimate, log: SensorLog, align: np.ndarray) -> dict[str, float | None]:
    from scipy.spatial import cKDTree

    scene = log.scene
    if scene is None or len(est.map_xyz) == 0 or log.groundtruth is None:
        return {"map_completeness": None, "map_error_p95": None}
    pts = est.map_xyz @ align[:3, :3].T + align[:3, 3]
    err = scene.distance(pts, None)
    samples = surface_samples(scene, log.groundtruth.positions)
    if len(samples) == 0:
        complete = None
    else:
        d, _ = cKDTree(pts).query(samples, k=1, distance_upper_bound=COMPLETENESS_TOLERANCE)
        complete = float(np.mean(np.isfinite(d)))
    return {"map_completeness": complete, "map_error_p95": float(np.percentile(err, 95))}


def _origin_aligned(est: Estimate, gt) -> object:
    """``est`` moved so that its first pose is the ground truth's at that stamp."""
    from airis.core.trajectory_metrics import interpolate

    g = interpolate(gt, est.stamps[:1])
    T_gt = pose_matrices(g.positions, g.quaternions)[0]
    A = T_gt @ np.linalg.inv(est.poses[0])
    moved = Estimate(est.method, est.stamps, A @ est.poses, est.ms_per_scan)
    return moved.trajectory()


def evaluate(est: Estimate, log: SensorLog, fail_ate_fraction: float = 0.05) -> dict[str, Any]:
    """The JSON figures of ``est`` (``methods.<name>`` of ``airis slam run --json``)."""
    traj = est.trajectory()
    x_o, y_o, z_o, rte = closure(traj)
    times = np.asarray(est.ms_per_scan, dtype=float)
    duration = float(est.stamps[-1] - est.stamps[0]) + 0.1 if len(est.stamps) else 0.0
    out: dict[str, Any] = {
        "rte": rte, "x_o": x_o, "y_o": y_o, "z_o": z_o,
        "ate_rmse": None, "ate_z_rmse": None, "rpe_trans_m": None, "rpe_rot_deg": None,
        "map_completeness": None, "map_error_p95": None,
        "processing_s": est.processing_s,
        "realtime_factor": duration / est.processing_s if est.processing_s > 0 else None,
        "ms_per_scan": {"median": float(np.median(times)) if times.size else None,
                        "p95": float(np.percentile(times, 95)) if times.size else None},
        "stage_ms": dict(est.stage_ms),
        "failed": bool(est.failed), "fail_reason": est.fail_reason,
    }  # fmt: skip
    gt = log.groundtruth
    a = None
    if gt is not None:
        try:
            a = ate(traj, gt, align="se3")
        except InputError:  # too short or straight to align (a standstill): by the origin
            a = ate(_origin_aligned(est, gt), gt, align="none")
        out["ate_rmse"] = a.rmse
        out["ate_z_rmse"] = a.z_rmse
        try:
            r = rpe(traj, gt, delta=RPE_DELTA_M)
            out["rpe_trans_m"] = r.trans_rmse
            out["rpe_rot_deg"] = r.rot_rmse_deg
        except InputError:  # less than 1 m of path: no RPE pair
            pass
        if est.enu:
            out["ate_enu_rmse"] = ate(traj, gt, align="none").rmse
        out.update(_map_figures(est, log, a.alignment))
        dist = log.distance
        if not est.failed and dist > 0 and a.rmse > fail_ate_fraction * dist:
            out["failed"] = True
            out["fail_reason"] = (f"ATE {a.rmse:.2f} m > {100 * fail_ate_fraction:g} % of the "
                                  f"{dist:.1f} m travelled")  # fmt: skip
    for k, v in list(out.items()):
        if isinstance(v, float) and not math.isfinite(v):
            out[k] = None
    out.update({f"info_{k}": v for k, v in est.info.items()})
    return out

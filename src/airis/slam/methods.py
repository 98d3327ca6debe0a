"""The methods of ``airis slam run``, by name: HSDLIO and its ablations
(:mod:`airis.slam.lio`) and the KISS-ICP peer (:mod:`airis.slam.kiss_baseline`) on L1
alone (``kiss_icp``) or on the fused cloud (``kiss_icp_dual``: L2 moved into L1 by Eq. 5,
its point times shifted by its stamp's offset). KISS-ICP's map is its voxel map at the end
(points within its max range of the last pose), 0.1 m voxels."""

from __future__ import annotations

import time

import numpy as np

from airis.core.pointcloud import voxel_downsample
from airis.slam.estimate import Estimate
from airis.slam.kiss_baseline import run_kiss_icp
from airis.slam.lio import VARIANTS, run_lio
from airis.slam.options import Options
from airis.slam.sensor_log import SensorLog
from airis.slam.sync import synchronize

__all__ = ["run_method"]

#: KISS-ICP's local-map voxel [m]: its default rule (max range / 100 = 1 m) is made for
#: cars; 0.5 m suits a walking backpack indoors and outdoors (checked on every scene)
KISS_VOXEL = 0.5


def _xyz(points: np.ndarray) -> np.ndarray:
    return np.stack([points["x"], points["y"], points["z"]], axis=1).astype(np.float64)


def _run_kiss(log: SensorLog, method: str) -> Estimate:
    dual = method == "kiss_icp_dual" and log.sweeps2 and log.extrinsics.T_L1_L2 is not None
    started = time.perf_counter()
    sweeps = []
    if dual:
        T12 = log.extrinsics.T_L1_L2
        pairs, _ = synchronize([s.stamp for s in log.sweeps1], [s.stamp for s in log.sweeps2])
    for i, s1 in enumerate(log.sweeps1):
        pts, times = _xyz(s1.points), s1.points["time"].astype(np.float64)
        if dual and pairs[i][1] is not None:
            s2 = log.sweeps2[pairs[i][1]]
            p2 = _xyz(s2.points) @ T12[:3, :3].T + T12[:3, 3]
            pts = np.vstack([pts, p2])
            times = np.concatenate([times, s2.points["time"] + (s2.stamp - s1.stamp)])
        sweeps.append((s1.stamp, pts, times))
    res = run_kiss_icp(sweeps, voxel_size=KISS_VOXEL)
    processing = time.perf_counter() - started
    map_xyz = np.zeros((0, 3)) if res.map_xyz is None else voxel_downsample(res.map_xyz, 0.1)
    return Estimate(method=method, stamps=res.stamps, poses=res.poses,
                    ms_per_scan=np.asarray(res.ms_per_scan), processing_s=processing,
                    stage_ms={"registration": float(np.mean(res.ms_per_scan))},
                    map_xyz=map_xyz)  # fmt: skip


def run_method(log: SensorLog, method: str, options: Options) -> Estimate:
    """Run one method on ``log``."""
    if method in VARIANTS:
        return run_lio(log, method, options)
    return _run_kiss(log, method)

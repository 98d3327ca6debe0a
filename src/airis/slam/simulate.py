"""The dual-lidar backpack simulator of paper 05's experiments (issue 11, item 2): a scene
(:mod:`airis.core.scene`), a C² spline through L1's trajectory, two skewed VLP-16 sweeps
per 100 ms (:mod:`airis.core.lidar`, Embree ray casting), a 200 Hz IMU on the lever arm of
Eq. 7 (:mod:`airis.core.imu`) and a 5 Hz GPS (:mod:`airis.core.gnss`).

L2 is mounted by Eq. 5-6 (θ = −77.94° about y, H = (−0.177, 0, −0.213) m), its sweeps
stamped :attr:`SimOptions.lidar2_delay` (37 ms) after L1's; every sweep's message arrives
5-40 ms after the sweep ends (the bag's log time; the synchronisation of Sec. 3.3.2 uses
the stamps only). Each sweep has its own seeded generator, so the sweeps can be ray cast
on any executor with the same result. The paper's data are private
(ERRATA 05): every experiment runs on these scenes.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from airis.core.executor import Executor, InProcessExecutor, worker_cache
from airis.core.gnss import GnssModel, simulate_gnss
from airis.core.imu import ImuModel, simulate_imu
from airis.core.lidar import LidarModel, Sweep, simulate_sweep
from airis.core.pointcloud import write_pcd
from airis.core.pose_spline import PoseSpline
from airis.core.raycast import RayCaster
from airis.core.results import atomic_write
from airis.core.scene import Scene, load_scene
from airis.core.system import Progress, no_progress, write_run_dir
from airis.core.trajectory import PoseTrajectory, write_tum
from airis.errors import InputError
from airis.slam.extrinsics import Extrinsics, read_extrinsics
from airis.slam.options import SimOptions
from airis.slam.sensor_log import SensorLog, write_log_bag

__all__ = ["GROUNDTRUTH_HZ", "SimResult", "simulate", "simulate_log"]

#: rate of the written ground truth [Hz]
GROUNDTRUTH_HZ = 100.0


def _sweep_stamps(t0: float, t1: float, period: float, delay: float) -> np.ndarray:
    """Stamps of sweeps that end inside [t0, t1]."""
    n = int(np.floor((t1 - t0 - delay - period) / period + 1e-9)) + 1
    return t0 + delay + period * np.arange(max(n, 0))


@dataclass(frozen=True)
class _Context:
    """What every sweep of one simulation needs (built once per process)."""

    scene: Scene
    spline: PoseSpline
    caster: RayCaster
    ext: Extrinsics
    lidar: LidarModel


def _build_context(options: SimOptions, scene: Scene | None = None) -> _Context:
    sc = scene if scene is not None else load_scene(options.scene)
    if options.extrinsics is not None:
        ext = replace(read_extrinsics(options.extrinsics), origin_lla=sc.origin_lla)
    else:
        ext = Extrinsics.paper(options.x_imu, origin_lla=sc.origin_lla)
    return _Context(sc, PoseSpline(sc.trajectory), RayCaster(sc), ext, LidarModel())


def _context(options: SimOptions) -> _Context:
    return worker_cache(("slam-simulation", options), lambda: _build_context(options))


def _sweep(options: SimOptions, item: tuple[int, float, int]) -> Sweep:
    """:func:`_sweep_local` in a worker, with the worker's cached context."""
    return _sweep_local(_context(options), options, item)


def simulate_log(
    options: SimOptions,
    progress: Progress | None = None,
    scene: Scene | None = None,
    executor: Executor | None = None,
) -> tuple[SensorLog, dict[str, float]]:
    """Simulate one run; returns the log and the simulator's timing figures.

    Args:
        options: the simulation's options.
        progress: ``progress(stage, done, total)``; stages ``scene``, ``lidar``, ``imu``.
        scene: an already loaded scene instead of ``options.scene`` (in this process).
        executor: where the sweeps are ray cast (default: in this process); the log is
            the same for every executor.

    Raises:
        InputError: an unknown scene, a malformed scene file, a trajectory through a solid,
            or a duration too short for one sweep.
    """
    report = progress or no_progress
    report("scene", 0, 1)
    ctx = _build_context(options, scene) if scene is not None else _context(options)
    sc, spline, ext, lidar = ctx.scene, ctx.spline, ctx.ext, ctx.lidar
    t0, t_end = float(spline.t0), float(spline.t1)
    if options.duration is not None:
        t_end = min(t_end, t0 + options.duration)
    period = 1.0 / lidar.rate_hz
    stamps1 = _sweep_stamps(t0, t_end, period, 0.0)
    stamps2 = (_sweep_stamps(t0, t_end, period, options.lidar2_delay)
               if ext.T_L1_L2 is not None else np.zeros(0))  # fmt: skip
    if len(stamps1) < 2:
        raise InputError(f"too short for two lidar sweeps ({t_end - t0:.3f} s)", param="duration")
    rng = np.random.default_rng(options.seed)
    _rng_lidar, rng_imu, rng_gps, rng_arrival = rng.spawn(4)
    items = [(k, float(s), 1) for k, s in enumerate(stamps1)]
    items += [(k, float(s), 2) for k, s in enumerate(stamps2)]
    n_total = len(items)
    report("lidar", 0, n_total)
    started = time.perf_counter()
    if scene is not None or executor is None:
        ex: Executor = InProcessExecutor()
        job = partial(_sweep_local, ctx, options)
    else:
        ex, job = executor, partial(_sweep, options)
    sweeps = ex.map(job, items, on_progress=lambda done, total: report("lidar", done, total))
    sweeps1 = sweeps[: len(stamps1)]
    sweeps2 = sweeps[len(stamps1) :]
    rays = n_total * lidar.rings * lidar.columns
    lidar_s = time.perf_counter() - started

    # message arrival: 5-40 ms after the end of the sweep (the bag's order)
    def arrive(sw: Sweep) -> Sweep:
        delay = rng_arrival.uniform(options.arrival_min, options.arrival_max)
        return sw.with_arrival(float(sw.stamp + period + delay))

    sweeps1 = [arrive(s) for s in sweeps1]
    sweeps2 = [arrive(s) for s in sweeps2]
    report("imu", 0, 1)
    imu, _truth = simulate_imu(spline, ext.T_L1_I, t0, t_end, ImuModel(), rng_imu,
                               noise=options.noise)  # fmt: skip
    gnss = None
    if sc.origin_lla is not None:
        gnss = simulate_gnss(spline, t0, t_end, sc.origin_lla, GnssModel(), rng_gps,
                             antenna=ext.gps_xyz, noise=options.noise)  # fmt: skip
    t_gt = t0 + np.arange(int(np.floor((t_end - t0) * GROUNDTRUTH_HZ + 1e-9)) + 1) / GROUNDTRUTH_HZ
    R, p = spline.pose(t_gt)
    from airis.core.geometry import matrix_to_quat

    gt = PoseTrajectory(t_gt, p, matrix_to_quat(R), name="groundtruth")
    elapsed = time.perf_counter() - started
    report("imu", 1, 1)
    log = SensorLog(sc.name, sweeps1, sweeps2, imu, gnss, ext, gt, sc)
    sim_duration = t_end - t0
    timing = {"rays_per_s": rays / lidar_s if lidar_s > 0 else 0.0,
              "realtime_factor": sim_duration / elapsed if elapsed > 0 else 0.0,
              "simulate_s": elapsed}  # fmt: skip
    return log, timing


def _sweep_local(ctx: _Context, options: SimOptions, item: tuple[int, float, int]) -> Sweep:
    """Sweep ``k`` of lidar ``which`` (1, 2) at ``stamp``; its own seeded generator, so the
    result does not depend on where or in which order the sweeps run."""
    k, stamp, which = item
    rng = np.random.default_rng([options.seed, which, k])
    topic = ctx.ext.topics.lidar1 if which == 1 else ctx.ext.topics.lidar2
    body = None if which == 1 else ctx.ext.T_L1_L2
    return simulate_sweep(ctx.caster, ctx.spline.matrices, float(stamp), ctx.lidar, rng, topic,
                          T_body_lidar=body, noise=options.noise)  # fmt: skip


@dataclass
class SimResult:
    """``airis slam simulate``'s result: the log and what ``--json`` prints."""

    options: SimOptions
    log: SensorLog
    timing: dict[str, float] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        log = self.log
        return {
            "scene": log.name,
            "duration_s": round(log.duration + 0.1, 6),
            "distance_m": log.distance,
            "scans": len(log.sweeps1),
            "scans_lidar2": len(log.sweeps2),
            "imu_samples": len(log.imu.t),
            "gps_fixes": 0 if log.gnss is None else len(log.gnss.t),
            "seed": self.options.seed,
            "rays_per_s": self.timing.get("rays_per_s", 0.0),
            "realtime_factor": self.timing.get("realtime_factor", 0.0),
            "simulate_s": self.timing.get("simulate_s", 0.0),
        }

    def write(self, run_dir: str | Path) -> list[Path]:
        """``bag/`` (rosbag2 MCAP), ``groundtruth.tum``, ``extrinsics.yaml``, and every
        ``pcd_every``-th raw sweep of each lidar as PCD (``pcd/index.csv``), plus
        ``config.json`` and ``result.json``."""
        log, every = self.log, self.options.pcd_every

        def artifacts(stage: Path) -> list[Path]:
            out = [write_log_bag(log, stage / "bag")]
            if log.groundtruth is not None:
                write_tum(log.groundtruth, stage / "groundtruth.tum")
                out.append(stage / "groundtruth.tum")
            out.append(log.extrinsics.write(stage / "extrinsics.yaml"))
            if every > 0:
                pcd = stage / "pcd"
                pcd.mkdir()
                rows = ["file,topic,stamp"]
                for tag, sweeps in (("l1", log.sweeps1), ("l2", log.sweeps2)):
                    for k, sw in enumerate(sweeps):
                        if k % every:
                            continue
                        name = f"{tag}_{k:06d}.pcd"
                        write_pcd(pcd / name, sw.points)
                        rows.append(f"{name},{sw.topic},{sw.stamp:.9f}")
                with atomic_write(pcd / "index.csv") as f:
                    f.write("\n".join(rows) + "\n")
                out.append(pcd / "index.csv")
            return out

        return write_run_dir(run_dir, config=self.options, result=self.to_json(),
                             artifacts=artifacts)  # fmt: skip


def simulate(
    options: SimOptions, progress: Progress | None = None, executor: Executor | None = None
) -> SimResult:
    """``airis slam simulate``: one simulated run of the rig through a scene."""
    log, timing = simulate_log(options, progress, executor=executor)
    return SimResult(options, log, timing)

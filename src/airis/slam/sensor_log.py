"""One recorded (or simulated) run of the dual-lidar rig: both lidars' sweeps, the IMU, the
GPS, the extrinsics and, where known, the ground truth.

:func:`read_log` reads a user's bag (rosbag2 MCAP/sqlite3 or ROS 1, through
:mod:`airis.core.bag`); :func:`write_log_bag` writes the simulator's. The topics are the
rig's (``/lidar_201/points``, ``/lidar_202/points``, ``/imu/data``, ``/gps/fix`` by
default); header stamps are sweep start times on the trajectory's clock, the bag's log
times the messages' arrival.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from airis.core.bag import read_bag, write_bag
from airis.core.gnss import GnssFixes
from airis.core.imu import ImuData
from airis.core.lidar import Sweep
from airis.core.trajectory import PoseTrajectory, read_tum
from airis.errors import InputError
from airis.slam.extrinsics import Extrinsics, read_extrinsics
from airis.slam.options import Topics

__all__ = ["SensorLog", "read_log", "write_log_bag"]


@dataclass
class SensorLog:
    """The inputs of one SLAM run.

    Attributes:
        name: the scene's or the bag's name.
        sweeps1: L1's sweeps in stamp order.
        sweeps2: L2's sweeps in stamp order (empty on a single-lidar rig).
        imu: the IMU samples.
        gnss: the GPS fixes (``None``: no GPS).
        extrinsics: the rig.
        groundtruth: L1's true poses (``None``: unknown).
        scene: the simulated scene (``None`` for a bag): map metrics need it.
    """

    name: str
    sweeps1: list[Sweep]
    sweeps2: list[Sweep]
    imu: ImuData
    gnss: GnssFixes | None
    extrinsics: Extrinsics
    groundtruth: PoseTrajectory | None = None
    scene: object | None = None

    @property
    def duration(self) -> float:
        """From the first L1 stamp to the last one [s]."""
        if not self.sweeps1:
            return 0.0
        return float(self.sweeps1[-1].stamp - self.sweeps1[0].stamp)

    @property
    def distance(self) -> float:
        """The ground truth's path length over the sweeps' span [m] (0 when unknown)."""
        gt = self.groundtruth
        if gt is None or not self.sweeps1:
            return 0.0
        t0, t1 = self.sweeps1[0].stamp, self.sweeps1[-1].stamp
        keep = (gt.t >= t0 - 1e-9) & (gt.t <= t1 + 1e-9)
        p = gt.positions[keep]
        return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum()) if len(p) > 1 else 0.0


def _extrinsics_for(bag: Path, path: str | None, topics: Topics | None) -> Extrinsics:
    if path is not None:
        ext = read_extrinsics(path)
    else:
        ext = Extrinsics.paper()
        for folder in (bag if bag.is_dir() else bag.parent, bag.parent):
            f = folder / "extrinsics.yaml"
            if f.is_file():
                ext = read_extrinsics(f)
                break
    return ext if topics is None else ext.with_topics(topics)


def read_log(
    bag: str | Path,
    *,
    extrinsics: str | None = None,
    topics: Topics | None = None,
    groundtruth: str | None = None,
    duration: float | None = None,
) -> SensorLog:
    """A user's bag as a :class:`SensorLog`.

    Args:
        bag: a rosbag2 folder (MCAP or sqlite3) or a ROS 1 ``.bag``.
        extrinsics: the extrinsics YAML; default ``extrinsics.yaml`` beside the bag (or in
            its parent folder), else the paper's rig.
        topics: the topics; default the extrinsics file's (else the simulator's).
        groundtruth: a TUM file of L1's true poses.
        duration: keep only the first ``duration`` s after the first L1 sweep.

    Raises:
        InputError: a missing or malformed bag, a topic not in it (the message lists the
            bag's topics), a cloud without x/y/z, IMU stamps not increasing.
    """
    bag = Path(bag)
    if not bag.exists():
        raise InputError("bag not found", bag)
    ext = _extrinsics_for(bag, extrinsics, topics)
    t = ext.topics
    want = {"lidar1": t.lidar1, "imu": t.imu}
    optional = {}
    if ext.T_L1_L2 is not None:
        optional["lidar2"] = t.lidar2
    optional["gps"] = t.gps
    data = read_bag(bag, required=want, optional=optional)
    sweeps1 = data.sweeps(t.lidar1)
    if not sweeps1:
        raise InputError(f"{t.lidar1}: no point clouds in the bag", bag)
    sweeps2 = data.sweeps(t.lidar2) if t.lidar2 in data.clouds else []
    if not sweeps2:
        ext = Extrinsics(None, ext.T_L1_I, ext.gps_xyz, ext.origin_lla, ext.topics, ext.frame)
    imu = data.imu[t.imu]
    gnss = data.gnss.get(t.gps)
    if gnss is not None and len(gnss.t) == 0:
        gnss = None
    gt = read_tum(groundtruth) if groundtruth is not None else None
    log = SensorLog(str(bag), sweeps1, sweeps2, imu, gnss, ext, gt)
    return truncate(log, duration) if duration is not None else log


def truncate(log: SensorLog, duration: float) -> SensorLog:
    """The first ``duration`` s of ``log`` after its first L1 stamp."""
    if not log.sweeps1:
        return log
    end = log.sweeps1[0].stamp + duration
    s1 = [s for s in log.sweeps1 if s.stamp <= end + 1e-9]
    s2 = [s for s in log.sweeps2 if s.stamp <= end + 0.1]
    imu = log.imu
    k = imu.t <= end + 0.25
    imu = ImuData(imu.t[k], imu.acc[k], imu.gyro[k])
    gnss = log.gnss
    if gnss is not None:
        g = gnss.t <= end + 1e-9
        gnss = GnssFixes(gnss.t[g], gnss.lla[g], gnss.var_enu[g])
    return SensorLog(log.name, s1, s2, imu, gnss, log.extrinsics, log.groundtruth, log.scene)


def write_log_bag(log: SensorLog, folder: str | Path) -> Path:
    """The log as a rosbag2 (MCAP) folder: both lidars, the IMU and the GPS on the rig's
    topics, header stamps = sweep stamps, log times = arrival times."""
    t = log.extrinsics.topics
    clouds = {t.lidar1: [(s.stamp, s.arrival, s.points, "lidar_201") for s in log.sweeps1]}
    if log.sweeps2:
        clouds[t.lidar2] = [(s.stamp, s.arrival, s.points, "lidar_202") for s in log.sweeps2]
    imu = {t.imu: (log.imu.t, log.imu.acc, log.imu.gyro, "imu")}
    gnss = {}
    if log.gnss is not None:
        gnss[t.gps] = (log.gnss.t, log.gnss.lla, log.gnss.var_enu, "gps")
    write_bag(folder, clouds=clouds, imu=imu, gnss=gnss)
    return Path(folder)

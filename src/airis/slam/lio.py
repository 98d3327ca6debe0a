"""HSDLIO's odometry loop (paper 05, Sec. 3, Fig. 2) and its two ablations.

Per synchronised pair (Sec. 3.3.2) at L1's stamp t_k:

1. the IMU samples up to the end of both sweeps go into the smoother's buffer; the newest
   optimized state, propagated by Eq. 2, predicts L1's pose at t_k and its motion during
   the sweeps (the state "used as the next state of the IMU ... applied to deskewing",
   Sec. 3.4.2);
2. both sweeps are deskewed to L1's frame at t_k; L2 is fused into L1 by Eq. 5;
3. each lidar's own 16 × 1800 range image gives ground, segments and curvature features
   (Sec. 2.2, Eq. 4);
4. scan-to-map registration of the fused features on the voxel map of recent keyframes,
   started at the IMU prediction, with degeneracy detection (degenerate directions left
   to the IMU);
5. the registered pose enters the fixed-lag smoother (Eq. 8-9) as the lidar factor; with
   GPS, fixes become factors only when the position covariance exceeds the fix's
   (Sec. 3.2), or go through the UKF (``--gps ukf``);
6. a keyframe every 0.5 m / 0.2 rad extends the map.

Beyond the paper: a zero-velocity factor on every scan whose IMU samples show a standstill
(:attr:`~airis.slam.options.EstimatorOptions.zero_velocity_updates`). Without it the
accelerometer bias along a featureless corridor is unobservable and the IMU carries the
registration's degenerate direction with that bias.

``single`` is the same loop on L1 alone (the LIO-SAM role); ``lidar_only`` uses L1 alone
and no IMU (the LeGO-LOAM role): a constant-velocity prediction as the registration's
start, no deskew (LeGO-LOAM deskews with the IMU only), and the registration result as
the pose. A method whose registration finds too few
correspondences or jumps implausibly far from its prediction has lost tracking: it is
marked failed and carries on from its prediction (no sweep is skipped).
"""

from __future__ import annotations

import time
from collections import defaultdict
from dataclasses import dataclass

import numpy as np

from airis.core.gnss import lla_to_enu
from airis.core.pointcloud import voxel_downsample
from airis.slam.deskew import deskew
from airis.slam.estimate import Estimate
from airis.slam.features import FeatureOptions, extract
from airis.slam.gps_fusion import EnuAligner, GpsGate
from airis.slam.gps_ukf import GpsUkf
from airis.slam.imu_propagation import initial_alignment
from airis.slam.local_map import LocalMap, MapOptions
from airis.slam.options import Options
from airis.slam.registration import RegistrationOptions, register
from airis.slam.sensor_log import SensorLog
from airis.slam.smoother import FixedLagSmoother
from airis.slam.sync import synchronize

__all__ = ["LioConfig", "run_lio"]

#: voxel of the output map (``_map.pcd``, completeness) [m]
MAP_VOXEL = 0.1
#: fewest correspondences of a tracked scan
MIN_CORRESPONDENCES = 30
#: registration farther than this from the prediction is a lost track [m]
MAX_JUMP_M = 1.0
#: standstill test over the last STILL_WINDOW_S before a scan (about one step): every axis'
#: std of the specific force [m/s²] and of the rate [rad/s] below these, and the two halves'
#: mean specific force within STILL_ACC_DRIFT (a start or stop changes it) -- the
#: simulator's IMU noise alone gives ~0.3 and ~0.03; walking adds ~0.9 on z and the sway
STILL_WINDOW_S = 0.6
STILL_ACC_STD = 0.42
STILL_GYRO_STD = 0.045
STILL_ACC_DRIFT = 0.15
#: re-solve the ENU alignment from all fixes after this many new ones (10 s at 5 Hz)
GPS_REFINE_FIXES = 50
#: the zero-velocity update's sigma [m/s]
ZUPT_SIGMA = 0.01


@dataclass(frozen=True)
class LioConfig:
    """Which sensors a variant uses."""

    use_l2: bool
    use_imu: bool


VARIANTS = {
    "hsdlio": LioConfig(use_l2=True, use_imu=True),
    "single": LioConfig(use_l2=False, use_imu=True),
    "lidar_only": LioConfig(use_l2=False, use_imu=False),
}


def _inv(T: np.ndarray) -> np.ndarray:
    Ti = np.eye(4)
    Ti[:3, :3] = T[:3, :3].T
    Ti[:3, 3] = -T[:3, :3].T @ T[:3, 3]
    return Ti


def _xyz(points: np.ndarray) -> np.ndarray:
    return np.stack([points["x"], points["y"], points["z"]], axis=1).astype(np.float64)


def _transform(T: np.ndarray, p: np.ndarray) -> np.ndarray:
    return p @ T[:3, :3].T + T[:3, 3]


class _Timer:
    def __init__(self) -> None:
        self.total: dict[str, float] = defaultdict(float)
        self._t = 0.0

    def start(self) -> None:
        self._t = time.perf_counter()

    def lap(self, stage: str) -> None:
        now = time.perf_counter()
        self.total[stage] += now - self._t
        self._t = now


def run_lio(log: SensorLog, method: str, options: Options) -> Estimate:
    """Run ``hsdlio``, ``single`` or ``lidar_only`` on ``log``."""
    cfg = VARIANTS[method]
    est_opts = options.estimator
    ext = log.extrinsics
    use_l2 = cfg.use_l2 and ext.T_L1_L2 is not None and bool(log.sweeps2)
    T12 = ext.T_L1_L2 if use_l2 else None
    feat_opts = FeatureOptions(
        segment_theta_deg=est_opts.segment_theta_deg,
        min_cluster=est_opts.min_cluster,
        curvature=est_opts.curvature,
        subimages=est_opts.subimages,
        edge_threshold=est_opts.edge_threshold,
    )
    R_up2 = None if T12 is None else T12[:3, :3]
    local_map = LocalMap(MapOptions(keyframe_distance=est_opts.keyframe_distance,
                                    keyframe_angle=est_opts.keyframe_angle))  # fmt: skip
    reg_opts = RegistrationOptions(degeneracy_threshold=est_opts.degeneracy_threshold)
    stamps1 = np.array([s.stamp for s in log.sweeps1])
    if use_l2:
        pairs, _ = synchronize(stamps1, np.array([s.stamp for s in log.sweeps2]))
    else:
        pairs = [(i, None) for i in range(len(stamps1))]
    imu = log.imu
    smoother = None
    n_imu_fed = 0
    gps_mode = options.gps if log.gnss is not None and cfg.use_imu else "off"
    gps = _Gps(log, gps_mode, est_opts.gps_min_distance) if gps_mode != "off" else None
    timer = _Timer()
    started = time.perf_counter()
    poses = np.zeros((len(pairs), 4, 4))
    ms = np.zeros(len(pairs))
    map_clouds: list[tuple[np.ndarray, np.ndarray]] = []
    info = defaultdict(float)
    failed, reason = False, None
    T_prev = T_prev2 = None

    def feed_imu(t_until: float) -> None:
        nonlocal n_imu_fed
        k = int(np.searchsorted(imu.t, t_until, side="right"))
        if k > n_imu_fed:
            smoother.add_imu(imu.t[n_imu_fed:k], imu.acc[n_imu_fed:k], imu.gyro[n_imu_fed:k])
            n_imu_fed = k

    for n, (i, j) in enumerate(pairs):
        t_scan = time.perf_counter()
        timer.start()
        s1 = log.sweeps1[i]
        s2 = log.sweeps2[j] if (use_l2 and j is not None) else None
        tref = float(s1.stamp)
        t_last = tref + (float(s1.points["time"].max()) if len(s1.points) else 0.0)
        if s2 is not None and len(s2.points):
            t_last = max(t_last, float(s2.stamp) + float(s2.points["time"].max()))
        # 1. prediction and motion during the sweeps
        if cfg.use_imu:
            if smoother is None:
                al = initial_alignment(imu, min(2.0, max(imu.t[-1] - imu.t[0], 0.05)))
                T0 = np.eye(4)
                T0[:3, :3] = al.R_W_I @ ext.T_L1_I[:3, :3].T
                smoother = FixedLagSmoother(ext.T_L1_I, window_s=est_opts.window_s,
                                            map_tilt_sigma=est_opts.map_tilt_sigma)  # fmt: skip
                n_imu_fed = int(np.searchsorted(imu.t, tref, side="right"))
                smoother.initialize(tref, T0, bias=np.concatenate([np.zeros(3), al.bg]))
                info["static_start"] = float(al.is_static)
            feed_imu(t_last + 0.005)
            T_pred_w = smoother.predict(tref)[0] if n else smoother.latest.T_W_L1
            T_pred = _inv(smoother.map_frame) @ T_pred_w  # in the map's frame
            T_pred_inv = _inv(T_pred_w)

            def rel(times: np.ndarray, _Ti=T_pred_inv, _s=smoother) -> np.ndarray:
                return _Ti @ _s.motion(times)
        else:
            if T_prev is None:
                T_pred = np.eye(4)
            else:
                T_pred = T_prev @ (np.eye(4) if T_prev2 is None else _inv(T_prev2) @ T_prev)
            rel = None  # no IMU, no deskew (LeGO-LOAM's)

        timer.lap("predict")
        # 2. deskew to L1 at tref (each sweep in its own frame at tref)
        p1 = s1.points
        if cfg.use_imu:
            d1 = deskew(p1, tref + p1["time"].astype(np.float64), rel)
        else:
            d1 = _xyz(p1)
        d2 = None
        if s2 is not None and len(s2.points):
            p2 = s2.points
            T21 = _inv(T12)

            def rel2(times: np.ndarray, _r=rel, _T21=T21) -> np.ndarray:
                return _T21 @ _r(times) @ T12

            d2 = deskew(p2, float(s2.stamp) + p2["time"].astype(np.float64), rel2)
        timer.lap("deskew")
        # 3. features per lidar on its own range image, then L2's into L1 (Eq. 5)
        f1 = extract(p1, feat_opts, xyz=d1)
        edges, planes, normals = f1.edges, f1.planes, f1.plane_normals
        if d2 is not None:
            f2 = extract(s2.points, feat_opts, xyz=d2, R_up=R_up2)
            if est_opts.lidar2_edges:
                edges = np.vstack([edges, _transform(T12, f2.edges)])
            planes = np.vstack([planes, _transform(T12, f2.planes)])
            normals = np.vstack([normals, f2.plane_normals @ T12[:3, :3].T])
        timer.lap("features")
        # 4. scan-to-map from the prediction
        if n == 0:
            T = T_pred
            reg = None
        else:
            view = local_map.build(T_pred)
            reg = register(edges, planes, view, T_pred, reg_opts, plane_normals=normals)
            T = reg.T
            lost = (reg.n_edge + reg.n_plane < MIN_CORRESPONDENCES
                    or np.linalg.norm(T[:3, 3] - T_pred[:3, 3]) > MAX_JUMP_M)  # fmt: skip
            if reg.degenerate:
                info["degenerate_scans"] += 1
            if lost:
                if not failed:
                    failed, reason = True, f"tracking lost at t = {tref - stamps1[0]:.1f} s"
                T = T_pred
        T_map = _orthonormal(T)
        timer.lap("registration")
        # 5. the smoother (and GPS)
        if cfg.use_imu and n > 0:
            still = (ZUPT_SIGMA if est_opts.zero_velocity_updates
                     and _standstill(imu, tref - STILL_WINDOW_S, tref) else None)  # fmt: skip
            if still is not None:
                info["zero_velocity_scans"] += 1
            if reg is not None and not failed:
                info_m = reg.information
                st = smoother.add_scan(tref, T, information=_floor_information(info_m),
                                       zero_velocity=still)  # fmt: skip
            else:
                st = smoother.add_scan(tref, T, sigma=[0.1] * 3 + [1.0] * 3, zero_velocity=still)
            if st.reset:
                info["smoother_resets"] += 1
            T = st.T_W_L1
            if gps is not None:
                moved = gps.step(tref, st, smoother, info)
                if moved is not None:  # now in ENU: the trajectory so far moves with it (the
                    T = smoother.latest.T_W_L1  # map keeps its frame; M moved)
                    poses[:n] = moved @ poses[:n]
        timer.lap("smoother")
        # 6. keyframes (in the map's frame)
        if n == 0 or local_map.is_keyframe(T_map):
            local_map.add_keyframe(tref, T_map, edges, planes)
            full = d1 if d2 is None else np.vstack([d1, _transform(T12, d2)])
            map_clouds.append((T_map, voxel_downsample(full, MAP_VOXEL).astype(np.float32)))
            info["keyframes"] += 1
        timer.lap("map")
        T = _orthonormal(T)
        poses[n] = T
        T_prev2, T_prev = T_prev, T_map
        ms[n] = 1e3 * (time.perf_counter() - t_scan)
    processing = time.perf_counter() - started
    M = smoother.map_frame if smoother is not None else np.eye(4)  # the map into the world
    world = [_transform(M @ Tk, c.astype(np.float64)) for Tk, c in map_clouds]
    map_xyz = voxel_downsample(np.vstack(world), MAP_VOXEL) if world else np.zeros((0, 3))
    stage_ms = {k: 1e3 * v / max(len(pairs), 1) for k, v in timer.total.items()}
    return Estimate(method=method, stamps=stamps1[[i for i, _ in pairs]], poses=poses,
                    ms_per_scan=ms, stage_ms=stage_ms, map_xyz=map_xyz,
                    processing_s=processing, failed=failed, fail_reason=reason,
                    info=dict(info), enu=gps is not None and gps.aligned)  # fmt: skip


class _Gps:
    """GPS in the loop (Sec. 3.2): the fixes anchor the smoother's gravity-aligned frame in
    ENU (yaw and translation by weighted least squares, once the walk spans
    ``min_distance``, refined every :data:`GPS_REFINE_FIXES` fixes from all fixes so far);
    then, in ``factor`` mode, a fix becomes a factor only when the position covariance
    exceeds the fix's; in ``ukf`` mode a UKF fuses the odometry increments with every fix
    and its corrected position goes back to the smoother as a position prior."""

    def __init__(self, log: SensorLog, mode: str, min_distance: float):
        ext = log.extrinsics
        g = log.gnss
        origin = ext.origin_lla or tuple(float(v) for v in g.lla[0])
        self.t, self.var = g.t, g.var_enu
        self.enu = lla_to_enu(g.lla, origin)
        self.mode = mode
        self.next = 0
        self.aligner = EnuAligner(min_distance)
        self.gate = GpsGate(axes="all")
        self.aligned = False
        #: the current T_enu_local (identity until aligned)
        self.T = np.eye(4)
        self._since = 0
        self.ukf: GpsUkf | None = None
        self._last_p: np.ndarray | None = None

    def step(self, t: float, st, smoother: FixedLagSmoother, info) -> np.ndarray | None:
        """Consume the fixes up to ``t``; returns the frame change when the frame moved."""
        p, v = st.T_W_L1[:3, 3], st.v_W
        T_inv = np.linalg.inv(self.T)
        while self.next < len(self.t) and self.t[self.next] <= t:
            k = self.next
            self.next += 1
            # every pair in the original local frame, for the (re)alignment
            p_fix = p + v * (self.t[k] - t)
            self.aligner.add(T_inv[:3, :3] @ p_fix + T_inv[:3, 3], self.enu[k], self.var[k])
            self._since += 1
            if not self.aligned:
                continue
            if self.mode == "factor":
                if self.gate.accept(smoother.position_covariance(), self.var[k]):
                    smoother.add_gps(self.t[k], self.enu[k], self.var[k])
                    info["gps_factors"] += 1
            else:
                self.ukf.update_gps(self.enu[k], self.var[k])
                info["gps_ukf_updates"] += 1
        if self.aligner.ready and (not self.aligned or self._since >= GPS_REFINE_FIXES):
            sol = self.aligner.solve()
            if sol is not None:
                self._since = 0
                moved = sol.T_enu_local @ np.linalg.inv(self.T)
                self.T = sol.T_enu_local
                smoother.transform_world(moved)
                if not self.aligned:
                    info["gps_aligned_at_s"] = float(t)
                info["gps_align_rms_m"] = float(sol.rms)
                info["gps_realignments"] += 1
                self.aligned = True
                if self.mode == "ukf":
                    p0 = smoother.latest.T_W_L1[:3, 3]
                    self.ukf = GpsUkf(p0, smoother.latest.v_W, sigma_p0=0.1)
                    self._last_p = p0.copy()
                return moved
        if self.mode == "ukf" and self.ukf is not None:
            self.ukf.predict_increment(p - self._last_p, Q=np.full(3, 1e-4))
            self._last_p = p.copy()
            prior, cov = self.ukf.position_prior()
            smoother.add_gps(t, prior, cov)
        return None


def _standstill(imu, t0: float, t1: float) -> bool:
    """Whether the IMU samples of ``(t0, t1]`` show the rig standing still."""
    k0, k1 = np.searchsorted(imu.t, [t0, t1], side="right")
    if k1 - k0 < 10:
        return False
    a, w = imu.acc[k0:k1], imu.gyro[k0:k1]
    half = (k1 - k0) // 2
    drift = np.abs(a[:half].mean(axis=0) - a[half:].mean(axis=0)).max()
    return bool(a.std(axis=0).max() < STILL_ACC_STD and w.std(axis=0).max() < STILL_GYRO_STD
                and drift < STILL_ACC_DRIFT)  # fmt: skip


def _orthonormal(T: np.ndarray) -> np.ndarray:
    """``T`` with its rotation projected onto SO(3) (round-off must not compound)."""
    u, _, vt = np.linalg.svd(T[:3, :3])
    out = T.copy()
    out[:3, :3] = u @ vt
    return out


def _floor_information(info: np.ndarray) -> np.ndarray:
    """The registration's information with a small floor (a well-posed prior factor)."""
    return info + np.eye(6) * 1e-6

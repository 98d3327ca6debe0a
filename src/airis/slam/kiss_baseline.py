"""The peer baseline: KISS-ICP (Vizzo et al. 2023) on the same sweeps, with its own deskew.

``kiss_icp`` runs the horizontal lidar L1 alone; ``kiss_icp_dual`` runs the fused cloud (the
caller transforms L2 into L1 by the extrinsic, Eq. 5, and shifts its point times by the
synchronization offset). Registration, the adaptive threshold and the voxel-hash local map are
``kiss_icp.kiss_icp.KissICP`` (package ``kiss-icp`` 1.3) unchanged.

Deskew. KISS-ICP 1.3 deskews with its constant-velocity model: the last frame-to-frame motion
``delta = exp(omega)`` and ``p_ref = exp((s - 1) * omega) p`` with ``s`` the point time
normalised by the cloud's own min/max time, i.e. to the frame at the *end* of the sweep (checked
against the compiled preprocessor in the tests). That normalisation assumes a cloud spans
exactly one frame period; a fused cloud spans period + offset (0.137 s), which would
over-stretch the correction. We therefore apply the same model ourselves with
``s = t / period`` (reference: the end of the L1 sweep, ``stamp + period``) and hand KISS-ICP
the deskewed cloud with its own deskew off; for a cloud spanning one period this is KISS-ICP's
internal deskew (a test checks it to 1e-9). The end reference matters: deskewing to the sweep
start makes the velocity feedback marginally unstable (pose error x_k = -(x_{k-1} - x_{k-2})/2
has a root at -1, and the run oscillates), the end reference gives roots of modulus 0.71.
Every pose is then reported at its stamp: ``T(stamp_k) = T(end_k) exp(-omega_k)``.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from scipy.spatial.transform import Rotation

from airis.errors import InputError

__all__ = ["KissResult", "run_kiss_icp", "se3_exp_apply", "se3_log"]


class KissResult(NamedTuple):
    """Output of :func:`run_kiss_icp`: one pose per input sweep."""

    stamps: np.ndarray  # (K,) [s]
    poses: np.ndarray  # (K, 4, 4) T_world_L1 at each stamp
    ms_per_scan: list[float]  # wall time of deskew + registration per sweep [ms]
    map_xyz: np.ndarray | None = None  # (M, 3) KISS-ICP's voxel map at the end, world frame


def _skew_apply(w: np.ndarray, x: np.ndarray) -> np.ndarray:
    return np.cross(w, x)


def se3_log(T: np.ndarray) -> np.ndarray:
    """SE(3) logarithm ``(omega, v)`` (6,) of one 4x4 pose (rotation vector first)."""
    w = Rotation.from_matrix(T[:3, :3]).as_rotvec()
    th = float(np.linalg.norm(w))
    t = T[:3, 3]
    if th < 1e-9:
        return np.r_[w, t - 0.5 * np.cross(w, t)]
    W = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
    c = (1.0 - th / 2.0 * np.sin(th) / (1.0 - np.cos(th))) / th**2
    Vinv = np.eye(3) - 0.5 * W + c * (W @ W)
    return np.r_[w, Vinv @ t]


def se3_exp_apply(xi: np.ndarray, s: np.ndarray, points: np.ndarray) -> np.ndarray:
    """``exp(s_n * xi) @ p_n`` for every point n (vectorized SE(3) exponential).

    Args:
        xi: (6,) twist (omega, v).
        s: (N,) scale of the twist per point.
        points: (N, 3).
    """
    w = s[:, None] * xi[:3]
    v = s[:, None] * xi[3:]
    th = np.linalg.norm(w, axis=1)
    small = th < 1e-6
    th_safe = np.where(small, 1.0, th)
    a = np.where(small, 0.5 - th**2 / 24.0, (1.0 - np.cos(th_safe)) / th_safe**2)
    b = np.where(small, 1.0 / 6.0 - th**2 / 120.0, (th_safe - np.sin(th_safe)) / th_safe**3)
    wv = _skew_apply(w, v)
    trans = v + a[:, None] * wv + b[:, None] * _skew_apply(w, wv)
    return Rotation.from_rotvec(w).apply(points) + trans


def run_kiss_icp(
    sweeps: Sequence[tuple[float, np.ndarray, np.ndarray | None]],
    *,
    deskew: bool = True,
    period: float | None = None,
    max_range: float = 100.0,
    min_range: float = 0.4,
    voxel_size: float | None = None,
    max_points_per_voxel: int = 20,
    initial_threshold: float = 2.0,
    min_motion_th: float = 0.1,
    max_num_iterations: int = 500,
    convergence_criterion: float = 1e-4,
    max_num_threads: int = 0,
    T_world_start: np.ndarray | None = None,
) -> KissResult:
    """Run KISS-ICP over a sequence of sweeps.

    Args:
        sweeps: ``(stamp [s], points (N, 3) in L1's frame, times (N,) [s] after the stamp
            or None)`` in stamp order.
        deskew: apply KISS-ICP's constant-velocity deskew (needs ``times``).
        period: sweep period [s]; default the median stamp difference (0.1 s at 10 Hz).
        max_range, min_range: range gate [m] (KISS ``data.max_range`` / ``data.min_range``).
        voxel_size: local-map voxel [m]; None is KISS-ICP's rule ``max_range / 100``.
        max_points_per_voxel, initial_threshold, min_motion_th, max_num_iterations,
            convergence_criterion, max_num_threads: KISS-ICP's settings of the same names.
        T_world_start: pose of L1 at the first stamp in the world (default identity).

    Returns:
        :class:`KissResult` with ``poses[k] = T_world_L1(stamps[k])``.
    """
    from kiss_icp.config import KISSConfig
    from kiss_icp.config.config import (
        AdaptiveThresholdConfig,
        DataConfig,
        MappingConfig,
        RegistrationConfig,
    )
    from kiss_icp.kiss_icp import KissICP

    if len(sweeps) == 0:
        raise InputError("no sweeps to run kiss-icp on", param="sweeps")
    if not (0.0 <= min_range < max_range):
        raise InputError("need 0 <= min_range < max_range", param="min_range")
    stamps = np.array([float(s[0]) for s in sweeps])
    if stamps.size > 1 and np.any(np.diff(stamps) <= 0):
        raise InputError("sweep stamps must be strictly increasing", param="sweeps")
    if period is None:
        period = float(np.median(np.diff(stamps))) if stamps.size > 1 else 0.1
    if not period > 0:
        raise InputError("period must be > 0", param="period")
    vs = float(max_range / 100.0) if voxel_size is None else float(voxel_size)
    if not vs > 0:
        raise InputError("voxel_size must be > 0", param="voxel_size")
    config = KISSConfig(
        data=DataConfig(max_range=max_range, min_range=min_range, deskew=False),
        mapping=MappingConfig(voxel_size=vs, max_points_per_voxel=max_points_per_voxel),
        registration=RegistrationConfig(
            max_num_iterations=max_num_iterations,
            convergence_criterion=convergence_criterion,
            max_num_threads=max_num_threads,
        ),
        adaptive_threshold=AdaptiveThresholdConfig(
            initial_threshold=initial_threshold, min_motion_th=min_motion_th
        ),
    )
    odom = KissICP(config)
    T0 = np.eye(4) if T_world_start is None else np.asarray(T_world_start, dtype=np.float64)
    ends = np.empty((stamps.size, 4, 4))  # KISS poses: L1 at stamp + period
    poses = np.empty((stamps.size, 4, 4))
    ms: list[float] = []
    empty_t = np.zeros(0)
    for k, (_, pts, times) in enumerate(sweeps):
        p = np.ascontiguousarray(np.asarray(pts, dtype=np.float64).reshape(-1, 3))
        tic = time.perf_counter()
        if deskew and times is not None and k > 0:
            t = np.asarray(times, dtype=np.float64).reshape(-1)
            if t.size != p.shape[0]:
                raise InputError(f"sweep {k}: {t.size} times for {p.shape[0]} points")
            p = se3_exp_apply(se3_log(odom.last_delta), t / period - 1.0, p)
        odom.register_frame(p, empty_t)
        ms.append(1e3 * (time.perf_counter() - tic))
        ends[k] = odom.last_pose
        if k > 0:
            poses[k] = ends[k] @ np.linalg.inv(odom.last_delta)  # back to the stamp
        if k == 1:
            poses[0] = ends[0] @ np.linalg.inv(odom.last_delta)
    if stamps.size == 1:
        poses[0] = ends[0]
    poses = np.einsum("ij,njk->nik", T0 @ np.linalg.inv(poses[0]), poses)
    local = np.asarray(odom.local_map.point_cloud(), dtype=np.float64).reshape(-1, 3)
    world = local @ T0[:3, :3].T + T0[:3, 3]
    return KissResult(stamps, poses, ms, world)

"""IMU state propagation (paper 05, Eq. 2), its exact in-segment pose, and the initial alignment.

The IMU is integrated sample by sample with a zero-order hold: sample ``k`` (time ``t_k``) holds
on ``[t_k, t_{k+1})``; before the first sample the first one holds. Over one hold of length
``δt`` with bias-corrected specific force ``a = â - b_a`` and rate ``ω = ω̂ - b_ω`` (Eq. 2)::

    v ← v + g δt + R a δt
    p ← p + v δt + ½ g δt² + ½ R a δt²
    q ← q ⊗ Exp(ω δt)                      (Hamilton quaternion, R = R(q))

Over each hold the world acceleration ``R_k a + g`` and the body rate are constant (the model of
Eq. 2 and of gtsam's preintegration; first order in ``δt`` for a rotating body), and
:meth:`ImuTrack.pose_at` evaluates that same model in closed form between samples (deskew).
The paper prints the first-order quaternion increment ``[½ ω δt, 1]``; ``first_order=True`` uses it
(normalized) instead of the exact ``Exp``. Gravity is ``g = (0, 0, -9.80665)`` in the world.

States here are IMU states (``R_W_I``, ``p_W_I``, ``v_W_I``); the L1 pose is ``T_W_I @ T_I_L1``
(see :mod:`airis.slam.smoother`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

__all__ = [
    "GRAVITY",
    "Alignment",
    "ImuState",
    "ImuTrack",
    "imu_segments",
    "initial_alignment",
    "propagate",
    "so3_exp",
]

#: gravity in the world frame [m/s²]
GRAVITY = np.array([0.0, 0.0, -9.80665])


class ImuState(NamedTuple):
    """An IMU navigation state at time ``t`` [s]: ``R`` = R_W_I (3, 3), ``p``, ``v`` (3,) in the
    world [m, m/s], ``ba`` (3,) accelerometer bias [m/s²], ``bg`` (3,) gyro bias [rad/s]."""

    t: float
    R: np.ndarray
    p: np.ndarray
    v: np.ndarray
    ba: np.ndarray
    bg: np.ndarray


def so3_exp(w: np.ndarray) -> np.ndarray:
    """Rodrigues' formula, batched: rotation vectors (..., 3) [rad] -> matrices (..., 3, 3)."""
    w = np.asarray(w, dtype=float)
    th2 = np.sum(w * w, axis=-1)[..., None, None]
    th = np.sqrt(th2)
    small = th2 < 1e-12
    safe = np.where(small, 1.0, th)
    a = np.where(small, 1.0 - th2 / 6.0, np.sin(safe) / safe)
    b = np.where(small, 0.5 - th2 / 24.0, (1.0 - np.cos(safe)) / (safe * safe))
    K = np.zeros((*w.shape[:-1], 3, 3))
    K[..., 0, 1], K[..., 0, 2] = -w[..., 2], w[..., 1]
    K[..., 1, 0], K[..., 1, 2] = w[..., 2], -w[..., 0]
    K[..., 2, 0], K[..., 2, 1] = -w[..., 1], w[..., 0]
    return np.eye(3) + a * K + b * (K @ K)


def _first_order_rot(w: np.ndarray) -> np.ndarray:
    """R(q) for the paper's printed increment q = normalize([½ w, 1]) (xyz, w), batched."""
    q = np.concatenate([0.5 * w, np.ones((*w.shape[:-1], 1))], axis=-1)
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    x, y, z, s = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    R = np.empty((*w.shape[:-1], 3, 3))
    R[..., 0, 0] = 1 - 2 * (y * y + z * z)
    R[..., 0, 1] = 2 * (x * y - z * s)
    R[..., 0, 2] = 2 * (x * z + y * s)
    R[..., 1, 0] = 2 * (x * y + z * s)
    R[..., 1, 1] = 1 - 2 * (x * x + z * z)
    R[..., 1, 2] = 2 * (y * z - x * s)
    R[..., 2, 0] = 2 * (x * z - y * s)
    R[..., 2, 1] = 2 * (y * z + x * s)
    R[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return R


def imu_segments(t_imu: np.ndarray, t0: float, t1: float) -> tuple[np.ndarray, np.ndarray]:
    """The zero-order-hold segments covering ``[t0, t1]``.

    Args:
        t_imu: sample times (N,) [s], increasing, N >= 1.
        t0, t1: start and end [s], ``t1 >= t0``.

    Returns:
        ``(index, dt)``: for each segment the sample that holds on it and its length [s]; the
        segment boundaries are ``t0``, the sample times strictly inside ``(t0, t1)``, ``t1``.
        Zero-length segments are dropped (so ``t1 == t0`` gives empty arrays).
    """
    t_imu = np.asarray(t_imu, dtype=float)
    lo = int(np.searchsorted(t_imu, t0, side="right"))
    hi = int(np.searchsorted(t_imu, t1, side="left"))
    inner = t_imu[lo:hi]
    bounds = np.concatenate([[t0], inner, [t1]])
    dt = np.diff(bounds)
    index = np.concatenate([[max(lo - 1, 0)], np.arange(lo, hi)])
    keep = dt > 0
    return index[keep], dt[keep]


@dataclass(frozen=True)
class ImuTrack:
    """IMU states at the segment boundaries of one propagation, with the held inputs.

    Attributes:
        t: boundary times (K,) [s]; ``t[0]`` is the start state's time, ``t[-1]`` the end.
        R, p, v: R_W_I (K, 3, 3), p_W_I (K, 3), v_W_I (K, 3) at those times.
        acc, gyro: bias-corrected specific force [m/s²] and rate [rad/s] held on each segment
            (K-1, 3); the last one is also used past ``t[-1]`` and the first before ``t[0]``.
    """

    t: np.ndarray
    R: np.ndarray
    p: np.ndarray
    v: np.ndarray
    acc: np.ndarray
    gyro: np.ndarray

    def pose_at(self, times: np.ndarray, T_I_X: np.ndarray | None = None) -> np.ndarray:
        """World poses (K, 4, 4) of the IMU (or of frame X rigidly attached, ``T_W_I @ T_I_X``).

        The closed form of Eq. 2's model inside a segment (it agrees with :func:`propagate`
        ending there to rounding); times
        outside ``[t[0], t[-1]]`` extrapolate with the first/last held input.
        """
        times = np.atleast_1d(np.asarray(times, dtype=float))
        if len(self.acc) == 0:
            T = np.broadcast_to(np.eye(4), (len(times), 4, 4)).copy()
            T[:, :3, :3] = self.R[0]
            T[:, :3, 3] = self.p[0] + self.v[0] * (times - self.t[0])[:, None]
            T[:, :3, 3] += 0.5 * GRAVITY * ((times - self.t[0]) ** 2)[:, None]
            return T if T_I_X is None else T @ T_I_X
        seg = np.clip(np.searchsorted(self.t, times, side="right") - 1, 0, len(self.acc) - 1)
        tau = (times - self.t[seg])[:, None]
        R0 = self.R[seg]
        a_w = np.einsum("kij,kj->ki", R0, self.acc[seg]) + GRAVITY
        T = np.zeros((len(times), 4, 4))
        T[:, 3, 3] = 1.0
        T[:, :3, :3] = R0 @ so3_exp(self.gyro[seg] * tau)
        T[:, :3, 3] = self.p[seg] + self.v[seg] * tau + 0.5 * a_w * tau * tau
        return T if T_I_X is None else T @ T_I_X

    def state_at_end(self, ba: np.ndarray, bg: np.ndarray) -> ImuState:
        """The propagated end state (time ``t[-1]``) with the given biases."""
        return ImuState(float(self.t[-1]), self.R[-1], self.p[-1], self.v[-1], ba, bg)


def propagate(state: ImuState, imu, t_end: float, *, first_order: bool = False) -> ImuTrack:
    """Propagate ``state`` through the IMU samples up to ``t_end`` (Eq. 2).

    Args:
        state: start state (its biases are removed from every sample).
        imu: any object with ``t`` (N,), ``acc`` (N, 3), ``gyro`` (N, 3) (e.g.
            :class:`airis.core.imu.ImuData`); only samples up to ``t_end`` matter, the one at
            or before ``state.t`` holds from ``state.t``.
        t_end: end time [s], ``>= state.t``.
        first_order: use the paper's printed quaternion increment ``[½ ω δt, 1]`` (normalized)
            instead of the exact ``Exp(ω δt)``.

    Returns:
        The :class:`ImuTrack` at ``state.t``, every sample time inside ``(state.t, t_end)`` and
        ``t_end``.
    """
    if t_end < state.t:
        raise ValueError(f"t_end {t_end} is before the state's time {state.t}")
    t_imu = np.asarray(imu.t, dtype=float)
    idx, dt = imu_segments(t_imu, state.t, t_end)
    acc = np.asarray(imu.acc, dtype=float)[idx] - state.ba
    gyro = np.asarray(imu.gyro, dtype=float)[idx] - state.bg
    n = len(dt)
    # rotations: R_{k+1} = R_k Exp(ω_k δt_k), a short sequential product (Eq. 2, third line)
    dR = _first_order_rot(gyro * dt[:, None]) if first_order else so3_exp(gyro * dt[:, None])
    R = np.empty((n + 1, 3, 3))
    R[0] = state.R
    for k in range(n):
        R[k + 1] = R[k] @ dR[k]
    # velocities and positions: closed-form cumulative sums (Eq. 2, first two lines)
    a_w = np.einsum("kij,kj->ki", R[:-1], acc) + GRAVITY
    dv = a_w * dt[:, None]
    v = np.empty((n + 1, 3))
    v[0] = state.v
    np.cumsum(dv, axis=0, out=v[1:])
    v[1:] += state.v
    dp = v[:-1] * dt[:, None] + 0.5 * a_w * (dt * dt)[:, None]
    p = np.empty((n + 1, 3))
    p[0] = state.p
    np.cumsum(dp, axis=0, out=p[1:])
    p[1:] += state.p
    t = np.concatenate([[state.t], state.t + np.cumsum(dt)])
    if n:
        t[-1] = t_end
    return ImuTrack(t=t, R=R, p=p, v=v, acc=acc, gyro=gyro)


class Alignment(NamedTuple):
    """Result of :func:`initial_alignment`.

    Attributes:
        R_W_I: initial attitude (3, 3): roll and pitch from the mean specific force, yaw 0.
        bg: gyro bias (3,) [rad/s]: the mean rate when static, else zeros.
        is_static: whether the window passed the standstill test; if not, only the first
            ``fallback_s`` seconds were used (and ``bg`` is zero).
        t_end: end of the window used [s].
    """

    R_W_I: np.ndarray
    bg: np.ndarray
    is_static: bool
    t_end: float


def initial_alignment(
    imu,
    t_static_end: float = 2.0,
    *,
    block_s: float = 0.1,
    acc_block_std_max: float = 0.15,
    gyro_block_dev_max: float = 0.03,
    fallback_s: float = 0.2,
) -> Alignment:
    """Gravity alignment from the initial standstill.

    The samples of ``[t_0, t_0 + t_static_end]`` are averaged over blocks of ``block_s``
    (which averages out the white noise); the window is static when the std of the block mean
    specific-force norms is below ``acc_block_std_max`` [m/s²] and every block mean rate is
    within ``gyro_block_dev_max`` [rad/s] of the window's mean rate. A level IMU at rest reads
    ``f = R_W_Iᵀ (0, 0, 9.80665)``, so ``roll = atan2(f_y, f_z)``,
    ``pitch = atan2(-f_x, hypot(f_y, f_z))``, ``R = Ry(pitch) Rx(roll)`` (yaw unobservable: 0).
    The accelerometer bias is left to the smoother.

    Args:
        imu: object with ``t``, ``acc``, ``gyro`` (see :func:`propagate`).
        t_static_end: length of the standstill window from the first sample [s].

    Returns:
        :class:`Alignment`; not static -> aligned from the first ``fallback_s`` seconds only.
    """
    t = np.asarray(imu.t, dtype=float)
    acc = np.asarray(imu.acc, dtype=float)
    gyro = np.asarray(imu.gyro, dtype=float)
    if len(t) == 0:
        raise ValueError("no imu samples")
    in_win = t <= t[0] + t_static_end
    block = np.floor((t[in_win] - t[0]) / block_s).astype(int)
    nb = int(block.max()) + 1
    counts = np.bincount(block, minlength=nb).astype(float)
    ok = counts > 0
    acc_b = np.stack([np.bincount(block, acc[in_win, i], nb) for i in range(3)], 1)[ok]
    gyro_b = np.stack([np.bincount(block, gyro[in_win, i], nb) for i in range(3)], 1)[ok]
    acc_b /= counts[ok, None]
    gyro_b /= counts[ok, None]
    w_mean = gyro[in_win].mean(axis=0)
    is_static = bool(
        ok.sum() >= 2
        and np.std(np.linalg.norm(acc_b, axis=1)) < acc_block_std_max
        and np.max(np.linalg.norm(gyro_b - w_mean, axis=1)) < gyro_block_dev_max
    )
    if is_static:
        f = acc[in_win].mean(axis=0)
        bg = w_mean
        t_used = float(t[in_win][-1])
    else:
        sel = t <= t[0] + fallback_s
        f = acc[sel].mean(axis=0)
        bg = np.zeros(3)
        t_used = float(t[sel][-1])
    roll = np.arctan2(f[1], f[2])
    pitch = np.arctan2(-f[0], np.hypot(f[1], f[2]))
    cr, sr, cp, sp = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch)
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    return Alignment(R_W_I=Ry @ Rx, bg=bg, is_static=is_static, t_end=t_used)

"""Task space of the paper-01 planner: the orientation error (Eqs. 31-32), the task law
(Eq. 33) and the paper's Lissajous path (Sec. 5.4).

Quaternions are xyzw arrays here as everywhere in airis (the paper writes {s, v}).

ERRATA 01: Eq. 31's scalar is printed Δs = s_c s_d − v_dᵀ v_c; the scalar of
ΔQ = Q_d ⊗ Q_c⁻¹ is s_c s_d + v_dᵀ v_c, which is what :func:`orientation_error` uses
(``printed=True`` keeps the printed form for comparison: it gives Δs = −1 for aligned
frames, so Eq. 32 flips e_O and the loop diverges).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from airis.mobile_manipulation.timing import trapezoidal_timing


def orientation_error(q_d: np.ndarray, q_c: np.ndarray, *, printed: bool = False) -> np.ndarray:
    """Eqs. 31-32: e_O from the desired and current unit quaternions (xyzw).

    For a small rotation error of angle φ about axis n (desired = δ ⊗ current),
    e_O ≈ n sin(φ/2).
    """
    v_d, s_d = np.asarray(q_d[:3], dtype=float), float(q_d[3])
    v_c, s_c = np.asarray(q_c[:3], dtype=float), float(q_c[3])
    ds = s_c * s_d + v_d @ v_c if not printed else s_c * s_d - v_d @ v_c  # Eq. 31
    dv = s_c * v_d - s_d * v_c - np.cross(v_d, v_c)
    return dv if ds >= 0 else -dv  # Eq. 32


def task_velocity(
    p_d: np.ndarray,
    q_d: np.ndarray,
    v_d: np.ndarray,
    w_d: np.ndarray,
    p_c: np.ndarray,
    q_c: np.ndarray,
    k_p: float = 10.0,
    k_o: float = 20.0,
) -> np.ndarray:
    """Eq. 33: ṙ = ṙ_d + diag(K_P, K_O)[e_P; e_O] with K_P = 10 I, K_O = 20 I (Sec. 5.3).

    Returns:
        (6,) commanded twist [linear m/s; angular rad/s], world frame.
    """
    e_p = np.asarray(p_d, dtype=float) - np.asarray(p_c, dtype=float)
    e_o = orientation_error(q_d, q_c)
    return np.r_[np.asarray(v_d, dtype=float) + k_p * e_p, np.asarray(w_d, dtype=float) + k_o * e_o]


class TaskTrajectory(NamedTuple):
    """Desired end-effector motion sampled at times t.

    Attributes:
        t: times (N,) [s]; p: positions (N, 3) [m]; q: orientations (N, 4) xyzw;
        v: linear velocities (N, 3) [m/s]; w: angular velocities (N, 3) [rad/s].
    """

    t: np.ndarray
    p: np.ndarray
    q: np.ndarray
    v: np.ndarray
    w: np.ndarray


def lissajous(
    p0: np.ndarray,
    q0: np.ndarray,
    *,
    A: float = 1.3,
    B: float = 1.3,
    C: float = 0.27,
    t_f: float = 64.0,
    t_s: float = 0.02,
    accel_fraction: float = 0.1,
) -> TaskTrajectory:
    """Sec. 5.4: P_d = P_0 + [A cos(s + π/2), B cos(2(s + π/2) + π/2), C cos(2s) − C].

    s runs 0 → 2π with a trapezoidal ṡ whose acceleration phase lasts
    ``accel_fraction``·t_f (not given in the paper; with 0.25 the peak tool speed needs
    more than the platform's v_p ≤ 0.3 m/s and the run becomes infeasible at t ≈ 33 s,
    with 0.1 it is feasible); the orientation stays Q_0. At s = 0 the offset is
    [0, 0, 0], so the path starts at P_0 (A cos(π/2) = 0, B cos(3π/2) = 0, C − C = 0).
    """
    t = np.arange(0.0, t_f + 0.5 * t_s, t_s)
    s, sd = trapezoidal_timing(t, t_f, 2 * np.pi, accel_fraction)
    a1 = s + np.pi / 2
    a2 = 2 * (s + np.pi / 2) + np.pi / 2
    offset = np.stack([A * np.cos(a1), B * np.cos(a2), C * np.cos(2 * s) - C], axis=1)
    d_offset = np.stack([-A * np.sin(a1), -2 * B * np.sin(a2), -2 * C * np.sin(2 * s)], axis=1)
    p = np.asarray(p0, dtype=float) + offset
    v = d_offset * sd[:, None]
    q = np.tile(np.asarray(q0, dtype=float), (len(t), 1))
    return TaskTrajectory(t, p, q, v, np.zeros_like(v))

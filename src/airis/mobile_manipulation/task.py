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
    a, b = v_d, v_c
    cross = np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                      a[0] * b[1] - a[1] * b[0]])  # fmt: skip
    dv = s_c * v_d - s_d * v_c - cross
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
    out = np.empty(6)
    out[:3] = np.asarray(v_d, dtype=float) + k_p * e_p
    out[3:] = np.asarray(w_d, dtype=float) + k_o * e_o
    return out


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


def quintic(t: np.ndarray, t_f: float) -> tuple[np.ndarray, np.ndarray]:
    """τ(t) = 10x³ − 15x⁴ + 6x⁵ with x = t/t_f, and τ̇: rest to rest with zero acceleration."""
    x = np.clip(np.asarray(t, dtype=float) / t_f, 0.0, 1.0)
    return 10 * x**3 - 15 * x**4 + 6 * x**5, (30 * x**2 - 60 * x**3 + 30 * x**4) / t_f


def elliptic_arc(
    p0: np.ndarray,
    q0: np.ndarray,
    p_d: np.ndarray,
    q_d: np.ndarray,
    *,
    t_f: float = 20.0,
    t_s: float = 0.02,
) -> TaskTrajectory:
    """Sec. 5.5: a quarter ellipse in x-y from P_0 to P_d, z linear in the angle s.

    The centre is the corner (P_0,x, P_d,y) or (P_d,x, P_0,y) closer to the origin, the
    semi-axes reach P_0 and P_d, and s sweeps the 90° between them with a fifth-order
    profile (ERRATA 01 reading: centre (−0.781, −1.0), semi-axes 2.331 and 1.669, 90° → 0°
    for the paper's poses). The orientation is slerped from Q_0 to Q_d with the same
    quintic profile — zero angular velocity and acceleration at both ends, the boundary
    conditions of the paper's quaternion polynomials.
    """
    p0, p_d = np.asarray(p0, dtype=float), np.asarray(p_d, dtype=float)
    corners = [np.array([p0[0], p_d[1]]), np.array([p_d[0], p0[1]])]
    c = min(corners, key=lambda v: float(np.linalg.norm(v)))
    s0 = float(np.arctan2(p0[1] - c[1], p0[0] - c[0]))
    s_d = float(np.arctan2(p_d[1] - c[1], p_d[0] - c[0]))
    # semi-axes from the two end points (each lies on an axis of the ellipse)
    A = abs(p_d[0] - c[0]) if abs(np.cos(s_d)) > 0.5 else abs(p0[0] - c[0])
    B = abs(p0[1] - c[1]) if abs(np.sin(s0)) > 0.5 else abs(p_d[1] - c[1])
    t = np.arange(0.0, t_f + 0.5 * t_s, t_s)
    tau, taud = quintic(t, t_f)
    s = s0 + (s_d - s0) * tau
    sd = (s_d - s0) * taud
    m = (p_d[2] - p0[2]) / (s_d - s0)
    p = np.stack([A * np.cos(s) + c[0], B * np.sin(s) + c[1], m * (s - s0) + p0[2]], axis=1)
    v = np.stack([-A * np.sin(s) * sd, B * np.cos(s) * sd, m * sd], axis=1)
    from scipy.spatial.transform import Rotation, Slerp

    rots = Rotation.from_quat(np.stack([q0, q_d]))
    q = Slerp([0.0, 1.0], rots)(tau).as_quat()
    rotvec = (rots[1] * rots[0].inv()).as_rotvec()  # world-frame rotation Q_0 → Q_d
    w = rotvec[None, :] * taud[:, None]
    return TaskTrajectory(t, p, q, v, w)

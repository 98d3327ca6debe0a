"""The SQP of the nine-axis robot for the non-recommended region (paper 04, Wang et al.,
Sec. 4.2).

SQP (Sec. 4.2, Eqs. 20–22) for targets in the non-recommended region: the 6 joints and the
3 platform axes move; the objective (Eq. 20) is the joint change from the previous joint
vector plus ``K_d`` times the platform displacement, subject to the position error
``≤ es`` (Eq. 21, 5 mm) and the spray-axis error ``≤ es'`` (Eq. 22, 5°). Solved with scipy's
SLSQP (the SQP of Eqs. 23–25) with analytic gradients (:func:`sqp_objective`,
:func:`sqp_constraints`; the Jacobian comes from Pinocchio). Choices where the paper is
silent or ambiguous: SLSQP minimizes ``f²`` (same minimizer as Eq. 20's ``f``, smooth at
``f = 0``); the constraints are written smoothly as ``1 − |Δp|²/es² ≥ 0`` and
``(z·z' − cos es') / (1 − cos es') ≥ 0`` with a small safety margin; ``K_d`` (the paper's
"number of movements of the platform") is a weight [rad²/mm²], default ``1e-4`` (100 mm of
platform travel cost as much as 1 rad of joint travel).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike
from scipy.optimize import minimize

from airis.errors import InputError
from airis.painting.ik import ik_all, nearest_equivalents
from airis.painting.nine_axis import (
    AXIS_TOL_DEG,
    POSITION_TOL_MM,
    arm_model,
    as_limits,
    as_poses,
    as_vectors,
    fk,
    flange_positions,
    pose_error,
    shoulder_position,
)

logger = logging.getLogger(__name__)


_PLATFORM_SCALE = 100.0  # mm per unit of the scaled platform variable of the SQP


@dataclass(frozen=True)
class SqpOptions:
    """Options of :func:`sqp` (Eqs. 20–22).

    Attributes:
        position_tol_mm: ``es`` of Eq. 21, allowed position error [mm] (Sec. 6: 5 mm).
        axis_tol_deg: ``es'`` of Eq. 22, allowed spray-axis error [deg] (Sec. 6: 5°).
        k_d: ``K_d`` of Eq. 20, weight of the squared platform displacement [rad²/mm²].
        margin: the constraints are imposed on ``(1 − margin)`` times the tolerances, so
            that SLSQP's constraint slack cannot end just outside them.
        max_iter: SLSQP iteration limit per start.
        ftol: SLSQP's objective tolerance.
    """

    position_tol_mm: float = POSITION_TOL_MM
    axis_tol_deg: float = AXIS_TOL_DEG
    k_d: float = 1e-4
    margin: float = 0.02
    max_iter: int = 200
    ftol: float = 1e-10

    def __post_init__(self) -> None:
        for key in ("position_tol_mm", "axis_tol_deg", "k_d", "margin", "ftol"):
            v = getattr(self, key)
            if not isinstance(v, int | float) or not math.isfinite(v) or v < 0:
                raise InputError(f"sqp options: {key} must be a finite number >= 0, got {v!r}")
        if self.position_tol_mm <= 0 or not 0 < self.axis_tol_deg < 90:
            raise InputError("sqp options: position_tol_mm must be > 0, axis_tol_deg in (0, 90)")
        if not self.margin < 1:
            raise InputError(f"sqp options: margin must be in [0, 1), got {self.margin}")
        if not isinstance(self.max_iter, int) or self.max_iter < 1:
            raise InputError(f"sqp options: max_iter must be an int >= 1, got {self.max_iter!r}")


class SqpResult(NamedTuple):
    """Result of :func:`sqp`.

    Attributes:
        platform: platform position (3,) [mm].
        q: joint angles (6,) [rad].
        position_error_mm: distance of the reached target point from the target [mm].
        axis_error_deg: angle between the reached and the target spray axes [deg].
        success: both errors within the tolerances (and all variables within bounds).
    """

    platform: np.ndarray
    q: np.ndarray
    position_error_mm: float
    axis_error_deg: float
    success: bool


def sqp_objective(
    x: ArrayLike, q0: ArrayLike, platform0: ArrayLike, k_d: float
) -> tuple[float, np.ndarray]:
    """Squared Eq. 20 and its gradient: ``Σ(q − q0)² + K_d·|p − p0|²``.

    Args:
        x: variables (9,): joints [rad] then platform [mm].
        q0: previous joint vector (6,) [rad].
        platform0: current platform position (3,) [mm].
        k_d: weight ``K_d`` [rad²/mm²].

    Returns:
        ``f²`` [rad²] and its gradient (9,).
    """
    x = np.asarray(x, dtype=float)
    dq = x[:6] - np.asarray(q0, dtype=float)
    dp = x[6:] - np.asarray(platform0, dtype=float)
    f = float(dq @ dq + k_d * (dp @ dp))
    return f, np.concatenate([2.0 * dq, 2.0 * k_d * dp])


def pose_jacobian(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Target pose in the platform frame (4, 4) and its Jacobian (6, 6) [linear; angular]
    with the axes of the platform frame (Pinocchio, LOCAL_WORLD_ALIGNED)."""
    robot = arm_model()
    model, data = robot.model, robot.data
    fid = robot.frame_id("tool")
    pin.computeJointJacobians(model, data, q)
    pose = pin.updateFramePlacement(model, data, fid).homogeneous
    jac = pin.getFrameJacobian(model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    return pose, jac


def sqp_constraints(
    x: ArrayLike, T_target: ArrayLike, options: SqpOptions | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Eqs. 21 and 22 as smooth inequality constraints ``g(x) ≥ 0`` and their Jacobian.

    ``g_0 = 1 − |p(x) − p'|² / es²`` (Eq. 21) and
    ``g_1 = (z(x)·z' − cos es') / (1 − cos es')`` (Eq. 22), where ``p``, ``z`` are the
    reached target point and spray axis, ``p'``, ``z'`` the target's, and ``es``, ``es'``
    the tolerances shrunk by ``options.margin``.

    Args:
        x: variables (9,): joints [rad] then platform [mm].
        T_target: target pose in the world (4, 4) [mm].
        options: tolerances (default :class:`SqpOptions`).

    Returns:
        ``g`` (2,) and ``dg/dx`` (2, 9).
    """
    opt = SqpOptions() if options is None else options
    x = np.asarray(x, dtype=float)
    tt = np.asarray(T_target, dtype=float)
    pose, jac = pose_jacobian(x[:6])
    es = opt.position_tol_mm * (1.0 - opt.margin)
    cos_a = math.cos(math.radians(opt.axis_tol_deg * (1.0 - opt.margin)))
    dp = pose[:3, 3] + x[6:] - tt[:3, 3]
    z, z_t = pose[:3, 2], tt[:3, 2]
    g = np.array([1.0 - (dp @ dp) / es**2, (z @ z_t - cos_a) / (1.0 - cos_a)])
    dg = np.zeros((2, 9))
    dg[0, :6] = -2.0 / es**2 * (dp @ jac[:3])
    dg[0, 6:] = -2.0 / es**2 * dp
    # dz/dq_j = ω_j × z, so z'·(ω_j × z) = ω_j·(z × z').
    dg[1, :6] = np.cross(z, z_t) @ jac[3:] / (1.0 - cos_a)
    return g, dg


def _start_points(
    t: np.ndarray, p0: np.ndarray, q0: np.ndarray, pb: np.ndarray, lim: np.ndarray
) -> list[tuple[np.ndarray, np.ndarray]]:
    """SQP starts: (q0, p0); the closest analytic solution at p0, else at a platform
    position moved (within bounds) to bring the flange point to 600 mm from the shoulder."""
    starts = [(np.clip(q0, lim[:, 0], lim[:, 1]), p0)]
    platforms = [p0]
    flange = flange_positions(t)
    v = flange - (p0 + shoulder_position())
    dist = float(np.linalg.norm(v))
    if dist > 0:
        platforms.append(np.clip(p0 + v * (1.0 - 600.0 / dist), pb[:, 0], pb[:, 1]))
    for p in platforms:
        sols = ik_all(t, p)[0]
        if np.isfinite(sols).any():
            c, d2 = nearest_equivalents(sols, q0, lim)
            b = int(np.argmin(d2))
            if np.isfinite(d2[b]):
                starts.append((c[b], p))
                break
    return starts


def sqp(
    T_target: ArrayLike,
    platform0: ArrayLike,
    q0: ArrayLike,
    platform_bounds: ArrayLike,
    joint_limits: ArrayLike | None = None,
    *,
    options: SqpOptions | None = None,
) -> SqpResult:
    """Joints and platform for a target of the non-recommended region (Eqs. 20–22, SLSQP).

    Minimizes Eq. 20 (squared: ``Σ(q − q0)² + K_d·|p − platform0|²``) over the 6 joints and
    the 3 platform axes subject to Eq. 21 (position error ≤ ``es``) and Eq. 22 (spray-axis
    error ≤ ``es'``), the joint limits and the platform bounds, with analytic gradients.
    SLSQP is run from up to two starts: ``(q0, platform0)`` and the closest analytic IK
    solution at ``platform0`` (or, if there is none, at a platform moved toward the target
    within its bounds); the feasible result with the lowest objective is returned.
    Unreachable targets are flagged (``success=False``, the least-violating result), not
    raised.

    Args:
        T_target: target pose in the world (4, 4) [mm]; its +z axis is the wanted spray axis.
        platform0: current platform position (3,) [mm] (inside ``platform_bounds``).
        q0: previous joint vector (6,) [rad].
        platform_bounds: (3, 2) rows ``[lower, upper]`` per platform axis [mm].
        joint_limits: (6, 2) [rad]; default :data:`JOINT_LIMITS`.
        options: tolerances and solver settings (:class:`SqpOptions`).

    Returns:
        The :class:`SqpResult`; ``success`` is judged on the final pose (SLSQP's own
        optimality flag is only logged).
    """
    opt = SqpOptions() if options is None else options
    if not isinstance(opt, SqpOptions):
        raise InputError(f"options must be SqpOptions, got {type(opt).__name__}")
    t = as_poses("T_target", T_target)
    if t.shape != (4, 4):
        raise InputError(f"T_target must have shape (4, 4), got {t.shape}")
    p0 = as_vectors("platform0", platform0, 3)
    qs = as_vectors("q0", q0, 6)
    if p0.shape != (3,) or qs.shape != (6,):
        raise InputError("platform0 must have shape (3,) and q0 shape (6,)")
    pb = np.asarray(platform_bounds, dtype=float)
    if pb.shape != (3, 2) or np.isnan(pb).any() or np.any(pb[:, 0] > pb[:, 1]):
        raise InputError(f"platform_bounds must be (3, 2) rows [lower, upper], got {pb!r}")
    if np.any(p0 < pb[:, 0]) or np.any(p0 > pb[:, 1]):
        raise InputError(f"platform0 {p0.tolist()} lies outside platform_bounds")
    lim = as_limits(joint_limits)

    # Scaled variables y = [q, (p − p0)/L]: joints and platform of similar magnitude.
    L = _PLATFORM_SCALE
    scale = np.concatenate([np.ones(6), np.full(3, L)])
    shift = np.concatenate([np.zeros(6), p0])
    bounds = [tuple(b) for b in lim] + [
        ((lo - p) / L, (hi - p) / L) for (lo, hi), p in zip(pb, p0, strict=True)
    ]

    def to_x(y: np.ndarray) -> np.ndarray:
        return y * scale + shift

    def obj(y: np.ndarray) -> tuple[float, np.ndarray]:
        f, g = sqp_objective(to_x(y), qs, p0, opt.k_d)
        return f, g * scale

    cache: dict[bytes, tuple[np.ndarray, np.ndarray]] = {}

    def cons(y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        key = y.tobytes()
        if key not in cache:
            cache.clear()
            g, dg = sqp_constraints(to_x(y), t, opt)
            cache[key] = (g, dg * scale)
        return cache[key]

    constraints = {
        "type": "ineq",
        "fun": lambda y: cons(y)[0],
        "jac": lambda y: cons(y)[1],
    }
    best: tuple[float, float, SqpResult] | None = None
    for q_init, p_init in _start_points(t, p0, qs, pb, lim):
        y0 = np.concatenate([q_init, (p_init - p0) / L])
        res = minimize(
            obj,
            y0,
            jac=True,
            method="SLSQP",
            bounds=bounds,
            constraints=[constraints],
            options={"maxiter": opt.max_iter, "ftol": opt.ftol},
        )
        x = to_x(np.clip(res.x, [b[0] for b in bounds], [b[1] for b in bounds]))
        q, p = x[:6], x[6:]
        err = pose_error(fk(p, q), t)
        pos, ang = float(err.position_mm), float(err.axis_deg)
        ok = bool(pos <= opt.position_tol_mm and ang <= opt.axis_tol_deg)
        violation = max(pos / opt.position_tol_mm, ang / opt.axis_tol_deg)
        cost = sqp_objective(x, qs, p0, opt.k_d)[0]
        logger.debug(
            "sqp start: %s (%d it), pos %.3g mm, axis %.3g deg, cost %.4g",
            res.message,
            res.nit,
            pos,
            ang,
            cost,
        )
        key = (0.0 if ok else violation, cost)
        if best is None or key < best[:2]:
            best = (*key, SqpResult(p, q, pos, ang, ok))
    assert best is not None
    return best[2]

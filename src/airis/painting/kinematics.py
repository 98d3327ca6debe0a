"""Kinematics of the nine-axis painting robot: a UR5 hung from an x-y-z platform.

Paper 04 (Wang et al., spray-painting large objects with a UR5 on a three-axis platform),
Sections 3 and 4. Frames and units: millimetres and radians throughout.

* **world**: the platform's fixed frame; the platform translates the robot mount by
  ``platform = (t_x, t_y, t_z)`` [mm] along its axes (axes 7–9).
* **platform frame**: the world frame shifted by ``platform`` (same axes); the robot base
  (DH frame 0) sits at its origin turned by ``Rot(x, π)``, i.e. the arm hangs (base z axis
  pointing down in the world).
* **target frame**: the chain's end frame, at the paint target; its +z axis is the spray
  direction (Sec. 6: the spray gun's axis is the flange z axis, offset by ``T_tool`` and
  ``T_dis`` which are pure translations).

Eq. 8, the pose of the target frame in the world::

    T = Trans(t_x, t_y, t_z) · Rot(x, π) · T_robot(q) · T_tool · T_dis

with ``T_robot`` the product of the six standard DH links of Table 1 (Eqs. 9–11, Eq. 10's
signs), :data:`T_TOOL` ``= Trans(5.5, 94.5, 165.5)`` and :data:`T_DIS` ``= Trans(0, 0, 113)``
(Sec. 6). Table 1 is used exactly as printed (positive ``a2``, ``a3``, joint offsets zero,
ranges ±2π); :func:`arm_model` builds it as a Pinocchio model through
:func:`airis.core.dh.build_model`, and :func:`fk` is the vectorized numpy version.

Analytic IK (Sec. 4.1, Eqs. 14–19). ERRATA 04: the printed Rot(z) has transposed sine signs
and Eqs. 16–18 contain typos, so the standard UR closed-form IK is used instead: Table 1 is
the UR standard DH structure with the signs of ``a2``, ``a3`` flipped, which the closed-form
solver :class:`airis.core.ur_ik.URKinematics` handles (its elbow stage works with
``|a2|``, ``|a3|`` and the sign of ``a2·a3``; the tests certify every solution by FK against
Pinocchio's model of Table 1). :func:`ik_all` returns the 8 solution slots per target (NaN
rows where a branch has no solution), each re-certified by :func:`fk` in the world frame.
:func:`ik_closest` and :func:`ik_sequence` pick, per target, the solution closest to the
previous joint vector (Sec. 4.1 and 6.4: "the smallest Euler distance"), see
:func:`ik_closest` for the metric and the ±2π wrap-around.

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

Example:
    >>> import numpy as np
    >>> q = np.array([0.3, -1.2, 1.5, -0.4, 1.1, 0.2])
    >>> T = fk(np.array([100.0, 0.0, 1500.0]), q)
    >>> sols = ik_all(T, np.array([100.0, 0.0, 1500.0]))
    >>> sols.shape, bool(np.nanmin(np.abs(sols[0] - q).max(axis=1)) < 1e-9)
    ((1, 8, 6), True)
"""

from __future__ import annotations

import functools
import logging
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike
from scipy.optimize import minimize

from airis.core.dh import DHRow, DHTable, build_model
from airis.core.robot import RobotModel
from airis.core.ur_ik import URKinematics
from airis.errors import InfeasibleError, InputError

logger = logging.getLogger(__name__)

__all__ = [
    "AXIS_TOL_DEG",
    "CERTIFY_TOL",
    "JOINT_LIMITS",
    "POSITION_TOL_MM",
    "ROT_X_PI",
    "TABLE1_DH",
    "T_DIS",
    "T_FLANGE_TARGET",
    "T_TOOL",
    "IkSequence",
    "PoseError",
    "SqpOptions",
    "SqpResult",
    "arm_model",
    "fk",
    "flange_positions",
    "ik_all",
    "ik_closest",
    "ik_sequence",
    "pose_error",
    "shoulder_position",
    "sqp",
    "sqp_constraints",
    "sqp_objective",
]

_PI = math.pi
_TWO_PI = 2.0 * math.pi


def _trans(x: float, y: float, z: float) -> np.ndarray:
    t = np.eye(4)
    t[:3, 3] = (x, y, z)
    t.setflags(write=False)
    return t


# ----- Table 1 and the constant transforms ----------------------------------------------
_T1_D = (89.2, 0.0, 0.0, 109.2, 94.7, 82.3)  # d_i [mm]
_T1_A = (0.0, 425.0, 392.3, 0.0, 0.0, 0.0)  # a_i [mm]
_T1_ALPHA = (_PI / 2, 0.0, 0.0, _PI / 2, -_PI / 2, 0.0)  # α_i [rad]

#: Table 1 (paper 04) as printed: standard DH, lengths in mm, θ offsets 0, ranges ±2π.
TABLE1_DH: DHTable = DHTable(
    rows=tuple(
        DHRow(
            a=_T1_A[i],
            alpha=_T1_ALPHA[i],
            d=_T1_D[i],
            theta=0.0,
            name=f"joint_{i + 1}",
            lower=-_TWO_PI,
            upper=_TWO_PI,
        )
        for i in range(6)
    ),
    convention="standard",
    name="paper04_ur5",
)

#: Spray gun on the flange, Sec. 6: ``Trans(5.5, 94.5, 165.5)`` [mm].
T_TOOL: np.ndarray = _trans(5.5, 94.5, 165.5)
#: Gun nozzle to paint target along the spray axis, Sec. 6: ``Trans(0, 0, 113)`` [mm].
T_DIS: np.ndarray = _trans(0.0, 0.0, 113.0)
#: ``T_tool · T_dis``: the target frame in the flange frame (DH frame 6) [mm].
T_FLANGE_TARGET: np.ndarray = T_TOOL @ T_DIS
T_FLANGE_TARGET.setflags(write=False)
#: ``Rot(x, π)`` of Eq. 8 (exact; the printed matrix has ``sin π`` entries): the robot base
#: in the platform frame.
ROT_X_PI: np.ndarray = np.diag([1.0, -1.0, -1.0, 1.0])
ROT_X_PI.setflags(write=False)
#: Joint limits (6, 2) [rad] of Table 1: ``[-2π, 2π]`` for every joint.
JOINT_LIMITS: np.ndarray = np.array([[r.lower, r.upper] for r in TABLE1_DH.rows], dtype=float)
JOINT_LIMITS.setflags(write=False)
#: Painting tolerance on the target position, Sec. 6 (``es`` of Eq. 21) [mm].
POSITION_TOL_MM: float = 5.0
#: Painting tolerance on the spray axis, Sec. 6 (``es'`` of Eq. 22) [deg].
AXIS_TOL_DEG: float = 5.0
#: FK certification of analytic IK solutions: position [mm] and rotation entries [-].
CERTIFY_TOL: float = 1e-9

# The closed-form solver on Table 1 (platform frame → target frame).
_KIN = URKinematics(
    d1=_T1_D[0],
    a2=_T1_A[1],
    a3=_T1_A[2],
    d4=_T1_D[3],
    d5=_T1_D[4],
    d6=_T1_D[5],
    T_base_dh=ROT_X_PI,
    T_flange_tool=T_FLANGE_TARGET,
    family="paper04_ur5",
)


@functools.cache
def arm_model() -> RobotModel:
    """Pinocchio model of Table 1 from :func:`airis.core.dh.build_model` (cached).

    Its world frame is the platform frame (base ``Rot(x, π)``), its ``tool`` frame the
    target frame (``T_tool · T_dis``); lengths in mm. The world pose for platform ``p`` is
    ``Trans(p) · arm_model().fk(q, "tool")``. Share it read-only (one ``data``).
    """
    return build_model(TABLE1_DH, base=ROT_X_PI, tool=T_FLANGE_TARGET)


def shoulder_position() -> np.ndarray:
    """The shoulder (origin of DH frame 1, on joints 1 and 2) in the platform frame (3,) [mm]."""
    return ROT_X_PI[:3, :3] @ np.array([0.0, 0.0, _T1_D[0]])


# ----- validation --------------------------------------------------------------------------
def _poses(name: str, value: ArrayLike) -> np.ndarray:
    t = np.asarray(value, dtype=float)
    if t.shape[-2:] != (4, 4):
        raise InputError(f"{name} must have shape (4, 4) or (N, 4, 4), got {t.shape}")
    if not np.all(np.isfinite(t)):
        raise InputError(f"{name} must be finite")
    r = t[..., :3, :3]
    orth = np.abs(np.swapaxes(r, -1, -2) @ r - np.eye(3)).max() if t.size else 0.0
    if orth > 1e-6 or (t.size and np.linalg.det(r).min() < 0.0):
        raise InputError(f"{name}: rotation part is not a proper rotation (error {orth:.2g})")
    return t


def _vectors(name: str, value: ArrayLike, size: int) -> np.ndarray:
    v = np.asarray(value, dtype=float)
    if v.shape[-1:] != (size,):
        raise InputError(f"{name} must have shape ({size},) or (N, {size}), got {v.shape}")
    if not np.all(np.isfinite(v)):
        raise InputError(f"{name} must be finite")
    return v


def _limits(joint_limits: ArrayLike | None) -> np.ndarray:
    if joint_limits is None:
        return JOINT_LIMITS
    lim = np.asarray(joint_limits, dtype=float)
    if lim.shape != (6, 2) or np.isnan(lim).any() or np.any(lim[:, 0] > lim[:, 1]):
        raise InputError(f"joint_limits must be (6, 2) rows [lower, upper], got {lim!r}")
    return lim


# ----- forward kinematics ------------------------------------------------------------------
def _fk_platform(q: np.ndarray) -> np.ndarray:
    """Target poses in the platform frame (..., 4, 4) for joint angles q (..., 6) [rad].

    The DH product of Table 1 written out (joints 2–4 parallel, as in Eq. 18's structure),
    then ``Rot(x, π)`` (negates rows y and z) and ``T_tool · T_dis`` (a translation).
    """
    c = np.cos(q)
    s = np.sin(q)
    c1, c2, c5, c6 = c[..., 0], c[..., 1], c[..., 4], c[..., 5]
    s1, s2, s5, s6 = s[..., 0], s[..., 1], s[..., 4], s[..., 5]
    t23 = q[..., 1] + q[..., 2]
    t234 = t23 + q[..., 3]
    c23, s23 = np.cos(t23), np.sin(t23)
    c234, s234 = np.cos(t234), np.sin(t234)
    d1, a2, a3, d4, d5, d6 = _T1_D[0], _T1_A[1], _T1_A[2], _T1_D[3], _T1_D[4], _T1_D[5]
    # Columns of R_1_6 and p_1_6 in DH frame 1.
    x1 = (c234 * c5 * c6 - s234 * s6, s234 * c5 * c6 + c234 * s6, s5 * c6)
    y1 = (-c234 * c5 * s6 - s234 * c6, -s234 * c5 * s6 + c234 * c6, -s5 * s6)
    z1 = (-c234 * s5, -s234 * s5, c5)
    ox, oy, oz = T_FLANGE_TARGET[:3, 3]
    p1 = tuple(
        pk + ox * xk + oy * yk + oz * zk
        for pk, xk, yk, zk in zip(
            (
                a2 * c2 + a3 * c23 + d5 * s234 - d6 * c234 * s5,
                a2 * s2 + a3 * s23 - d5 * c234 - d6 * s234 * s5,
                d4 + d6 * c5,
            ),
            x1,
            y1,
            z1,
            strict=True,
        )
    )
    t = np.empty((*q.shape[:-1], 4, 4))
    for j, v in enumerate((x1, y1, z1, p1)):
        # Frame 1 → frame 0 (α1 = π/2, d1), then Rot(x, π): rows y and z negated.
        t[..., 0, j] = c1 * v[0] + s1 * v[2]
        t[..., 1, j] = c1 * v[2] - s1 * v[0]
        t[..., 2, j] = -v[1]
    t[..., 2, 3] -= d1
    t[..., 3, :3] = 0.0
    t[..., 3, 3] = 1.0
    return t


def fk(platform: ArrayLike, q: ArrayLike) -> np.ndarray:
    """Eq. 8: world poses of the target frame, vectorized.

    Args:
        platform: platform positions ``(t_x, t_y, t_z)`` (..., 3) [mm].
        q: joint angles (..., 6) [rad]; leading shapes broadcast with ``platform``.

    Returns:
        ``T_world_target`` (..., 4, 4) [mm]; its +z axis is the spray axis.
    """
    p = _vectors("platform", platform, 3)
    qq = _vectors("q", q, 6)
    t = _fk_platform(qq)
    lead = np.broadcast_shapes(p.shape[:-1], qq.shape[:-1])
    if t.shape[:-2] != lead:
        t = np.broadcast_to(t, (*lead, 4, 4)).copy()
    t[..., :3, 3] += p
    return t


def flange_positions(T_world_target: ArrayLike) -> np.ndarray:
    """Flange points (origin of DH frame 6) of target poses, Eq. 27: ``T · T_dis⁻¹ · T_tool⁻¹``.

    These are the "points at the ends of the UR5 robot joints" of Sec. 6 (Fig. 25), the
    points the workspace cylinder must contain.

    Args:
        T_world_target: target poses (..., 4, 4) [mm].

    Returns:
        Flange positions in the world (..., 3) [mm].
    """
    t = _poses("T_world_target", T_world_target)
    off = T_FLANGE_TARGET[:3, 3]
    return t[..., :3, 3] - t[..., :3, :3] @ off


class PoseError(NamedTuple):
    """Errors of a pose against a target.

    Attributes:
        position_mm: distance between the origins (...,) [mm] (Eq. 21).
        axis_deg: angle between the two +z (spray) axes (...,) [deg] (Eq. 22).
    """

    position_mm: np.ndarray
    axis_deg: np.ndarray


def pose_error(T: ArrayLike, T_target: ArrayLike) -> PoseError:
    """Position error [mm] and spray-axis error [deg] of poses ``T`` against ``T_target``.

    Args:
        T: poses (..., 4, 4) [mm].
        T_target: target poses (..., 4, 4), broadcast against ``T``.
    """
    a = np.asarray(T, dtype=float)
    b = np.asarray(T_target, dtype=float)
    pos = np.linalg.norm(a[..., :3, 3] - b[..., :3, 3], axis=-1)
    za, zb = a[..., :3, 2], b[..., :3, 2]
    ang = np.arctan2(np.linalg.norm(np.cross(za, zb), axis=-1), np.sum(za * zb, axis=-1))
    return PoseError(pos, np.degrees(ang))


# ----- analytic inverse kinematics ------------------------------------------------------
def ik_all(T_target: ArrayLike, platform: ArrayLike) -> np.ndarray:
    """All closed-form solutions (standard UR IK on Table 1; ERRATA 04), vectorized.

    Args:
        T_target: target poses in the world (4, 4) or (N, 4, 4) [mm].
        platform: platform position (3,) or one per target (N, 3) [mm].

    Returns:
        Joint angles (N, 8, 6) [rad] wrapped to (−π, π] (inside Table 1's ±2π), ``N = 1``
        for a single pose; slot ``4·shoulder + 2·wrist + elbow`` as in
        :mod:`airis.core.ur_ik`; NaN rows for branches without a solution. Every finite
        row reproduces its target by :func:`fk` to :data:`CERTIFY_TOL` (position [mm],
        rotation entries).
    """
    t = _poses("T_target", T_target).reshape(-1, 4, 4)
    p = _vectors("platform", platform, 3)
    n = len(t)
    if p.ndim == 1:
        p = np.broadcast_to(p, (n, 3))
    elif p.shape != (n, 3):
        raise InputError(f"platform must have shape (3,) or ({n}, 3), got {p.shape}")
    t_pt = t.copy()
    t_pt[:, :3, 3] -= p  # target in the platform frame
    sols = _KIN.ik(t_pt, tol=CERTIFY_TOL)
    # Re-certify in the world frame (the guarantee of this function).
    ok = np.isfinite(sols).all(axis=-1)
    t_fk = _fk_platform(np.where(ok[..., None], sols, 0.0))
    t_fk[..., :3, 3] += p[:, None, :]
    err = np.abs(t_fk[..., :3, :] - t[:, None, :3, :]).max(axis=(-2, -1))
    sols[~(ok & (err <= CERTIFY_TOL))] = np.nan
    return sols


def _nearest_equivalents(
    sols: np.ndarray, q_prev: np.ndarray, lim: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Shift each joint of each solution (..., 8, 6) by whole turns to the value nearest
    ``q_prev`` (..., 6) within ``lim``; return the shifted solutions and their squared
    distances (..., 8) (inf for NaN rows or a joint that fits no turn)."""
    prev = q_prev[..., None, :]
    k = np.round((prev - sols) / _TWO_PI)
    c = sols + _TWO_PI * k
    c = np.where(c > lim[:, 1], c - _TWO_PI, c)
    c = np.where(c < lim[:, 0], c + _TWO_PI, c)
    inside = np.all((c >= lim[:, 0]) & (c <= lim[:, 1]), axis=-1)
    d2 = np.sum((c - prev) ** 2, axis=-1)
    d2 = np.where(inside & np.isfinite(d2), d2, np.inf)
    return c, d2


def ik_closest(
    T_target: ArrayLike,
    platform: ArrayLike,
    q_prev: ArrayLike,
    *,
    joint_limits: ArrayLike | None = None,
) -> np.ndarray:
    """The analytic solution closest to the previous joint vector (Sec. 4.1, Sec. 6.4).

    Metric: the Euclidean norm of the joint change ``‖q − q_prev‖`` [rad] (the paper's
    "smallest Euler distance"). Wrap-around: a revolute joint value and the same value
    ±2π are the same pose; each joint of each solution is first moved by whole turns to
    the value nearest ``q_prev`` that lies within the joint limits (Table 1: ±2π), so the
    returned vector is the nearest *equivalent* and may lie outside (−π, π].

    Args:
        T_target: target pose in the world (4, 4) [mm].
        platform: platform position (3,) [mm].
        q_prev: previous joint vector (6,) [rad].
        joint_limits: (6, 2) [rad]; default :data:`JOINT_LIMITS`.

    Returns:
        Joint angles (6,) [rad].

    Raises:
        InfeasibleError: no solution (``reason="reach"``) or none within the limits
            (``reason="joint_limits"``).
    """
    t = _poses("T_target", T_target)
    if t.shape != (4, 4):
        raise InputError(f"T_target must have shape (4, 4), got {t.shape}; see ik_sequence")
    prev = _vectors("q_prev", q_prev, 6)
    if prev.shape != (6,):
        raise InputError(f"q_prev must have shape (6,), got {prev.shape}")
    sols = ik_all(t, platform)[0]
    if not np.isfinite(sols).any():
        raise InfeasibleError(
            f"target at {np.round(t[:3, 3], 3).tolist()} mm is out of the arm's reach from "
            f"platform {np.round(np.asarray(platform, float), 3).tolist()} mm",
            reason="reach",
        )
    c, d2 = _nearest_equivalents(sols, prev, _limits(joint_limits))
    best = int(np.argmin(d2))
    if not np.isfinite(d2[best]):
        raise InfeasibleError("no ik solution within the joint limits", reason="joint_limits")
    return c[best]


class IkSequence(NamedTuple):
    """Result of :func:`ik_sequence`.

    Attributes:
        q: chosen joint vectors (N, 6) [rad] (unwrapped, continuous); NaN rows where
            ``reachable`` is False.
        reachable: mask (N,) of the targets with an analytic solution within the limits.
    """

    q: np.ndarray
    reachable: np.ndarray


def ik_sequence(
    T_targets: ArrayLike,
    platform: ArrayLike,
    q_start: ArrayLike,
    *,
    joint_limits: ArrayLike | None = None,
) -> IkSequence:
    """Analytic IK along an ordered list of targets, each closest to the previous one.

    The batch version of :func:`ik_closest` (same metric and wrap-around): the 8
    solutions of all targets are computed at once, then target ``i`` takes the solution
    nearest the joint vector chosen for the last reachable target before it (``q_start``
    for the first). Unreachable targets are flagged, not raised, so that a caller can send
    them to :func:`sqp`.

    Args:
        T_targets: target poses in the world (N, 4, 4) [mm].
        platform: platform position (3,) or per target (N, 3) [mm].
        q_start: joint vector before the first target (6,) [rad].
        joint_limits: (6, 2) [rad]; default :data:`JOINT_LIMITS`.
    """
    t = _poses("T_targets", T_targets).reshape(-1, 4, 4)
    q_start = _vectors("q_start", q_start, 6)
    if q_start.shape != (6,):
        raise InputError(f"q_start must have shape (6,), got {q_start.shape}")
    lim = _limits(joint_limits)
    sols = ik_all(t, platform)
    n = len(t)
    q = np.full((n, 6), np.nan)
    reach = np.zeros(n, dtype=bool)
    if n == 0:
        return IkSequence(q, reach)
    slots = _chain_slots(sols, q_start)
    # Unwrap along the chain: q_i = q_prev + wrap(s_i - q_prev) (the nearest equivalent).
    prev = q_start.copy()
    idx = np.flatnonzero(slots >= 0)
    if len(idx):
        w = sols[idx, slots[idx]]
        steps = np.diff(np.vstack([prev, w]), axis=0)
        steps -= _TWO_PI * np.round(steps / _TWO_PI)
        q[idx] = prev + np.cumsum(steps, axis=0)
        reach[idx] = True
    lo, hi = lim[:, 0], lim[:, 1]
    bad = np.flatnonzero(reach & np.any((q < lo) | (q > hi), axis=1))
    if len(bad):
        # A nearest equivalent left the limits: redo from there, step by step, exactly.
        i0 = int(bad[0])
        before = np.flatnonzero(reach[:i0])
        prev = q[before[-1]].copy() if len(before) else q_start.copy()
        q[i0:] = np.nan
        reach[i0:] = False
        for i in range(i0, n):
            c, d2 = _nearest_equivalents(sols[i], prev, lim)
            k = int(np.argmin(d2))
            if np.isfinite(d2[k]):
                prev = c[k]
                q[i] = prev
                reach[i] = True
    return IkSequence(q, reach)


_SEQ_CHUNK = 2048  # targets per block of the slot-transition table


def _chain_slots(sols: np.ndarray, q_start: np.ndarray) -> np.ndarray:
    """Slot (N,) chosen at each target by the wrapped Euclidean distance to the previous
    choice (−1: no solution); exact for the nearest-equivalent metric while no limit binds.

    The (8 × 8) distances between consecutive targets are computed at once; the chain is
    then followed by table look-ups (a gap of unreachable targets is bridged explicitly).
    """
    n = len(sols)
    valid = np.isfinite(sols).all(axis=-1)  # (N, 8)
    S = np.where(valid[..., None], sols, 0.0)
    pen = np.where(valid, 0.0, np.inf)
    nxt = np.empty((max(n - 1, 0), 8), dtype=np.int64)
    for c0 in range(0, n - 1, _SEQ_CHUNK):
        c1 = min(c0 + _SEQ_CHUNK, n - 1)
        d = S[c0 + 1 : c1 + 1, None, :, :] - S[c0:c1, :, None, :]  # (m, a, b, 6)
        d -= _TWO_PI * np.round(d / _TWO_PI)
        dist = np.einsum("mabj,mabj->mab", d, d) + pen[c0 + 1 : c1 + 1, None, :]
        nxt[c0:c1] = np.argmin(dist, axis=2)
    any_valid = valid.any(axis=1)

    def nearest(w: np.ndarray, i: int) -> int:
        d = S[i] - w
        d -= _TWO_PI * np.round(d / _TWO_PI)
        return int(np.argmin(np.sum(d * d, axis=1) + pen[i]))

    slots = np.full(n, -1, dtype=np.int64)
    last_i, last_s = -1, -1
    nxt_l = nxt.tolist()
    ok_l = any_valid.tolist()
    for i in range(n):
        if not ok_l[i]:
            continue
        if last_i == i - 1 and last_i >= 0:
            s = nxt_l[last_i][last_s]
        else:
            s = nearest(q_start if last_i < 0 else S[last_i, last_s], i)
        slots[i] = s
        last_i, last_s = i, s
    return slots


# ----- SQP for the non-recommended region ------------------------------------------------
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


def _pose_jacobian(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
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
    pose, jac = _pose_jacobian(x[:6])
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
            c, d2 = _nearest_equivalents(sols, q0, lim)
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
    t = _poses("T_target", T_target)
    if t.shape != (4, 4):
        raise InputError(f"T_target must have shape (4, 4), got {t.shape}")
    p0 = _vectors("platform0", platform0, 3)
    qs = _vectors("q0", q0, 6)
    if p0.shape != (3,) or qs.shape != (6,):
        raise InputError("platform0 must have shape (3,) and q0 shape (6,)")
    pb = np.asarray(platform_bounds, dtype=float)
    if pb.shape != (3, 2) or np.isnan(pb).any() or np.any(pb[:, 0] > pb[:, 1]):
        raise InputError(f"platform_bounds must be (3, 2) rows [lower, upper], got {pb!r}")
    if np.any(p0 < pb[:, 0]) or np.any(p0 > pb[:, 1]):
        raise InputError(f"platform0 {p0.tolist()} lies outside platform_bounds")
    lim = _limits(joint_limits)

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

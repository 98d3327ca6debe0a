"""The nine-axis painting robot: a UR5 hung from an x-y-z platform (Eq. 8, Table 1).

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

The analytic IK is :mod:`airis.painting.ik`, the SQP :mod:`airis.painting.sqp`.

Example:
    >>> import numpy as np
    >>> T = fk(np.array([100.0, 0.0, 1500.0]), np.zeros(6))
    >>> T.shape
    (4, 4)
"""

from __future__ import annotations

import functools
import math
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from airis.core.dh import DHRow, DHTable, build_model
from airis.core.robot import RobotModel
from airis.core.ur_ik import URKinematics
from airis.errors import InputError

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

#: The closed-form UR solver on Table 1 (platform frame → target frame), ERRATA 04.
UR_IK = URKinematics(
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


# ----- input checks --------------------------------------------------------------------------
def as_poses(name: str, value: ArrayLike) -> np.ndarray:
    """``value`` as finite (..., 4, 4) poses with proper rotations."""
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


def as_vectors(name: str, value: ArrayLike, size: int) -> np.ndarray:
    """``value`` as finite (..., size) vectors."""
    v = np.asarray(value, dtype=float)
    if v.shape[-1:] != (size,):
        raise InputError(f"{name} must have shape ({size},) or (N, {size}), got {v.shape}")
    if not np.all(np.isfinite(v)):
        raise InputError(f"{name} must be finite")
    return v


def as_limits(joint_limits: ArrayLike | None) -> np.ndarray:
    """(6, 2) joint limits [rad]; None: :data:`JOINT_LIMITS`."""
    if joint_limits is None:
        return JOINT_LIMITS
    lim = np.asarray(joint_limits, dtype=float)
    if lim.shape != (6, 2) or np.isnan(lim).any() or np.any(lim[:, 0] > lim[:, 1]):
        raise InputError(f"joint_limits must be (6, 2) rows [lower, upper], got {lim!r}")
    return lim


# ----- forward kinematics ------------------------------------------------------------------
def fk_platform(q: np.ndarray) -> np.ndarray:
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
    p = as_vectors("platform", platform, 3)
    qq = as_vectors("q", q, 6)
    t = fk_platform(qq)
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
    t = as_poses("T_world_target", T_world_target)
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

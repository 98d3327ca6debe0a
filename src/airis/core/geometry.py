"""Small vectorized rotation helpers on numpy arrays.

Quaternions are stored in **xyzw** order (scalar last, as in the TUM trajectory format
and ``scipy.spatial.transform.Rotation``) everywhere in airis. Functions accept
leading batch dimensions ``(...)`` and broadcast where stated.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

__all__ = [
    "RIGID_TOL",
    "matrix_to_quat",
    "pose_from_xyz_rpy",
    "pose_matrices",
    "quat_angle_between",
    "quat_slerp",
    "quat_to_matrix",
    "rigid_transform",
    "rotation_angle_between",
    "rpy_matrix",
]

#: tolerance of :func:`rigid_transform` on RᵀR = I and on the last row (0, 0, 0, 1)
RIGID_TOL = 1e-6


def rigid_transform(name: str, value, *, none_is_identity: bool = True) -> np.ndarray:
    """A validated rigid transform (4, 4): finite, RᵀR = I, det R = +1, last row (0, 0, 0, 1).

    The one check every model input (DH base/tool, UR IK frames, arm mounts) goes through.

    Args:
        name: the parameter's name, for the error message.
        value: array-like (4, 4), or None (the identity unless ``none_is_identity`` is False).

    Returns:
        A read-only float copy.

    Raises:
        InputError: not a finite rigid transform (``param=name``).
    """
    from airis.errors import InputError

    if value is None:
        if not none_is_identity:
            raise InputError("a (4, 4) rigid transform is required", param=name)
        value = np.eye(4)
    try:
        t = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError("must be a (4, 4) rigid transform of numbers", param=name) from None
    if t.shape != (4, 4):
        raise InputError(f"must be a (4, 4) rigid transform, got shape {t.shape}", param=name)
    if not np.all(np.isfinite(t)):
        raise InputError("must be finite", param=name)
    r = t[:3, :3]
    if (
        np.abs(t[3] - (0.0, 0.0, 0.0, 1.0)).max() > RIGID_TOL
        or np.abs(r.T @ r - np.eye(3)).max() > RIGID_TOL
        or np.linalg.det(r) < 0.0
    ):
        raise InputError("is not a rigid transform (rotation not orthonormal/proper)", param=name)
    t.setflags(write=False)
    return t


def _as_quats(q: np.ndarray, name: str = "q") -> np.ndarray:
    q = np.asarray(q, dtype=float)
    if q.ndim == 0 or q.shape[-1] != 4:
        raise ValueError(f"{name} must have shape (..., 4), got {q.shape}")
    return q


def _normalized(q: np.ndarray) -> np.ndarray:
    norm = np.linalg.norm(q, axis=-1, keepdims=True)
    if np.any(norm == 0.0) or not np.all(np.isfinite(norm)):
        raise ValueError("quaternions must be finite and non-zero")
    return q / norm


def quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrices of quaternions.

    Args:
        q: quaternions (..., 4), xyzw; normalised before use.

    Returns:
        Rotation matrices (..., 3, 3).
    """
    q = _normalized(_as_quats(q))
    x, y, z, w = np.moveaxis(q, -1, 0)
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz = x * y, x * z, y * z
    wx, wy, wz = w * x, w * y, w * z
    rows = [
        [1.0 - 2.0 * (yy + zz), 2.0 * (xy - wz), 2.0 * (xz + wy)],
        [2.0 * (xy + wz), 1.0 - 2.0 * (xx + zz), 2.0 * (yz - wx)],
        [2.0 * (xz - wy), 2.0 * (yz + wx), 1.0 - 2.0 * (xx + yy)],
    ]
    return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)


def matrix_to_quat(R: np.ndarray) -> np.ndarray:
    """Quaternions of rotation matrices, sign-normalised to ``w >= 0``.

    Uses scipy's robust conversion (well conditioned for all angles, including pi);
    slightly non-orthogonal input is projected to the nearest rotation.

    Args:
        R: rotation matrices (..., 3, 3).

    Returns:
        Unit quaternions (..., 4), xyzw. One (3, 3) matrix takes a scalar path
        (Shepperd's method, no batch overhead) with the same sign convention.
    """
    R = np.asarray(R, dtype=float)
    if R.shape == (3, 3):
        return _one_matrix_to_quat(R)
    if R.ndim < 2 or R.shape[-2:] != (3, 3):
        raise ValueError(f"R must have shape (..., 3, 3), got {R.shape}")
    batch = R.shape[:-2]
    if R.size == 0:
        return np.zeros((*batch, 4))
    q = Rotation.from_matrix(R.reshape(-1, 3, 3)).as_quat(canonical=True)
    return q.reshape(*batch, 4)


def quat_slerp(q0: np.ndarray, q1: np.ndarray, s: float | np.ndarray) -> np.ndarray:
    """Spherical linear interpolation along the shorter arc.

    ``s = 0`` gives ``q0`` and ``s = 1`` gives ``q1`` or, when ``q0 . q1 < 0``,
    ``-q1`` (the same rotation). Inputs are normalised first.

    Args:
        q0: start quaternions (..., 4), xyzw.
        q1: end quaternions (..., 4), xyzw.
        s: interpolation parameters (...) [-], usually in [0, 1]; broadcast with the
            batch dimensions of ``q0`` and ``q1``.

    Returns:
        Unit quaternions with the broadcast batch shape (..., 4).
    """
    q0 = _normalized(_as_quats(q0, "q0"))
    q1 = _normalized(_as_quats(q1, "q1"))
    s = np.asarray(s, dtype=float)
    dot = np.sum(q0 * q1, axis=-1, keepdims=True)
    q1 = np.where(dot < 0.0, -q1, q1)
    # angle between the unit 4-vectors, accurate for tiny and large angles
    theta = 2.0 * np.arctan2(
        np.linalg.norm(q0 - q1, axis=-1, keepdims=True),
        np.linalg.norm(q0 + q1, axis=-1, keepdims=True),
    )
    s = s[..., None]
    sin_theta = np.sin(theta)
    tiny = sin_theta < 1e-12
    safe = np.where(tiny, 1.0, sin_theta)
    w0 = np.where(tiny, 1.0 - s, np.sin((1.0 - s) * theta) / safe)
    w1 = np.where(tiny, s, np.sin(s * theta) / safe)
    out = w0 * q0 + w1 * q1
    if np.any(tiny):
        out = np.where(tiny, out / np.linalg.norm(out, axis=-1, keepdims=True), out)
    return out


def quat_angle_between(q0: np.ndarray, q1: np.ndarray) -> np.ndarray:
    """Angle of the relative rotation between two orientations.

    Args:
        q0: quaternions (..., 4), xyzw.
        q1: quaternions (..., 4), xyzw; broadcast with ``q0``.

    Returns:
        Angles (...) [rad] in [0, pi].
    """
    q0 = _normalized(_as_quats(q0, "q0"))
    q1 = _normalized(_as_quats(q1, "q1"))
    dot = np.sum(q0 * q1, axis=-1, keepdims=True)
    q1 = np.where(dot < 0.0, -q1, q1)
    return 4.0 * np.arctan2(np.linalg.norm(q0 - q1, axis=-1), np.linalg.norm(q0 + q1, axis=-1))


def rotation_angle_between(R0: np.ndarray, R1: np.ndarray) -> np.ndarray:
    """Angle of the relative rotation ``R0^T R1``.

    Computed with ``atan2(sin, cos)`` so it is accurate near 0 and near pi.

    Args:
        R0: rotation matrices (..., 3, 3).
        R1: rotation matrices (..., 3, 3); broadcast with ``R0``.

    Returns:
        Angles (...) [rad] in [0, pi].
    """
    R0 = np.asarray(R0, dtype=float)
    R1 = np.asarray(R1, dtype=float)
    R = np.swapaxes(R0, -1, -2) @ R1
    cos = 0.5 * (np.trace(R, axis1=-2, axis2=-1) - 1.0)
    skew = np.stack(
        [R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]],
        axis=-1,
    )
    sin = 0.5 * np.linalg.norm(skew, axis=-1)
    return np.arctan2(sin, cos)


def pose_matrices(positions: np.ndarray, quats: np.ndarray) -> np.ndarray:
    """Homogeneous transforms from positions and orientations.

    Args:
        positions: translations (N, 3) [m] (any leading batch shape works).
        quats: orientations (N, 4), xyzw, same batch shape.

    Returns:
        Transforms (N, 4, 4), e.g. ``T_world_tool``.
    """
    positions = np.asarray(positions, dtype=float)
    quats = _as_quats(quats, "quats")
    if positions.shape[-1:] != (3,) or positions.shape[:-1] != quats.shape[:-1]:
        raise ValueError(
            f"positions (..., 3) and quats (..., 4) must share their batch shape, "
            f"got {positions.shape} and {quats.shape}"
        )
    T = np.zeros((*positions.shape[:-1], 4, 4))
    T[..., :3, :3] = quat_to_matrix(quats)
    T[..., :3, 3] = positions
    T[..., 3, 3] = 1.0
    return T


def rpy_matrix(rpy_deg) -> np.ndarray:
    """R = Rz(yaw) · Ry(pitch) · Rx(roll) of ``(roll, pitch, yaw)`` in degrees (3, 3), the
    convention of every airis file that gives an orientation as ``rpy_deg``."""
    r, p, y = np.radians(np.asarray(rpy_deg, dtype=float).reshape(3))
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    return rz @ ry @ rx


def pose_from_xyz_rpy(xyz, rpy_deg) -> np.ndarray:
    """The 4×4 pose ``[rpy_matrix(rpy_deg) | xyz]``."""
    T = np.eye(4)
    T[:3, :3] = rpy_matrix(rpy_deg)
    T[:3, 3] = np.asarray(xyz, dtype=float).reshape(3)
    return T


def _one_matrix_to_quat(m: np.ndarray) -> np.ndarray:
    """Shepperd's method on one orthonormal matrix; w >= 0 (scipy's canonical sign)."""
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    q = np.empty(4)
    if tr > 0.0:
        s = 2.0 * np.sqrt(tr + 1.0)
        q[0] = (m[2, 1] - m[1, 2]) / s
        q[1] = (m[0, 2] - m[2, 0]) / s
        q[2] = (m[1, 0] - m[0, 1]) / s
        q[3] = 0.25 * s
    else:
        i = int(np.argmax((m[0, 0], m[1, 1], m[2, 2])))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(max(1.0 + m[i, i] - m[j, j] - m[k, k], 0.0))
        q[i] = 0.25 * s
        q[j] = (m[j, i] + m[i, j]) / s
        q[k] = (m[k, i] + m[i, k]) / s
        q[3] = (m[k, j] - m[j, k]) / s
    q /= np.sqrt(q @ q)
    if q[3] < 0.0 or (q[3] == 0.0 and q[np.flatnonzero(q)[0]] < 0.0):
        q = -q
    return q

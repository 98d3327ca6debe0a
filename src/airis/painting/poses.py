"""Spray target frames for paper 04 (Wang et al., Appl. Sci. 12, 7219, 2022), Eq. 5.

Eq. 5 is Rodrigues' formula for the rotation taking a fixed axis n0 onto a target
direction a: R = E cos θ + (1 − cos θ) r rᵀ + sin θ [r]×, with θ the angle between n0
and a and r the unit vector along n0 × a.

ERRATA 04: the paper prints "rᵀ × r"; it is the outer product r rᵀ, and r must be
normalized. For a = ±n0 the axis r is undefined: a = n0 gives R = E; a = −n0 is a half
turn about any axis normal to n0, here the x axis (R = diag(1, −1, −1), which is the
paper's Rot(x, π) of Eq. 8 when n0 = +z).

Frame convention (ours, the paper does not spell it out): the frame sits at the surface
point and its +z axis is the spray direction a = −n (n the outward normal). The nozzle
stands off 113 mm along −z of this frame (the paper's T_dis = Trans(0, 0, 113), applied
by the kinematics).

``base="down"`` (default) applies Eq. 5 with n0 = −z on top of the fixed Rot(x, π):
R = R_Eq5(−z → a) · Rot(x, π). Spraying straight down (a horizontal roof) is then the
regular case R = Rot(x, π) and neighbouring frames on a roof differ by small rotations;
the degenerate direction is spraying straight up, which a roof never needs.
``base="up"`` is the paper's literal n0 = +z: every horizontal roof point is then the
degenerate a = −n0 case and the frame's x axis can flip between neighbours.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from airis.errors import InputError

#: Rot(x, π): z axis to −z
ROT_X_PI = np.diag([1.0, -1.0, -1.0])


def rotation_between(n0: np.ndarray, a: np.ndarray) -> np.ndarray:
    """Rotations taking the unit axis ``n0`` onto unit directions ``a`` (Eq. 5).

    Args:
        n0: (3,) unit axis.
        a: (N, 3) unit target directions.

    Returns:
        (N, 3, 3) rotation matrices with ``R @ n0 == a``.
    """
    n0 = np.asarray(n0, float)
    a = np.asarray(a, float)
    v = np.cross(n0, a)  # n0 × a
    s = np.linalg.norm(v, axis=1)  # sin θ
    c = a @ n0  # cos θ
    degenerate = s <= 1e-300
    # r: unit rotation axis (ERRATA 04: normalized); any axis normal to n0 when a = ±n0
    perp = np.cross(n0, [1.0, 0.0, 0.0])
    if np.linalg.norm(perp) < 0.5:
        perp = np.cross(n0, [0.0, 1.0, 0.0])
    perp = np.cross(perp, n0)
    perp /= np.linalg.norm(perp)
    r = np.where(degenerate[:, None], perp, v / np.where(degenerate, 1.0, s)[:, None])
    c = np.where(degenerate, np.sign(c), c)
    s = np.where(degenerate, 0.0, s)
    K = np.zeros((len(a), 3, 3))
    K[:, 0, 1], K[:, 0, 2] = -r[:, 2], r[:, 1]
    K[:, 1, 0], K[:, 1, 2] = r[:, 2], -r[:, 0]
    K[:, 2, 0], K[:, 2, 1] = -r[:, 1], r[:, 0]
    rrT = r[:, :, None] * r[:, None, :]  # ERRATA 04: r rᵀ, not "rᵀ × r"
    return (
        c[:, None, None] * np.eye(3)
        + (1.0 - c)[:, None, None] * rrT
        + s[:, None, None] * K  # Eq. 5
    )


def spray_frames(
    points: np.ndarray,
    normals: np.ndarray,
    *,
    base: Literal["down", "up"] = "down",
) -> np.ndarray:
    """Target frames T_world_target whose +z axis is the spray direction −n.

    Args:
        points: (N, 3) surface points [mm].
        normals: (N, 3) outward normals (normalized here).
        base: ``"down"`` (n0 = −z over Rot(x, π); regular for roofs) or ``"up"`` (the
            paper's literal n0 = +z).

    Returns:
        (N, 4, 4) homogeneous frames; rotation columns are the frame axes.

    Raises:
        InputError: shapes differ, a normal is zero or not finite, or ``base`` is unknown.
    """
    p = np.asarray(points, float).reshape(-1, 3)
    n = np.asarray(normals, float).reshape(-1, 3)
    if p.shape != n.shape:
        raise InputError(f"points {p.shape} and normals {n.shape} differ in shape")
    norm = np.linalg.norm(n, axis=1)
    if not np.all(np.isfinite(norm)) or np.any(norm < 1e-12):
        raise InputError("every normal must be finite and non-zero")
    a = -n / norm[:, None]  # spray direction
    if base == "down":
        R = rotation_between(np.array([0.0, 0.0, -1.0]), a) @ ROT_X_PI
    elif base == "up":
        R = rotation_between(np.array([0.0, 0.0, 1.0]), a)
    else:
        raise InputError(f"unknown frame base {base!r}; choose 'down' or 'up'")
    T = np.zeros((len(p), 4, 4))
    T[:, :3, :3] = R
    T[:, :3, 3] = p
    T[:, 3, 3] = 1.0
    return T

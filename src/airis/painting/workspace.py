"""The recommended workspace of the painting robot: the largest inscribed cylinder.

Paper 04 (Wang et al.), Sec. 4 and Eq. 13. The recommended working area of the UR5
(Fig. 13) is taken as a full ball of radius ``r`` (the reach, 850 mm) about the shoulder;
the paper removes nothing for the 151 mm-diameter column about the base axis when sizing
the cylinder ("the green area is assumed to be a complete ball"), and keeps the arm's end
below a plane ``163`` mm from the ball's centre toward the mount (no collision with the
platform). The painting volume of one platform stop is the largest cylinder, coaxial with
joint 1, inside the ball and below that plane. With ``θ`` the elevation of the cylinder's
lower rim on the ball (negative: below the centre), Eq. 13::

    V(θ) = π (r cos θ)² · (163 − r sin θ)

``dV/dθ = 0`` gives ``3 r sin²θ − 2·163·sin θ − r = 0``, so
``sin θ = (163 − sqrt(163² + 3 r²)) / (3 r)``; for ``r = 850`` mm: ``θ = −0.543`` rad,
radius ``r cos θ = 727.6`` mm, height ``163 − r sin θ = 602.4`` mm (the paper's values and
ERRATA 04's check). If the top plane is too far up to bind (the rim of the top face would
leave the ball), the symmetric cylinder is used instead (see :func:`workspace_cylinder`).

Choices where the paper is silent: the ball is centred on the shoulder (origin of DH frame 1,
``d1`` from the base along joint 1's axis); ``163`` mm (``top_offset``) is measured from that
centre along the axis toward the mount (world +z, since the arm hangs, Eq. 8); the points the
cylinder must contain are the flange points ``T·T_dis⁻¹·T_tool⁻¹`` (Eq. 27, Fig. 25; see
:func:`airis.painting.nine_axis.flange_positions`), not the paint targets themselves.

Observed (tested): with a vertical spray axis, every flange point of the cylinder has an
analytic IK solution except those within ``d4 = 109.2`` mm of joint 1's axis (the shoulder
singularity: the wrist centre must keep ``d4`` from that axis); the paper's 151 mm-diameter
column (``core_radius`` 75.5 mm, UR's figure) is narrower. :func:`in_recommended` can
exclude a core column on request; pass ``core_radius=109.2`` for the IK's exact one.

Example:
    >>> cyl = workspace_cylinder()
    >>> round(cyl.theta, 3), round(cyl.radius, 1), round(cyl.height, 1)
    (-0.543, 727.6, 602.4)
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from airis.errors import InfeasibleError, InputError
from airis.painting.nine_axis import ROT_X_PI, T_FLANGE_TARGET, TABLE1_DH

logger = logging.getLogger(__name__)

__all__ = [
    "CORE_DIAMETER_MM",
    "REACH_MM",
    "TOP_OFFSET_MM",
    "Cylinder",
    "in_recommended",
    "platform_height_range",
    "targets_in_recommended",
    "workspace_cylinder",
]

#: UR5 reach, the ball radius ``r`` of Eq. 13 [mm].
REACH_MM: float = 850.0
#: Height of the top plane above the ball's centre (toward the mount), Eq. 13 [mm].
TOP_OFFSET_MM: float = 163.0
#: Diameter of the non-recommended column about joint 1's axis, Sec. 4 (Fig. 13) [mm].
CORE_DIAMETER_MM: float = 151.0

_SHOULDER_BASE = (0.0, 0.0, TABLE1_DH.rows[0].d)  # origin of DH frame 1 in DH frame 0 [mm]


@dataclass(frozen=True)
class Cylinder:
    """A vertical cylinder of the recommended region, placed in the robot base frame.

    The robot base frame is DH frame 0 of Table 1; the arm hangs (Eq. 8), so its +z axis
    points down in the world and ``axis_base = (0, 0, −1)`` points up, toward the mount.

    Attributes:
        theta: Eq. 13 angle of the lower rim on the ball [rad] (negative: below the centre).
        radius: cylinder radius [mm].
        height: cylinder height [mm].
        reach: radius of the ball ``r`` [mm].
        top_offset: distance of the top face from the ball's centre along ``axis_base``
            [mm] (the bottom face is at ``top_offset − height``).
        centre_base: the ball's centre in the base frame (3,) [mm] (default: the shoulder).
        axis_base: unit cylinder axis in the base frame, pointing to the top face (3,).
        core_radius: radius of the non-recommended column about the axis that
            :func:`in_recommended` excludes on request [mm].
    """

    theta: float
    radius: float
    height: float
    reach: float
    top_offset: float
    centre_base: tuple[float, float, float] = _SHOULDER_BASE
    axis_base: tuple[float, float, float] = (0.0, 0.0, -1.0)
    core_radius: float = CORE_DIAMETER_MM / 2.0

    def __post_init__(self) -> None:
        for key in ("theta", "radius", "height", "reach", "top_offset", "core_radius"):
            v = getattr(self, key)
            try:
                v = float(v)
            except (TypeError, ValueError) as exc:
                raise InputError(f"cylinder: {key} must be a number, got {v!r}") from exc
            if not math.isfinite(v):
                raise InputError(f"cylinder: {key} must be finite, got {v}")
            object.__setattr__(self, key, v)
        if self.radius <= 0 or self.height <= 0 or self.reach <= 0 or self.core_radius < 0:
            raise InputError("cylinder: radius, height and reach must be > 0, core_radius >= 0")
        c = np.asarray(self.centre_base, dtype=float)
        a = np.asarray(self.axis_base, dtype=float)
        if c.shape != (3,) or a.shape != (3,) or not np.all(np.isfinite(np.r_[c, a])):
            raise InputError("cylinder: centre_base and axis_base must be 3 finite numbers")
        norm = float(np.linalg.norm(a))
        if norm < 1e-12:
            raise InputError("cylinder: axis_base must be non-zero")
        object.__setattr__(self, "centre_base", tuple(float(x) for x in c))
        object.__setattr__(self, "axis_base", tuple(float(x) for x in a / norm))

    @property
    def volume(self) -> float:
        """``π radius² height`` [mm³] (Eq. 13's V)."""
        return math.pi * self.radius**2 * self.height

    @property
    def centre_platform(self) -> np.ndarray:
        """The ball's centre in the platform frame (3,) [mm] (world = platform + this)."""
        return ROT_X_PI[:3, :3] @ np.asarray(self.centre_base)

    @property
    def axis_platform(self) -> np.ndarray:
        """The cylinder axis in the platform (= world) axes (3,), toward the top face."""
        return ROT_X_PI[:3, :3] @ np.asarray(self.axis_base)


def workspace_cylinder(
    reach: float = REACH_MM,
    top_offset: float = TOP_OFFSET_MM,
    *,
    centre_base: ArrayLike = _SHOULDER_BASE,
    core_radius: float = CORE_DIAMETER_MM / 2.0,
) -> Cylinder:
    """The largest cylinder coaxial with joint 1 in the reach ball, below the top plane (Eq. 13).

    Regimes (``b`` = depth of the lower rim below the centre, ``c = top_offset``):
    ``b = (sqrt(c² + 3 r²) − c) / 3`` when ``b ≥ |c|`` (the top face then lies inside the
    ball; Eq. 13's optimum); otherwise the symmetric cylinder with half-height
    ``min(c, r/√3)`` (the plane binds at ``c``, or not at all beyond ``r/√3``).

    Args:
        reach: ball radius ``r`` [mm] (> 0).
        top_offset: ``c``, distance of the top plane from the centre toward the mount [mm]
            (> −reach).
        centre_base: the ball's centre in the robot base frame (3,) [mm] (default: the
            shoulder, ``(0, 0, d1)``).
        core_radius: radius of the non-recommended column (Sec. 4: 151 mm diameter) [mm].

    Returns:
        The :class:`Cylinder`.

    Raises:
        InputError: ``reach <= 0`` or ``top_offset <= −reach`` (no cylinder).
    """
    r, c = float(reach), float(top_offset)
    if not (math.isfinite(r) and math.isfinite(c)) or r <= 0:
        raise InputError(f"reach must be a finite number > 0, got {reach!r}")
    if c <= -r:
        raise InputError(f"top_offset must be > -reach ({-r}), got {c}")
    b = (math.sqrt(c * c + 3.0 * r * r) - c) / 3.0  # Eq. 13: dV/dθ = 0
    if b >= abs(c):
        top = c
    else:  # top face would leave the ball: symmetric cylinder
        b = min(c, r / math.sqrt(3.0))
        top = b
    theta = -math.asin(b / r)
    cyl = Cylinder(
        theta=theta,
        radius=r * math.cos(theta),
        height=top + b,
        reach=r,
        top_offset=top,
        centre_base=tuple(np.asarray(centre_base, dtype=float)),  # type: ignore[arg-type]
        core_radius=core_radius,
    )
    logger.debug("workspace cylinder: theta %.4f rad, radius %.1f, height %.1f mm",
                 cyl.theta, cyl.radius, cyl.height)  # fmt: skip
    return cyl


def in_recommended(
    points: ArrayLike,
    cylinder: Cylinder,
    platform: ArrayLike,
    *,
    exclude_core: bool = False,
) -> np.ndarray:
    """Which points lie in the recommended cylinder at a platform position.

    A flange point inside the cylinder can be reached without moving the platform (the
    paper's recommended region); the analytic IK (:func:`~airis.painting.ik.
    ik_all`) may still find no solution for an unusual spray direction.

    Args:
        points: flange points (N, 3) or (3,) in the world frame [mm] (see
            :func:`airis.painting.nine_axis.flange_positions`; use
            :func:`targets_in_recommended` for target poses).
        cylinder: the region (:func:`workspace_cylinder`).
        platform: platform position ``(t_x, t_y, t_z)`` (3,) [mm]; the robot base sits at
            ``Trans(platform) · Rot(x, π)`` (Eq. 8).
        exclude_core: also exclude the column of radius ``cylinder.core_radius`` about
            joint 1's axis (the paper does not when sizing the cylinder).

    Returns:
        Boolean mask (N,) (a scalar-shaped array for one point).
    """
    x = np.asarray(points, dtype=float)
    p = np.asarray(platform, dtype=float)
    if x.shape[-1:] != (3,) or x.ndim > 2:
        raise InputError(f"points must have shape (N, 3) or (3,), got {x.shape}")
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise InputError(f"platform must be 3 finite numbers, got {p!r}")
    if not isinstance(cylinder, Cylinder):
        raise InputError(f"cylinder must be a Cylinder, got {type(cylinder).__name__}")
    v = x - (p + cylinder.centre_platform)
    axis = cylinder.axis_platform
    s = v @ axis
    rho2 = np.sum(v * v, axis=-1) - s * s
    with np.errstate(invalid="ignore"):
        inside = (
            (s <= cylinder.top_offset)
            & (s >= cylinder.top_offset - cylinder.height)
            & (rho2 <= cylinder.radius**2)
        )
        if exclude_core:
            inside &= rho2 > cylinder.core_radius**2
    return inside


def targets_in_recommended(
    T_world_target: ArrayLike,
    cylinder: Cylinder,
    platform: ArrayLike,
    *,
    exclude_core: bool = False,
) -> np.ndarray:
    """:func:`in_recommended` for target poses (N, 4, 4) or (4, 4) in the world [mm].

    The flange point of each target, ``T · (T_tool · T_dis)⁻¹`` (Eq. 27), is tested.
    """
    t = np.asarray(T_world_target, dtype=float)
    if t.shape[-2:] != (4, 4) or t.ndim > 3:
        raise InputError(f"T_world_target must have shape (N, 4, 4) or (4, 4), got {t.shape}")
    flange = t[..., :3, 3] - t[..., :3, :3] @ T_FLANGE_TARGET[:3, 3]
    return in_recommended(flange, cylinder, platform, exclude_core=exclude_core)


def platform_height_range(points: ArrayLike, cylinder: Cylinder) -> tuple[float, float]:
    """Platform heights ``t_z`` [mm] at which every point's height fits the cylinder.

    The cylinder spans world heights ``t_z + centre_z + [top_offset − height, top_offset]``
    (the arm hangs, so its axis is world z); any ``t_z`` in the returned closed interval
    puts all ``points`` within that span (their horizontal placement is not considered).

    Args:
        points: flange points (N, 3) in the world frame [mm], N ≥ 1.
        cylinder: the region (:func:`workspace_cylinder`).

    Returns:
        ``(t_z_min, t_z_max)`` [mm].

    Raises:
        InfeasibleError: the points' height span exceeds the cylinder's height
            (``reason="height"``).
    """
    x = np.asarray(points, dtype=float).reshape(-1, 3)
    if len(x) == 0 or not np.all(np.isfinite(x)):
        raise InputError("points must be a non-empty finite (N, 3) array")
    axis = cylinder.axis_platform
    if not np.allclose(np.abs(axis), (0.0, 0.0, 1.0)):
        raise InputError("platform_height_range needs a vertical cylinder axis")
    sign = float(np.sign(axis[2]))
    z_lo = cylinder.top_offset - cylinder.height
    z_hi = cylinder.top_offset
    if sign < 0:
        z_lo, z_hi = -z_hi, -z_lo
    c = float(cylinder.centre_platform[2])
    lo = float(x[:, 2].max()) - c - z_hi
    hi = float(x[:, 2].min()) - c - z_lo
    if lo > hi:
        span = float(np.ptp(x[:, 2]))
        raise InfeasibleError(
            f"points span {span:.1f} mm in height, the cylinder only {cylinder.height:.1f} mm",
            reason="height",
        )
    return lo, hi

"""CHARMIE's omnidirectional base: four 203 mm omni wheels under a regular octagon.

Paper 03 (Ribeiro et al., CHARMIE), Sec. 2.1.1 "Motion Platform": a regular octagon
0.54 m across (corner to corner, so the inradius is ``0.27·cos(π/8) = 0.2494`` m), four
203 mm double omni wheels with MacPherson suspension, and the remark that a wheel may lose
contact with the floor (the current sensors tell which one). The paper prints no kinematic
equations, no wheel angles and no centre distance; the model below is the standard one and
its defaults are ours.

Frames and conventions:

* body frame: x forward, y left, z up, origin at the octagon's centre; body twist
  ``v_body = (vx, vy, ω)`` [m/s, m/s, rad/s].
* wheel ``i`` sits at angle ``α_i`` about the centre (its contact point at
  ``L·(cos α_i, sin α_i)``) with its drive direction tangential, ``(−sin α_i, cos α_i)``;
  its free rollers roll along the radial direction ``(cos α_i, sin α_i)``, so radial motion
  costs no wheel rotation. A positive wheel speed pushes the body counter-clockwise.
* wheel speeds ``ω_i`` [rad/s], wheel radius ``r`` [m]::

      ω_i = (−sin α_i · vx + cos α_i · vy + L · ω) / r          # inverse kinematics

Defaults: ``α = 45°, 135°, 225°, 315°`` (one wheel under every other face of the octagon,
the usual X layout; the paper gives no angles); the octagon's side is
``0.54·sin(π/8) = 0.2067`` m, just longer than the 0.203 m wheel, so each wheel fits in a
face with its outer side flush with it: ``L = inradius − WHEEL_WIDTH / 2`` with an assumed
0.05 m wide double wheel, ``L = 0.2244`` m.

Forward kinematics is the least-squares inverse over the wheels that touch the floor
(``faulty_wheels`` are excluded): with four or three working wheels the body twist is
determined, with fewer it is not (:class:`~airis.errors.InfeasibleError`, reason
``"wheels"``). :func:`integrate` moves a pose by a constant body twist exactly (the SE(2)
exponential).

Example:
    >>> base = OmniBase()
    >>> w = base.inverse([0.3, 0.0, 0.0])
    >>> [round(float(x), 4) for x in w]
    [-2.09, -2.09, 2.09, 2.09]
    >>> [round(float(x), 12) for x in base.forward(w)]
    [0.3, 0.0, 0.0]
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from airis.core.checks import require_finite, require_finite_vector, require_int
from airis.errors import InfeasibleError, InputError

logger = logging.getLogger(__name__)

__all__ = [
    "ACROSS_CORNERS",
    "DEFAULT_CENTRE_DISTANCE",
    "DEFAULT_WHEEL_ANGLES",
    "INRADIUS",
    "WHEEL_RADIUS",
    "WHEEL_WIDTH",
    "OmniBase",
    "integrate",
]

#: Octagon size across corners (Sec. 2.1.1: "a regular octagonal shape with a 54 cm
#: diameter") [m].
ACROSS_CORNERS: float = 0.54
#: Octagon inradius (centre to the middle of a face): ``0.27·cos(π/8)`` [m].
INRADIUS: float = 0.5 * ACROSS_CORNERS * math.cos(math.pi / 8)
#: Octagon side length: ``0.54·sin(π/8)`` [m].
SIDE: float = ACROSS_CORNERS * math.sin(math.pi / 8)
#: Wheel radius of the 203 mm omni wheels (Sec. 2.1.1) [m].
WHEEL_RADIUS: float = 0.1015
#: Width of a double omni wheel, our assumption (not in the paper) [m].
WHEEL_WIDTH: float = 0.05
#: Default centre distance: the wheel's outer side flush with its octagon face [m].
DEFAULT_CENTRE_DISTANCE: float = INRADIUS - 0.5 * WHEEL_WIDTH
#: Default wheel mounting angles, 45°, 135°, 225°, 315° (ours; the paper gives none) [rad].
DEFAULT_WHEEL_ANGLES: tuple[float, ...] = tuple(math.radians(a) for a in (45, 135, 225, 315))


def _vector(name: str, value: ArrayLike, size: int) -> np.ndarray:
    v = np.asarray(value, dtype=float)
    if v.shape[-1:] != (size,):
        raise InputError(f"needs {size} values per row, got shape {v.shape}", param=name)
    if not np.all(np.isfinite(v)):
        raise InputError("must be finite", param=name)
    return v


@dataclass(frozen=True)
class OmniBase:
    """Kinematics of a base with ``n`` omni wheels on a circle (CHARMIE: four).

    Attributes:
        wheel_radius: wheel radius ``r`` [m] (> 0).
        wheel_angles: mounting angle ``α_i`` of each wheel about the centre, from body x,
            counter-clockwise [rad] (at least three wheels, distinct).
        centre_distance: distance ``L`` from the centre to each wheel's contact point [m]
            (> 0).
        faulty_wheels: indices of wheels that have lost floor contact (they spin as
            commanded but move nothing); any iterable of ints, stored as a sorted tuple.

    Raises:
        InputError: a non-positive radius or distance, fewer than three or coinciding
            wheel angles, a faulty index out of range or repeated.
    """

    wheel_radius: float = WHEEL_RADIUS
    wheel_angles: tuple[float, ...] = DEFAULT_WHEEL_ANGLES
    centre_distance: float = DEFAULT_CENTRE_DISTANCE
    faulty_wheels: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        r = require_finite("wheel_radius", self.wheel_radius, lo=0.0, lo_open=True)
        object.__setattr__(self, "wheel_radius", r)
        dist = require_finite("centre_distance", self.centre_distance, lo=0.0, lo_open=True)
        object.__setattr__(self, "centre_distance", dist)
        angles = require_finite_vector("wheel_angles", self.wheel_angles)
        if len(angles) < 3:
            raise InputError(f"needs at least 3 wheels, got {len(angles)}", param="wheel_angles")
        wrapped = np.mod(np.array(angles), 2.0 * math.pi)
        gaps = np.abs(wrapped[:, None] - wrapped[None, :])
        gaps = np.minimum(gaps, 2.0 * math.pi - gaps)
        if np.any(gaps[np.triu_indices(len(angles), 1)] < 1e-9):
            raise InputError("wheel angles must be distinct", param="wheel_angles")
        object.__setattr__(self, "wheel_angles", angles)
        faulty = [
            require_int("faulty_wheels", i, lo=0, hi=len(angles) - 1) for i in self.faulty_wheels
        ]
        if len(set(faulty)) != len(faulty):
            raise InputError(f"repeated wheel index in {faulty}", param="faulty_wheels")
        object.__setattr__(self, "faulty_wheels", tuple(sorted(faulty)))

    @property
    def n_wheels(self) -> int:
        """Number of wheels."""
        return len(self.wheel_angles)

    @property
    def working_wheels(self) -> tuple[int, ...]:
        """Indices of the wheels in floor contact."""
        return tuple(i for i in range(self.n_wheels) if i not in self.faulty_wheels)

    @property
    def jacobian(self) -> np.ndarray:
        """Wheel Jacobian ``J`` (n, 3) with ``wheel_speeds = J @ v_body`` [rad/m, rad]."""
        a = np.array(self.wheel_angles)
        rows = np.stack([-np.sin(a), np.cos(a), np.full_like(a, self.centre_distance)], axis=1)
        return rows / self.wheel_radius

    def wheel_positions(self) -> np.ndarray:
        """Contact points of the wheels in the body frame (n, 2) [m]."""
        a = np.array(self.wheel_angles)
        return self.centre_distance * np.stack([np.cos(a), np.sin(a)], axis=1)

    def inverse(self, v_body: ArrayLike) -> np.ndarray:
        """Wheel speeds for a body twist (inverse kinematics).

        Args:
            v_body: body twist ``(vx, vy, ω)`` (3,) or (N, 3) [m/s, m/s, rad/s].

        Returns:
            Wheel speeds (n,) or (N, n) [rad/s], faulty wheels included (as commanded).
        """
        v = _vector("v_body", v_body, 3)
        return v @ self.jacobian.T  # ω_i = (−sin α_i vx + cos α_i vy + L ω) / r

    def forward(self, wheel_speeds: ArrayLike) -> np.ndarray:
        """Body twist from wheel speeds by least squares over the working wheels.

        The faulty wheels' speeds are ignored; the twist is ``pinv(J_w) @ ω_w`` with
        ``J_w`` the rows of :attr:`jacobian` of the working wheels.

        Args:
            wheel_speeds: measured wheel speeds (n,) or (N, n) [rad/s].

        Returns:
            Body twist (3,) or (N, 3) [m/s, m/s, rad/s].

        Raises:
            InfeasibleError: fewer than three working wheels, or working wheels that do
                not determine the twist (reason ``"wheels"``).
        """
        w = _vector("wheel_speeds", wheel_speeds, self.n_wheels)
        working = list(self.working_wheels)
        jw = self.jacobian[working]
        if len(working) < 3 or np.linalg.matrix_rank(jw) < 3:
            raise InfeasibleError(
                f"wheels {list(self.faulty_wheels)} lost contact: the {len(working)} "
                "working wheels do not determine the body twist",
                reason="wheels",
            )
        return w[..., working] @ np.linalg.pinv(jw).T

    def integrate(self, pose: ArrayLike, v_body: ArrayLike, dt: float) -> np.ndarray:
        """The pose after ``dt`` at constant body twist (see :func:`integrate`)."""
        return integrate(pose, v_body, dt)


def integrate(pose: ArrayLike, v_body: ArrayLike, dt: float) -> np.ndarray:
    """Move a planar pose by a constant body twist, exactly (SE(2) exponential).

    ``T(t + dt) = T(t) · exp(dt · [v_body])``: the body translates along a circular arc
    (a straight line when ``ω = 0``)::

        Δθ = ω dt
        Δp_body = V(Δθ) · (vx, vy) dt,  V = [[sin Δθ/Δθ, −(1 − cos Δθ)/Δθ],
                                             [(1 − cos Δθ)/Δθ, sin Δθ/Δθ]]
        p ← p + R(yaw) Δp_body,  yaw ← yaw + Δθ

    Args:
        pose: ``(x, y, yaw)`` in the world frame [m, m, rad].
        v_body: body twist ``(vx, vy, ω)`` [m/s, m/s, rad/s].
        dt: duration [s] (>= 0).

    Returns:
        The new pose (3,), yaw wrapped to [−π, π).

    Example:
        >>> p = integrate([0.0, 0.0, 0.0], [1.0, 0.0, math.pi / 2], 1.0)
        >>> [round(float(x), 6) for x in p]
        [0.63662, 0.63662, 1.570796]
    """
    x, y, yaw = require_finite_vector("pose", np.asarray(pose, dtype=float).tolist(), size=3)
    vx, vy, om = require_finite_vector("v_body", np.asarray(v_body, dtype=float).tolist(), size=3)
    dt = require_finite("dt", dt, lo=0.0)
    th = om * dt
    if abs(th) < 1e-4:  # Taylor series of sin θ/θ and (1 − cos θ)/θ
        s = 1.0 - th * th / 6.0 + th**4 / 120.0
        c = th / 2.0 - th**3 / 24.0 + th**5 / 720.0
    else:
        s = math.sin(th) / th
        c = (1.0 - math.cos(th)) / th
    dx = (s * vx - c * vy) * dt
    dy = (c * vx + s * vy) * dt
    cy, sy = math.cos(yaw), math.sin(yaw)
    new_yaw = (yaw + th + math.pi) % (2.0 * math.pi) - math.pi
    return np.array([x + cy * dx - sy * dy, y + sy * dx + cy * dy, new_yaw])

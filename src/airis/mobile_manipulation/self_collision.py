"""Arm-to-platform clearances of a mobile manipulator from coal (the general option of
paper 01's self-collision avoidance, Sec. 4.2.2).

The paper evaluates two hand-picked point/plane pairs (elbow above the platform top,
wrist ahead of its front, Sec. 5.2). This module computes the real distances instead:
each arm body carries a capsule along the kinematic skeleton, from its joint's origin to
the next joint's origin (or to the end-effector frame for the last body); both ends are
fixed in that body for any Pinocchio chain (DH-built or URDF), so the capsule moves
rigidly with it. The platform is a box fixed in the ``platform`` frame. For each capsule
coal returns the signed distance d_j and the witness points; with the platform point
fixed in the platform frame, Eq. 22 gives

    ∂d_j/∂q = −nᵀ J_p1(q)

where n is coal's unit normal from the capsule to the box and J_p1 is the translational
Jacobian of the capsule's witness point in the platform frame, with the platform columns
zero (the platform moves both bodies together). Capsule radii and the box are named
options; :data:`ITRI_PLATFORM_BOX` is a reconstruction sized from the paper's clearance
planes (elbow plane 0.5 m above the axle, wrist plane 0.37 m ahead of it: with the default
radii the box lies 2-3 cm inside them, so a zero paper distance still leaves a gap, as
the paper says of its own choice).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import coal
import numpy as np
import pinocchio as pin

from airis.errors import InputError

#: (min corner, max corner) of the ITRI platform box in the platform frame [m]
#: (reconstruction; the paper gives only the clearance planes of Sec. 5.2).
ITRI_PLATFORM_BOX = ((-0.45, -0.30, -0.15), (0.30, 0.30, 0.42))
#: Capsule radii per arm body, from the lift outward (UR5-like) [m]; the lift and the
#: shoulder body (the first two) sit on the platform and are not checked by default.
ITRI_CAPSULE_RADII = (0.07, 0.06, 0.06, 0.05, 0.045, 0.045, 0.04)


class Clearance(NamedTuple):
    """Distances of the checked arm bodies to the platform at one configuration.

    Attributes:
        distance: signed distances (m,) [m] (negative: penetration).
        gradient: ∂d_j/∂q (m, n), platform columns zero.
        bodies: names of the checked joints (m,).
    """

    distance: np.ndarray
    gradient: np.ndarray
    bodies: tuple[str, ...]


@dataclass(frozen=True)
class PlatformBox:
    """An axis-aligned box in the platform frame: ``lower``/``upper`` corners [m]."""

    lower: tuple[float, float, float]
    upper: tuple[float, float, float]

    def __post_init__(self) -> None:
        lo, hi = np.asarray(self.lower, float), np.asarray(self.upper, float)
        if lo.shape != (3,) or hi.shape != (3,) or not np.all(np.isfinite(np.r_[lo, hi])):
            raise InputError("platform box corners must be 3 finite numbers each")
        if np.any(hi <= lo):
            raise InputError(f"platform box upper {tuple(hi)} must exceed lower {tuple(lo)}")


class PlatformClearance:
    """Coal distances between the arm's body capsules and the platform box.

    Args:
        robot: a :class:`~airis.mobile_manipulation.mobile_manipulator.MobileManipulator`.
        box: the platform box (default :data:`ITRI_PLATFORM_BOX`).
        radii: capsule radius per arm body [m], from the first joint after the platform
            (default :data:`ITRI_CAPSULE_RADII`, cycled with its last value if the arm has
            more bodies).
        skip: number of arm bodies next to the platform that are not checked (default 2:
            the lift and shoulder of the ITRI robot; use 1 for an arm without a lift).

    Raises:
        InputError: bad radii, box or skip.
    """

    def __init__(
        self,
        robot,
        box: PlatformBox | None = None,
        radii: tuple[float, ...] | None = None,
        skip: int = 2,
    ) -> None:
        self.robot = robot
        m = robot.model.model
        self._model = m
        self._data = m.createData()
        box = box or PlatformBox(*ITRI_PLATFORM_BOX)
        lo, hi = np.asarray(box.lower, float), np.asarray(box.upper, float)
        self._box = coal.Box(*(hi - lo))
        self._box_tf = coal.Transform3s(np.eye(3), 0.5 * (lo + hi))
        self._plat = m.getFrameId("platform")
        ee_frame = m.frames[m.getFrameId(robot.ee_frame)]
        chain = [int(j) for j in m.supports[ee_frame.parentJoint] if j > 3]
        if not (0 <= skip < len(chain)):
            raise InputError(f"skip must be in [0, {len(chain) - 1}], got {skip}")
        radii = tuple(ITRI_CAPSULE_RADII if radii is None else radii)
        if not radii or any(not np.isfinite(r) or r <= 0 for r in radii):
            raise InputError(f"capsule radii must be positive, got {radii}")
        # capsule ends in the body frame of each joint: its origin and the next joint's
        # placement (fixed in this body), or the end-effector frame for the last body
        self._caps: list[tuple[int, np.ndarray, coal.Capsule]] = []
        names = []
        for i, j in enumerate(chain):
            end = (
                m.jointPlacements[chain[i + 1]].translation
                if i + 1 < len(chain)
                else ee_frame.placement.translation
            )
            r = radii[min(i, len(radii) - 1)]
            if i < skip:
                continue
            end = np.array(end, dtype=float)
            self._caps.append((j, end, coal.Capsule(r, max(float(np.linalg.norm(end)), 1e-9))))
            names.append(m.names[j])
        self.bodies = tuple(names)
        self._req = coal.DistanceRequest()
        self._res = coal.DistanceResult()

    def __call__(self, q: np.ndarray) -> Clearance:
        """Distances and gradients at ``q`` (see module doc)."""
        m, d = self._model, self._data
        pin.computeJointJacobians(m, d, np.asarray(q, dtype=float))
        pin.updateFramePlacements(m, d)
        T_wp = d.oMf[self._plat]
        R_pw = T_wp.rotation.T
        dist = np.empty(len(self._caps))
        grad = np.zeros((len(self._caps), m.nv))
        for k, (j, end, cap) in enumerate(self._caps):
            T_pj = T_wp.actInv(d.oMi[j])  # body frame in the platform frame
            a = T_pj.translation
            b = T_pj.act(end)
            axis = b - a
            length = np.linalg.norm(axis)
            z = axis / length if length > 1e-12 else np.array([0.0, 0.0, 1.0])
            tf = coal.Transform3s(_rotation_to_z(z), 0.5 * (a + b))
            self._res.clear()
            dist[k] = coal.distance(cap, tf, self._box, self._box_tf, self._req, self._res)
            p1 = np.asarray(self._res.getNearestPoint1())  # on the capsule, platform frame
            n = np.asarray(self._res.normal)  # capsule -> box
            J = pin.getJointJacobian(m, d, j, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            o_w = d.oMi[j].translation
            p1_w = T_wp.act(p1)
            Jp = J[:3] - np.cross(p1_w - o_w, J[3:].T).T  # v_p = v_o + ω × (p − o)
            g = -(n @ (R_pw @ Jp))
            g[:3] = 0.0
            grad[k] = g
        return Clearance(dist, grad, self.bodies)


def _rotation_to_z(z: np.ndarray) -> np.ndarray:
    """A rotation whose third column is the unit vector ``z``."""
    x = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = x - (x @ z) * z
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])

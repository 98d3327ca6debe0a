"""CHARMIE's tendon hand closing around a can: 16 joints on 5 servos.

Paper 03 (Ribeiro et al., CHARMIE), Sec. 2.1.3 and Fig. 5: five InMoov-style fingers, each
pulled by one servo in the forearm through fishing-line tendons; the thumb has 2 joints,
the index and middle fingers 3, the ring and little fingers 4. ERRATA 03: these sum to 16
(the paper says seventeen), so the hand has 16 joints on 5 actuators and the arm 5 + 16 =
21 DOF, not 22. Issue 14 item 6: the fingers close in the paper's order (thumb, then index
to little) and the arm lifts at most 0.4 kg (Sec. 2.1.3: "a maximum load of around 400 g").

The paper gives no tendon equations or finger dimensions; the model here is ours:

* each finger is a planar chain in its own plane, perpendicular to the can's axis, so the
  can is a circle of radius ``R`` centred at ``(0, −R)`` touching the palm line ``y = 0`` at
  the origin; the finger's base joint is at ``(b, 0)`` and, open, the finger lies straight
  along +x. Joint angles ``θ_j ≥ 0`` curl the finger clockwise, towards the can; link ``j``
  points along ``−Σ_{k≤j} θ_k``.
* the tendon moves every free joint together: a servo excursion ``ds`` turns joint ``j`` by
  ``c_j · ds`` (coupling ratios, proximal to distal), each joint stopping at its limit.
* a link that touches the can stops: it and all joints proximal to it are blocked, and the
  tendon keeps closing the distal joints until the last link touches or every free joint
  is at its limit (the usual underactuated, self-adapting grasp).
* the fingers close one after the other in :data:`CLOSING_ORDER`; the grasp succeeds when
  every finger touches the can and the thumb and at least one other finger wrap past the
  can's equator (a contact below its centre, so palm and fingers enclose it).

Contacts are found by a scan over the servo excursion refined by bisection, so each contact
point lies on the can's surface to about 1e-12 m.

Example:
    >>> g = grasp(0.033)
    >>> g.success, g.joint_angles.shape, g.order[0]
    (True, (16,), 'thumb')
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from airis.core.checks import require_finite, require_finite_vector
from airis.errors import InfeasibleError, InputError

logger = logging.getLogger(__name__)

__all__ = [
    "CLOSING_ORDER",
    "FINGERS",
    "MAX_PAYLOAD",
    "N_JOINTS",
    "Contact",
    "Finger",
    "Grasp",
    "grasp",
]

#: Heaviest load the arm lifts (Sec. 2.1.3, "around 400 g") [kg].
MAX_PAYLOAD: float = 0.4
#: The paper's closing order: the thumb first, then index to little.
CLOSING_ORDER: tuple[str, ...] = ("thumb", "index", "middle", "ring", "little")
_SCAN_STEP = 0.002  # servo excursion scan step [rad]
_TOL = 1e-13  # bisection tolerance on the excursion [rad]


@dataclass(frozen=True)
class Finger:
    """One tendon finger (our dimensions, InMoov-like).

    Attributes:
        name: finger name.
        lengths: link lengths, proximal to distal [m] (each > 0).
        base_offset: distance ``b`` along the palm from the can's tangent point to the
            base joint [m] (> 0).
        coupling: tendon ratio ``c_j`` of each joint [rad/rad] (> 0).
        joint_limit: upper limit of every joint [rad] (lower limit 0, open).

    Raises:
        InputError: non-positive lengths, offset or ratios, or mismatched lengths.
    """

    name: str
    lengths: tuple[float, ...]
    base_offset: float
    coupling: tuple[float, ...]
    joint_limit: float = math.pi / 2

    def __post_init__(self) -> None:
        lengths = require_finite_vector("lengths", self.lengths)
        coupling = require_finite_vector("coupling", self.coupling, size=len(lengths))
        if not lengths or min(lengths) <= 0.0 or min(coupling) <= 0.0:
            raise InputError("link lengths and tendon ratios must be > 0", param="lengths")
        object.__setattr__(self, "lengths", lengths)
        object.__setattr__(self, "coupling", coupling)
        b = require_finite("base_offset", self.base_offset, lo=0.0, lo_open=True)
        object.__setattr__(self, "base_offset", b)
        lim = require_finite("joint_limit", self.joint_limit, lo=0.0, lo_open=True, hi=math.pi)
        object.__setattr__(self, "joint_limit", lim)

    @property
    def n_joints(self) -> int:
        """Number of joints (= links)."""
        return len(self.lengths)

    def points(self, theta: np.ndarray) -> np.ndarray:
        """Joint and tip positions in the finger plane (n + 1, 2) [m]."""
        phi = -np.cumsum(theta)
        steps = np.array(self.lengths)[:, None] * np.stack([np.cos(phi), np.sin(phi)], axis=1)
        return np.vstack(
            [
                [self.base_offset, 0.0],
                self.base_offset * np.array([1.0, 0.0]) + np.cumsum(steps, axis=0),
            ]
        )


#: Our finger set: 2 + 3 + 3 + 4 + 4 = 16 joints (ERRATA 03), in :data:`CLOSING_ORDER`.
FINGERS: tuple[Finger, ...] = (
    Finger("thumb", (0.045, 0.035), 0.015, (1.0, 1.0)),
    Finger("index", (0.045, 0.028, 0.022), 0.012, (1.0, 0.9, 0.8)),
    Finger("middle", (0.048, 0.030, 0.024), 0.012, (1.0, 0.9, 0.8)),
    Finger("ring", (0.020, 0.040, 0.027, 0.021), 0.008, (0.5, 1.0, 0.9, 0.8)),
    Finger("little", (0.020, 0.034, 0.022, 0.019), 0.008, (0.5, 1.0, 0.9, 0.8)),
)
#: Joints in the hand (16).
N_JOINTS: int = sum(f.n_joints for f in FINGERS)


class Contact(NamedTuple):
    """A link touching the can.

    Attributes:
        finger: finger name.
        link: link index in the finger, 0 = proximal.
        point: contact point in the finger plane (2,) [m] (can centre at ``(0, −R)``).
        excursion: the finger's servo excursion when the link touched [rad].
        step: global closing step (contacts are numbered in the order they happen).
    """

    finger: str
    link: int
    point: np.ndarray
    excursion: float
    step: int


class Grasp(NamedTuple):
    """The closed hand.

    Attributes:
        joint_angles: the 16 joint angles, fingers in :data:`CLOSING_ORDER`, proximal to
            distal [rad].
        contacts: every link contact, in the order they happened.
        order: the order in which the fingers closed.
        success: every finger touches and the thumb and another finger wrap past the
            equator.
        excursions: final servo excursion per finger (5,) [rad].
    """

    joint_angles: np.ndarray
    contacts: tuple[Contact, ...]
    order: tuple[str, ...]
    success: bool
    excursions: np.ndarray


def _segment_gaps(
    pts: np.ndarray, centre: np.ndarray, radius: float
) -> tuple[np.ndarray, np.ndarray]:
    """Distance of each link (segment) from the can's surface (n,) and its closest points."""
    p, q = pts[:-1], pts[1:]
    d = q - p
    t = np.clip(np.einsum("ij,ij->i", centre - p, d) / np.einsum("ij,ij->i", d, d), 0.0, 1.0)
    closest = p + t[:, None] * d
    return np.linalg.norm(closest - centre, axis=1) - radius, closest


def _close_finger(
    finger: Finger, radius: float, first_step: int
) -> tuple[np.ndarray, list[Contact], float]:
    """Close one finger around the can (our tendon model); returns angles, contacts, excursion."""
    centre = np.array([0.0, -radius])
    c = np.array(finger.coupling)
    lim = finger.joint_limit
    theta = np.zeros(finger.n_joints)
    contacts: list[Contact] = []
    first_free = 0  # joints >= first_free move with the tendon
    excursion = 0.0

    def pose(ds: float) -> np.ndarray:
        th = theta.copy()
        th[first_free:] = np.minimum(theta[first_free:] + c[first_free:] * ds, lim)
        return th

    def min_gap(ds: float) -> tuple[float, int, np.ndarray]:
        gaps, closest = _segment_gaps(finger.points(pose(ds)), centre, radius)
        k = first_free + int(np.argmin(gaps[first_free:]))
        return float(gaps[k]), k, closest[k]

    while first_free < finger.n_joints:
        ds_max = float(np.max((lim - theta[first_free:]) / c[first_free:]))
        if ds_max <= 0.0:
            break
        lo, hi = 0.0, None
        for ds in np.arange(_SCAN_STEP, ds_max + _SCAN_STEP, _SCAN_STEP):
            ds = min(float(ds), ds_max)
            if min_gap(ds)[0] < 0.0:
                hi = ds
                break
            lo = ds
        if hi is None:  # closed to the limits without (another) contact
            theta = pose(ds_max)
            excursion += ds_max
            break
        while hi - lo > _TOL:  # bisection: last free pose / first penetrating pose
            mid = 0.5 * (lo + hi)
            if min_gap(mid)[0] < 0.0:
                hi = mid
            else:
                lo = mid
        _, k, point = min_gap(lo)
        theta = pose(lo)
        excursion += lo
        contacts.append(Contact(finger.name, k, point, excursion, first_step + len(contacts)))
        first_free = k + 1  # the touching link and everything proximal to it are blocked
    return theta, contacts, excursion


def grasp(can_radius: float, payload: float = 0.0, fingers: tuple[Finger, ...] = FINGERS) -> Grasp:
    """Close the hand around a can (a cylinder of radius ``can_radius``).

    Args:
        can_radius: can radius [m] (> 0); a 330 ml can is about 0.033 m.
        payload: the can's mass [kg] (>= 0, at most :data:`MAX_PAYLOAD`).
        fingers: the finger set, in closing order (default :data:`FINGERS`).

    Returns:
        The :class:`Grasp`.

    Raises:
        InputError: a non-positive radius or a negative payload.
        InfeasibleError: the payload is heavier than :data:`MAX_PAYLOAD` (reason
            ``"payload"``).
    """
    radius = require_finite("can_radius", can_radius, lo=0.0, lo_open=True)
    mass = require_finite("payload", payload, lo=0.0)
    if mass > MAX_PAYLOAD:
        raise InfeasibleError(
            f"payload {mass:g} kg exceeds the arm's {MAX_PAYLOAD:g} kg", reason="payload"
        )
    angles, contacts, excursions = [], [], []
    wraps = {}
    for finger in fingers:  # Sec. 2.1.3 / issue 14: thumb first, then index to little
        th, cs, ex = _close_finger(finger, radius, len(contacts))
        angles.append(th)
        contacts.extend(cs)
        excursions.append(ex)
        wraps[finger.name] = any(ct.point[1] < -radius for ct in cs)
        logger.debug("finger %s: %d contacts, excursion %.3f rad", finger.name, len(cs), ex)
    touched = {ct.finger for ct in contacts}
    others = [name for name in wraps if name != fingers[0].name and wraps[name]]
    success = len(touched) == len(fingers) and wraps[fingers[0].name] and bool(others)
    return Grasp(
        np.concatenate(angles),
        tuple(contacts),
        tuple(f.name for f in fingers),
        bool(success),
        np.array(excursions),
    )

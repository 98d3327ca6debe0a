"""Mobile manipulators on Pinocchio: a planar platform carrying a serial arm (paper 01).

The kinematic model of Leoro & Hsiao, paper 01 Section 2, for any arm:

* generalized coordinates ``q = [x_p, y_p, θ_p, q_arm...]`` (``n = 3 + n_arm``), the
  platform pose in the world plane followed by the arm's joints (for the ITRI robot of
  Sec. 5, ``q_arm = [z_pj, q_a1 .. q_a6]`` and ``n = 10``);
* the end-effector pose ``r = f(q)`` (Eq. 1) by Pinocchio forward kinematics of a model
  whose first three joints are prismatic-x, prismatic-y and revolute-z (the platform),
  followed by the arm chain;
* the input map ``q̇ = S(q) u`` (Eqs. 2-4): a differential-drive base has inputs
  ``u = [v_p, ω_p, u_arm]`` (``δ_m = 2 + n_arm``) and ``S = blockdiag(G(θ_p), I)`` with
  ``G = [[cos θ_p, 0], [sin θ_p, 0], [0, 1]]``; an omnidirectional base has
  ``u = [ẋ_p, ẏ_p, θ̇_p, u_arm]`` and ``S = I``;
* the Jacobian ``J`` (6, n) of the end-effector, rows ``[linear; angular]``, origin at the
  end-effector and world-aligned axes, and the reduced Jacobian ``J̄ = J S`` (Eq. 5);
* the arm Jacobian ``J_a`` used for Ω_a (Sec. 5): the columns of the arm's own joints
  (for the ITRI robot the six UR5 joints, *not* the lift ``z_pj``), expressed in the arm's
  base frame ``X_a Y_a Z_a`` (after the lift), origin at the end-effector;
* their derivatives ``∂J/∂q_i``, ``∂J̄/∂q_i`` and ``∂J_a/∂q_i`` (needed by Eq. 14), by the
  closed-form Hessian of a serial chain of 1-DOF joints (see :meth:`jacobian_derivatives`).

ERRATA choices (``/work/shared/papers/ERRATA.md``, section 01): Table 1 prints
``a = −0.049`` for the ``z_pj`` row, which does not reproduce the paper's stated start
poses; ``a ≈ +0.011`` does (to about 1 cm). :func:`itri_mobile_manipulator` keeps the
printed value as its default and offers ``a_zpj=+0.011``; start poses should be defined
by FK of the chosen model, not copied from the text.

The platform joints carry no mass (kinematics only); the arm keeps the inertias of its
source (DH table defaults or URDF).

Example:
    >>> import numpy as np
    >>> robot = itri_mobile_manipulator()
    >>> robot.nq, robot.nu, robot.arm_joint_indices
    (10, 9, (4, 5, 6, 7, 8, 9))
    >>> robot.reduced_jacobian(np.zeros(10)).shape
    (6, 9)
"""

from __future__ import annotations

import functools
import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal, NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from airis.core.dh import DHRow, DHTable, build_model
from airis.core.geometry import rigid_transform
from airis.core.robot import RobotModel, load_urdf
from airis.errors import InputError, RobotModelError

logger = logging.getLogger(__name__)

__all__ = [
    "ITRI_A_ZPJ_FIXED",
    "ITRI_A_ZPJ_PRINTED",
    "PLATFORM_JOINTS",
    "BaseKind",
    "MobileManipulator",
    "itri_dh_table",
    "itri_mobile_manipulator",
    "mobile_manipulator_from_urdf",
]

BaseKind = Literal["differential", "omni"]

#: Names of the three platform joints of every model built here (x_p, y_p, θ_p).
PLATFORM_JOINTS: tuple[str, str, str] = ("x_p", "y_p", "theta_p")
#: Table 1's printed ``a`` of the ``z_pj`` row [m] (the default, see ERRATA).
ITRI_A_ZPJ_PRINTED: float = -0.049
#: The ``a`` of the ``z_pj`` row that reproduces the paper's start poses to ~1 cm [m].
ITRI_A_ZPJ_FIXED: float = 0.011

_PLATFORM_SHORTNAMES = ("JointModelPX", "JointModelPY", "JointModelRZ")
_BIG = float(np.finfo(float).max)
_PI = math.pi


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a × b`` over the last axis (…, 3), without ``np.cross``'s per-call overhead."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


def _limit(value: float) -> float:
    """Pinocchio's ±max-double "unbounded" position limit as ±inf."""
    return math.copysign(math.inf, value) if abs(value) >= 0.5 * _BIG else float(value)


class DifferentialKinematics(NamedTuple):
    """Jacobians at one configuration (see :meth:`MobileManipulator.differential_kinematics`).

    Attributes:
        J: (6, n) end-effector Jacobian; J_bar: (6, δ_m) reduced Jacobian J S (Eq. 5);
        J_a: (6, n_a) arm Jacobian in the arm base frame; dJ_bar: (n, 6, δ_m) and
        dJ_a: (n, 6, n_a) their derivatives with respect to each q_i.
    """

    J: np.ndarray
    J_bar: np.ndarray
    J_a: np.ndarray
    dJ_bar: np.ndarray
    dJ_a: np.ndarray


@dataclass(frozen=True, eq=False)
class MobileManipulator:
    """A mobile manipulator: planar platform (x_p, y_p, θ_p) carrying an arm (paper 01).

    Build one with :func:`itri_mobile_manipulator` or :func:`mobile_manipulator_from_urdf`,
    or directly from a :class:`~airis.core.robot.RobotModel` whose first three joints are
    prismatic-x, prismatic-y and revolute-z (the platform, ``q[0:3]``) and whose other
    joints all descend from the revolute-z joint.

    Attributes:
        model: the whole system as a Pinocchio model; its world frame is the world.
        base_kind: ``"differential"`` (``u = [v_p, ω_p, u_arm]``) or ``"omni"``
            (``u = [ẋ_p, ẏ_p, θ̇_p, u_arm]``).
        ee_frame: end-effector frame name.
        arm_base_frame: frame ``X_a Y_a Z_a`` in which :meth:`arm_jacobian` is expressed.
        arm_joint_indices: indices into ``q`` of the joints whose columns form ``J_a``; each
            must lie between ``arm_base_frame`` and ``ee_frame`` in the kinematic tree.
        u_max: input velocity limits (nu,) [m/s or rad/s], ``inf`` for unbounded.
        lower: position lower limits (nq,) [m or rad], ``-inf`` for unbounded (from the
            model; set at construction).
        upper: position upper limits (nq,) [m or rad], ``+inf`` for unbounded.

    Raises:
        InputError: unknown ``base_kind``, bad ``u_max`` or ``arm_joint_indices``.
        RobotModelError: the model does not start with the PX-PY-RZ platform, has a joint
            that is not 1-DOF, lacks a frame, or an arm joint is not between the arm base
            and the end-effector.
    """

    model: RobotModel = field(repr=False)
    base_kind: BaseKind
    ee_frame: str
    arm_base_frame: str
    arm_joint_indices: tuple[int, ...]
    u_max: np.ndarray
    lower: np.ndarray = field(init=False, repr=False)
    upper: np.ndarray = field(init=False, repr=False)
    _ee_id: int = field(init=False, repr=False)
    _arm_base_id: int = field(init=False, repr=False)
    _arm_base_support: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.model, RobotModel):
            raise InputError(f"model must be a RobotModel, got {type(self.model).__name__}")
        if self.base_kind not in ("differential", "omni"):
            raise InputError(f"base_kind must be 'differential' or 'omni', got {self.base_kind!r}")
        m = self.model.model
        self._check_structure(m)
        ee_id = self.model.frame_id(self.ee_frame)
        base_id = self.model.frame_id(self.arm_base_frame)
        object.__setattr__(self, "_ee_id", ee_id)
        object.__setattr__(self, "_arm_base_id", base_id)

        idx = self._checked_indices(m, ee_id, base_id)
        object.__setattr__(self, "arm_joint_indices", idx)

        support = np.zeros(m.nv, dtype=bool)
        for jid in m.supports[m.frames[base_id].parentJoint]:
            if jid > 0:
                support[m.joints[jid].idx_v] = True
        support.setflags(write=False)
        object.__setattr__(self, "_arm_base_support", support)

        u = np.array(self.u_max, dtype=float).reshape(-1)
        if u.shape != (self.nu,) or np.any(np.isnan(u)) or np.any(u <= 0.0):
            raise InputError(
                f"u_max must be {self.nu} positive velocity limits ({self.base_kind} base), "
                f"got {self.u_max!r}"
            )
        u.setflags(write=False)
        object.__setattr__(self, "u_max", u)
        for name, arr in (("lower", m.lowerPositionLimit), ("upper", m.upperPositionLimit)):
            lim = np.array([_limit(float(x)) for x in arr])
            lim.setflags(write=False)
            object.__setattr__(self, name, lim)

    @staticmethod
    def _check_structure(m: pin.Model) -> None:
        if m.njoints < 4:
            raise RobotModelError("a mobile manipulator needs the 3 platform joints and an arm")
        for jid in range(1, m.njoints):
            j = m.joints[jid]
            if j.nq != 1 or j.nv != 1:
                raise RobotModelError(
                    f"joint {m.names[jid]!r} ({j.shortname()}) is not a 1-dof joint; only "
                    "revolute and prismatic joints with nq = nv = 1 are supported"
                )
        for jid, want in enumerate(_PLATFORM_SHORTNAMES, start=1):
            if m.joints[jid].shortname() != want or m.parents[jid] != jid - 1:
                raise RobotModelError(
                    "the first three joints must be the platform chain "
                    f"PX -> PY -> RZ; joint {jid} is {m.joints[jid].shortname()} "
                    f"({m.names[jid]!r}) with parent {m.parents[jid]}"
                )
        for jid in range(4, m.njoints):
            if 3 not in list(m.supports[jid]):
                raise RobotModelError(f"joint {m.names[jid]!r} is not carried by the platform")

    def _checked_indices(self, m: pin.Model, ee_id: int, base_id: int) -> tuple[int, ...]:
        try:
            idx = tuple(int(i) for i in self.arm_joint_indices)
        except (TypeError, ValueError) as exc:
            raise InputError("arm_joint_indices must be a sequence of integers") from exc
        if not idx or len(set(idx)) != len(idx) or any(i < 3 or i >= m.nv for i in idx):
            raise InputError(
                f"arm_joint_indices must be distinct indices in [3, {m.nv}), got {idx}"
            )
        ee_support = set(m.supports[m.frames[ee_id].parentJoint])
        base_joint = m.frames[base_id].parentJoint
        for i in idx:
            jid = next(j for j in range(1, m.njoints) if m.joints[j].idx_v == i)
            between = jid in ee_support and base_joint in list(m.supports[jid])
            if not between or jid == base_joint:
                raise RobotModelError(
                    f"arm joint {m.names[jid]!r} (q[{i}]) is not between the arm base "
                    f"{self.arm_base_frame!r} and the end-effector {self.ee_frame!r}"
                )
        return idx

    # ----- structure ---------------------------------------------------------------------
    @property
    def nq(self) -> int:
        """Number of generalized coordinates ``n = 3 + n_arm``."""
        return int(self.model.model.nq)

    @property
    def nu(self) -> int:
        """Number of inputs ``δ_m``: ``2 + n_arm`` (differential) or ``n`` (omni)."""
        return self.nq - 1 if self.base_kind == "differential" else self.nq

    @property
    def joint_names(self) -> list[str]:
        """Names of the joints in ``q`` order (platform first)."""
        return self.model.joint_names

    def random_configuration(
        self, rng: np.random.Generator, *, unbounded: float = _PI
    ) -> np.ndarray:
        """A configuration drawn uniformly within the position limits (nq,).

        Args:
            rng: the random generator.
            unbounded: half-width used for unbounded coordinates [m or rad]; they are
                drawn in ``[-unbounded, unbounded]`` clipped to the finite side, if any.
        """
        fin_lo, fin_hi = np.isfinite(self.lower), np.isfinite(self.upper)
        lo = np.where(fin_lo, self.lower, np.where(fin_hi, self.upper - 2 * unbounded, -unbounded))
        hi = np.where(fin_hi, self.upper, lo + 2 * unbounded)
        return rng.uniform(lo, hi)

    def _check_q(self, q: ArrayLike) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        if q.shape != (self.nq,):
            raise InputError(f"expected q with shape ({self.nq},), got {q.shape}")
        if not np.all(np.isfinite(q)):
            raise InputError("q must be finite")
        return q

    # ----- input map (Eqs. 2-4) ----------------------------------------------------------
    def S(self, q: ArrayLike) -> np.ndarray:
        """Input map ``S(q)`` (n, δ_m) with ``q̇ = S(q) u`` (Eq. 4).

        Args:
            q: configuration (n,) [m, rad].
        """
        q = self._check_q(q)
        if self.base_kind == "omni":
            return np.eye(self.nq)
        s = np.zeros((self.nq, self.nu))
        s[0, 0], s[1, 0], s[2, 1] = math.cos(q[2]), math.sin(q[2]), 1.0  # G(θ_p), Eq. 2
        s[3:, 2:] = np.eye(self.nq - 3)  # q̇_a = u_a, Eq. 3
        return s

    def dS(self, q: ArrayLike) -> np.ndarray:
        """Derivatives ``∂S/∂q_i`` (n, n, δ_m); only ``i = 2`` (θ_p) is non-zero.

        Args:
            q: configuration (n,) [m, rad].
        """
        q = self._check_q(q)
        out = np.zeros((self.nq, self.nq, self.nu))
        if self.base_kind == "differential":
            out[2, 0, 0], out[2, 1, 0] = -math.sin(q[2]), math.cos(q[2])
        return out

    # ----- kinematics --------------------------------------------------------------------
    def fk(self, q: ArrayLike) -> np.ndarray:
        """End-effector pose ``T_world_ee`` (4, 4) (Eq. 1)."""
        return self.model.fk(self._check_q(q), self.ee_frame)

    def _jacobian_and_base_rotation(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        m, d = self.model.model, self.model.data
        pin.computeJointJacobians(m, d, q)
        pin.updateFramePlacements(m, d)
        jac = pin.getFrameJacobian(m, d, self._ee_id, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        return np.array(jac), np.array(d.oMf[self._arm_base_id].rotation)

    def jacobian(self, q: ArrayLike) -> np.ndarray:
        """End-effector Jacobian ``J`` (6, n), rows ``[linear; angular]``.

        Origin at the end-effector, world-aligned axes: ``[v_ee; ω] = J q̇`` [m/s, rad/s].
        """
        return self._jacobian_and_base_rotation(self._check_q(q))[0]

    def reduced_jacobian(self, q: ArrayLike) -> np.ndarray:
        """Reduced Jacobian ``J̄ = J S`` (6, δ_m) with ``[v_ee; ω] = J̄ u`` (Eq. 5)."""
        q = self._check_q(q)
        return self.jacobian(q) @ self.S(q)

    def arm_jacobian(self, q: ArrayLike) -> np.ndarray:
        """Arm Jacobian ``J_a`` (6, len(arm_joint_indices)) (paper 01 Sec. 5).

        The columns of :attr:`arm_joint_indices`, rows ``[linear; angular]`` with the origin
        at the end-effector and the axes of :attr:`arm_base_frame`.
        """
        jac, r = self._jacobian_and_base_rotation(self._check_q(q))
        sub = jac[:, list(self.arm_joint_indices)]
        return np.vstack([r.T @ sub[:3], r.T @ sub[3:]])

    @staticmethod
    def _hessian(jac: np.ndarray) -> np.ndarray:
        """``∂J/∂q_i`` (n, 6, n) of a world-aligned point Jacobian of 1-DOF joints.

        With ``ω_j`` and ``v_j`` the angular and linear parts of column ``j`` (``ω_j = 0``
        for prismatic joints and for joints outside the end-effector's support) and joints
        ordered from the root, ``∂v_j/∂q_i = ω_min(i,j) × v_max(i,j)`` and
        ``∂ω_j/∂q_i = ω_i × ω_j`` for ``i < j``, else 0.
        """
        n = jac.shape[1]
        w, v = jac[3:].T, jac[:3].T  # (n, 3)
        ii, jj = _index_grid(n)
        out = np.empty((n, 6, n))
        out[:, :3, :] = _cross(w[np.minimum(ii, jj)], v[np.maximum(ii, jj)]).transpose(0, 2, 1)
        ang = _cross(w[ii], w[jj])
        ang[ii >= jj] = 0.0
        out[:, 3:, :] = ang.transpose(0, 2, 1)
        return out

    def jacobian_derivatives(self, q: ArrayLike) -> np.ndarray:
        """``∂J/∂q_i`` (n, 6, n), entry ``[i]`` the derivative w.r.t. ``q_i``.

        Closed form for a serial chain (see :meth:`_hessian`); checked against central
        finite differences of :meth:`jacobian` in the tests.
        """
        return self._hessian(self.jacobian(q))

    def reduced_jacobian_derivatives(self, q: ArrayLike) -> np.ndarray:
        """``∂J̄/∂q_i = ∂J/∂q_i S + J ∂S/∂q_i`` (n, 6, δ_m)."""
        q = self._check_q(q)
        jac = self.jacobian(q)
        return self._hessian(jac) @ self.S(q) + jac @ self.dS(q)

    def arm_jacobian_derivatives(self, q: ArrayLike) -> np.ndarray:
        """``∂J_a/∂q_i`` (n, 6, len(arm_joint_indices)).

        ``J_a = blockdiag(Rᵀ, Rᵀ) J[:, arm]`` with ``R = R_world_armbase``; for joints that
        move the arm base, ``∂R/∂q_i = [ω_i]× R``.
        """
        jac, r = self._jacobian_and_base_rotation(self._check_q(q))
        return self._arm_derivatives(jac, r, self._hessian(jac))

    def _arm_derivatives(self, jac: np.ndarray, r: np.ndarray, hess: np.ndarray) -> np.ndarray:
        cols = list(self.arm_joint_indices)
        sub = jac[:, cols]
        dj = hess[:, :, cols].copy()
        moving = np.flatnonzero(self._arm_base_support)  # joints that move the arm base
        if len(moving):
            w = jac[3:, moving].T[:, None, :]  # (k, 1, 3): [ω_i]× applied to each column
            dj[moving, :3] -= _cross(w, sub[:3].T[None]).transpose(0, 2, 1)
            dj[moving, 3:] -= _cross(w, sub[3:].T[None]).transpose(0, 2, 1)
        out = np.empty_like(dj)
        out[:, :3] = r.T @ dj[:, :3]
        out[:, 3:] = r.T @ dj[:, 3:]
        return out

    def differential_kinematics(self, q: ArrayLike) -> DifferentialKinematics:
        """J, J̄, J_a and the derivatives of J̄ and J_a from one Jacobian and one Hessian
        (what :meth:`reduced_jacobian`, :meth:`arm_jacobian` and their ``_derivatives``
        return one by one, without recomputing the shared parts)."""
        q = self._check_q(q)
        jac, r = self._jacobian_and_base_rotation(q)
        hess = self._hessian(jac)
        S = self.S(q)
        sub = jac[:, list(self.arm_joint_indices)]
        return DifferentialKinematics(
            J=jac,
            J_bar=jac @ S,
            J_a=np.vstack([r.T @ sub[:3], r.T @ sub[3:]]),
            dJ_bar=hess @ S + jac @ self.dS(q),
            dJ_a=self._arm_derivatives(jac, r, hess),
        )


# ----- builders ----------------------------------------------------------------------------
@functools.cache
def _index_grid(n: int) -> tuple[np.ndarray, np.ndarray]:
    ii, jj = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    ii.flags.writeable = jj.flags.writeable = False
    return ii, jj


def _platform_model(platform_velocity: Sequence[float]) -> tuple[pin.Model, int]:
    """The PX -> PY -> RZ platform chain and its frame ``platform`` (at the axle centre)."""
    vx, vy, wz = (float(x) if math.isfinite(x) else _BIG for x in platform_velocity)
    m = pin.Model()
    m.name = "platform"
    parent = 0
    for name, jmodel, vel in zip(
        PLATFORM_JOINTS,
        (pin.JointModelPX(), pin.JointModelPY(), pin.JointModelRZ()),
        (vx, vy, wz),
        strict=True,
    ):
        parent = m.addJoint(
            parent,
            jmodel,
            pin.SE3.Identity(),
            name,
            np.array([_BIG]),
            np.array([vel]),
            np.array([-_BIG]),
            np.array([_BIG]),
        )
    frame = m.addJointFrame(parent, 0)
    fid = m.addFrame(
        pin.Frame("platform", parent, frame, pin.SE3.Identity(), pin.FrameType.OP_FRAME), False
    )
    return m, fid


def _platform_u_max(base_kind: str, v_max: float, w_max: float) -> list[float]:
    if base_kind == "differential":
        return [v_max, w_max]
    return [v_max, v_max, w_max]


def _mount(
    arm: pin.Model,
    mount: np.ndarray,
    platform_velocity: Sequence[float],
) -> pin.Model:
    platform, fid = _platform_model(platform_velocity)
    t = pin.SE3(np.ascontiguousarray(mount[:3, :3]), np.ascontiguousarray(mount[:3, 3]))
    try:
        return pin.appendModel(platform, arm, fid, t)
    except (RuntimeError, ValueError) as exc:  # pinocchio's C++ exceptions
        raise RobotModelError(f"cannot mount the arm on the platform: {exc}") from exc


def _check_base_kind(base_kind: str) -> None:
    if base_kind not in ("differential", "omni"):
        raise InputError(f"base_kind must be 'differential' or 'omni', got {base_kind!r}")


def itri_dh_table(a_zpj: float = ITRI_A_ZPJ_PRINTED) -> DHTable:
    """Paper 01 Table 1 (ITRI mobile manipulator) with Table 2's limits, all 8 rows.

    Rows: the platform ``θ_p`` (revolute, a = α = d = 0), the lift ``z_pj`` (prismatic,
    ``d = z_pj + 0.5562``, ``a = a_zpj``), and the UR5 ``q_a1 .. q_a6`` (``θ_1 = q_a1 + π``).
    The table's frame 0 is the platform frame at the centre of the wheels' axle.

    Args:
        a_zpj: ``a`` of the ``z_pj`` row [m]; the printed −0.049 (default) or the ERRATA
            value +0.011 that reproduces the paper's start poses.
    """
    arm_limits = [(-1.7453, 0.0175), (-_PI / 2, 0.4363), (0.0, _PI)] + [(-2 * _PI, 2 * _PI)] * 3
    arm = [  # (a, α, d, θ offset), Table 1
        (0.0, _PI / 2, 0.08916, _PI),
        (-0.425, 0.0, 0.0, 0.0),
        (-0.39225, 0.0, 0.0, 0.0),
        (0.0, _PI / 2, 0.1093, 0.0),
        (0.0, -_PI / 2, 0.09465, 0.0),
        (0.0, 0.0, 0.0823, 0.0),
    ]
    rows = [
        DHRow(a=0.0, alpha=0.0, d=0.0, theta=0.0, name="theta_p", velocity=_PI / 2),
        DHRow(
            a=a_zpj,
            alpha=0.0,
            d=0.5562,
            theta=0.0,
            joint="prismatic",
            name="z_pj",
            lower=0.0,
            upper=0.25,
            velocity=0.025,
        ),
    ] + [
        DHRow(a=a, alpha=al, d=d, theta=th, name=f"q_a{i + 1}", lower=lo, upper=hi, velocity=_PI)
        for i, ((a, al, d, th), (lo, hi)) in enumerate(zip(arm, arm_limits, strict=True))
    ]
    return DHTable(rows=rows, name="itri_nmm")


def itri_mobile_manipulator(
    base_kind: BaseKind = "differential", a_zpj: float = ITRI_A_ZPJ_PRINTED
) -> MobileManipulator:
    """The 10-DOF ITRI mobile manipulator of paper 01 (Sec. 5, Tables 1-2).

    ``q = [x_p, y_p, θ_p, z_pj, q_a1 .. q_a6]``. The platform ``θ_p`` row of Table 1 is the
    platform's revolute-z joint; the other rows are built by
    :func:`~airis.core.dh.build_model` and mounted at the platform frame. Frames:
    ``platform`` (axle centre, x forward), ``arm_base`` (``X_a Y_a Z_a``: UR5 DH frame 0,
    after the lift), ``tool`` (UR5 flange, the end-effector). ``J_a`` uses the six UR5
    joints, not the lift (Sec. 5).

    Limits (Table 2): ``v_p`` 0.3 m/s, ``ω_p`` π/2 rad/s, ``z_pj`` [0, 0.25] m at
    0.025 m/s, ``q_a1`` [−1.7453, 0.0175], ``q_a2`` [−π/2, 0.4363], ``q_a3`` [0, π],
    ``q_a4..6`` [−2π, 2π] rad, arm speeds π rad/s; ``x_p, y_p, θ_p`` unbounded. For the
    omni variant (not in the paper) ``ẋ_p, ẏ_p`` are limited to 0.3 m/s and ``θ̇_p`` to
    π/2 rad/s.

    Args:
        base_kind: ``"differential"`` (the paper's robot) or ``"omni"``.
        a_zpj: ``a`` of the ``z_pj`` row [m]: the printed −0.049 (default) or the ERRATA
            value +0.011 (:data:`ITRI_A_ZPJ_FIXED`) that reproduces the stated start poses.

    Raises:
        InputError: unknown ``base_kind`` or a non-finite ``a_zpj``.
    """
    _check_base_kind(base_kind)
    table = itri_dh_table(a_zpj)
    arm_table = DHTable(rows=table.rows[1:], name="itri_arm")
    arm = build_model(arm_table).model
    v_max, w_max = 0.3, _PI / 2
    model = _mount(arm, np.eye(4), (v_max, v_max, w_max))
    lift_frame = model.getFrameId("link_1")  # DH frame after z_pj: UR5 base X_a Y_a Z_a
    f = model.frames[lift_frame]
    model.addFrame(
        pin.Frame("arm_base", f.parentJoint, lift_frame, f.placement, pin.FrameType.OP_FRAME),
        False,
    )
    model.name = "itri_nmm"
    robot = RobotModel(model=model, name="itri_nmm")
    return MobileManipulator(
        model=robot,
        base_kind=base_kind,
        ee_frame="tool",
        arm_base_frame="arm_base",
        arm_joint_indices=tuple(range(4, 10)),
        u_max=np.array([*_platform_u_max(base_kind, v_max, w_max), 0.025] + [_PI] * 6),
    )


def mobile_manipulator_from_urdf(
    urdf: str | Path,
    ee_frame: str,
    *,
    base_kind: BaseKind = "differential",
    arm_joints: Sequence[str] | None = None,
    mount: ArrayLike | None = None,
    arm_base_frame: str | None = None,
    platform_velocity: tuple[float, float] = (math.inf, math.inf),
) -> MobileManipulator:
    """A fixed-base arm URDF mounted on the planar platform.

    ``q = [x_p, y_p, θ_p, q_urdf...]`` with the URDF's joints in Pinocchio order. The
    arm's root is placed at ``mount`` in the platform frame (``platform``, axle centre).

    Args:
        urdf: the arm's URDF (e.g. :func:`~airis.core.robot.example_robot_urdf` ``("ur5")``).
        ee_frame: end-effector frame of the URDF (e.g. ``"tool0"``).
        base_kind: ``"differential"`` or ``"omni"``.
        arm_joints: joint names whose columns form ``J_a`` (None: every URDF joint that
            moves the end-effector).
        mount: pose of the URDF root in the platform frame ``T_platform_root`` (4, 4)
            (None: identity).
        arm_base_frame: frame ``X_a Y_a Z_a`` of ``J_a`` (None: the URDF's root link,
            skipping a dummy link named ``world``; ``base_link`` for the UR URDFs).
        platform_velocity: ``(v_max [m/s], ω_max [rad/s])`` of the platform inputs (for an
            omni base ``v_max`` bounds ẋ_p and ẏ_p); default unbounded. Arm input limits
            are the URDF's velocity limits.

    Raises:
        InputError: bad ``base_kind``, ``mount`` or ``platform_velocity``.
        RobotModelError: the URDF cannot be read, has a joint that is not 1-DOF, or lacks
            a named frame or joint.
    """
    _check_base_kind(base_kind)
    t_mount = rigid_transform("mount", mount)
    pv = tuple(float(x) for x in platform_velocity)
    if len(pv) != 2 or any(math.isnan(x) or x <= 0.0 for x in pv):
        raise InputError(f"platform_velocity must be two positive limits, got {platform_velocity}")
    arm = load_urdf(urdf, with_collision=False)
    am = arm.model
    if not am.existFrame(ee_frame):
        raise RobotModelError(
            f"{urdf}: no frame {ee_frame!r}; frames: {[f.name for f in am.frames]}"
        )
    if arm_base_frame is None:
        roots = [f.name for f in am.frames if f.parentJoint == 0 and f.type == pin.FrameType.BODY]
        roots = [r for r in roots if r != "world"] or roots  # skip a dummy "world" link
        if not roots:
            raise RobotModelError(f"{urdf}: no root link frame; pass arm_base_frame")
        arm_base_frame = roots[0]
    model = _mount(am, t_mount, (pv[0], pv[0], pv[1]))
    model.name = am.name or Path(urdf).stem
    robot = RobotModel(model=model, name=arm.name, urdf_path=Path(urdf))
    ee_joint = model.frames[robot.frame_id(ee_frame)].parentJoint
    if arm_joints is None:
        ids = [j for j in model.supports[ee_joint] if j > 3]
    else:
        ids = []
        for name in arm_joints:
            if not model.existJointName(name) or name in PLATFORM_JOINTS:
                raise RobotModelError(
                    f"{urdf}: no arm joint {name!r}; joints: {robot.joint_names[3:]}"
                )
            ids.append(int(model.getJointId(name)))
    idx = tuple(int(model.joints[j].idx_v) for j in ids)
    arm_u = np.array(model.velocityLimit[3:], dtype=float)
    arm_u = np.where(arm_u >= 0.5 * _BIG, math.inf, arm_u)
    return MobileManipulator(
        model=robot,
        base_kind=base_kind,
        ee_frame=ee_frame,
        arm_base_frame=arm_base_frame,
        arm_joint_indices=idx,
        u_max=np.array([*_platform_u_max(base_kind, pv[0], pv[1]), *arm_u]),
    )

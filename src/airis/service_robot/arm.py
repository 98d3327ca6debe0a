"""CHARMIE's arm (Table 1) on the lift and the omni base: FK, IK and the whole-body pose.

Paper 03 (Ribeiro et al., CHARMIE), Sec. 2.1.3 "Robotic Arm", Table 1: five revolute
joints (two at the shoulder, two at the bicep, the wrist rotation), standard DH, printed as
(θ [deg], d [mm], l [mm], α [deg]) with ``l`` the length along ``X_i`` (the textbook
``a_i``)::

    θ_1          d = 0.00     l = 40.02    α = −90
    θ_2 + 90     d = 66.10    l = 0.00     α = +90
    θ_3 + 90     d = 287.83   l = 31.04    α = +90
    θ_4 − 26.6   d = 0.00     l = 0.00     α = −90
    θ_5          d = 283.03   l = 59.74    α = 0

Used as printed, lengths in metres; ``q`` is the joint variable and ``θ_i = q_i + offset``
(offsets 0, +90°, +90°, −26.6°, 0), built with :func:`airis.core.dh.build_model`. Joint
limits ±90° (an option; the paper gives none). The hand (16 joints, ERRATA 03: the arm has
5 + 16 = 21 DOF, not 22) is :mod:`airis.service_robot.hand`.

IK (ours; the paper has none): the origin of DH frame 5 (the model's ``link_5``) reaches a
target, optionally with the forearm axis ``z_5`` along a given direction. Damped
Levenberg–Marquardt steps on Pinocchio Jacobians, projected onto the joint limits, from a
seeded set of starts (``q = 0`` first, then uniform draws within the limits); the result
says whether the target was reached (``reachable``) and how far off it is. Targets beyond
the chain's reach bound ``Σ ‖(a_i, d_i)‖ = 0.685`` m are rejected before any iteration.

Whole body (ours; Sec. 2.1.2 gives the lift, not its geometry): the base pose
``(x, y, yaw)`` on the floor, the lift raising the shoulder (DH frame 0) to height ``h``
(0.45–1.25 m, an option), and DH frame 0 mounted at ``mount_xy`` in the base frame with
``z_0`` pointing to the robot's right (``Rx(+90°)``: joint 1 swings the arm forward and
back, the shoulder's "parallel to the robot body" DOF)::

    T_world_5 = T_world_base(x, y, yaw) · Tz(h) · T_mount · T_0_5(q)

Example:
    >>> arm = Arm()
    >>> p = arm.position(np.zeros(5))
    >>> res = arm.ik(p, seed=0)
    >>> bool(res.reachable), res.position_error < 1e-9
    (True, True)
"""

from __future__ import annotations

import functools
import logging
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from airis.core.checks import require_finite, require_finite_vector, require_int
from airis.core.dh import DHRow, DHTable, build_model
from airis.core.robot import RobotModel
from airis.errors import InfeasibleError, InputError

logger = logging.getLogger(__name__)

__all__ = [
    "DEFAULT_MOUNT_XY",
    "LIFT_RANGE",
    "TABLE1",
    "Arm",
    "IKResult",
    "WholeBodyIK",
    "arm_table",
]

#: Table 1 as printed: (θ offset [deg], d [mm], l [mm], α [deg]) per joint.
TABLE1: tuple[tuple[float, float, float, float], ...] = (
    (0.0, 0.00, 40.02, -90.0),
    (90.0, 66.10, 0.00, 90.0),
    (90.0, 287.83, 31.04, 90.0),
    (-26.6, 0.00, 0.00, -90.0),
    (0.0, 283.03, 59.74, 0.0),
)
#: Shoulder (DH frame 0) height range of the lift [m] (ours, from Sec. 2.1.2's floor-to-adult
#: reach; issue 14 item 6).
LIFT_RANGE: tuple[float, float] = (0.45, 1.25)
#: Shoulder position in the base frame, forward and left [m] (ours: a right arm at the
#: octagon's edge).
DEFAULT_MOUNT_XY: tuple[float, float] = (0.0, -0.2)
_JOINT_NAMES = ("shoulder_flex", "shoulder_abduct", "bicep_rotate", "elbow", "wrist_rotate")


def arm_table(joint_limit: float = math.pi / 2) -> DHTable:
    """Table 1 as a :class:`~airis.core.dh.DHTable` (metres, radians), limits ``±joint_limit``."""
    rows = tuple(
        DHRow(
            a=l_mm * 1e-3,
            alpha=math.radians(alpha),
            d=d_mm * 1e-3,
            theta=math.radians(offset),
            name=name,
            lower=-joint_limit,
            upper=joint_limit,
        )
        for (offset, d_mm, l_mm, alpha), name in zip(TABLE1, _JOINT_NAMES, strict=True)
    )
    return DHTable(rows=rows, convention="standard", name="charmie_arm")


class IKResult(NamedTuple):
    """An IK answer.

    Attributes:
        q: joint variables (5,) [rad], within the limits (the best found if unreachable).
        reachable: the target was met within the tolerances.
        position_error: distance from the DH frame-5 origin to the target [m].
        axis_error: angle between ``z_5`` and the target axis [rad] (0.0 without an axis).
    """

    q: np.ndarray
    reachable: bool
    position_error: float
    axis_error: float


class WholeBodyIK(NamedTuple):
    """A whole-body IK answer: the lift height chosen and the arm's answer there.

    Attributes:
        lift_height: shoulder (DH frame 0) height above the floor [m].
        arm: the arm's :class:`IKResult` in DH frame 0.
    """

    lift_height: float
    arm: IKResult


def _rot_x90() -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]
    return t


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


@dataclass(frozen=True)
class Arm:
    """The arm of Table 1 with the lift and its mount on the base.

    Attributes:
        joint_limit: symmetric position limit of every joint [rad] (default 90°, in (0, π]).
        lift_range: ``(low, high)`` shoulder height range of the lift [m].
        mount_xy: DH frame 0 in the base frame, forward and left [m].
        position_tol: IK success tolerance on the position [m].
        axis_tol: IK success tolerance on the ``z_5`` direction [rad].
        starts: number of IK starts (``q = 0`` and ``starts − 1`` random ones).
        max_iterations: LM iterations per start.

    Raises:
        InputError: a value out of range.
    """

    joint_limit: float = math.pi / 2
    lift_range: tuple[float, float] = LIFT_RANGE
    mount_xy: tuple[float, float] = DEFAULT_MOUNT_XY
    position_tol: float = 1e-9
    axis_tol: float = 1e-9
    starts: int = 50
    max_iterations: int = 200

    def __post_init__(self) -> None:
        lim = require_finite("joint_limit", self.joint_limit, lo=0.0, lo_open=True, hi=math.pi)
        object.__setattr__(self, "joint_limit", lim)
        lo, hi = require_finite_vector("lift_range", self.lift_range, size=2)
        if not 0.0 <= lo <= hi:
            raise InputError(f"needs 0 <= low <= high, got ({lo:g}, {hi:g})", param="lift_range")
        object.__setattr__(self, "lift_range", (lo, hi))
        object.__setattr__(
            self, "mount_xy", require_finite_vector("mount_xy", self.mount_xy, size=2)
        )
        for key in ("position_tol", "axis_tol"):
            object.__setattr__(
                self, key, require_finite(key, getattr(self, key), lo=0.0, lo_open=True)
            )
        object.__setattr__(self, "starts", require_int("starts", self.starts, lo=1))
        object.__setattr__(
            self, "max_iterations", require_int("max_iterations", self.max_iterations, lo=1)
        )

    # ----- model --------------------------------------------------------------------------
    @property
    def table(self) -> DHTable:
        """Table 1 with this arm's limits."""
        return arm_table(self.joint_limit)

    @property
    def robot(self) -> RobotModel:
        """The Pinocchio model (frames ``link_0`` .. ``link_5``; shared per joint limit)."""
        return _model(self.joint_limit)

    @property
    def reach(self) -> float:
        """Upper bound on the distance of the frame-5 origin from frame 0 [m]."""
        return float(sum(math.hypot(l_mm, d_mm) for _, d_mm, l_mm, _ in TABLE1) * 1e-3)

    def _q(self, q: ArrayLike) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        if q.shape != (5,) or not np.all(np.isfinite(q)):
            raise InputError(f"needs 5 finite joint values, got shape {q.shape}", param="q")
        return q

    def fk(self, q: ArrayLike) -> np.ndarray:
        """Pose of DH frame 5 in DH frame 0, ``T_0_5(q)`` (4, 4) [m]."""
        return self.robot.fk(self._q(q), "link_5")

    def position(self, q: ArrayLike) -> np.ndarray:
        """Origin of DH frame 5 in DH frame 0 (3,) [m]."""
        return self.fk(q)[:3, 3]

    def jacobian(self, q: ArrayLike) -> np.ndarray:
        """Jacobian of :meth:`position` and of ``z_5``, rows ``[dp; dz5]`` (6, 5) [m/rad, 1/rad]."""
        q = self._q(q)
        j = self.robot.jacobian(q, "link_5", "local_world_aligned")
        z5 = self.fk(q)[:3, 2]
        return np.vstack([j[:3], -_skew(z5) @ j[3:]])  # dz/dq = ω × z

    # ----- inverse kinematics -------------------------------------------------------------
    def ik(
        self,
        target: ArrayLike,
        axis: ArrayLike | None = None,
        *,
        seed: int = 0,
        q_start: ArrayLike | None = None,
        raise_unreachable: bool = False,
    ) -> IKResult:
        """Joint variables that put the frame-5 origin at ``target`` (and ``z_5`` along ``axis``).

        Args:
            target: position in DH frame 0 (3,) [m].
            axis: desired direction of ``z_5`` in frame 0 (3,), any non-zero length; None:
                position only (the arm is then redundant and any solution is returned).
            seed: seed of the random starts.
            q_start: first start (5,) [rad] (default ``q = 0``), clipped to the limits.
            raise_unreachable: raise instead of returning ``reachable=False``.

        Returns:
            The :class:`IKResult` (the best start's, when none reaches the target; the
            first start, unsolved, when the target lies beyond :attr:`reach`).

        Raises:
            InputError: a malformed target, axis or start.
            InfeasibleError: only with ``raise_unreachable``: the target was not reached
                (reason ``"reach"``).
        """
        p_t = np.array(require_finite_vector("target", np.ravel(target).tolist(), size=3))
        a_t = None
        if axis is not None:
            a_t = np.array(require_finite_vector("axis", np.ravel(axis).tolist(), size=3))
            norm = float(np.linalg.norm(a_t))
            if norm < 1e-12:
                raise InputError("must be a non-zero vector", param="axis")
            a_t = a_t / norm
        lim = self.joint_limit
        first = np.zeros(5) if q_start is None else np.clip(self._q(q_start), -lim, lim)
        rng = np.random.default_rng(seed)
        best: IKResult | None = None
        if np.linalg.norm(p_t) > self.reach + self.position_tol:
            q = first
            best = self._result(q, p_t, a_t)
            logger.debug("ik: target %s beyond the reach bound %.3f m", p_t, self.reach)
        else:
            for k in range(self.starts):
                q0 = first if k == 0 else rng.uniform(-lim, lim, 5)
                res = self._solve(q0, p_t, a_t)
                if best is None or self._score(res) < self._score(best):
                    best = res
                if res.reachable:
                    break
        assert best is not None
        if raise_unreachable and not best.reachable:
            raise InfeasibleError(
                f"ik: target {np.round(p_t, 4).tolist()} not reached "
                f"(error {best.position_error:.3g} m)",
                reason="reach",
            )
        return best

    @staticmethod
    def _score(res: IKResult) -> float:
        return res.position_error + 0.1 * res.axis_error

    def _result(self, q: np.ndarray, p_t: np.ndarray, a_t: np.ndarray | None) -> IKResult:
        t = self.fk(q)
        pos_err = float(np.linalg.norm(t[:3, 3] - p_t))
        ax_err = 0.0
        if a_t is not None:
            ax_err = float(math.atan2(np.linalg.norm(np.cross(t[:3, 2], a_t)), t[:3, 2] @ a_t))
        ok = pos_err <= self.position_tol and ax_err <= self.axis_tol
        return IKResult(q.copy(), bool(ok), pos_err, ax_err)

    def _solve(self, q: np.ndarray, p_t: np.ndarray, a_t: np.ndarray | None) -> IKResult:
        """Projected Levenberg–Marquardt from ``q`` (damping adapted on success/failure)."""
        lim = self.joint_limit
        rows = 3 if a_t is None else 6

        def residual(qq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            t = self.fk(qq)
            e = p_t - t[:3, 3]
            if a_t is not None:
                e = np.concatenate([e, a_t - t[:3, 2]])
            return e, t

        e, _ = residual(q)
        cost = float(e @ e)
        lam = 1e-3
        for _ in range(self.max_iterations):
            if cost < 1e-26:
                break
            jac = self.jacobian(q)[:rows]
            free = np.ones(5, dtype=bool)
            for _ in range(5):  # freeze joints at a limit that the step pushes outwards
                jf = jac * free
                # Δq = Jᵀ (J Jᵀ + λ I)⁻¹ e: damped least squares, minimal-norm (redundant arm)
                step = jf.T @ np.linalg.solve(jf @ jf.T + lam * np.eye(rows), e)
                out = free & (np.abs(q) >= lim - 1e-12) & (step * np.sign(q) > 0.0)
                if not out.any():
                    break
                free &= ~out
            q_new = np.clip(q + step, -lim, lim)
            e_new, _ = residual(q_new)
            cost_new = float(e_new @ e_new)
            if cost_new < cost:
                q, e, cost = q_new, e_new, cost_new
                lam = max(lam * 0.1, 1e-12)
            else:
                lam *= 10.0
                if lam > 1e6:
                    break
        return self._result(q, p_t, a_t)

    # ----- whole body ---------------------------------------------------------------------
    def _lift(self, lift_height: float) -> float:
        lo, hi = self.lift_range
        return require_finite("lift_height", lift_height, lo=lo, hi=hi)

    def T_base_dh0(self, lift_height: float) -> np.ndarray:
        """DH frame 0 in the base frame at a lift height (4, 4) [m]."""
        t = _rot_x90()
        t[:3, 3] = (self.mount_xy[0], self.mount_xy[1], self._lift(lift_height))
        return t

    def T_world_dh0(self, base_pose: ArrayLike, lift_height: float) -> np.ndarray:
        """DH frame 0 in the world for a base pose ``(x, y, yaw)`` [m, m, rad] (4, 4)."""
        x, y, yaw = require_finite_vector("base_pose", np.ravel(base_pose).tolist(), size=3)
        c, s = math.cos(yaw), math.sin(yaw)
        t_wb = np.array([[c, -s, 0.0, x], [s, c, 0.0, y], [0.0, 0.0, 1.0, 0.0], [0, 0, 0, 1.0]])
        return t_wb @ self.T_base_dh0(lift_height)

    def whole_body_fk(self, base_pose: ArrayLike, lift_height: float, q: ArrayLike) -> np.ndarray:
        """``T_world_5 = T_world_base · Tz(h) · T_mount · T_0_5(q)`` (4, 4) [m]."""
        return self.T_world_dh0(base_pose, lift_height) @ self.fk(q)

    def whole_body_ik(
        self,
        target_world: ArrayLike,
        base_pose: ArrayLike,
        axis_world: ArrayLike | None = None,
        *,
        heights: int = 9,
        seed: int = 0,
        raise_unreachable: bool = False,
    ) -> WholeBodyIK:
        """Lift height and arm joints reaching a world target from a given base pose.

        Tries the lift height that puts the shoulder level with the target first, then
        ``heights`` evenly spaced heights over the range, nearest first; returns the first
        reachable answer (else the best).

        Args:
            target_world: target position in the world (3,) [m].
            base_pose: ``(x, y, yaw)`` of the base [m, m, rad].
            axis_world: desired ``z_5`` direction in the world (3,), or None.
            heights: number of evenly spaced lift heights tried after the first.
            seed: seed of the arm IK's random starts.
            raise_unreachable: raise :class:`InfeasibleError` (reason ``"reach"``) when no
                height works.
        """
        p_w = np.array(
            require_finite_vector("target_world", np.ravel(target_world).tolist(), size=3)
        )
        heights = require_int("heights", heights, lo=1)
        lo, hi = self.lift_range
        level = float(np.clip(p_w[2], lo, hi))
        axis_w = None if axis_world is None else require_finite_vector("axis", axis_world, size=3)
        grid = np.linspace(lo, hi, heights)
        candidates = [level, *sorted(grid, key=lambda h: abs(h - level))]
        best: WholeBodyIK | None = None
        for h in candidates:
            t_w0 = self.T_world_dh0(base_pose, float(h))
            r_0w = t_w0[:3, :3].T
            p_0 = r_0w @ (p_w - t_w0[:3, 3])
            a_0 = None if axis_world is None else r_0w @ axis_w
            res = self.ik(p_0, a_0, seed=seed)
            if best is None or self._score(res) < self._score(best.arm):
                best = WholeBodyIK(float(h), res)
            if res.reachable:
                break
        assert best is not None
        if raise_unreachable and not best.arm.reachable:
            raise InfeasibleError(
                f"whole-body ik: target {np.round(p_w, 4).tolist()} not reached from base "
                f"{np.round(np.ravel(base_pose), 4).tolist()}",
                reason="reach",
            )
        return best


@functools.cache
def _model(joint_limit: float) -> RobotModel:
    return build_model(arm_table(joint_limit))

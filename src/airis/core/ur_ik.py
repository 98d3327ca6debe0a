"""Closed-form inverse kinematics of the Universal Robots arm family, vectorized over poses.

The UR arms (UR3/UR5/UR10 and their e-series) share one kinematic structure, the standard
(distal) DH table ``T_{i-1,i} = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i)`` with

====  ======  ======  =====  ======
 i     θ_i     d_i     a_i    α_i
====  ======  ======  =====  ======
 1     q_1     d1      0      π/2
 2     q_2     0       a2     0
 3     q_3     0       a3     0
 4     q_4     d4      0      π/2
 5     q_5     d5      0      −π/2
 6     q_6     d6      0      0
====  ======  ======  =====  ======

(``a2``, ``a3`` negative). Joints 2, 3, 4 are parallel, joints 1/2 and 5/6 intersect, so
every pose has up to 8 closed-form solutions. :class:`URKinematics` adds the two constant
transforms that tie the DH chain to a robot model (``T_base_dh``, ``T_flange_tool``) and
optional joint offsets, so that for the model's joint values ``q``::

    T_base_tool(q) = T_base_dh · T_dh_flange(q + joint_offsets) · T_flange_tool

Solution slots of :meth:`URKinematics.ik` (fixed branch labels, the same for every pose):
``slot = 4·shoulder + 2·wrist + elbow``, with

* shoulder 0: ``θ1 = φ + atan2(d4, +h)``; shoulder 1: ``θ1 = φ + atan2(d4, −h)``, where
  ``φ`` is the azimuth of the wrist centre (origin of DH frame 5) and
  ``h = sqrt(r² − d4²)`` with ``r`` its distance from the base z axis;
* wrist 0: ``θ5 ∈ [0, π]`` (sin θ5 ≥ 0); wrist 1: ``θ5 ∈ [−π, 0]``;
* elbow 0: ``θ3 ∈ [0, π]``; elbow 1: ``θ3 ∈ [−π, 0]``.

Degenerate cases (deterministic):

* shoulder singularity (the wrist centre at distance ``|d4|`` from the base axis, ``h = 0``):
  the two shoulder solutions coincide and both are returned (equal);
* wrist singularity (``|sin θ5| < sing_tol``, joint 6 parallel to joints 2–4): only
  ``θ2 + θ3 + θ4 ± θ6`` is fixed by the pose; the solver sets ``θ6 = 0`` (DH angle, i.e.
  ``q6 = −joint_offsets[5]`` wrapped) and solves the rest; both wrist slots then hold the
  same solution (up to the sign of a ``θ5`` below ``sing_tol``). If the elbow is then out
  of reach, ``θ6`` is moved to the nearest value that brings it into reach. The same
  move is tried for ``|sin θ5| < 1e-6``, where ``θ6`` is fixed by the pose only to
  ``~eps/|sin θ5|`` and rounding can push a stretched elbow just out of reach; a solution
  so obtained must reproduce the pose to 1e-10;
* elbow fully stretched or folded (within ``reach_tol`` [m] of the reach annulus): the
  two elbow solutions coincide (``θ3 = 0`` or ``π``, up to ``~sqrt(eps)``) and both are
  returned.

Near these singularities the pose fixes the joint values less precisely than elsewhere
(``~sqrt(eps)`` times a conditioning factor at the elbow and shoulder ones), but every
returned solution still reproduces the pose.

Every returned solution is checked by forward kinematics; one whose pose differs from the
target by more than ``tol`` (max abs difference of the rotation entries and of the
position in m) is set to NaN, so a non-NaN solution is never wrong.

Example:
    >>> from airis.core.robot import load_example_robot
    >>> robot = load_example_robot("ur5", with_collision=False)
    >>> kin = URKinematics.from_robot(robot, "ur5")
    >>> q = np.array([[0.1, -1.0, 1.2, -0.5, 0.8, 0.3]])
    >>> sols = kin.ik(kin.fk(q))
    >>> bool(np.nanmin(np.abs(sols - q).max(axis=-1)) < 1e-9)
    True
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from airis.core.geometry import rigid_transform
from airis.errors import RobotModelError

if TYPE_CHECKING:
    from airis.core.robot import RobotModel

logger = logging.getLogger(__name__)

__all__ = [
    "SLOT_LABELS",
    "UR_DH",
    "URKinematics",
    "wrap_angle",
]

_TWO_PI = 2.0 * math.pi
_IK_CHUNK = 1024  # poses per vectorized IK pass (bounds the temporaries' memory)
_NEAR_SING = 1e-6  # |sin θ5| below which theta6 may be moved to bring the elbow into reach
_FIX_TOL = 1e-10  # pose error allowed for such a moved-theta6 solution

#: Published UR DH parameters [m]: ``d1, a2, a3, d4, d5, d6`` per family.
UR_DH: dict[str, dict[str, float]] = {
    "ur3": {"d1": 0.1519, "a2": -0.24365, "a3": -0.21325, "d4": 0.11235, "d5": 0.08535,
            "d6": 0.0819},
    "ur5": {"d1": 0.089159, "a2": -0.425, "a3": -0.39225, "d4": 0.10915, "d5": 0.09465,
            "d6": 0.0823},
    "ur10": {"d1": 0.1273, "a2": -0.612, "a3": -0.5723, "d4": 0.163941, "d5": 0.1157,
             "d6": 0.0922},
    "ur3e": {"d1": 0.15185, "a2": -0.24355, "a3": -0.2132, "d4": 0.13105, "d5": 0.08535,
             "d6": 0.0921},
    "ur5e": {"d1": 0.1625, "a2": -0.425, "a3": -0.3922, "d4": 0.1333, "d5": 0.0997,
             "d6": 0.0996},
    "ur10e": {"d1": 0.1807, "a2": -0.6127, "a3": -0.57155, "d4": 0.17415, "d5": 0.11985,
              "d6": 0.11655},
}  # fmt: skip

#: ``(shoulder, wrist, elbow)`` branch bits of each of the 8 IK slots.
SLOT_LABELS: tuple[tuple[int, int, int], ...] = tuple(
    (s, w, e) for s in (0, 1) for w in (0, 1) for e in (0, 1)
)


def wrap_angle(x: ArrayLike) -> np.ndarray:
    """Wrap angles to (−π, π] [rad]."""
    w = np.pi - np.mod(np.pi - np.asarray(x, dtype=float), _TWO_PI)
    return np.where(w <= -np.pi, w + _TWO_PI, w)


def _wrap_small(x: np.ndarray, offset: float) -> np.ndarray:
    """``x − offset`` wrapped to (−π, π] for ``x`` in [−π, π] and ``|offset| ≤ π``."""
    y = x - offset if offset else x.copy()
    y[y > np.pi] -= _TWO_PI
    y[y <= -np.pi] += _TWO_PI
    return y


@dataclass(frozen=True, eq=False)
class URKinematics:
    """Analytic kinematics of a UR-type arm (standard DH table, see the module docstring).

    Equality and hashing are by identity (the fields hold arrays).

    Attributes:
        d1: shoulder height [m].
        a2: upper arm length [m] (negative in the UR convention).
        a3: forearm length [m] (negative in the UR convention).
        d4: shoulder-to-wrist offset along the parallel axes [m].
        d5: wrist 1 to wrist 2 distance [m].
        d6: wrist 2 to flange distance [m].
        T_base_dh: pose of the DH base frame (frame 0) in the model's base frame (4, 4).
        T_flange_tool: pose of the tool frame in the DH flange frame (frame 6) (4, 4).
        joint_offsets: DH angle minus model joint value, ``θ = q + joint_offsets`` (6,)
            [rad]; zero for the ROS ``ur_description`` models.
        family: family name (informative), e.g. ``"ur5"``.
    """

    d1: float
    a2: float
    a3: float
    d4: float
    d5: float
    d6: float
    T_base_dh: np.ndarray = field(default_factory=lambda: np.eye(4))
    T_flange_tool: np.ndarray = field(default_factory=lambda: np.eye(4))
    joint_offsets: np.ndarray = field(default_factory=lambda: np.zeros(6))
    family: str = ""
    _offsets_wrapped: np.ndarray = field(init=False, repr=False)
    _affine: tuple[np.ndarray, np.ndarray] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        for name in ("d1", "a2", "a3", "d4", "d5", "d6"):
            v = float(getattr(self, name))
            if not math.isfinite(v):
                raise ValueError(f"URKinematics.{name} must be finite, got {v}")
            object.__setattr__(self, name, v)
        if self.a2 == 0.0 or self.a3 == 0.0:
            raise ValueError("URKinematics: a2 and a3 must be non-zero")
        object.__setattr__(self, "T_base_dh", rigid_transform("T_base_dh", self.T_base_dh))
        object.__setattr__(
            self, "T_flange_tool", rigid_transform("T_flange_tool", self.T_flange_tool)
        )
        off = np.array(self.joint_offsets, dtype=float)
        if off.shape != (6,) or not np.all(np.isfinite(off)):
            raise ValueError(f"joint_offsets must be 6 finite values, got {off!r}")
        off.setflags(write=False)
        object.__setattr__(self, "joint_offsets", off)
        object.__setattr__(self, "family", str(self.family))
        object.__setattr__(self, "_offsets_wrapped", wrap_angle(off))
        object.__setattr__(self, "_affine", self._tool_map())

    def _tool_map(self) -> tuple[np.ndarray, np.ndarray]:
        """Affine map (M (15, 16), c (15,)) from the 16 entries of T_base_tool to
        ``[R_0_6 (row-major, 9), p_0_6 (3), p_0_tool (3)]`` in the DH base frame."""
        ra_t, pa = self.T_base_dh[:3, :3].T, self.T_base_dh[:3, 3]
        rb_t, pb = self.T_flange_tool[:3, :3].T, self.T_flange_tool[:3, 3]

        def f(t: np.ndarray) -> np.ndarray:
            r06 = ra_t @ t[:3, :3] @ rb_t
            p_tool = ra_t @ (t[:3, 3] - pa)
            return np.concatenate([r06.ravel(), p_tool - r06 @ pb, p_tool])

        c = f(np.zeros((4, 4)))
        m = np.empty((15, 16))
        for i in range(16):
            e = np.zeros(16)
            e[i] = 1.0
            m[:, i] = f(e.reshape(4, 4)) - c
        m.setflags(write=False)
        c.setflags(write=False)
        return m, c

    # ----- construction ------------------------------------------------------------
    @classmethod
    def from_family(cls, family: str, **kwargs: object) -> URKinematics:
        """The bare DH chain of a UR family (``ur3``, ``ur5``, ``ur10``, ``ur3e``, ...).

        Args:
            family: key of :data:`UR_DH` (case-insensitive).
            **kwargs: further fields (``T_base_dh``, ``T_flange_tool``, ``joint_offsets``).

        Raises:
            RobotModelError: unknown family.
        """
        key = family.lower()
        if key not in UR_DH:
            raise RobotModelError(f"unknown UR family {family!r}; choose one of {', '.join(UR_DH)}")
        return cls(**UR_DH[key], family=key, **kwargs)  # type: ignore[arg-type]

    @classmethod
    def from_robot(
        cls,
        robot: RobotModel,
        family: str,
        base_frame: str = "base_link",
        tool_frame: str = "tool0",
        *,
        joint_offsets: ArrayLike | None = None,
        n_check: int = 32,
        check_tol: float = 1e-9,
        refine: bool = True,
        seed: int = 0,
    ) -> URKinematics:
        """Fit the UR DH chain of ``family`` to a robot model and verify it.

        The DH base frame is solved from the model's joint axes at the DH zero
        configuration ``q = −joint_offsets``: its z axis is joint 1's axis, its origin lies
        ``d1`` below the intersection of the axes of joints 1 and 2, and its y axis is
        minus joint 2's axis (as in the DH chain at ``θ = 0``). ``T_flange_tool`` then
        follows from the model's FK at that configuration. With ``refine``, a few
        Gauss–Newton steps on the FK residual of 12 random configurations then adjust both
        transforms and the offsets of joints 2–5 (joints 1 and 6 offsets are equivalent to
        rotating the transforms), which absorbs e.g. the rounded ``1.57079632679`` of the
        ``ur_description`` URDFs (offsets of ~5e-12 rad). The result is checked against
        the model's FK on ``n_check`` other random configurations.

        Args:
            robot: the robot; its first 6 joints must be the arm's revolute joints.
            family: UR family (key of :data:`UR_DH`).
            base_frame: model frame in which poses are expressed.
            tool_frame: model frame whose pose is solved for.
            joint_offsets: ``θ_DH − q_model`` per joint [rad] (default zeros, right for the
                ROS ``ur_description`` URDFs).
            n_check: number of random configurations of the check (≥ 20 recommended).
            check_tol: allowed max abs difference of ``T_base_tool`` entries [m / -].
            refine: refine transforms and offsets by least squares before the check.
            seed: seed of the check's random configurations.

        Raises:
            RobotModelError: unknown family, wrong joint structure, missing frames, or
                the model does not match the family within ``check_tol``.
        """
        import pinocchio as pin

        key = family.lower()
        if key not in UR_DH:
            raise RobotModelError(f"unknown UR family {family!r}; choose one of {', '.join(UR_DH)}")
        model = robot.model
        name = getattr(robot, "name", "") or "?"
        if model.nq != 6 or model.nv != 6 or any(j.nq != 1 for j in list(model.joints)[1:]):
            raise RobotModelError(
                f"robot {name!r} does not match UR family {key!r}: expected 6 revolute "
                f"joints, got nq={model.nq}, nv={model.nv}"
            )
        base_id = robot.frame_id(base_frame)
        tool_id = robot.frame_id(tool_frame)
        off = np.zeros(6) if joint_offsets is None else np.asarray(joint_offsets, float)
        if off.shape != (6,):
            raise ValueError(f"joint_offsets must have shape (6,), got {off.shape}")
        data = model.createData()

        def model_fk(q: np.ndarray) -> np.ndarray:
            pin.framesForwardKinematics(model, data, q)
            t_wb = data.oMf[base_id]
            return (t_wb.actInv(data.oMf[tool_id])).homogeneous

        q_ref = -off
        pin.computeJointJacobians(model, data, q_ref)
        pin.framesForwardKinematics(model, data, q_ref)
        t_wb = data.oMf[base_id].homogeneous
        r_bw, p_wb = t_wb[:3, :3].T, t_wb[:3, 3]
        jac = pin.getJointJacobian(model, data, model.njoints - 1, pin.ReferenceFrame.WORLD)
        axes, points = [], []
        for k in range(6):
            idx = model.joints[k + 1].idx_v
            w, v = jac[3:, idx], jac[:3, idx]
            nw = float(np.linalg.norm(w))
            if nw < 1e-9:
                raise RobotModelError(
                    f"robot {name!r} does not match UR family {key!r}: joint {k + 1} does "
                    "not move the last joint (not a serial 6R chain)"
                )
            axes.append(r_bw @ (w / nw))
            points.append(r_bw @ (np.cross(w, v) / nw**2 - p_wb))
        z0 = axes[0]
        u2 = axes[1]
        if abs(float(z0 @ u2)) > 1e-6:
            raise RobotModelError(
                f"robot {name!r} does not match UR family {key!r} within {check_tol:g}: "
                "joint 1 and joint 2 axes are not perpendicular"
            )
        y0 = -(u2 - (z0 @ u2) * z0)
        y0 /= np.linalg.norm(y0)
        x0 = np.cross(y0, z0)
        # Closest point on axis 1 to axis 2 (they intersect for a UR arm).
        w0 = points[0] - points[1]
        b = float(z0 @ u2)
        t1 = (b * float(u2 @ w0) - float(z0 @ w0)) / (1.0 - b * b)
        shoulder = points[0] + t1 * z0
        dh = UR_DH[key]
        t_base_dh = np.eye(4)
        t_base_dh[:3, :3] = np.column_stack([x0, y0, z0])
        t_base_dh[:3, 3] = shoulder - dh["d1"] * z0

        bare = cls(**dh, family=key)  # type: ignore[arg-type]
        t_dh_flange0 = bare.fk(np.zeros(6))
        t_flange_tool = np.linalg.solve(t_dh_flange0, np.linalg.solve(t_base_dh, model_fk(q_ref)))
        t_flange_tool[:3, :3] = _nearest_rotation(t_flange_tool[:3, :3])
        t_flange_tool[3] = [0.0, 0.0, 0.0, 1.0]
        kin = cls(
            **dh,  # type: ignore[arg-type]
            T_base_dh=t_base_dh,
            T_flange_tool=t_flange_tool,
            joint_offsets=off,
            family=key,
        )

        rng = np.random.default_rng(seed)
        q_fit = rng.uniform(-np.pi, np.pi, size=(12, 6))
        qs = rng.uniform(-np.pi, np.pi, size=(max(int(n_check), 1), 6))
        ref_fit = np.stack([model_fk(q) for q in q_fit])
        ref = np.stack([model_fk(q) for q in qs])
        if refine:
            kin = _refine(kin, q_fit, ref_fit)
        err = float(np.abs(kin.fk(qs) - ref).max())
        if not err <= check_tol:
            raise RobotModelError(
                f"robot {name!r} does not match UR family {key!r} within {check_tol:g}: "
                f"max |T_{base_frame}_{tool_frame}| entry error {err:.3g} over {len(qs)} "
                "random configurations"
            )
        logger.debug("URKinematics for %r (%s): FK check error %.2e", name, key, err)
        return kin

    # ----- forward kinematics --------------------------------------------------------
    def fk(self, q: ArrayLike) -> np.ndarray:
        """Tool poses for joint values ``q`` (..., 6) [rad]: T_base_tool (..., 4, 4)."""
        q = np.asarray(q, dtype=float)
        if q.shape[-1:] != (6,):
            raise ValueError(f"expected 6 joint values, got shape {q.shape}")
        th = q + self.joint_offsets
        c = np.cos(th)
        s = np.sin(th)
        c1, c2, c5, c6 = c[..., 0], c[..., 1], c[..., 4], c[..., 5]
        s1, s2, s5, s6 = s[..., 0], s[..., 1], s[..., 4], s[..., 5]
        t23 = th[..., 1] + th[..., 2]
        t234 = t23 + th[..., 3]
        c23, s23 = np.cos(t23), np.sin(t23)
        c234, s234 = np.cos(t234), np.sin(t234)
        # Columns of R_1_6 and p_1_6 (DH frame 1 coordinates).
        x1 = (c234 * c5 * c6 - s234 * s6, s234 * c5 * c6 + c234 * s6, s5 * c6)
        y1 = (-c234 * c5 * s6 - s234 * c6, -s234 * c5 * s6 + c234 * c6, -s5 * s6)
        z1 = (-c234 * s5, -s234 * s5, c5)
        p1 = (
            self.a2 * c2 + self.a3 * c23 + self.d5 * s234 - self.d6 * c234 * s5,
            self.a2 * s2 + self.a3 * s23 - self.d5 * c234 - self.d6 * s234 * s5,
            self.d4 + self.d6 * c5,
        )
        t = np.zeros((*q.shape[:-1], 4, 4))
        for j, v in enumerate((x1, y1, z1, p1)):
            t[..., 0, j] = c1 * v[0] + s1 * v[2]
            t[..., 1, j] = s1 * v[0] - c1 * v[2]
            t[..., 2, j] = v[1]
        t[..., 2, 3] += self.d1
        t[..., 3, 3] = 1.0
        return self.T_base_dh @ t @ self.T_flange_tool

    # ----- inverse kinematics --------------------------------------------------------
    def ik(
        self,
        T_base_tool: ArrayLike,
        *,
        tol: float = 1e-7,
        reach_tol: float = 1e-10,
        sing_tol: float = 1e-12,
    ) -> np.ndarray:
        """All 8 closed-form IK solutions per pose.

        Args:
            T_base_tool: target tool poses (..., 4, 4) in the base frame.
            tol: a solution whose FK pose differs by more than this (max abs entry of the
                rotation, position in m) is set to NaN.
            reach_tol: poses this far [m] outside the reach of the shoulder or the elbow
                are solved at the boundary (coinciding solutions) instead of NaN.
            sing_tol: ``|sin θ5|`` below which the wrist is singular (``θ6 := 0``).

        Returns:
            Joint values (..., 8, 6) [rad] wrapped to (−π, π], slot
            ``4·shoulder + 2·wrist + elbow`` (see the module docstring); NaN rows where
            the branch has no solution. For a flat batch of at most 1024 poses the array
            is Fortran-ordered (the transpose of the internal pose-last layout).
        """
        t = np.asarray(T_base_tool, dtype=float)
        if t.shape[-2:] != (4, 4):
            raise ValueError(f"T_base_tool must have shape (..., 4, 4), got {t.shape}")
        lead = t.shape[:-2]
        t = t.reshape(-1, 4, 4)
        n = len(t)
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            if n <= _IK_CHUNK:
                q = self._ik_dh(t, tol, reach_tol, sing_tol)
            else:
                q = np.empty((n, 8, 6))
                for i in range(0, n, _IK_CHUNK):
                    q[i : i + _IK_CHUNK] = self._ik_dh(
                        t[i : i + _IK_CHUNK], tol, reach_tol, sing_tol
                    )
        return q.reshape(*lead, 8, 6)

    def _ik_dh(self, t: np.ndarray, tol: float, reach_tol: float, sing_tol: float) -> np.ndarray:
        # Layout: the pose index is the LAST axis (long inner loops); branch axes lead:
        # shoulder level (2, n), wrist level (2, 2, n), elbow level (2, 2, 2, n). The work
        # is split into stages whose temporaries die at return, which keeps the peak
        # memory (and the page faults of a trimmed heap) small.
        n = len(t)
        # Flange pose in the DH base frame (R_0_6 row-major, p_0_6) and tool point p_0_tool:
        # an affine map of the 16 entries of T_base_tool, (15, n).
        comp = self._affine[0] @ t.reshape(n, 16).T + self._affine[1][:, None]
        out = np.empty((6, 2, 2, 2, n))
        retry = self._solve(comp, tol, reach_tol, sing_tol, out, reach_fix=False)
        if retry.any():
            # Near-singular wrist whose elbow is out of reach: re-solve those poses with
            # theta6 moved (along the near-redundant direction) to bring it into reach;
            # such a solution must reproduce the pose to 1e-10 (or tol if smaller).
            idx = np.flatnonzero(retry.any(axis=(0, 1)))
            sub = np.empty((6, 2, 2, 2, len(idx)))
            fix_tol = min(tol, _FIX_TOL)
            self._solve(comp[:, idx], fix_tol, reach_tol, sing_tol, sub, reach_fix=True)
            take = retry[:, :, idx][None, :, :, None, :]
            out[..., idx] = np.where(take, sub, out[..., idx])
        return out.reshape(6, 8, n).T

    def _solve(
        self,
        comp: np.ndarray,
        tol: float,
        reach_tol: float,
        sing_tol: float,
        out: np.ndarray,
        reach_fix: bool,
    ) -> np.ndarray:
        """Fill ``out`` (6, 2, 2, 2, n); return the (shoulder, wrist) entries (2, 2, n) at a
        near-singular wrist whose elbow is out of reach (candidates for ``reach_fix``)."""
        off = self._offsets_wrapped
        c1, s1, ok_sh, p5 = self._stage_shoulder(comp, reach_tol, out, off[0])
        X5 = (c1 * p5[0] + s1 * p5[1])[:, None]  # wrist centre in the arm plane, (2, 1, n)
        Y5 = p5[2] - self.d1
        del p5
        c234, s234, err_w, ex_w, ey_w, near = self._stage_wrist(
            comp, c1, s1, X5, Y5, tol, reach_tol, sing_tol, out, off, reach_fix
        )
        err_w += np.where(ok_sh, 0.0, np.inf)
        X = X5 - self.d5 * s234  # origin of frame 4 in the arm plane, (2, 2, n)
        Y = Y5 + self.d5 * c234
        del c1, s1, X5, Y5
        ok_el = self._stage_elbow(X, Y, c234, s234, err_w, ex_w, ey_w, tol, reach_tol, out, off)
        return near & ~ok_el & ok_sh

    def _stage_shoulder(
        self, comp: np.ndarray, reach_tol: float, out: np.ndarray, off1: float
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple[np.ndarray, ...]]:
        """theta1 from s1·p5x − c1·p5y = d4 (p5: wrist centre); writes out[0]."""
        d4, d6 = self.d4, self.d6
        p5x = comp[9] - d6 * comp[2]
        p5y = comp[10] - d6 * comp[5]
        p5z = comp[11] - d6 * comp[8]
        r2 = p5x * p5x + p5y * p5y
        r = np.sqrt(r2)
        ok_sh = r >= abs(d4) - reach_tol
        h = np.sqrt(np.maximum(r2 - d4 * d4, 0.0))
        hs = np.stack([h, -h])  # (2, n)
        rho = np.sqrt(h * h + d4 * d4) * r
        c1 = (p5x * hs - p5y * d4) / rho
        s1 = (p5y * hs + p5x * d4) / rho
        out[0] = _wrap_small(np.arctan2(s1, c1), off1)[:, None, None]
        return c1, s1, ok_sh, (p5x, p5y, p5z)

    def _stage_wrist(
        self,
        comp: np.ndarray,
        c1: np.ndarray,
        s1: np.ndarray,
        X5: np.ndarray,
        Y5: np.ndarray,
        tol: float,
        reach_tol: float,
        sing_tol: float,
        out: np.ndarray,
        off: np.ndarray,
        reach_fix: bool,
    ) -> tuple[np.ndarray, ...]:
        """theta5, theta6 (written to out[4], out[5]), theta234 and the wrist-level checks.

        Returns ``c234, s234``; per (shoulder, wrist) the FK error of the rotation and of
        the tool point's z1 component (``err_w``) and the parts of the tool point's x1/y1
        error that do not depend on the elbow (``ex_w``, ``ey_w``); and the mask of
        near-singular wrists (``|sin θ5| < 1e-6``). With ``reach_fix``, theta6 is moved to
        the nearest value that puts the origin of frame 4 within the elbow's reach.
        """
        nx, ox, ax, ny, oy, ay, nz, oz, az = comp[:9]

        def f1(vx: np.ndarray, vy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            """x1·v and z1·v of a frame-0 vector (y1·v is its z component), (2, 1, n)."""
            return (c1 * vx + s1 * vy)[:, None], (s1 * vx - c1 * vy)[:, None]

        xn, zn = f1(nx, ny)  # x6 in frame 1: (xn, nz, zn)
        xo, zo = f1(ox, oy)  # y6 in frame 1: (xo, oz, zo)
        xa, za = f1(ax, ay)  # z6 in frame 1: (xa, az, za)
        # Row z1 of R_1_6 is (s5 c6, −s5 s6, c5).
        sgn = np.array([[1.0], [-1.0]])  # wrist 0: sin theta5 >= 0; wrist 1: <= 0
        s5a = np.sqrt(zn * zn + zo * zo)
        sing = s5a < sing_tol
        inv = 1.0 / np.where(sing, 1.0, s5a)
        s5 = s5a * sgn  # (2, 2, n)
        c6 = np.where(sing, 1.0, zn * inv * sgn)
        s6 = np.where(sing, 0.0, -zo * inv * sgn)
        c5 = za  # (2, 1, n)
        if reach_fix:
            c6, s6 = self._reach_theta6(xn, nz, xo, oz, xa, az, c5, s5, c6, s6, X5, Y5)
        out[4] = _wrap_small(np.arctan2(s5, c5), off[4])[:, :, None]
        out[5] = _wrap_small(np.arctan2(s6, c6), off[5])[:, :, None]
        # theta234 from x4 = c5c6·x6 − c5s6·y6 − s5·z6 (frame-1 x and y components).
        cc, cs = c5 * c6, c5 * s6
        c234 = cc * xn - cs * xo - s5 * xa
        s234 = cc * nz - cs * oz - s5 * az
        nrm = np.sqrt(c234 * c234 + s234 * s234)
        c234 /= nrm
        s234 /= nrm
        # Verification of R_1_6(theta234, theta5, theta6) and of the tool point. Its z1 row
        # (s5 c6, −s5 s6, c5) equals the target's (zn, zo, za) by construction, up to
        # rounding off the singularity and within 2·sing_tol on it; unless that could
        # matter against tol, the row is taken from the target.
        pbx, pby, pbz = p_ft = self.T_flange_tool[:3, 3]
        err = np.zeros(s5.shape)
        rows = [
            ((c234 * cc - s234 * s6, -c234 * cs - s234 * c6, -c234 * s5), (xn, xo, xa)),
            ((s234 * cc + c234 * s6, -s234 * cs + c234 * c6, -s234 * s5), (nz, oz, az)),
        ]
        if reach_fix or 2.0 * sing_tol * (1.0 + float(np.abs(p_ft).sum())) > 1e-3 * tol:
            rows.append(((s5 * c6, -s5 * s6, c5), (zn, zo, za)))
        else:
            rows.append(((zn, zo, za), (zn, zo, za)))
        rp = []
        for cand, goal in rows:
            if cand is not goal:
                for cv, gv in zip(cand, goal, strict=True):
                    np.maximum(err, np.abs(cv - gv), out=err)
            rp.append(pbx * cand[0] + pby * cand[1] + pbz * cand[2])
        d4, d5, d6 = self.d4, self.d5, self.d6
        ptx, ptz = f1(comp[12], comp[13])
        np.maximum(err, np.abs(d4 + d6 * c5 + rp[2] - ptz), out=err)
        ex_w = d5 * s234 - d6 * c234 * s5 + rp[0] - ptx
        ey_w = -d5 * c234 - d6 * s234 * s5 + rp[1] - (comp[14] - self.d1)
        near = np.broadcast_to(s5a < _NEAR_SING, s5.shape)
        return c234, s234, err, ex_w, ey_w, near

    def _reach_theta6(
        self,
        xn: np.ndarray,
        nz: np.ndarray,
        xo: np.ndarray,
        oz: np.ndarray,
        xa: np.ndarray,
        az: np.ndarray,
        c5: np.ndarray,
        s5: np.ndarray,
        c6: np.ndarray,
        s6: np.ndarray,
        X5: np.ndarray,
        Y5: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray]:
        """theta6 nearest to the given one that brings the elbow into reach (NaN if none).

        At a (near-)singular wrist theta6 mostly turns theta234 (rate ``kappa`` ≈ ±1),
        and the origin of frame 4, ``P5 + d5·(−sin θ234, cos θ234)`` in the arm plane,
        moves on a circle about the wrist centre ``P5``; its distance ``D`` from the
        shoulder satisfies ``D² = A + B·cos(θ234 − β)``. The nearest θ234 with ``D``
        inside the reach annulus (by 1e-10 m) gives the new theta6.
        """
        d5 = self.d5
        vx = c5 * (c6 * xn - s6 * xo) - s5 * xa  # x4 in the arm plane (∝ cos, sin θ234)
        vy = c5 * (c6 * nz - s6 * oz) - s5 * az
        dvx = -c5 * (s6 * xn + c6 * xo)  # its derivative by theta6
        dvy = -c5 * (s6 * nz + c6 * oz)
        kappa = (vx * dvy - vy * dvx) / (vx * vx + vy * vy)
        th234 = np.arctan2(vy, vx)
        r5 = np.sqrt(X5 * X5 + Y5 * Y5)
        A = r5 * r5 + d5 * d5
        B = 2.0 * d5 * r5
        beta = np.arctan2(-X5, Y5)
        big = abs(self.a2) + abs(self.a3)
        small = abs(abs(self.a2) - abs(self.a3))
        chi = (big * big - A) / B  # cos(θ234 − β) must lie in [clo, chi]
        clo = (small * small - A) / B
        phi0 = th234 - beta
        phi0 = np.where(
            phi0 > np.pi, phi0 - _TWO_PI, np.where(phi0 <= -np.pi, phi0 + _TWO_PI, phi0)
        )
        cos0 = np.cos(phi0)
        mag = np.where(
            cos0 > chi,
            np.arccos(np.clip(chi, -1.0, 1.0)),
            np.where(cos0 < clo, np.arccos(np.clip(clo, -1.0, 1.0)), np.abs(phi0)),
        )
        slack = 1e-9  # in cos units: a circle tangent to the annulus still counts
        feasible = (chi >= -1.0 - slack) & (clo <= 1.0 + slack) & (chi >= clo - slack)
        feasible = feasible & (np.abs(kappa) > 0.5)
        th6 = np.arctan2(s6, c6) + (np.copysign(mag, phi0) - phi0) / kappa
        th6 = np.where(feasible, th6, np.nan)
        return np.cos(th6), np.sin(th6)

    def _stage_elbow(
        self,
        X: np.ndarray,
        Y: np.ndarray,
        c234: np.ndarray,
        s234: np.ndarray,
        err_w: np.ndarray,
        ex_w: np.ndarray,
        ey_w: np.ndarray,
        tol: float,
        reach_tol: float,
        out: np.ndarray,
        off: np.ndarray,
    ) -> np.ndarray:
        """Planar 2R (theta2, theta3) for the origin of frame 4, theta4, final checks.

        Returns the mask (2, 2, n) of the (shoulder, wrist) entries within the elbow's reach.
        """
        a2, a3 = self.a2, self.a3
        D2 = X * X + Y * Y
        big, small = abs(a2) + abs(a3), abs(abs(a2) - abs(a3))
        D = np.sqrt(D2)
        ok_el = (D <= big + reach_tol) & (D >= small - reach_tol)
        err_w += np.where(ok_el, 0.0, np.inf)
        Q = (D2 - a2 * a2 - a3 * a3) * math.copysign(1.0, a2 * a3)
        Pq = np.sqrt(np.maximum((big * big - D2) * (D2 - small * small), 0.0))
        kn = np.sqrt(Q * Q + Pq * Pq)  # = 2|a2 a3| unless clipped
        c3 = Q / kn
        s3a = Pq / kn  # |sin theta3|; elbow 0 has sin theta3 >= 0, elbow 1 <= 0
        del Q, Pq, kn, D2
        th3a = np.arctan2(s3a, c3)
        # theta2 = atan2(Y, X) − atan2(a3 s3, a2 + a3 c3), by angle-difference identities.
        u = a2 + a3 * c3
        va = a3 * s3a
        uv = np.sqrt(u * u + va * va)
        u /= uv
        va /= uv
        X /= D
        Y /= D
        cxcu, sysv, sycu, cxsv = X * u, Y * va, Y * u, X * va
        del u, va, uv, X, Y, D
        for e, sg in ((0, 1.0), (1, -1.0)):
            c2 = cxcu + sg * sysv
            s2 = sycu - sg * cxsv
            s3 = sg * s3a
            c23 = c2 * c3 - s2 * s3
            s23 = s2 * c3 + c2 * s3
            err = np.abs(a2 * c2 + a3 * c23 + ex_w)
            np.maximum(err, np.abs(a2 * s2 + a3 * s23 + ey_w), out=err)
            np.maximum(err, err_w, out=err)
            nan = np.where(err <= tol, 0.0, np.nan)
            out[1, :, :, e] = _wrap_small(np.arctan2(s2, c2), off[1]) + nan
            out[2, :, :, e] = _wrap_small(sg * th3a, off[2]) + nan
            th4 = np.arctan2(s234 * c23 - c234 * s23, c234 * c23 + s234 * s23)
            out[3, :, :, e] = _wrap_small(th4, off[3]) + nan
            for j in (0, 4, 5):
                out[j, :, :, e] += nan
        return ok_el


def _nearest_rotation(r: np.ndarray) -> np.ndarray:
    """The rotation matrix nearest to ``r`` (polar factor)."""
    u, _, vt = np.linalg.svd(r)
    return u @ vt


def _rotvec_matrix(w: np.ndarray) -> np.ndarray:
    """Rotation matrix of a rotation vector [rad] (Rodrigues)."""
    th = float(np.linalg.norm(w))
    k = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
    if th < 1e-8:
        return np.eye(3) + k + 0.5 * k @ k
    return np.eye(3) + math.sin(th) / th * k + (1.0 - math.cos(th)) / th**2 * k @ k


def _refine(kin: URKinematics, qs: np.ndarray, ref: np.ndarray, iters: int = 6) -> URKinematics:
    """Gauss–Newton fit of T_base_dh, T_flange_tool and offsets 2–5 to reference poses."""
    a0, b0, o0 = kin.T_base_dh, kin.T_flange_tool, kin.joint_offsets

    def build(x: np.ndarray) -> URKinematics:
        a = a0.copy()
        a[:3, :3] = a0[:3, :3] @ _rotvec_matrix(x[0:3])
        a[:3, 3] += x[3:6]
        b = b0.copy()
        b[:3, :3] = b0[:3, :3] @ _rotvec_matrix(x[6:9])
        b[:3, 3] += x[9:12]
        off = o0.copy()
        off[1:5] += x[12:16]
        return URKinematics(
            kin.d1, kin.a2, kin.a3, kin.d4, kin.d5, kin.d6,
            T_base_dh=a, T_flange_tool=b, joint_offsets=off, family=kin.family,
        )  # fmt: skip

    def residual(x: np.ndarray) -> np.ndarray:
        return (build(x).fk(qs) - ref)[:, :3, :].ravel()

    x = np.zeros(16)
    r = residual(x)
    h = 1e-6
    for _ in range(iters):
        if np.abs(r).max() < 1e-15:
            break
        jac = np.empty((r.size, 16))
        for i in range(16):
            e = np.zeros(16)
            e[i] = h
            jac[:, i] = (residual(x + e) - residual(x - e)) / (2 * h)
        dx = np.linalg.lstsq(jac, -r, rcond=None)[0]
        x_new = x + dx
        r_new = residual(x_new)
        if not np.abs(r_new).max() < np.abs(r).max():
            break
        x, r = x_new, r_new
    return build(x) if np.any(x) else kin

"""Robot models from Denavit–Hartenberg tables.

A :class:`DHTable` is a serial chain given row by row (:class:`DHRow`), in the standard
(distal) convention or the modified (proximal, Craig) one. :func:`build_model` turns it
into a Pinocchio model wrapped in a :class:`~airis.core.robot.RobotModel`; the table's own
:meth:`DHTable.fk` is a plain numpy product of the textbook DH transforms and serves as the
independent reference for that model.

Conventions (row ``i``, 1-based, joint variable ``q_i``):

* standard: ``T_{i-1,i} = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i)``; joint ``i`` moves along or
  about the z axis of DH frame ``i-1``.
* modified: ``T_{i-1,i} = Rx(α_{i-1}) Tx(a_{i-1}) Rz(θ_i) Tz(d_i)``; the row holds
  ``(a_{i-1}, α_{i-1}, d_i, θ_i)`` and joint ``i`` moves along or about the z axis of DH
  frame ``i``.

Joint variables and offsets: the model's ``q`` is the joint variable and the row's
``theta`` (revolute) or ``d`` (prismatic) is its constant offset, so
``θ_i = q_i + theta`` for a revolute row and ``d_i = q_i + d`` for a prismatic row; ``q = 0``
is the configuration where every variable equals its offset. A table printed as
``θ_1 = q_1 + π`` is therefore ``DHRow(theta=pi, ...)``, and ``d = z + 0.5562`` on a
prismatic row is ``DHRow(d=0.5562, joint="prismatic", ...)``.

Frames of the built model: ``link_0`` (DH base frame, at ``base``), ``link_i`` (DH frame
``i`` of the row's convention, ``i = 1..n``), ``tool`` (the flange ``link_n`` offset by the
optional ``tool`` transform). Joints are named by :attr:`DHRow.name` or ``joint_i``.

Inertial data: a row without ``mass`` gets :data:`DEFAULT_LINK_MASS` at the link origin;
a row without ``inertia`` gets :data:`DEFAULT_LINK_INERTIA` about its COM. Both are tiny
but valid, so the joint-space inertia matrix stays positive definite; a kinematics-only
table thus gives near-zero (not meaningful) dynamics.

Example:
    >>> from airis.core.dh import UR_DH_TABLES, build_model
    >>> robot = build_model(UR_DH_TABLES["ur5"])
    >>> robot.nq, robot.joint_names[0]
    (6, 'shoulder_pan_joint')
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Literal

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from airis.core.geometry import rigid_transform
from airis.core.robot import RobotModel
from airis.errors import InputError, RobotModelError

logger = logging.getLogger(__name__)

__all__ = [
    "DEFAULT_LINK_INERTIA",
    "DEFAULT_LINK_MASS",
    "UR_DH_TABLES",
    "DHRow",
    "DHTable",
    "build_model",
    "dh_transform",
]

JointType = Literal["revolute", "prismatic"]
Convention = Literal["standard", "modified"]

#: Mass given to a link whose row has no ``mass`` [kg] (about one gram).
DEFAULT_LINK_MASS: float = 1e-3
#: Rotational inertia about the COM for a row without ``inertia`` [kg·m²] (1e-6·I, about a
#: 1 g solid sphere of 5 cm radius).
DEFAULT_LINK_INERTIA: np.ndarray = np.eye(3) * 1e-6
DEFAULT_LINK_INERTIA.setflags(write=False)

_RESERVED_NAMES = ("universe", "tool")


# ----- elementary transforms ----------------------------------------------------------------
def _rot_z(t: float) -> np.ndarray:
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s, 0.0, 0.0], [s, c, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0, 0, 0, 1.0]])


def _rot_x(t: float) -> np.ndarray:
    c, s = math.cos(t), math.sin(t)
    return np.array([[1.0, 0.0, 0.0, 0.0], [0.0, c, -s, 0.0], [0.0, s, c, 0.0], [0, 0, 0, 1.0]])


def _trans(x: float, y: float, z: float) -> np.ndarray:
    t = np.eye(4)
    t[:3, 3] = (x, y, z)
    return t


def dh_transform(
    a: float, alpha: float, d: float, theta: float, convention: Convention = "standard"
) -> np.ndarray:
    """One DH link transform ``T_{i-1,i}`` (4, 4).

    Args:
        a: link length [m] (``a_i`` standard, ``a_{i-1}`` modified).
        alpha: link twist [rad] (``α_i`` standard, ``α_{i-1}`` modified).
        d: link offset along z [m].
        theta: joint angle about z [rad].
        convention: ``"standard"``: ``Rz(θ) Tz(d) Tx(a) Rx(α)``; ``"modified"``:
            ``Rx(α) Tx(a) Rz(θ) Tz(d)``.

    Returns:
        The homogeneous transform from frame ``i-1`` to frame ``i``.
    """
    if convention == "standard":
        return _rot_z(theta) @ _trans(0.0, 0.0, d) @ _trans(a, 0.0, 0.0) @ _rot_x(alpha)
    if convention == "modified":
        return _rot_x(alpha) @ _trans(a, 0.0, 0.0) @ _rot_z(theta) @ _trans(0.0, 0.0, d)
    raise InputError(f"unknown dh convention {convention!r}; use 'standard' or 'modified'")


# ----- validation helpers ------------------------------------------------------------------
def _finite(name: str, value: object) -> float:
    try:
        x = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError) as exc:
        raise InputError(f"dh row: {name} must be a number, got {value!r}") from exc
    if not math.isfinite(x):
        raise InputError(f"dh row: {name} must be finite, got {x}")
    return x


def _optional_finite(name: str, value: object) -> float | None:
    return None if value is None else _finite(name, value)


def _homogeneous(name: str, value: ArrayLike | None) -> np.ndarray | None:
    """A validated rigid transform (4, 4), or None (:func:`airis.core.geometry.rigid_transform`)."""
    return None if value is None else rigid_transform(name, value)


def _se3(t: np.ndarray) -> pin.SE3:
    return pin.SE3(np.ascontiguousarray(t[:3, :3]), np.ascontiguousarray(t[:3, 3]))


# ----- rows and tables ---------------------------------------------------------------------
@dataclass(frozen=True)
class DHRow:
    """One row of a DH table: a joint and the link it moves.

    For a revolute row ``theta`` is the joint offset (``θ = q + theta``) and ``d`` is
    constant; for a prismatic row ``d`` is the offset (``d = q + d``) and ``theta`` is
    constant. In the modified convention ``a`` and ``alpha`` are ``a_{i-1}``, ``α_{i-1}``.

    Attributes:
        a: link length along x [m].
        alpha: link twist about x [rad].
        d: link offset along z [m] (offset of the joint variable if prismatic).
        theta: joint angle about z [rad] (offset of the joint variable if revolute).
        joint: ``"revolute"`` or ``"prismatic"``.
        name: joint name in the built model (default ``joint_i``, 1-based).
        lower: lower position limit of ``q`` [rad or m] (None: unbounded).
        upper: upper position limit of ``q`` [rad or m] (None: unbounded).
        velocity: maximal |q̇| [rad/s or m/s] (None: unbounded).
        effort: maximal |τ| [N·m or N] (None: unbounded).
        mass: link mass [kg] (None: :data:`DEFAULT_LINK_MASS`).
        com: centre of mass in DH frame ``i`` [m]; any (3,) array-like, stored as a tuple
            (None: the frame origin).
        inertia: rotational inertia about the COM, axes of DH frame ``i`` [kg·m²]; any
            symmetric positive semi-definite (3, 3) array-like satisfying the triangle
            inequality, stored as a tuple of rows (None: :data:`DEFAULT_LINK_INERTIA`).

    Raises:
        InputError: a value is not finite, ``lower > upper``, a negative velocity, effort or
            mass, ``com``/``inertia`` without ``mass``, or a non-physical inertia.
    """

    a: float
    alpha: float
    d: float
    theta: float
    joint: JointType = "revolute"
    name: str | None = None
    lower: float | None = None
    upper: float | None = None
    velocity: float | None = None
    effort: float | None = None
    mass: float | None = None
    com: tuple[float, float, float] | None = None
    inertia: tuple[tuple[float, float, float], ...] | None = None

    def __post_init__(self) -> None:
        for key in ("a", "alpha", "d", "theta"):
            object.__setattr__(self, key, _finite(key, getattr(self, key)))
        if self.joint not in ("revolute", "prismatic"):
            raise InputError(f"dh row: joint must be 'revolute' or 'prismatic', got {self.joint!r}")
        if self.name is not None and (not isinstance(self.name, str) or not self.name):
            raise InputError(f"dh row: name must be a non-empty string, got {self.name!r}")
        for key in ("lower", "upper", "velocity", "effort", "mass"):
            object.__setattr__(self, key, _optional_finite(key, getattr(self, key)))
        if self.lower is not None and self.upper is not None and self.lower > self.upper:
            raise InputError(f"dh row: lower limit {self.lower} > upper limit {self.upper}")
        for key in ("velocity", "effort", "mass"):
            value = getattr(self, key)
            if value is not None and value < 0.0:
                raise InputError(f"dh row: {key} must be >= 0, got {value}")
        if self.mass is None and (self.com is not None or self.inertia is not None):
            raise InputError("dh row: com/inertia given without mass")
        if self.com is not None:
            c = np.asarray(self.com, dtype=float)
            if c.shape != (3,) or not np.all(np.isfinite(c)):
                raise InputError(f"dh row: com must be 3 finite numbers, got {self.com!r}")
            object.__setattr__(self, "com", tuple(float(x) for x in c))
        if self.inertia is not None:
            object.__setattr__(self, "inertia", self._checked_inertia(self.inertia))

    @staticmethod
    def _checked_inertia(value: object) -> tuple[tuple[float, float, float], ...]:
        i3 = np.asarray(value, dtype=float)
        if i3.shape != (3, 3) or not np.all(np.isfinite(i3)):
            raise InputError("dh row: inertia must be a finite (3, 3) matrix")
        scale = max(float(np.max(np.abs(i3))), 1e-300)
        tol = 1e-9 * scale
        if not np.allclose(i3, i3.T, rtol=0.0, atol=tol):
            raise InputError("dh row: inertia must be symmetric")
        ev = np.linalg.eigvalsh(0.5 * (i3 + i3.T))
        if ev[0] < -tol:
            raise InputError(f"dh row: inertia must be positive semi-definite, eigenvalues {ev}")
        if ev[0] + ev[1] < ev[2] - tol:
            raise InputError(f"dh row: inertia violates the triangle inequality, eigenvalues {ev}")
        return tuple(tuple(float(x) for x in row) for row in i3)  # type: ignore[return-value]

    @property
    def is_revolute(self) -> bool:
        """True for a revolute row."""
        return self.joint == "revolute"

    def parameters(self, q: float) -> tuple[float, float, float, float]:
        """The row's ``(a, alpha, d, theta)`` at joint variable ``q`` [m, rad, m, rad]."""
        if self.is_revolute:
            return self.a, self.alpha, self.d, self.theta + q
        return self.a, self.alpha, self.d + q, self.theta

    def spatial_inertia(self) -> pin.Inertia:
        """The link's spatial inertia in DH frame ``i``, defaults filled in."""
        mass = DEFAULT_LINK_MASS if self.mass is None else self.mass
        com = np.zeros(3) if self.com is None else np.array(self.com)
        inertia = DEFAULT_LINK_INERTIA if self.inertia is None else np.array(self.inertia)
        return pin.Inertia(float(mass), com, np.array(inertia, dtype=float))


@dataclass(frozen=True)
class DHTable:
    """A serial chain as a DH table.

    Attributes:
        rows: the rows, base to tip (any sequence, stored as a tuple).
        convention: ``"standard"`` (distal) or ``"modified"`` (proximal, Craig).
        name: robot name.

    Raises:
        InputError: no rows, a row that is not a :class:`DHRow`, an unknown convention,
            duplicate or reserved joint names.
    """

    rows: tuple[DHRow, ...]
    convention: Convention = "standard"
    name: str = "dh_robot"

    def __post_init__(self) -> None:
        if isinstance(self.rows, DHRow) or not isinstance(self.rows, Sequence):
            raise InputError("dh table: rows must be a sequence of DHRow")
        rows = tuple(self.rows)
        if not rows:
            raise InputError("dh table: needs at least one row")
        for i, row in enumerate(rows):
            if not isinstance(row, DHRow):
                raise InputError(f"dh table: row {i + 1} is not a DHRow ({type(row).__name__})")
        object.__setattr__(self, "rows", rows)
        if self.convention not in ("standard", "modified"):
            raise InputError(
                f"dh table: convention must be 'standard' or 'modified', got {self.convention!r}"
            )
        names = self.joint_names
        if len(set(names)) != len(names):
            raise InputError(f"dh table: duplicate joint names {names}")
        frame_names = {f"link_{i}" for i in range(len(rows) + 1)} | set(_RESERVED_NAMES)
        clash = sorted(set(names) & frame_names)
        if clash:
            raise InputError(f"dh table: joint names {clash} are reserved for frames")

    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.rows)

    @property
    def joint_names(self) -> list[str]:
        """Joint names: the row's ``name`` or ``joint_i`` (1-based)."""
        return [r.name if r.name is not None else f"joint_{i + 1}" for i, r in enumerate(self.rows)]

    def _check_q(self, q: ArrayLike) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        if q.shape != (self.n,):
            raise InputError(
                f"dh table {self.name!r}: expected {self.n} joint values, got {q.shape}"
            )
        if not np.all(np.isfinite(q)):
            raise InputError(f"dh table {self.name!r}: joint values must be finite")
        return q

    def frames(self, q: ArrayLike) -> np.ndarray:
        """Poses of DH frames ``0..n`` in frame 0 at joint variables ``q``: (n+1, 4, 4).

        Args:
            q: joint variables (n,) [rad or m]; offsets are added per row.
        """
        q = self._check_q(q)
        out = np.empty((self.n + 1, 4, 4))
        t = np.eye(4)
        out[0] = t
        for i, (row, qi) in enumerate(zip(self.rows, q, strict=True)):
            t = t @ dh_transform(*row.parameters(float(qi)), convention=self.convention)
            out[i + 1] = t
        return out

    def fk(
        self, q: ArrayLike, *, base: ArrayLike | None = None, tool: ArrayLike | None = None
    ) -> np.ndarray:
        """Flange pose ``T_0n(q)`` (4, 4), optionally ``base @ T_0n(q) @ tool``.

        Pure numpy product of the DH transforms (the reference for :func:`build_model`).

        Args:
            q: joint variables (n,) [rad or m].
            base: pose of DH frame 0 in the world (4, 4), or None.
            tool: tool pose in the flange frame (4, 4), or None.
        """
        t = self.frames(q)[-1]
        b = _homogeneous("base", base)
        tt = _homogeneous("tool", tool)
        if b is not None:
            t = b @ t
        if tt is not None:
            t = t @ tt
        return t

    def limits(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(lower, upper, velocity, effort)`` (n,) each, unbounded entries as ±inf."""
        inf = math.inf
        lo = np.array([-inf if r.lower is None else r.lower for r in self.rows])
        hi = np.array([inf if r.upper is None else r.upper for r in self.rows])
        vel = np.array([inf if r.velocity is None else r.velocity for r in self.rows])
        eff = np.array([inf if r.effort is None else r.effort for r in self.rows])
        return lo, hi, vel, eff


# ----- model builder -----------------------------------------------------------------------
def _split_row(row: DHRow, convention: Convention) -> tuple[np.ndarray, np.ndarray]:
    """Constant parts ``(B, A)`` of a row with ``T(q) = B · M(q) · A``.

    ``M(q)`` is ``Rz(q)`` (revolute) or ``Tz(q)`` (prismatic); Rz and Tz commute, so the
    offset of the joint variable can always be moved into ``A``.
    """
    after = _rot_z(row.theta) @ _trans(0.0, 0.0, row.d)
    if convention == "standard":
        return np.eye(4), after @ _trans(row.a, 0.0, 0.0) @ _rot_x(row.alpha)
    return _rot_x(row.alpha) @ _trans(row.a, 0.0, 0.0), after


def build_model(
    table: DHTable, *, base: ArrayLike | None = None, tool: ArrayLike | None = None
) -> RobotModel:
    """Build a fixed-base Pinocchio model from a DH table.

    Joint ``i`` is a Pinocchio revolute (``RZ``) or prismatic (``PZ``) joint about/along the
    z axis of DH frame ``i-1`` (standard) or ``i`` (modified); joint offsets are folded into
    the fixed placements, so the model's ``q`` is the joint variable (``θ = q + theta``,
    ``d = q + d``) and ``robot.fk(q, "tool")`` equals ``base @ table.fk(q) @ tool``.
    Limits and inertias come from the rows (defaults: unbounded limits, Pinocchio's ±max
    double; :data:`DEFAULT_LINK_MASS` and :data:`DEFAULT_LINK_INERTIA`). Gravity is
    Pinocchio's default, −9.81 m/s² along z of the world frame.

    Args:
        table: the DH table.
        base: pose of DH frame 0 in the model's world frame (4, 4); None: identity.
        tool: pose of the ``tool`` frame in the flange frame ``link_n`` (4, 4); None:
            identity (``tool`` is the flange).

    Returns:
        A :class:`RobotModel` with joints ``table.joint_names`` and frames ``link_0`` ..
        ``link_n`` and ``tool``.

    Raises:
        InputError: ``base`` or ``tool`` is not a rigid transform.
        RobotModelError: Pinocchio refuses the model.
    """
    if not isinstance(table, DHTable):
        raise InputError(f"build_model expects a DHTable, got {type(table).__name__}")
    b = _homogeneous("base", base)
    tt = _homogeneous("tool", tool)
    base_t = np.eye(4) if b is None else b
    tool_t = np.eye(4) if tt is None else tt
    big = np.finfo(float).max

    model = pin.Model()
    model.name = table.name
    try:
        prev_frame = model.addFrame(
            pin.Frame("link_0", 0, 0, _se3(base_t), pin.FrameType.OP_FRAME), False
        )
        parent_joint = 0
        parent_after = base_t  # placement of DH frame i-1 in the parent joint frame
        for row, jname in zip(table.rows, table.joint_names, strict=True):
            before, after = _split_row(row, table.convention)
            jmodel = pin.JointModelRZ() if row.is_revolute else pin.JointModelPZ()
            jid = model.addJoint(
                parent_joint,
                jmodel,
                _se3(parent_after @ before),
                jname,
                np.array([big if row.effort is None else row.effort]),
                np.array([big if row.velocity is None else row.velocity]),
                np.array([-big if row.lower is None else row.lower]),
                np.array([big if row.upper is None else row.upper]),
            )
            jframe = model.addJointFrame(jid, prev_frame)
            model.appendBodyToJoint(jid, row.spatial_inertia(), _se3(after))
            prev_frame = model.addBodyFrame(f"link_{jid}", jid, _se3(after), jframe)
            parent_joint, parent_after = jid, after
        model.addFrame(
            pin.Frame(
                "tool",
                parent_joint,
                prev_frame,
                _se3(parent_after @ tool_t),
                pin.FrameType.OP_FRAME,
            ),
            False,
        )
    except (RuntimeError, ValueError) as exc:  # pinocchio's C++ exceptions
        raise RobotModelError(f"dh table {table.name!r}: cannot build model: {exc}") from exc
    logger.debug("built DH model %r: %d joints (%s)", table.name, table.n, table.convention)
    return RobotModel(model=model, name=table.name)


# ----- published UR tables -----------------------------------------------------------------
_UR_JOINTS = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
)
_UR_ALPHA = (math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0)
_PI = math.pi

# name: (a, d, velocity limits [rad/s], effort limits [N·m]); CB3-series values.
_UR_PARAMS: dict[str, tuple[tuple[float, ...], ...]] = {
    "ur3": (
        (0.0, -0.24365, -0.21325, 0.0, 0.0, 0.0),
        (0.1519, 0.0, 0.0, 0.11235, 0.08535, 0.0819),
        (_PI, _PI, _PI, 2 * _PI, 2 * _PI, 2 * _PI),
        (56.0, 56.0, 28.0, 12.0, 12.0, 12.0),
    ),
    "ur5": (
        (0.0, -0.425, -0.39225, 0.0, 0.0, 0.0),
        (0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823),
        (_PI,) * 6,
        (150.0, 150.0, 150.0, 28.0, 28.0, 28.0),
    ),
    "ur10": (
        (0.0, -0.612, -0.5723, 0.0, 0.0, 0.0),
        (0.1273, 0.0, 0.0, 0.163941, 0.1157, 0.0922),
        (2 * _PI / 3, 2 * _PI / 3, _PI, _PI, _PI, _PI),
        (330.0, 330.0, 150.0, 56.0, 56.0, 56.0),
    ),
}


def _ur_table(name: str) -> DHTable:
    a, d, vel, eff = _UR_PARAMS[name]
    rows = tuple(
        DHRow(
            a=a[i],
            alpha=_UR_ALPHA[i],
            d=d[i],
            theta=0.0,
            name=_UR_JOINTS[i],
            lower=-2 * _PI,
            upper=2 * _PI,
            velocity=vel[i],
            effort=eff[i],
        )
        for i in range(6)
    )
    return DHTable(rows=rows, convention="standard", name=name)


#: Universal Robots' published standard DH tables (CB3 series: ``ur3``, ``ur5``, ``ur10``),
#: kinematics and limits only. DH frame 0 is UR's controller base frame (the URDF frame
#: ``base``, i.e. ``base_link`` turned by π about z) and frame 6 is the flange (URDF
#: ``tool0``). Position limits ±2π (UR's ±360° working range; the CB3 UR3's wrist 3 is
#: unlimited on the real robot). Velocity/effort limits are UR's nominal joint ratings
#: (UR3: as paper 12 Table 1; UR5 speeds: as paper 01 Table 2). Link masses and COMs are
#: deliberately absent: the values UR publishes next to these tables are for the e-series
#: and no inertia tensors are published, so the rows carry the tiny default inertias. Use
#: the URDF (:func:`~airis.core.robot.load_example_robot`) for dynamics.
UR_DH_TABLES: Mapping[str, DHTable] = MappingProxyType({k: _ur_table(k) for k in _UR_PARAMS})

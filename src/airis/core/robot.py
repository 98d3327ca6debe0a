"""Robot models on Pinocchio: load a URDF (or a shipped example robot), query FK,
frame Jacobians and inverse dynamics (RNEA), with joint limits as data.

A :class:`RobotModel` wraps a ``pinocchio.Model`` (kinematic tree + inertias) and,
when the URDF has collision geometry, a ``pinocchio.GeometryModel``. Batch variants
take configurations as rows ``(N, nq)`` and use Pinocchio's parallel kernels.

Example:
    >>> robot = load_example_robot("ur3")
    >>> robot.nq, robot.joint_names[0]
    (6, 'shoulder_pan_joint')
"""

from __future__ import annotations

import logging
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np
import pinocchio as pin

from airis.core.io import data_path, read_text
from airis.errors import RobotModelError

logger = logging.getLogger(__name__)

#: Shipped example robots: name -> URDF path relative to example-robot-data's robots dir.
EXAMPLE_ROBOTS: dict[str, str] = {
    "ur3": "ur_description/urdf/ur3_robot.urdf",
    "ur5": "ur_description/urdf/ur5_robot.urdf",
    "ur10": "ur_description/urdf/ur10_robot.urdf",
    "panda": "panda_description/urdf/panda.urdf",
}


def example_robot_data_dir() -> Path:
    """The ``robots`` folder of the installed example-robot-data package [path]."""
    import importlib.util

    candidates: list[Path] = []
    spec = importlib.util.find_spec("cmeel")
    for base in {Path(p) for p in __import__("sys").path if p}:
        candidates.append(base / "cmeel.prefix" / "share" / "example-robot-data" / "robots")
    if spec is not None and spec.origin:
        candidates.append(
            Path(spec.origin).parent.parent / "cmeel.prefix/share/example-robot-data/robots"
        )
    for c in candidates:
        if c.is_dir():
            return c
    raise RobotModelError("example-robot-data is not installed (pip install example-robot-data)")


def collision_exclusions_srdf(name: str) -> Path | None:
    """SRDF of link pairs that never collide for a known robot family (UR), else None."""
    if name.startswith("ur"):
        return data_path("robots", "ur.srdf")
    return None


def example_robot_urdf(name: str) -> Path:
    """URDF path of a shipped example robot (``ur3``, ``ur5``, ``ur10``, ``panda``)."""
    if name not in EXAMPLE_ROBOTS:
        raise RobotModelError(
            f"unknown example robot {name!r}; choose one of {', '.join(EXAMPLE_ROBOTS)}"
        )
    path = example_robot_data_dir() / EXAMPLE_ROBOTS[name]
    if not path.is_file():
        raise RobotModelError(f"example robot URDF not found: {path}")
    return path


@dataclass(frozen=True)
class JointLimits:
    """Joint limits as data, one entry per velocity DOF.

    Attributes:
        lower: lower position limits [rad or m].
        upper: upper position limits [rad or m].
        velocity: maximal |velocity| [rad/s or m/s].
        effort: maximal |torque| [N·m or N].
    """

    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    effort: np.ndarray

    def __post_init__(self) -> None:
        n = len(self.lower)
        for name in ("lower", "upper", "velocity", "effort"):
            arr = np.asarray(getattr(self, name), dtype=float)
            if arr.shape != (n,):
                raise ValueError(f"JointLimits.{name} must have shape ({n},), got {arr.shape}")
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        if np.any(self.lower > self.upper):
            raise RobotModelError("joint limits: lower > upper")


@dataclass
class RobotModel:
    """A Pinocchio model with convenience queries.

    Attributes:
        model: the kinematic/dynamic model.
        collision_model: collision geometry (may be empty).
        name: robot name.
        urdf_path: source URDF, if any.
    """

    model: pin.Model
    collision_model: pin.GeometryModel = field(default_factory=pin.GeometryModel)
    name: str = ""
    urdf_path: Path | None = None

    def __post_init__(self) -> None:
        self.data = self.model.createData()

    # ----- structure -------------------------------------------------------------
    @property
    def nq(self) -> int:
        return int(self.model.nq)

    @property
    def nv(self) -> int:
        return int(self.model.nv)

    @property
    def joint_names(self) -> list[str]:
        """Names of the actuated joints (universe excluded)."""
        return [str(n) for n in list(self.model.names)[1:]]

    @cached_property
    def limits(self) -> JointLimits:
        m = self.model
        return JointLimits(
            lower=np.array(m.lowerPositionLimit, dtype=float),
            upper=np.array(m.upperPositionLimit, dtype=float),
            velocity=np.array(m.velocityLimit, dtype=float),
            effort=np.array(m.effortLimit, dtype=float),
        )

    def frame_id(self, frame: str) -> int:
        """Index of a frame by name, with an error listing close names."""
        if not self.model.existFrame(frame):
            names = [f.name for f in self.model.frames]
            raise RobotModelError(f"robot {self.name!r} has no frame {frame!r}; frames: {names}")
        return int(self.model.getFrameId(frame))

    @property
    def gravity(self) -> np.ndarray:
        """Gravity vector in the base frame [m/s^2]."""
        return np.array(self.model.gravity.linear)

    def set_gravity(self, g_base: np.ndarray) -> None:
        """Set the gravity vector in the base frame [m/s^2]."""
        self.model.gravity.linear = np.asarray(g_base, dtype=float)

    # ----- kinematics --------------------------------------------------------------
    def _check_q(self, q: np.ndarray) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        if q.shape[-1] != self.nq:
            raise ValueError(f"expected {self.nq} joint values, got shape {q.shape}")
        return q

    def fk(self, q: np.ndarray, frame: str) -> np.ndarray:
        """Pose of ``frame`` in the base frame at configuration ``q``: T_base_frame (4, 4)."""
        q = self._check_q(q)
        fid = self.frame_id(frame)
        pin.framesForwardKinematics(self.model, self.data, q)
        return self.data.oMf[fid].homogeneous.copy()

    def fk_batch(self, q: np.ndarray, frame: str) -> np.ndarray:
        """Poses of ``frame`` for configurations ``q`` (N, nq): (N, 4, 4)."""
        q = self._check_q(np.atleast_2d(q))
        fid = self.frame_id(frame)
        out = np.empty((len(q), 4, 4))
        for i, qi in enumerate(q):
            pin.forwardKinematics(self.model, self.data, qi)
            out[i] = pin.updateFramePlacement(self.model, self.data, fid).homogeneous
        return out

    def jacobian(self, q: np.ndarray, frame: str, reference: str = "local_world_aligned"):
        """Frame Jacobian (6, nv), rows [linear; angular].

        Args:
            q: configuration.
            frame: frame name.
            reference: ``"local"``, ``"world"`` or ``"local_world_aligned"`` (Pinocchio's
                reference frames; the last one: origin at the frame, axes of the base).
        """
        refs = {
            "local": pin.ReferenceFrame.LOCAL,
            "world": pin.ReferenceFrame.WORLD,
            "local_world_aligned": pin.ReferenceFrame.LOCAL_WORLD_ALIGNED,
        }
        if reference not in refs:
            raise ValueError(f"reference must be one of {list(refs)}")
        q = self._check_q(q)
        fid = self.frame_id(frame)
        return pin.computeFrameJacobian(self.model, self.data, q, fid, refs[reference]).copy()

    # ----- dynamics ----------------------------------------------------------------
    def rnea(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        """Inverse dynamics τ = M(q)a + C(q,v)v + g(q) (RNEA) for one sample [N·m]."""
        return pin.rnea(self.model, self.data, self._check_q(q), v, a).copy()

    def rnea_batch(
        self, q: np.ndarray, v: np.ndarray, a: np.ndarray, threads: int = 1
    ) -> np.ndarray:
        """Inverse dynamics for N samples given as rows (N, nv); returns (N, nv) [N·m].

        Uses ``pinocchio.rneaInParallel`` (one C++ call for the whole batch).
        """
        q = self._check_q(np.atleast_2d(q))
        pool = self._pool(threads)
        tau = np.zeros((self.nv, len(q)), order="F")
        pin.rneaInParallel(
            threads,
            pool,
            np.asfortranarray(q.T),
            np.asfortranarray(np.atleast_2d(v).T),
            np.asfortranarray(np.atleast_2d(a).T),
            tau,
        )
        return tau.T.copy()

    def _pool(self, threads: int) -> pin.ModelPool:
        pool = getattr(self, "_model_pool", None)
        if pool is None or pool.size() < threads:
            pool = pin.ModelPool(self.model, max(threads, 1))
            self._model_pool = pool
        return pool

    def random_configuration(self, rng: np.random.Generator) -> np.ndarray:
        """A configuration drawn uniformly within the position limits (finite ones)."""
        lo = np.maximum(self.limits.lower, -np.pi)
        hi = np.minimum(self.limits.upper, np.pi)
        return rng.uniform(lo, hi)


def mesh_package_dirs(urdf: str | Path) -> list[str]:
    """Folders in which ``package://`` mesh paths of ``urdf`` are resolved: the URDF's
    folder and its parent, and example-robot-data's share folders when installed."""
    urdf = Path(urdf)
    dirs = [str(urdf.parent), str(urdf.parent.parent)]
    try:
        erd = example_robot_data_dir()
        dirs += [str(erd.parent.parent), str(erd.parent)]
    except RobotModelError:
        pass
    return dirs


def _one_line(exc: Exception) -> str:
    """A C++ exception's message on one line, at most 160 characters."""
    msg = " ".join(str(exc).split()) or type(exc).__name__
    return msg if len(msg) <= 160 else msg[:157] + "..."


@contextmanager
def quiet_stderr() -> Iterator[None]:
    """Send what C++ code writes to file descriptor 2 (stderr) to /dev/null meanwhile.

    Pinocchio's URDF parser (urdfdom) prints its errors there before raising; the raised
    exception carries the message that matters. Python's own ``sys.stderr`` is flushed
    first; where fd 2 cannot be duplicated this does nothing.
    """
    try:
        sys.stderr.flush()
        saved = os.dup(2)
    except (OSError, ValueError, AttributeError):
        yield
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 2)
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(devnull)


def load_urdf(path: str | Path, *, name: str | None = None, with_collision: bool = True):
    """Load a robot from a URDF file (fixed base).

    Args:
        path: URDF file.
        name: robot name (default: file stem).
        with_collision: also load collision geometry (meshes resolved relative to the
            URDF's package; ``package://example-robot-data/...`` is resolved for the shipped
            robots).

    Raises:
        RobotModelError: the file is missing or cannot be parsed (the parser's C++
            messages on stderr are silenced; the error carries them).
        InputError: the file cannot be read, is empty or binary.
    """
    path = Path(path)
    if not path.is_file():
        raise RobotModelError(f"URDF not found: {path}")
    read_text(path)  # unreadable, empty or binary: an InputError naming the file
    try:
        with quiet_stderr():  # urdfdom prints its parse errors on fd 2
            model = pin.buildModelFromUrdf(str(path))
    except Exception as exc:  # pinocchio raises plain RuntimeError/ValueError
        raise RobotModelError(f"{path}: cannot parse URDF: {_one_line(exc)}") from exc
    geom = pin.GeometryModel()
    if with_collision:
        try:
            with quiet_stderr():
                geom = pin.buildGeomFromUrdf(
                    model,
                    str(path),
                    pin.GeometryType.COLLISION,
                    package_dirs=mesh_package_dirs(path),
                )
        except Exception as exc:
            raise RobotModelError(
                f"{path}: cannot load collision geometry: {_one_line(exc)}"
            ) from exc
    return RobotModel(model=model, collision_model=geom, name=name or path.stem, urdf_path=path)


def load_example_robot(name: str, *, with_collision: bool = True) -> RobotModel:
    """Load a robot shipped with example-robot-data (offline).

    Args:
        name: ``ur3``, ``ur5``, ``ur10`` or ``panda``.
        with_collision: also load the collision meshes.
    """
    return load_urdf(example_robot_urdf(name), name=name, with_collision=with_collision)

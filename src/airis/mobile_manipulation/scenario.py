"""Paper-01 experiments as resolved scenarios: robot, start, task and the manipulability
normalizers (cached per robot).

The shipped tasks are the Lissajous path (Sec. 5.4) and the elliptic arc (Sec. 5.5); a
user task is a TUM pose file (uniform time stamps, the end-effector pose in the world)
with a start configuration. The robot is the ITRI 10-DOF mobile manipulator with the
lift offset a_zpj = +0.011 m, which reproduces the paper's stated start poses (ERRATA 01;
with Table 1's printed −0.049 the ellipse starts 6 cm farther away and needs more than
the platform's 0.3 m/s at t ≈ 12.8 s). ``a_zpj`` is an option.

The law is not tied to that robot (:class:`RobotSpec`): the base may be differential or
omnidirectional, and the arm may be any URDF (``"ur5"`` takes example-robot-data's UR5,
mounted :data:`URDF_MOUNT_HEIGHT` above the axle where the ITRI arm base starts, with the
platform limited to the ITRI's 0.3 m/s and π/2 rad/s). A URDF arm has no paper elbow/wrist
planes, so its default self-collision model is coal's body-to-platform clearances.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Literal

import numpy as np

from airis.core.checks import require_choice, require_finite
from airis.core.geometry import matrix_to_quat
from airis.core.io import read_text
from airis.core.robot import example_robot_urdf
from airis.core.trajectory import read_tum
from airis.errors import InputError, RobotModelError
from airis.mobile_manipulation.manipulability import maximum_manipulability
from airis.mobile_manipulation.mobile_manipulator import (
    ITRI_A_ZPJ_FIXED,
    itri_mobile_manipulator,
    mobile_manipulator_from_urdf,
)
from airis.mobile_manipulation.task import TaskTrajectory, elliptic_arc, lissajous

ARM_START_DEG = (0.0, -80.0, 110.0, -120.0, -90.0, 0.0)  #: Sec. 5.3 [deg]
#: Platform and lift starts (x_p, y_p, θ_p [deg], z_pj) of Secs. 5.4 and 5.5.
STARTS = {"lissajous": (-0.1, -0.13, -90.0, 0.2), "ellipse": (-1.3, 0.56, 0.0, 0.24)}
ELLIPSE_GOAL = (np.array([1.55, -1.0, 0.26]), np.array([0.6533, 0.6533, -0.2706, 0.2706]))

#: Height of a URDF arm's root above the platform axle [m]: the ITRI arm base at the
#: Lissajous start (lift 0.2 m), so the paper's tasks start from the same pose.
URDF_MOUNT_HEIGHT = 0.756
#: Capsule radii of a 6-joint UR-like URDF arm from the shoulder outward [m].
URDF_CAPSULE_RADII = (0.07, 0.06, 0.05, 0.045, 0.045, 0.04)
Base = Literal["differential", "omni"]
BASES: tuple[str, ...] = ("differential", "omni")


@dataclass(frozen=True)
class RobotSpec:
    """Which mobile manipulator to build.

    Attributes:
        arm: ``"itri"`` (paper 01's lift + UR5 from Table 1), ``"ur5"`` (example-robot-data)
            or a URDF file path.
        base: ``"differential"`` (the paper's) or ``"omni"``.
        a_zpj: lift DH offset of the ITRI arm [m].
        ee_frame: end-effector frame of a URDF arm (None: ``tool0``).
        mount_height: height of a URDF arm's root above the axle [m].
    """

    arm: str = "itri"
    base: Base = "differential"
    a_zpj: float = ITRI_A_ZPJ_FIXED
    ee_frame: str | None = None
    mount_height: float = URDF_MOUNT_HEIGHT

    def __post_init__(self) -> None:
        require_choice("base", self.base, BASES)
        require_finite("a_zpj", self.a_zpj, lo=-0.5, hi=0.5)
        require_finite("mount_height", self.mount_height, lo=-10.0, hi=10.0)

    @property
    def is_itri(self) -> bool:
        return self.arm == "itri"

    def build(self):
        """The :class:`~airis.mobile_manipulation.mobile_manipulator.MobileManipulator`.

        Raises:
            InputError: a URDF that cannot be read or parsed, or lacks the end-effector
                frame (naming the file).
        """
        if self.is_itri:
            return itri_mobile_manipulator(base_kind=self.base, a_zpj=self.a_zpj)
        urdf = example_robot_urdf("ur5") if self.arm == "ur5" else Path(self.arm)
        read_text(urdf)  # missing, a folder, empty or binary: one line naming the file
        mount = np.eye(4)
        mount[2, 3] = self.mount_height
        ee = self.ee_frame or "tool0"
        try:
            return mobile_manipulator_from_urdf(
                urdf, ee, base_kind=self.base, mount=mount, platform_velocity=(0.3, math.pi / 2)
            )
        except RobotModelError as exc:
            msg = str(exc).removeprefix(f"{urdf}: ")
            if msg.startswith("no frame"):
                raise InputError(msg, urdf, param="ee_frame") from None
            raise InputError(msg, urdf) from None


@cache
def built(spec: RobotSpec):
    """The robot of ``spec``, built once per process."""
    return spec.build()


@cache
def maxima(spec: RobotSpec) -> tuple[float, float]:
    """(Ω_{a,max}, Ω_{p+a,max}) of the robot of ``spec`` (Eq. 15's normalizers)."""
    robot = built(spec)
    return (
        maximum_manipulability(robot, "arm", restarts=8).value,
        maximum_manipulability(robot, "system", restarts=8).value,
    )


def default_start(task: str, spec: RobotSpec | None = None) -> np.ndarray:
    """The paper's start configuration [m, rad]: ``[x_p, y_p, θ_p, z_pj, q_a1..q_a6]`` for
    the ITRI robot, ``[x_p, y_p, θ_p, q_a1..q_a6]`` for a 6-joint URDF arm (the same arm
    angles; other arms start at zero joint angles)."""
    x, y, th, z = STARTS[task]
    spec = spec or RobotSpec()
    if spec.is_itri:
        return np.r_[x, y, np.deg2rad(th), z, np.deg2rad(ARM_START_DEG)]
    n_arm = built(spec).nq - 3
    arm = np.deg2rad(ARM_START_DEG) if n_arm == 6 else np.zeros(n_arm)
    return np.r_[x, y, np.deg2rad(th), arm]


def tum_task(path: str | Path) -> TaskTrajectory:
    """A task from a TUM file: positions/orientations as given, velocities by differences."""
    from scipy.spatial.transform import Rotation

    traj = read_tum(path)
    dt = np.diff(traj.t)
    if np.ptp(dt) > 1e-6 * dt.mean():
        raise InputError("time stamps must be uniformly spaced (resample the file)", path=path)
    v = np.gradient(traj.positions, traj.t, axis=0)
    rots = Rotation.from_quat(traj.quaternions)
    step = (rots[1:] * rots[:-1].inv()).as_rotvec() / dt[:, None]  # world-frame rates
    w = np.vstack([step[:1] * 0.0, 0.5 * (step[1:] + step[:-1]), step[-1:] * 0.0])
    return TaskTrajectory(traj.t - traj.t[0], traj.positions, traj.quaternions, v, w)


@dataclass(frozen=True)
class Scenario:
    """A resolved run: robot, task, start and normalizers."""

    robot: object
    task: TaskTrajectory
    q0: np.ndarray
    omega_a_max: float
    omega_pa_max: float
    name: str
    spec: RobotSpec = RobotSpec()


def _start_names(n: int) -> str:
    return "x_p,y_p,theta_p,z_pj,q_a1..q_a6" if n == 10 else "x_p,y_p,theta_p,q_arm..."


def scenario(
    trajectory: str = "lissajous",
    start: np.ndarray | None = None,
    *,
    spec: RobotSpec | None = None,
    max_start_offset: float = 0.05,
) -> Scenario:
    """Resolve the robot, ``trajectory`` (lissajous, ellipse or a TUM file) and ``start``.

    Args:
        trajectory: ``"lissajous"``, ``"ellipse"`` or a TUM file.
        start: the start configuration (None: the paper's, for the shipped tasks).
        spec: the robot (default: the ITRI robot with the start-consistent lift offset).
        max_start_offset: how far a TUM task may start from the end-effector [m].

    Raises:
        InputError: a bad robot, task file or start (``param="start"`` for the start).
    """
    spec = spec or RobotSpec()
    robot = built(spec)
    if start is not None and len(start) != robot.nq:
        raise InputError(f"needs {robot.nq} values {_start_names(robot.nq)} for this robot, "
                         f"got {len(start)}", param="start")  # fmt: skip
    if trajectory in STARTS:
        q0 = default_start(trajectory, spec) if start is None else np.asarray(start, float)
        name = trajectory
    else:
        task = tum_task(trajectory)  # the file first: its errors name it
        if start is None:
            raise InputError(f"a TUM trajectory needs --start ({robot.nq} joint values)",
                             param="start")  # fmt: skip
        q0 = np.asarray(start, dtype=float)
        name = Path(trajectory).stem
    lo, hi = robot.lower, robot.upper
    bad = np.flatnonzero((q0 < lo) | (q0 > hi))
    if len(bad):
        i = int(bad[0])
        raise InputError(f"joint {i + 1} ({robot.joint_names[i]}) = {q0[i]:.4g} is outside "
                         f"[{lo[i]:.4g}, {hi[i]:.4g}]", param="start")  # fmt: skip
    T = robot.fk(q0)
    if trajectory in STARTS:
        p0, quat0 = T[:3, 3], matrix_to_quat(T[:3, :3])
        if trajectory == "lissajous":
            task = lissajous(p0, quat0)
        else:
            p_d, q_d = ELLIPSE_GOAL
            task = elliptic_arc(p0, quat0, p_d, q_d / np.linalg.norm(q_d))
    else:
        gap = float(np.linalg.norm(T[:3, 3] - task.p[0]))
        if gap > max_start_offset:
            raise InputError(
                f"the trajectory starts {gap:.3f} m from the end-effector at --start "
                f"(at most {max_start_offset} m)",
                path=trajectory,
            )
    oa, opa = maxima(spec)
    return Scenario(robot, task, q0, oa, opa, name, spec)

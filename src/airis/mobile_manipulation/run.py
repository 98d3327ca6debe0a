"""Paper-01 experiments as runnable scenarios: robot, start, task, maxima (cached), run.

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

Controllers: ``"paper"`` (:func:`~airis.mobile_manipulation.planner.plan`) and ``"qp"``
(:func:`~airis.mobile_manipulation.qp.plan_qp`, the peer baseline).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache, partial
from pathlib import Path
from typing import Literal

import numpy as np

from airis.core.geometry import matrix_to_quat
from airis.core.manipulability import manipulabilities, maximum_manipulability
from airis.core.mobile_manipulator import (
    ITRI_A_ZPJ_FIXED,
    itri_mobile_manipulator,
    mobile_manipulator_from_urdf,
)
from airis.core.robot import example_robot_urdf
from airis.core.trajectory import read_tum
from airis.errors import InputError
from airis.mobile_manipulation.planner import Objective, PlannerOptions, PlanResult, plan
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
Controller = Literal["paper", "qp"]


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
    base: str = "differential"
    a_zpj: float = ITRI_A_ZPJ_FIXED
    ee_frame: str | None = None
    mount_height: float = URDF_MOUNT_HEIGHT

    def __post_init__(self) -> None:
        if self.base not in ("differential", "omni"):
            raise InputError(f"--base must be differential or omni, got {self.base!r}")
        if not math.isfinite(self.a_zpj) or not math.isfinite(self.mount_height):
            raise InputError("a_zpj and the mount height must be finite")

    @property
    def is_itri(self) -> bool:
        return self.arm == "itri"

    def build(self):
        """The :class:`~airis.core.mobile_manipulator.MobileManipulator`."""
        if self.is_itri:
            return itri_mobile_manipulator(base_kind=self.base, a_zpj=self.a_zpj)  # type: ignore[arg-type]
        urdf = example_robot_urdf("ur5") if self.arm == "ur5" else Path(self.arm)
        if not urdf.is_file():
            raise InputError("URDF file not found (or use --arm itri|ur5)", path=urdf)
        mount = np.eye(4)
        mount[2, 3] = self.mount_height
        return mobile_manipulator_from_urdf(
            urdf, self.ee_frame or "tool0", base_kind=self.base, mount=mount,  # type: ignore[arg-type]
            platform_velocity=(0.3, math.pi / 2),
        )  # fmt: skip


def default_start(task: str, spec: RobotSpec | None = None) -> np.ndarray:
    """The paper's start configuration [m, rad]: ``[x_p, y_p, θ_p, z_pj, q_a1..q_a6]`` for
    the ITRI robot, ``[x_p, y_p, θ_p, q_a1..q_a6]`` for a 6-joint URDF arm (the same arm
    angles; other arms start at zero joint angles)."""
    x, y, th, z = STARTS[task]
    spec = spec or RobotSpec()
    if spec.is_itri:
        return np.r_[x, y, np.deg2rad(th), z, np.deg2rad(ARM_START_DEG)]
    n_arm = _built(spec).nq - 3
    arm = np.deg2rad(ARM_START_DEG) if n_arm == 6 else np.zeros(n_arm)
    return np.r_[x, y, np.deg2rad(th), arm]


def parse_start(text: str, n: int = 10) -> np.ndarray:
    """``--start`` as ``n`` comma-separated numbers (metres and radians)."""
    try:
        v = np.array([float(x) for x in text.split(",")])
    except ValueError:
        raise InputError(f"--start: not numbers: {text!r}") from None
    if v.shape != (n,) or not np.all(np.isfinite(v)):
        names = "x_p,y_p,theta_p,z_pj,q_a1..q_a6" if n == 10 else "x_p,y_p,theta_p,q_arm..."
        raise InputError(f"--start needs {n} values {names}, got {v.size}")
    return v


@cache
def _built(spec: RobotSpec):
    return spec.build()


@cache
def _maxima(spec: RobotSpec) -> tuple[float, float]:
    robot = _built(spec)
    return (
        maximum_manipulability(robot, "arm", restarts=8).value,
        maximum_manipulability(robot, "system", restarts=8).value,
    )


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


def scenario(
    trajectory: str = "lissajous",
    start: np.ndarray | None = None,
    *,
    a_zpj: float = ITRI_A_ZPJ_FIXED,
    base_kind: str = "differential",
    max_start_offset: float = 0.05,
    spec: RobotSpec | None = None,
) -> Scenario:
    """Resolve ``--trajectory`` (lissajous, ellipse or a TUM file) and ``--start``.

    ``spec`` chooses the robot (default: the ITRI robot with ``a_zpj`` and ``base_kind``).
    """
    spec = spec or RobotSpec(base=base_kind, a_zpj=a_zpj)
    robot = _built(spec)
    if start is not None and len(start) != robot.nq:
        raise InputError(f"--start needs {robot.nq} values for this robot, got {len(start)}")
    if trajectory in STARTS:
        q0 = default_start(trajectory, spec) if start is None else np.asarray(start, float)
        T = robot.fk(q0)
        p0, quat0 = T[:3, 3], matrix_to_quat(T[:3, :3])
        if trajectory == "lissajous":
            task = lissajous(p0, quat0)
        else:
            p_d, q_d = ELLIPSE_GOAL
            task = elliptic_arc(p0, quat0, p_d, q_d / np.linalg.norm(q_d))
        name = trajectory
    else:
        if start is None:
            raise InputError(f"a TUM trajectory needs --start ({robot.nq} joint values)")
        q0 = np.asarray(start, dtype=float)
        task = tum_task(trajectory)
        gap = float(np.linalg.norm(robot.fk(q0)[:3, 3] - task.p[0]))
        if gap > max_start_offset:
            raise InputError(
                f"the trajectory starts {gap:.3f} m from the end-effector at --start "
                f"(at most {max_start_offset} m)",
                path=trajectory,
            )
        name = Path(trajectory).stem
    lo, hi = robot.lower, robot.upper
    bad = np.flatnonzero((q0 < lo) | (q0 > hi))
    if len(bad):
        raise InputError(
            f"--start: joint {int(bad[0]) + 1} = {q0[bad[0]]:.4g} is outside "
            f"[{lo[bad[0]]:.4g}, {hi[bad[0]]:.4g}]"
        )
    oa, opa = _maxima(spec)
    return Scenario(robot, task, q0, oa, opa, name, spec)


def run(
    sc: Scenario,
    objective: Objective = "mm",
    controller: Controller = "paper",
    self_collision: str | None = None,
    on_progress=None,
) -> PlanResult:
    """Run a controller on a scenario.

    Args:
        sc: the scenario.
        objective: manipulability objective F.
        controller: ``"paper"`` (the paper's law) or ``"qp"`` (the QP peer baseline).
        self_collision: ``"paper"``, ``"coal"`` or ``"none"`` (None: ``"paper"`` for the
            ITRI robot, ``"coal"`` for a URDF arm).
        on_progress: ``(steps_done, steps_total)`` callback.
    """
    mode = self_collision or ("paper" if sc.spec.is_itri else "coal")
    if mode not in ("paper", "coal", "none"):
        raise InputError(f"--self-collision must be paper, coal or none, got {mode!r}")
    if mode == "paper" and not sc.spec.is_itri:
        raise InputError("the paper's elbow/wrist pairs are defined for the ITRI robot only; "
                         "use --self-collision coal or none")  # fmt: skip
    extra = {}
    if not sc.spec.is_itri:
        extra = {"capsule_radii": URDF_CAPSULE_RADII, "collision_skip": 1}
    measures = partial(manipulabilities, sc.robot)
    args = (sc.robot, sc.task, sc.q0, measures, sc.omega_a_max, sc.omega_pa_max)
    if controller == "qp":
        from airis.mobile_manipulation.qp import QPOptions, plan_qp

        opts = QPOptions(objective=objective, self_collision=mode, **extra)
        return plan_qp(*args, opts, on_progress=on_progress)
    if controller != "paper":
        raise InputError(f"--controller must be paper or qp, got {controller!r}")
    opts_p = PlannerOptions(objective=objective, self_collision=mode, **extra)
    return plan(*args, opts_p, on_progress=on_progress)


def summary(sc: Scenario, res: PlanResult) -> dict:
    """The JSON result (keys named by issue 3)."""
    robot = sc.robot
    viol = np.any((res.q < robot.lower - 1e-9) | (res.q > robot.upper + 1e-9), axis=1)
    viol |= np.any(np.abs(res.u) > robot.u_max + 1e-9, axis=1)

    def measures(i: int | None) -> dict:
        if i is None:
            return {
                "omega_a": float(np.min(res.omega_a)) / sc.omega_a_max,
                "omega_pa": float(np.min(res.omega_pa)) / sc.omega_pa_max,
                "omega_mm": float(np.min(res.omega_mm)),
            }
        return {
            "omega_a": float(res.omega_a[i]) / sc.omega_a_max,
            "omega_pa": float(res.omega_pa[i]) / sc.omega_pa_max,
            "omega_mm": float(res.omega_mm[i]),
        }

    D = res.distances if res.distances is not None else np.empty((len(res.t), 0))
    d = D[np.isfinite(D)]
    finite_lo, finite_hi = np.isfinite(robot.lower), np.isfinite(robot.upper)
    margin = np.minimum(
        np.where(finite_lo, res.q - robot.lower, np.inf),
        np.where(finite_hi, robot.upper - res.q, np.inf),
    )
    u_ratio = np.abs(res.u) / np.where(np.isfinite(robot.u_max), robot.u_max, np.inf)
    qp_ms = res.extra.get("qp_ms")
    return {
        "trajectory": sc.name,
        "steps": len(res.t),
        "feasible": bool(res.feasible),
        "failure": res.failure,
        "max_position_error": float(np.max(res.position_error)),
        "max_orientation_error": float(np.max(res.orientation_error)),
        "limit_violations": int(viol.sum()),
        "initial": measures(0),
        "final": measures(len(res.t) - 1),
        "min": measures(None),
        "min_self_collision_distance": float(d.min()) if len(d) else None,
        "us_per_step": float(res.us_per_step),
        "min_limit_margin": float(np.min(margin)),
        "min_limit_margin_joint": str(robot.joint_names[int(np.argmin(np.min(margin, axis=0)))]),
        "max_input_ratio": float(np.max(u_ratio)),
        "input_norm_start": float(np.max(np.abs(res.u[0]))),
        "input_norm_end": float(np.max(np.abs(res.u[-2]))) if len(res.u) > 1 else 0.0,
        "self_collision_pairs": list(res.distance_names),
        "qp_median_ms": float(np.nanmedian(qp_ms)) if qp_ms is not None else None,
        "robot": {"arm": sc.spec.arm, "base": sc.spec.base, "nq": robot.nq, "nu": robot.nu},
        "normalizers": {"omega_a_max": sc.omega_a_max, "omega_pa_max": sc.omega_pa_max},
        "start": sc.q0.tolist(),
    }

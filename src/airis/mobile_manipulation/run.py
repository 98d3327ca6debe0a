"""Paper-01 experiments as runnable scenarios: robot, start, task, maxima (cached), run.

The shipped tasks are the Lissajous path (Sec. 5.4) and the elliptic arc (Sec. 5.5); a
user task is a TUM pose file (uniform time stamps, the end-effector pose in the world)
with a start configuration. The robot is the ITRI 10-DOF mobile manipulator with the
lift offset a_zpj = +0.011 m, which reproduces the paper's stated start poses (ERRATA 01;
with Table 1's printed −0.049 the ellipse starts 6 cm farther away and needs more than
the platform's 0.3 m/s at t ≈ 12.8 s). ``a_zpj`` is an option.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache, partial
from pathlib import Path

import numpy as np

from airis.core.geometry import matrix_to_quat
from airis.core.manipulability import manipulabilities, maximum_manipulability
from airis.core.mobile_manipulator import ITRI_A_ZPJ_FIXED, itri_mobile_manipulator
from airis.core.trajectory import read_tum
from airis.errors import InputError
from airis.mobile_manipulation.planner import Objective, PlannerOptions, PlanResult, plan
from airis.mobile_manipulation.task import TaskTrajectory, elliptic_arc, lissajous

ARM_START_DEG = (0.0, -80.0, 110.0, -120.0, -90.0, 0.0)  #: Sec. 5.3 [deg]
#: Platform and lift starts (x_p, y_p, θ_p [deg], z_pj) of Secs. 5.4 and 5.5.
STARTS = {"lissajous": (-0.1, -0.13, -90.0, 0.2), "ellipse": (-1.3, 0.56, 0.0, 0.24)}
ELLIPSE_GOAL = (np.array([1.55, -1.0, 0.26]), np.array([0.6533, 0.6533, -0.2706, 0.2706]))


def default_start(task: str) -> np.ndarray:
    """The paper's start configuration q = [x_p, y_p, θ_p, z_pj, q_a1..q_a6] [m, rad]."""
    x, y, th, z = STARTS[task]
    return np.r_[x, y, np.deg2rad(th), z, np.deg2rad(ARM_START_DEG)]


def parse_start(text: str) -> np.ndarray:
    """``--start`` as 10 comma-separated numbers (metres and radians)."""
    try:
        v = np.array([float(x) for x in text.split(",")])
    except ValueError:
        raise InputError(f"--start: not numbers: {text!r}") from None
    if v.shape != (10,) or not np.all(np.isfinite(v)):
        raise InputError(f"--start needs 10 values x_p,y_p,theta_p,z_pj,q_a1..q_a6, got {v.size}")
    return v


@cache
def _maxima(a_zpj: float, base_kind: str) -> tuple[float, float]:
    robot = itri_mobile_manipulator(base_kind=base_kind, a_zpj=a_zpj)  # type: ignore[arg-type]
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


def scenario(
    trajectory: str = "lissajous",
    start: np.ndarray | None = None,
    *,
    a_zpj: float = ITRI_A_ZPJ_FIXED,
    base_kind: str = "differential",
    max_start_offset: float = 0.05,
) -> Scenario:
    """Resolve ``--trajectory`` (lissajous, ellipse or a TUM file) and ``--start``."""
    robot = itri_mobile_manipulator(base_kind=base_kind, a_zpj=a_zpj)  # type: ignore[arg-type]
    if trajectory in STARTS:
        q0 = default_start(trajectory) if start is None else np.asarray(start, dtype=float)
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
            raise InputError("a TUM trajectory needs --start (10 joint values)")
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
    oa, opa = _maxima(a_zpj, base_kind)
    return Scenario(robot, task, q0, oa, opa, name)


def run(sc: Scenario, objective: Objective = "mm") -> PlanResult:
    """Run the paper's planner on a scenario."""
    return plan(
        sc.robot,
        sc.task,
        sc.q0,
        partial(manipulabilities, sc.robot),
        sc.omega_a_max,
        sc.omega_pa_max,
        PlannerOptions(objective=objective),
    )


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

    d = np.concatenate(
        [res.d_elbow[np.isfinite(res.d_elbow)], res.d_wrist[np.isfinite(res.d_wrist)]]
    )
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
        "normalizers": {"omega_a_max": sc.omega_a_max, "omega_pa_max": sc.omega_pa_max},
        "start": sc.q0.tolist(),
    }

"""The control loop of paper 01 (Eqs. 6-12), shared by every controller.

One control step at the sampling time t_s of the task (0.02 s, Sec. 5.3):

1. sense: FK r = f(q) (Eq. 1), the position error and the quaternion orientation error
   (Eqs. 31-32), Ω_a, Ω_{p+a} and their gradients;
2. the controller's step (:class:`~airis.mobile_manipulation.controllers.base.Controller`):
   the inputs u and q̇ = S(q) u (Eq. 2), or the reason the step is infeasible, which ends
   the run;
3. integrate q̇ over t_s: the platform pose exactly (a unicycle moving on an arc), the
   other joints by an explicit Euler step (the paper does not give its scheme).

The compute time of one step (sensing to command) is measured for ``us_per_step``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from airis.core.geometry import matrix_to_quat
from airis.mobile_manipulation.controllers.base import Controller, Sensed
from airis.mobile_manipulation.task import TaskTrajectory, orientation_error


class Measures(Protocol):
    """What the loop needs from the manipulability module, per configuration q."""

    def __call__(self, q: np.ndarray) -> tuple[float, float, np.ndarray, np.ndarray]:
        """Return (Ω_a, Ω_{p+a}, ∇_q Ω_a, ∇_q Ω_{p+a})."""
        ...


@dataclass
class PlanResult:
    """Outcome of a planning run (arrays over the executed steps).

    Attributes:
        t: times [s]; q: configurations (N, n); u: inputs (N, δ_m);
        position_error [m], orientation_error [-]: (N,);
        omega_a, omega_pa, omega_mm: manipulabilities (N,);
        alpha, beta: (N,); d_elbow, d_wrist: the paper's self-collision distances (N,) [m]
        (NaN while a pair is inactive, e.g. the wrist above the platform, or not used);
        distances: every evaluated self-collision distance (N, m) [m], named by
        distance_names (the paper's pairs or coal's arm bodies);
        feasible: whether every step had a valid command;
        failure: message naming the failing step and input (empty if feasible);
        us_per_step: mean compute time of one control step [µs];
        extra: controller-specific records (the QP's ``qp_ms``).
    """

    t: np.ndarray
    q: np.ndarray
    u: np.ndarray
    position_error: np.ndarray
    orientation_error: np.ndarray
    omega_a: np.ndarray
    omega_pa: np.ndarray
    omega_mm: np.ndarray
    alpha: np.ndarray
    beta: np.ndarray
    d_elbow: np.ndarray
    d_wrist: np.ndarray
    feasible: bool
    failure: str = ""
    us_per_step: float = 0.0
    extra: dict = field(default_factory=dict)
    distances: np.ndarray | None = None
    distance_names: tuple[str, ...] = ()


def integrate(q: np.ndarray, qdot: np.ndarray, dt: float, differential: bool) -> np.ndarray:
    """Advance q by one step: the platform as an exact unicycle arc, the rest by Euler."""
    out = q + qdot * dt
    if differential:
        x, y, th = q[:3]
        v = qdot[0] * np.cos(th) + qdot[1] * np.sin(th)  # forward speed
        w = qdot[2]
        if abs(w * dt) > 1e-9:
            out[0] = x + v / w * (np.sin(th + w * dt) - np.sin(th))
            out[1] = y - v / w * (np.cos(th + w * dt) - np.cos(th))
        out[2] = th + w * dt
    return out


def _column(D: np.ndarray, names: tuple[str, ...], name: str) -> np.ndarray:
    """One pair's distances (NaN when the pair is not evaluated)."""
    return D[:, names.index(name)] if name in names else np.full(len(D), np.nan)


def track(
    robot,
    task: TaskTrajectory,
    q0: np.ndarray,
    measures: Measures,
    omega_a_max: float,
    omega_pa_max: float,
    controller: Controller,
    *,
    on_progress: Callable[[int, int], None] | None = None,
) -> PlanResult:
    """Run ``controller`` along ``task`` from ``q0`` (see module doc).

    Args:
        robot: a :class:`~airis.mobile_manipulation.mobile_manipulator.MobileManipulator`.
        task: desired end-effector poses and velocities at the control times.
        q0: start configuration (n,) [m, rad].
        measures: callback q → (Ω_a, Ω_{p+a}, ∇Ω_a, ∇Ω_{p+a}).
        omega_a_max: Ω_{a,max} for normalization (Eq. 15).
        omega_pa_max: Ω_{p+a,max}.
        controller: the law that turns a sensed step into inputs.
        on_progress: called as ``on_progress(steps_done, steps_total)`` every 100 steps.
    """
    differential = robot.base_kind == "differential"
    t = np.asarray(task.t, dtype=float)
    N = len(t)
    t_s = float(t[1] - t[0])
    controller.start(task, omega_a_max, omega_pa_max)
    names = tuple(controller.pair_names)
    ep, eo, oa, opa, omm, al, be = (np.full(N, np.nan) for _ in range(7))
    Q = np.full((N, robot.nq), np.nan)
    U = np.zeros((N, robot.nu))
    D = np.full((N, len(names)), np.nan)
    norm = omega_a_max * omega_pa_max
    q = np.asarray(q0, dtype=float).copy()
    feasible, failure = True, ""
    t_compute = 0.0
    k_done = 0
    for k in range(N):
        tic = time.perf_counter()
        # 1. sense: FK (Eq. 1), pose errors (Eqs. 31-32), manipulabilities
        T = robot.fk(q)
        p_c = T[:3, 3]
        quat_c = matrix_to_quat(T[:3, :3])
        ep[k] = float(np.linalg.norm(task.p[k] - p_c))
        eo[k] = float(np.linalg.norm(orientation_error(task.q[k], quat_c)))
        Q[k] = q
        om_a, om_pa, g_a, g_pa = measures(q)
        oa[k], opa[k], omm[k] = om_a, om_pa, om_a * om_pa / norm
        k_done = k + 1
        if on_progress is not None and (k % 100 == 0 or k == N - 1):
            on_progress(k + 1, N)
        if k == N - 1:
            break
        # 2. the controller's command (or why there is none)
        cmd = controller.step(Sensed(k, float(t[k] - t[0]), q, p_c, quat_c, om_a, om_pa,
                                     g_a, g_pa))  # fmt: skip
        al[k], be[k], D[k] = cmd.alpha, cmd.beta, cmd.distances
        if cmd.failure:
            feasible, failure = False, cmd.failure
            t_compute += time.perf_counter() - tic
            break
        U[k] = cmd.u
        # 3. integrate q' = S u over one step
        q = integrate(q, cmd.qdot, t_s, differential)
        t_compute += time.perf_counter() - tic
    sl = slice(0, k_done)
    return PlanResult(
        t=t[sl], q=Q[sl], u=U[sl], position_error=ep[sl], orientation_error=eo[sl],
        omega_a=oa[sl], omega_pa=opa[sl], omega_mm=omm[sl], alpha=al[sl], beta=be[sl],
        d_elbow=_column(D[sl], names, "elbow"), d_wrist=_column(D[sl], names, "wrist"),
        feasible=feasible, failure=failure, us_per_step=1e6 * t_compute / max(1, k_done - 1),
        extra=controller.extra(k_done), distances=D[sl], distance_names=names,
    )  # fmt: skip

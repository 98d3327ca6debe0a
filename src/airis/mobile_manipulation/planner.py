"""The paper-01 motion planner: weighted pseudo-inverse with a manipulability null-space
term, joint-limit and self-collision weights, β/α velocity shaping (Eqs. 6-12, 17-30).

One control step (sampling time t_s = 0.02 s, Sec. 5.3):

1. ṙ = ṙ_d + diag(K_P, K_O)[e_P; e_O] (Eq. 33, corrected Eq. 31);
2. W = W_Jlim W_Col T_q⁻¹ (Sec. 4.2) with w_i from Eq. 17 on the joint-limit gradient
   (Eq. 18) and on the paper's elbow/wrist distances to the platform (Sec. 5.2, Eqs.
   19-23); the gradients pass a 5-sample moving average (Sec. 5, "vibrations");
3. J̄_W = J̄ W^½; u_p = W^½ J̄_W⁺ ṙ; u_h = W^½ (I − J̄_W⁺ J̄_W) W^½ Sᵀ ∇F (Eq. 12);
4. β(t) (Eq. 24, t_b = 0.2 t_f), α(t) (Eqs. 26-30, α_s = 3): u = u_p + αβ u_h; when
   α_max < α_min the step is infeasible and the run stops, naming the step and input;
5. q̇ = S(q) u, integrated over t_s: the platform pose exactly (a unicycle moving on an
   arc), the other joints by an explicit Euler step (the paper does not give its scheme).

The objective F is a named option: ``"mm"`` (Ω_MM, Eq. 15), ``"arm"`` (Ω̂_a),
``"system"`` (Ω̂_{p+a}) or ``"linear"`` (0.5 Ω̂_{p+a} + 0.5 Ω̂_a), as in Fig. 9.
"""

from __future__ import annotations

import logging
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal, Protocol

import numpy as np

from airis.core.self_collision import (
    ITRI_CAPSULE_RADII,
    ITRI_PLATFORM_BOX,
    PlatformBox,
    PlatformClearance,
)
from airis.mobile_manipulation.task import TaskTrajectory, orientation_error, task_velocity
from airis.mobile_manipulation.timing import beta, select_alpha
from airis.mobile_manipulation.weights import (
    collision_gradient,
    joint_limit_gradient,
    weights_from_gradient,
)

logger = logging.getLogger(__name__)

Objective = Literal["mm", "arm", "system", "linear"]


class Measures(Protocol):
    """What the planner needs from the manipulability module, per configuration q."""

    def __call__(self, q: np.ndarray) -> tuple[float, float, np.ndarray, np.ndarray]:
        """Return (Ω_a, Ω_{p+a}, ∇_q Ω_a, ∇_q Ω_{p+a})."""
        ...


@dataclass(frozen=True)
class PlannerOptions:
    """Parameters of the planner; defaults are the paper's (Sec. 5.3) or documented choices.

    Attributes:
        objective: the manipulability objective F (see module doc).
        k_p: position gain K_P [1/s].
        k_o: orientation gain K_O [1/s].
        alpha_s: initial self-motion gain α_s.
        t_b_fraction: blend time t_b as a fraction of t_f.
        gamma: γ of the joint-limit criterion (Eq. 18; not given in the paper).
        rho, c1, c2: self-collision criterion parameters (Eq. 20).
        gradient_window: moving-average window of the constraint gradients [samples].
        self_collision: ``"paper"`` (elbow/wrist distances of Sec. 5.2), ``"coal"`` (the
            distances of every arm body capsule to the platform box, from coal: see
            :mod:`airis.core.self_collision`) or ``"none"``.
        platform_box: (lower, upper) corners of the platform box in the platform frame [m]
            for ``"coal"`` (default: the ITRI reconstruction).
        capsule_radii: capsule radius per arm body for ``"coal"`` [m].
        collision_skip: arm bodies next to the platform not checked by ``"coal"``.
        elbow_height: elbow clearance plane above the platform frame [m] (Sec. 5.2: 0.5).
        wrist_front: wrist clearance plane ahead of the platform frame [m] (0.37).
        wrist_check_height: the wrist pair is active only below this height [m] (0.5).
    """

    objective: Objective = "mm"
    k_p: float = 10.0
    k_o: float = 20.0
    alpha_s: float = 3.0
    t_b_fraction: float = 0.2
    gamma: float = 1.0
    rho: float = 1e-3
    c1: float = 50.0
    c2: float = 1.0
    gradient_window: int = 5
    self_collision: Literal["paper", "coal", "none"] = "paper"
    platform_box: tuple[tuple[float, float, float], tuple[float, float, float]] = ITRI_PLATFORM_BOX
    capsule_radii: tuple[float, ...] = ITRI_CAPSULE_RADII
    collision_skip: int = 2
    elbow_height: float = 0.5
    wrist_front: float = 0.37
    wrist_check_height: float = 0.5

    def __post_init__(self) -> None:
        if self.objective not in ("mm", "arm", "system", "linear"):
            raise ValueError(f"objective must be mm, arm, system or linear, got {self.objective}")
        if not (0 < self.t_b_fraction <= 0.5):
            raise ValueError("t_b_fraction must be in (0, 0.5]")
        if self.gradient_window < 1:
            raise ValueError("gradient_window must be >= 1")
        if self.self_collision not in ("paper", "coal", "none"):
            raise ValueError(f"self_collision must be paper, coal or none: {self.self_collision}")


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
        feasible: whether every step had a valid α;
        failure: message naming the failing step and input (empty if feasible);
        us_per_step: mean compute time of one control step [µs].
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


def _column(D: np.ndarray, names: tuple[str, ...], name: str) -> np.ndarray:
    """One pair's distances (NaN when the pair is not evaluated)."""
    return D[:, names.index(name)] if name in names else np.full(len(D), np.nan)


def objective_gradient(
    objective: Objective,
    om_a: float,
    om_pa: float,
    g_a: np.ndarray,
    g_pa: np.ndarray,
    om_a_max: float,
    om_pa_max: float,
) -> np.ndarray:
    """∇F for the four objectives of Fig. 9 (Eq. 16 for Ω_MM)."""
    if objective == "arm":
        return g_a / om_a_max
    if objective == "system":
        return g_pa / om_pa_max
    if objective == "linear":
        return 0.5 * g_pa / om_pa_max + 0.5 * g_a / om_a_max
    return (om_a * g_pa + om_pa * g_a) / (om_pa_max * om_a_max)  # Eq. 16


def quat_from_matrix(R: np.ndarray) -> np.ndarray:
    """xyzw quaternion of one rotation matrix (Shepperd's method; w ≥ 0), without the
    per-call overhead of scipy's batch conversion."""
    m = R
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = 2.0 * np.sqrt(tr + 1.0)
        q = np.array([(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s,
                      0.25 * s])  # fmt: skip
    else:
        i = int(np.argmax([m[0, 0], m[1, 1], m[2, 2]]))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + m[i, i] - m[j, j] - m[k, k])
        q = np.empty(4)
        q[i] = 0.25 * s
        q[j] = (m[j, i] + m[i, j]) / s
        q[k] = (m[k, i] + m[i, k]) / s
        q[3] = (m[k, j] - m[j, k]) / s
    return q if q[3] >= 0 else -q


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


class _PointPair:
    """A paper-style self-collision pair: one coordinate of a link point in the platform
    frame against a fixed plane (Sec. 5.2); d > 0 means clear of the platform."""

    def __init__(self, frame: str, axis: int, plane: float, active_below: float | None):
        self.frame, self.axis, self.plane, self.active_below = frame, axis, plane, active_below

    def distance_and_gradient(
        self, robot, q: np.ndarray, T_w_plat: np.ndarray
    ) -> tuple[float, np.ndarray, bool]:
        """(d, ∂d/∂q (n,), active) with d = p[axis] − plane in the platform frame (Eq. 22);
        ``T_w_plat`` is the platform pose at q."""
        model = robot.model
        T_w_pt = model.fk(q, self.frame)
        R = T_w_plat[:3, :3]
        p = R.T @ (T_w_pt[:3, 3] - T_w_plat[:3, 3])
        J = R.T @ model.jacobian(q, self.frame, "local_world_aligned")[:3]
        J[:, :3] = 0.0  # the platform pose moves point and platform together
        active = self.active_below is None or p[2] < self.active_below
        return float(p[self.axis] - self.plane), J[self.axis], active


class CollisionPairs:
    """The self-collision distances a controller keeps positive (Sec. 4.2.2): the paper's
    elbow/wrist pairs, coal's body-to-platform clearances, or none.

    Calling it at q returns ``[(d, ∂d/∂q, active), ...]``, one entry per pair.
    """

    def __init__(self, robot, mode: str, *, elbow_frame: str, wrist_frame: str, elbow_height:
                 float, wrist_front: float, wrist_check_height: float, platform_box=None,
                 capsule_radii=None, collision_skip: int = 2) -> None:  # fmt: skip
        self.robot, self.mode = robot, mode
        self.pairs: list[_PointPair] = []
        self.clearance: PlatformClearance | None = None
        if mode == "paper":
            self.pairs = [
                _PointPair(elbow_frame, 2, elbow_height, None),
                _PointPair(wrist_frame, 0, wrist_front, wrist_check_height),
            ]
            self.names: tuple[str, ...] = ("elbow", "wrist")
        elif mode == "coal":
            box = PlatformBox(*(platform_box or ITRI_PLATFORM_BOX))
            self.clearance = PlatformClearance(robot, box, capsule_radii, collision_skip)
            self.names = self.clearance.bodies
        else:
            self.names = ()

    def __len__(self) -> int:
        return len(self.names)

    def __call__(self, q: np.ndarray) -> list[tuple[float, np.ndarray, bool]]:
        if self.clearance is not None:
            c = self.clearance(q)
            return [(float(d), g, True) for d, g in zip(c.distance, c.gradient, strict=True)]
        if not self.pairs:
            return []
        T_w_plat = self.robot.model.fk(q, "platform")
        return [p.distance_and_gradient(self.robot, q, T_w_plat) for p in self.pairs]

    @classmethod
    def from_options(cls, robot, opt, elbow_frame: str, wrist_frame: str) -> CollisionPairs:
        return cls(
            robot, opt.self_collision, elbow_frame=elbow_frame, wrist_frame=wrist_frame,
            elbow_height=opt.elbow_height, wrist_front=opt.wrist_front,
            wrist_check_height=opt.wrist_check_height, platform_box=opt.platform_box,
            capsule_radii=opt.capsule_radii, collision_skip=opt.collision_skip,
        )  # fmt: skip


class _Log:
    """Per-step records shared by the controllers: the sensing part of a step (FK, pose
    errors, manipulabilities) and the assembly of the :class:`PlanResult`."""

    def __init__(self, robot, task: TaskTrajectory, n_pairs: int, oa_max: float, opa_max: float):
        N = len(task.t)
        self.robot, self.task, self.oa_max, self.opa_max = robot, task, oa_max, opa_max
        self.out = {k: np.full(N, np.nan) for k in ("ep", "eo", "oa", "opa", "omm", "al", "be")}
        self.Q = np.full((N, robot.nq), np.nan)
        self.U = np.zeros((N, robot.nu))
        self.D = np.full((N, n_pairs), np.nan)

    def sense(self, k: int, q: np.ndarray, measures: Measures):
        """FK, errors and measures at step ``k``; returns ``(p_c, q_c, Ω_a, Ω_pa, ∇Ω_a,
        ∇Ω_pa)``."""
        T = self.robot.fk(q)
        p_c = T[:3, 3]
        q_c = quat_from_matrix(T[:3, :3])
        out = self.out
        out["ep"][k] = float(np.linalg.norm(self.task.p[k] - p_c))
        out["eo"][k] = float(np.linalg.norm(orientation_error(self.task.q[k], q_c)))
        self.Q[k] = q
        om_a, om_pa, g_a, g_pa = measures(q)
        out["oa"][k], out["opa"][k] = om_a, om_pa
        out["omm"][k] = om_a * om_pa / (self.oa_max * self.opa_max)
        return p_c, q_c, om_a, om_pa, g_a, g_pa

    def result(self, k_done: int, feasible: bool, failure: str, t_compute: float,
               names: tuple[str, ...], alpha: np.ndarray | None = None,
               extra: dict | None = None) -> PlanResult:  # fmt: skip
        sl = slice(0, k_done)
        out, D = self.out, self.D[sl]
        return PlanResult(
            t=np.asarray(self.task.t, dtype=float)[sl],
            q=self.Q[sl],
            u=self.U[sl],
            position_error=out["ep"][sl],
            orientation_error=out["eo"][sl],
            omega_a=out["oa"][sl],
            omega_pa=out["opa"][sl],
            omega_mm=out["omm"][sl],
            alpha=out["al"][sl] if alpha is None else alpha,
            beta=out["be"][sl],
            d_elbow=_column(D, names, "elbow"),
            d_wrist=_column(D, names, "wrist"),
            feasible=feasible,
            failure=failure,
            us_per_step=1e6 * t_compute / max(1, k_done - 1),
            extra=extra or {},
            distances=D,
            distance_names=names,
        )


def plan(
    robot,
    task: TaskTrajectory,
    q0: np.ndarray,
    measures: Measures,
    omega_a_max: float,
    omega_pa_max: float,
    options: PlannerOptions | None = None,
    *,
    elbow_frame: str = "link_3",
    wrist_frame: str = "link_6",
    on_progress: Callable[[int, int], None] | None = None,
) -> PlanResult:
    """Run the planner along ``task`` from ``q0`` (Eqs. 6-12, 17-30; see module doc).

    Args:
        robot: a :class:`airis.core.mobile_manipulator.MobileManipulator`.
        task: desired end-effector poses and velocities at the control times.
        q0: start configuration (n,) [m, rad].
        measures: callback q → (Ω_a, Ω_{p+a}, ∇Ω_a, ∇Ω_{p+a}).
        omega_a_max: Ω_{a,max} for normalization (Eq. 15).
        omega_pa_max: Ω_{p+a,max}.
        options: planner parameters.
        elbow_frame: model frame of the elbow point (UR5: the elbow joint).
        wrist_frame: model frame of the wrist point (UR5: the wrist centre).
        on_progress: called as ``on_progress(steps_done, steps_total)`` every 100 steps.
    """
    opt = options or PlannerOptions()
    n, nu = robot.nq, robot.nu
    differential = robot.base_kind == "differential"
    arm_u = slice(nu - (n - 3), nu)  # inputs of the lift + arm joints
    arm_q = slice(3, n)
    t = np.asarray(task.t, dtype=float)
    N = len(t)
    t_s = float(t[1] - t[0])
    t_f = float(t[-1] - t[0])
    t_b = opt.t_b_fraction * t_f
    pairs = CollisionPairs.from_options(robot, opt, elbow_frame, wrist_frame)
    log = _Log(robot, task, len(pairs), omega_a_max, omega_pa_max)
    out, D, U = log.out, log.D, log.U
    grad_hist: deque[np.ndarray] = deque(maxlen=opt.gradient_window)
    prev_grads: list[np.ndarray] | None = None
    q = np.asarray(q0, dtype=float).copy()
    feasible, failure = True, ""
    t_compute = 0.0
    k_done = 0
    for k in range(N):
        tic = time.perf_counter()  # one control step: sensing (FK, measures) to command
        p_c, q_c, om_a, om_pa, g_a, g_pa = log.sense(k, q, measures)
        k_done = k + 1
        if on_progress is not None and (k % 100 == 0 or k == N - 1):
            on_progress(k + 1, N)
        if k == N - 1:
            break
        # 1. task velocity (Eq. 33)
        rdot = task_velocity(task.p[k], task.q[k], task.v[k], task.w[k], p_c, q_c, opt.k_p, opt.k_o)
        # 2. constraint gradients on the arm joints, smoothed (5-sample moving average)
        g_jl = joint_limit_gradient(q[arm_q], robot.lower[arm_q], robot.upper[arm_q], opt.gamma)
        g_col = []
        for j, (d, dd, active) in enumerate(pairs(q)):
            D[k, j] = d if active else np.nan
            g = (
                collision_gradient(max(d, 1e-6), dd, opt.rho, opt.c1, opt.c2)[arm_q]
                if active
                else np.zeros(n - 3)
            )
            g_col.append(g)
        grad_hist.append(np.stack([g_jl, *g_col]))
        grads = list(np.mean(np.stack(grad_hist), axis=0))
        # 3. weights (Eq. 17, Eq. 23, W = W_Jlim W_Col T_q^-1)
        w_arm = np.ones(n - 3)
        for i, g in enumerate(grads):
            w_arm *= weights_from_gradient(g, None if prev_grads is None else prev_grads[i])
        prev_grads = grads
        W = robot.u_max.astype(float).copy()
        W[arm_u] *= w_arm
        w_half = np.sqrt(W)
        # 4. weighted pseudo-inverse with the null-space term (Eq. 12)
        S = robot.S(q)
        Jbar = robot.jacobian(q) @ S
        Jw = Jbar * w_half
        Jw_pinv = np.linalg.pinv(Jw)
        u_p = w_half * (Jw_pinv @ rdot)
        grad_f = objective_gradient(
            opt.objective, om_a, om_pa, g_a, g_pa, omega_a_max, omega_pa_max
        )
        v0 = w_half * (S.T @ grad_f)
        u_h = w_half * (v0 - Jw_pinv @ (Jw @ v0))
        # 5. beta and alpha (Eqs. 24-30)
        b = float(beta(t[k] - t[0], t_f, t_b))
        choice = select_alpha(u_p, u_h, b, robot.u_max, opt.alpha_s)
        out["al"][k], out["be"][k] = choice.alpha, b
        if not choice.feasible:
            feasible = False
            platform_inputs = (
                ["v_p", "omega_p"] if differential else ["xdot_p", "ydot_p", "thetadot_p"]
            )
            names = platform_inputs + list(robot.joint_names[3:])
            which = names[choice.limiting] if 0 <= choice.limiting < len(names) else "?"
            failure = (
                f"step {k} (t = {t[k]:.2f} s): no alpha keeps input {which} within "
                f"its velocity limit (alpha_max {choice.alpha_max:.3g} < alpha_min "
                f"{choice.alpha_min:.3g}); try a longer t_f"
            )
            t_compute += time.perf_counter() - tic
            break
        u = u_p + choice.alpha * b * u_h
        U[k] = u
        # 6. integrate q' = S u over one step
        q = integrate(q, S @ u, t_s, differential)
        t_compute += time.perf_counter() - tic
    return log.result(k_done, feasible, failure, t_compute, pairs.names)

"""The paper-01 law: weighted pseudo-inverse with a manipulability null-space term,
joint-limit and self-collision weights, β/α velocity shaping (Eqs. 6-12, 17-30).

One control step (sampling time t_s = 0.02 s, Sec. 5.3):

1. ṙ = ṙ_d + diag(K_P, K_O)[e_P; e_O] (Eq. 33, corrected Eq. 31);
2. W = W_Jlim W_Col T_q⁻¹ (Sec. 4.2) with w_i from Eq. 17 on the joint-limit gradient
   (Eq. 18) and on the paper's elbow/wrist distances to the platform (Sec. 5.2, Eqs.
   19-22), multiplied (Eq. 23); the gradients pass a 5-sample moving average (Sec. 5,
   "vibrations");
3. J̄_W = J̄ W^½; u_p = W^½ J̄_W⁺ ṙ; u_h = W^½ (I − J̄_W⁺ J̄_W) W^½ Sᵀ ∇F (Eq. 12);
4. β(t) (Eq. 24, t_b = 0.2 t_f), α(t) (Eqs. 26-30, α_s = 3): u = u_p + αβ u_h; when
   α_max < α_min the step is infeasible and the run stops, naming the step and input.

The loop around it (sensing, integration) is :func:`airis.mobile_manipulation.loop.track`.
The objective F is a named option: ``"mm"`` (Ω_MM, Eq. 15), ``"arm"`` (Ω̂_a),
``"system"`` (Ω̂_{p+a}) or ``"linear"`` (0.5 Ω̂_{p+a} + 0.5 Ω̂_a), as in Fig. 9.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from airis.mobile_manipulation.collision_pairs import (
    SELF_COLLISION_MODES,
    CollisionPairs,
    SelfCollision,
)
from airis.mobile_manipulation.controllers.base import Command, Sensed, failure_message
from airis.mobile_manipulation.loop import Measures, PlanResult, track
from airis.mobile_manipulation.objectives import OBJECTIVES, Objective, objective_gradient
from airis.mobile_manipulation.self_collision import ITRI_CAPSULE_RADII, ITRI_PLATFORM_BOX
from airis.mobile_manipulation.task import TaskTrajectory, task_velocity
from airis.mobile_manipulation.timing import beta, select_alpha
from airis.mobile_manipulation.weights import (
    collision_gradient,
    combine,
    joint_limit_gradient,
    weights_from_gradient,
)


@dataclass(frozen=True)
class PlannerOptions:
    """Parameters of the paper's law; defaults are the paper's (Sec. 5.3) or documented
    choices.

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
            :mod:`airis.mobile_manipulation.self_collision`) or ``"none"``.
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
    self_collision: SelfCollision = "paper"
    platform_box: tuple[tuple[float, float, float], tuple[float, float, float]] = ITRI_PLATFORM_BOX
    capsule_radii: tuple[float, ...] = ITRI_CAPSULE_RADII
    collision_skip: int = 2
    elbow_height: float = 0.5
    wrist_front: float = 0.37
    wrist_check_height: float = 0.5

    def __post_init__(self) -> None:
        if self.objective not in OBJECTIVES:
            raise ValueError(f"objective must be mm, arm, system or linear, got {self.objective}")
        if not (0 < self.t_b_fraction <= 0.5):
            raise ValueError("t_b_fraction must be in (0, 0.5]")
        if self.gradient_window < 1:
            raise ValueError("gradient_window must be >= 1")
        if self.self_collision not in SELF_COLLISION_MODES:
            raise ValueError(f"self_collision must be paper, coal or none: {self.self_collision}")


class PaperController:
    """The paper's law as a :class:`~airis.mobile_manipulation.controllers.base.Controller`.

    Args:
        robot: a :class:`~airis.mobile_manipulation.mobile_manipulator.MobileManipulator`.
        options: the law's parameters.
        elbow_frame: model frame of the elbow point (UR5: the elbow joint).
        wrist_frame: model frame of the wrist point (UR5: the wrist centre).
    """

    name = "paper"

    def __init__(self, robot, options: PlannerOptions | None = None, *,
                 elbow_frame: str = "link_3", wrist_frame: str = "link_6") -> None:  # fmt: skip
        self.robot = robot
        self.opt = options or PlannerOptions()
        self.pairs = CollisionPairs.from_options(robot, self.opt, elbow_frame, wrist_frame)
        self.pair_names = self.pairs.names
        n, nu = robot.nq, robot.nu
        self._arm_u = slice(nu - (n - 3), nu)  # inputs of the lift + arm joints
        self._arm_q = slice(3, n)
        differential = robot.base_kind == "differential"
        platform = ["v_p", "omega_p"] if differential else ["xdot_p", "ydot_p", "thetadot_p"]
        self._input_names = platform + list(robot.joint_names[3:])
        self._u_max = np.asarray(robot.u_max, dtype=float)

    def start(self, task: TaskTrajectory, omega_a_max: float, omega_pa_max: float) -> None:
        self.task = task
        self._t_f = float(task.t[-1] - task.t[0])
        self._t_b = self.opt.t_b_fraction * self._t_f
        self._maxima = (omega_a_max, omega_pa_max)
        self._grad_hist: deque[np.ndarray] = deque(maxlen=self.opt.gradient_window)
        self._prev_grads: list[np.ndarray] | None = None

    def extra(self, steps: int) -> dict:
        return {}

    def step(self, s: Sensed) -> Command:
        robot, opt, task, k, q = self.robot, self.opt, self.task, s.k, s.q
        arm_q, n = self._arm_q, robot.nq
        # 1. task velocity (Eq. 33)
        rdot = task_velocity(task.p[k], task.q[k], task.v[k], task.w[k], s.p_c, s.quat_c,
                             opt.k_p, opt.k_o)  # fmt: skip
        # 2. constraint gradients on the arm joints (Eqs. 18-22), smoothed (moving average)
        g_jl = joint_limit_gradient(q[arm_q], robot.lower[arm_q], robot.upper[arm_q], opt.gamma)
        pairs = self.pairs(q)
        dist = np.full(len(pairs), np.nan)
        g_col = []
        for j, (d, dd, active) in enumerate(pairs):
            if active:
                dist[j] = d
                g_col.append(collision_gradient(max(d, 1e-6), dd, opt.rho, opt.c1, opt.c2)[arm_q])
            else:
                g_col.append(np.zeros(n - 3))
        self._grad_hist.append(np.stack([g_jl, *g_col]))
        grads = list(np.mean(np.stack(self._grad_hist), axis=0))
        # 3. weights (Eq. 17), their product (Eq. 23), W = W_Jlim W_Col T_q^-1
        prev = self._prev_grads
        w_arm = combine(*(weights_from_gradient(g, None if prev is None else prev[i])
                          for i, g in enumerate(grads)))  # fmt: skip
        self._prev_grads = grads
        W = self._u_max.copy()
        W[self._arm_u] *= w_arm
        w_half = np.sqrt(W)
        # 4. weighted pseudo-inverse with the null-space term (Eq. 12)
        S = robot.S(q)
        Jbar = robot.jacobian(q) @ S
        Jw = Jbar * w_half
        Jw_pinv = np.linalg.pinv(Jw)
        u_p = w_half * (Jw_pinv @ rdot)
        grad_f = objective_gradient(opt.objective, s.omega_a, s.omega_pa, s.grad_a, s.grad_pa,
                                    *self._maxima)  # fmt: skip
        v0 = w_half * (S.T @ grad_f)
        u_h = w_half * (v0 - Jw_pinv @ (Jw @ v0))
        # 5. beta and alpha (Eqs. 24-30)
        b = float(beta(s.t, self._t_f, self._t_b))
        choice = select_alpha(u_p, u_h, b, self._u_max, opt.alpha_s)
        if not choice.feasible:
            names = self._input_names
            which = names[choice.limiting] if 0 <= choice.limiting < len(names) else "?"
            failure = failure_message(
                k, float(task.t[k]),
                f"no alpha keeps input {which} within its velocity limit (alpha_max "
                f"{choice.alpha_max:.3g} < alpha_min {choice.alpha_min:.3g}); try a longer t_f",
            )  # fmt: skip
            return Command(None, None, choice.alpha, b, dist, failure)
        u = u_p + choice.alpha * b * u_h
        return Command(u, S @ u, choice.alpha, b, dist)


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
    """Run the paper's law along ``task`` from ``q0``: :func:`~airis.mobile_manipulation.
    loop.track` with a :class:`PaperController` (arguments as there)."""
    ctrl = PaperController(robot, options, elbow_frame=elbow_frame, wrist_frame=wrist_frame)
    return track(robot, task, q0, measures, omega_a_max, omega_pa_max, ctrl,
                 on_progress=on_progress)  # fmt: skip

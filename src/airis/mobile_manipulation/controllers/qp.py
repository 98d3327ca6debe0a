"""Peer baseline for paper 01: a QP resolved-rate controller with joint limits as constraints.

The approach of Haviland, Sünderhauf & Corke's holistic reactive mobile manipulation
(NEO-style QP): each control step solves, over the inputs u (δ_m) and a task slack δ (6),

    min  ½ uᵀ diag(1/u⁺) u + ½ λ_δ ‖δ‖² − κ β(t) (Sᵀ∇F)ᵀ u
    s.t. J̄ u + δ = ṙ                                   (task, Eq. 33's ṙ)
         −u⁺ ≤ u ≤ u⁺                                  (velocity limits)
         q̇_i ≥ −ξ (q_i − q_i⁻ − ρ_s)/(ρ_i − ρ_s)      when q_i − q_i⁻ < ρ_i (position dampers)
         q̇_i ≤  ξ (q_i⁺ − q_i − ρ_s)/(ρ_i − ρ_s)      when q_i⁺ − q_i < ρ_i
         ḋ_j ≥ −ξ (d_j − d_s)/(d_i − d_s)               when d_j < d_i (self-collision dampers)

with q̇ = S(q) u and ḋ_j = (∂d_j/∂q) S u for the same self-collision pairs as the paper's
planner. The task velocity ṙ, the objective F (Ω_MM by default) and its gradient are the
paper's, so the comparison isolates the resolution scheme: weighted pseudo-inverse with
α/β shaping (paper) against constrained optimization (QP).

The cost weight diag(1/u⁺) makes the unconstrained self-motion κ β diag(u⁺) P ∇F, the
paper's homogeneous term with α = κ (default 3 = the paper's α_s); β(t) is the paper's
Eq. 24 so that the inputs start and end at zero as in the paper. λ_δ, ξ, ρ_i and ρ_s are
not in either paper's experiment; they are the named options of :class:`QPOptions`.
The loop around it is :func:`airis.mobile_manipulation.loop.track`.
The QP is solved with :mod:`qpsolvers` (``daqp`` by default, dense active set; any
installed solver can be named); the extra is ``pip install 'airis[mobile_manipulation]'``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from airis.errors import AirisError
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
from airis.mobile_manipulation.timing import beta


@dataclass(frozen=True)
class QPOptions:
    """Parameters of the QP baseline.

    Attributes:
        objective: manipulability objective F, as for the paper's planner.
        k_p, k_o: task gains [1/s] (the paper's K_P, K_O).
        gain: κ, weight of the manipulability term (the paper's α_s).
        slack_weight: λ_δ, cost of task-velocity slack.
        damper_gain: ξ of the velocity dampers [1/s].
        influence_revolute, stop_revolute: ρ_i, ρ_s for revolute joints [rad].
        influence_prismatic, stop_prismatic: ρ_i, ρ_s for prismatic joints [m].
        collision_influence, collision_stop: d_i, d_s of the self-collision dampers [m].
        self_collision: ``"paper"`` (the planner's elbow/wrist pairs), ``"coal"`` (arm body
            capsules to the platform box) or ``"none"``; ``platform_box``,
            ``capsule_radii``, ``collision_skip`` and the elbow/wrist planes as for
            :class:`~airis.mobile_manipulation.controllers.paper.PlannerOptions`.
        solver: a :mod:`qpsolvers` solver name.
        t_b_fraction: blend time of β(t) as a fraction of t_f.
    """

    objective: Objective = "mm"
    k_p: float = 10.0
    k_o: float = 20.0
    gain: float = 3.0
    slack_weight: float = 1e6
    damper_gain: float = 1.0
    influence_revolute: float = 0.3
    stop_revolute: float = 0.005
    influence_prismatic: float = 0.03
    stop_prismatic: float = 0.002
    collision_influence: float = 0.1
    collision_stop: float = 0.01
    self_collision: SelfCollision = "paper"
    solver: str = "daqp"
    t_b_fraction: float = 0.2
    elbow_height: float = 0.5
    wrist_front: float = 0.37
    wrist_check_height: float = 0.5
    platform_box: tuple[tuple[float, float, float], tuple[float, float, float]] = ITRI_PLATFORM_BOX
    capsule_radii: tuple[float, ...] = ITRI_CAPSULE_RADII
    collision_skip: int = 2

    def __post_init__(self) -> None:
        if self.objective not in OBJECTIVES:
            raise ValueError(f"objective must be mm, arm, system or linear, got {self.objective}")
        if self.self_collision not in SELF_COLLISION_MODES:
            raise ValueError(f"self_collision must be paper, coal or none: {self.self_collision}")
        for name in ("slack_weight", "damper_gain", "influence_revolute", "influence_prismatic",
                     "collision_influence"):  # fmt: skip
            if getattr(self, name) <= 0:
                raise ValueError(f"{name} must be positive")
        if not (0 <= self.stop_revolute < self.influence_revolute):
            raise ValueError("need 0 <= stop_revolute < influence_revolute")
        if not (0 <= self.stop_prismatic < self.influence_prismatic):
            raise ValueError("need 0 <= stop_prismatic < influence_prismatic")
        if not (0 <= self.collision_stop < self.collision_influence):
            raise ValueError("need 0 <= collision_stop < collision_influence")


def _solve(solver: str):
    try:
        import qpsolvers
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise AirisError(
            "the QP baseline needs qpsolvers: pip install 'airis[mobile_manipulation]'"
        ) from exc
    if solver not in qpsolvers.available_solvers:
        raise ImportError(
            f"QP solver {solver!r} is not installed; available: {qpsolvers.available_solvers}"
        )
    return qpsolvers.solve_qp


class QPController:
    """The QP baseline as a :class:`~airis.mobile_manipulation.controllers.base.Controller`
    (see module doc). ``alpha`` in its commands is κ; :meth:`extra` gives ``qp_ms``, the
    solver time per step.

    Args:
        robot: a :class:`~airis.mobile_manipulation.mobile_manipulator.MobileManipulator`.
        options: the QP's parameters.
        elbow_frame, wrist_frame: the paper pairs' frames, as for the paper's law.

    Raises:
        ImportError: qpsolvers or the named solver is not installed.
    """

    name = "qp"

    def __init__(self, robot, options: QPOptions | None = None, *,
                 elbow_frame: str = "link_3", wrist_frame: str = "link_6") -> None:  # fmt: skip
        opt = self.opt = options or QPOptions()
        self.robot = robot
        self._solve_qp = _solve(opt.solver)
        self.pairs = CollisionPairs.from_options(robot, opt, elbow_frame, wrist_frame)
        self.pair_names = self.pairs.names
        n = robot.nq
        joints = robot.model.model.joints
        prismatic = np.array(
            [joints[j].shortname().startswith("JointModelP") for j in range(1, n + 1)]
        )
        self._rho_i = np.where(prismatic, opt.influence_prismatic, opt.influence_revolute)
        self._rho_s = np.where(prismatic, opt.stop_prismatic, opt.stop_revolute)
        self._limited = np.isfinite(robot.lower) | np.isfinite(robot.upper)
        u_max = self._u_max = np.asarray(robot.u_max, dtype=float)
        u_scale = np.where(np.isfinite(u_max), u_max, 1.0)
        self._P = np.diag(np.r_[1.0 / u_scale, np.full(6, opt.slack_weight)])
        lb = np.r_[-u_max, np.full(6, -np.inf)]
        ub = np.r_[u_max, np.full(6, np.inf)]
        self._lb = np.where(np.isfinite(lb), lb, -1e9)  # some solvers reject infinite bounds
        self._ub = np.where(np.isfinite(ub), ub, 1e9)

    def start(self, task: TaskTrajectory, omega_a_max: float, omega_pa_max: float) -> None:
        self.task = task
        self._t_f = float(task.t[-1] - task.t[0])
        self._t_b = self.opt.t_b_fraction * self._t_f
        self._maxima = (omega_a_max, omega_pa_max)
        self._qp_ms = np.full(len(task.t), np.nan)

    def extra(self, steps: int) -> dict:
        return {"qp_ms": self._qp_ms[:steps]}

    def step(self, s: Sensed) -> Command:
        robot, opt, task, k, q = self.robot, self.opt, self.task, s.k, s.q
        nu = robot.nu
        rdot = task_velocity(task.p[k], task.q[k], task.v[k], task.w[k], s.p_c, s.quat_c,
                             opt.k_p, opt.k_o)  # fmt: skip
        S = robot.S(q)
        Jbar = robot.jacobian(q) @ S
        b_t = float(beta(s.t, self._t_f, self._t_b))
        grad_f = objective_gradient(opt.objective, s.omega_a, s.omega_pa, s.grad_a, s.grad_pa,
                                    *self._maxima)  # fmt: skip
        c = np.r_[-opt.gain * b_t * (S.T @ grad_f), np.zeros(6)]
        # inequality rows G x <= h: joint dampers on q' = S u, collision dampers on d'
        rows, h = [], []
        rho_i, rho_s = self._rho_i, self._rho_s
        lo_gap, hi_gap = q - robot.lower, robot.upper - q
        for i in np.flatnonzero(self._limited & ((lo_gap < rho_i) | (hi_gap < rho_i))):
            scale = opt.damper_gain / (rho_i[i] - rho_s[i])
            if lo_gap[i] < rho_i[i]:
                rows.append(np.r_[-S[i], np.zeros(6)])
                h.append(scale * (lo_gap[i] - rho_s[i]))
            if hi_gap[i] < rho_i[i]:
                rows.append(np.r_[S[i], np.zeros(6)])
                h.append(scale * (hi_gap[i] - rho_s[i]))
        pairs = self.pairs(q)
        dist = np.full(len(pairs), np.nan)
        for j, (d, dd, active) in enumerate(pairs):
            if active:
                dist[j] = d
            if active and d < opt.collision_influence:
                scale = opt.damper_gain / (opt.collision_influence - opt.collision_stop)
                rows.append(np.r_[-(dd @ S), np.zeros(6)])
                h.append(scale * (d - opt.collision_stop))
        G = np.array(rows) if rows else None
        hv = np.array(h) if h else None
        A = np.hstack([Jbar, np.eye(6)])
        t0 = time.perf_counter()
        x = self._solve_qp(self._P, c, G, hv, A, rdot, self._lb, self._ub, solver=opt.solver)
        self._qp_ms[k] = 1e3 * (time.perf_counter() - t0)
        if x is None or not np.all(np.isfinite(x)):
            failure = failure_message(
                k, float(task.t[k]),
                "the QP has no solution (velocity limits and position/collision dampers "
                "conflict); try a longer t_f",
            )  # fmt: skip
            return Command(None, None, opt.gain, b_t, dist, failure)
        u = x[:nu]
        excess = float(np.max(np.abs(u) - self._u_max))
        if excess > 1e-7:
            raise RuntimeError(f"QP solver {opt.solver} returned inputs {excess:.2g} past limits")
        u = np.clip(u, -self._u_max, self._u_max)  # within the solver's tolerance (< 1e-7)
        return Command(u, S @ u, opt.gain, b_t, dist)


def plan_qp(
    robot,
    task: TaskTrajectory,
    q0: np.ndarray,
    measures: Measures,
    omega_a_max: float,
    omega_pa_max: float,
    options: QPOptions | None = None,
    *,
    elbow_frame: str = "link_3",
    wrist_frame: str = "link_6",
    on_progress: Callable[[int, int], None] | None = None,
) -> PlanResult:
    """Track ``task`` from ``q0`` with the QP resolved-rate controller:
    :func:`~airis.mobile_manipulation.loop.track` with a :class:`QPController`.

    A step whose QP has no solution (the dampers and velocity limits cannot all hold) ends
    the run as infeasible, naming the step.
    """
    ctrl = QPController(robot, options, elbow_frame=elbow_frame, wrist_frame=wrist_frame)
    return track(robot, task, q0, measures, omega_a_max, omega_pa_max, ctrl,
                 on_progress=on_progress)  # fmt: skip

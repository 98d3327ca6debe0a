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
from dataclasses import dataclass, field
from typing import Literal, Protocol

import numpy as np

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
        self_collision: ``"paper"`` (elbow/wrist distances of Sec. 5.2) or ``"none"``.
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
    self_collision: Literal["paper", "none"] = "paper"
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


@dataclass
class PlanResult:
    """Outcome of a planning run (arrays over the executed steps).

    Attributes:
        t: times [s]; q: configurations (N, n); u: inputs (N, δ_m);
        position_error [m], orientation_error [-]: (N,);
        omega_a, omega_pa, omega_mm: manipulabilities (N,);
        alpha, beta: (N,); d_elbow, d_wrist: self-collision distances (N,) [m];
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

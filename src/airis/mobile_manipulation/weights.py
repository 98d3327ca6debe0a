"""Constraint weights of the paper-01 planner (Sec. 4.2): W = W_Jlim W_Col T_q⁻¹.

* Joint limits (Eq. 18): H = Σ (q⁺ − q⁻)² / (4γ (q⁺ − q)(q − q⁻)) with gradient
  ∂H/∂q_i = (q⁺ − q⁻)²(2q_i − q⁺ − q⁻) / (4γ (q⁺ − q_i)²(q_i − q⁻)²). γ is not given in
  the paper: a named option (default 1).
* Weights (Eq. 17): w_i = 1/(1 + |∂H/∂q_i|) while |∂H/∂q_i| grows (the joint moves towards
  the constraint), else 1. The "change rate" is the difference to the previous control step.
* Self-collision (Eqs. 19-22): H = ρ e^{−c₁d} d^{−c₂}, ∂H/∂d = −ρ e^{−c₁d} d^{−c₂}(c₂/d + c₁),
  ∂H/∂q = ∂H/∂d · ∂d/∂q (∂d/∂q of the paper's point/plane pairs: :func:`plane_distance`,
  Eq. 22); one weight vector per constraint, multiplied (:func:`combine`, Eq. 23).
* T_q = diag(1/u_max) (velocity normalization).

Only the arm inputs are weighted; the platform inputs keep weight 1 (W_g = blockdiag(I, W_a)).
"""

from __future__ import annotations

import numpy as np


def joint_limit_gradient(
    q: np.ndarray, lower: np.ndarray, upper: np.ndarray, gamma: float = 1.0
) -> np.ndarray:
    """Eq. 18: ∂H_Jlim/∂q_i for joints strictly inside finite limits (0 for infinite ones)."""
    q, lo, hi = (np.asarray(x, dtype=float) for x in (q, lower, upper))
    out = np.zeros_like(q)
    finite = np.isfinite(lo) & np.isfinite(hi)
    r = hi[finite] - lo[finite]
    a = hi[finite] - q[finite]
    b = q[finite] - lo[finite]
    out[finite] = r**2 * (2 * q[finite] - hi[finite] - lo[finite]) / (4 * gamma * a**2 * b**2)
    return out


def joint_limit_criterion(
    q: np.ndarray, lower: np.ndarray, upper: np.ndarray, gamma: float = 1.0
) -> float:
    """H_Jlim(q) over the joints with finite limits (Sec. 4.2.1)."""
    q, lo, hi = (np.asarray(x, dtype=float) for x in (q, lower, upper))
    f = np.isfinite(lo) & np.isfinite(hi)
    return float(np.sum((hi[f] - lo[f]) ** 2 / (4 * gamma * (hi[f] - q[f]) * (q[f] - lo[f]))))


def weights_from_gradient(grad: np.ndarray, grad_prev: np.ndarray | None) -> np.ndarray:
    """Eq. 17: w_i = 1/(1 + |g_i|) where |g_i| increased since the previous step, else 1."""
    g = np.abs(np.asarray(grad, dtype=float))
    if grad_prev is None:
        return np.ones_like(g)
    growing = g - np.abs(np.asarray(grad_prev, dtype=float)) > 0
    return np.where(growing, 1.0 / (1.0 + g), 1.0)


def collision_criterion(d: float, rho: float = 1e-3, c1: float = 50.0, c2: float = 1.0) -> float:
    """H_Col(d) = ρ e^{−c₁ d} d^{−c₂} (Sec. 4.2.2); paper values ρ = 1e-3, c₁ = 50, c₂ = 1."""
    return float(rho * np.exp(-c1 * d) * d ** (-c2))


def collision_criterion_derivative(
    d: float, rho: float = 1e-3, c1: float = 50.0, c2: float = 1.0
) -> float:
    """Eq. 20: ∂H_Col/∂d."""
    return float(-rho * np.exp(-c1 * d) * d ** (-c2) * (c2 / d + c1))


def collision_gradient(
    d: float, dd_dq: np.ndarray, rho: float = 1e-3, c1: float = 50.0, c2: float = 1.0
) -> np.ndarray:
    """Eq. 19: ∂H_Col/∂q = ∂H/∂d · ∂d/∂q (∂d/∂q from Eq. 21 or 22)."""
    return collision_criterion_derivative(d, rho, c1, c2) * np.asarray(dd_dq, dtype=float)


def plane_distance(
    p: np.ndarray, J: np.ndarray, axis: int, plane: float
) -> tuple[float, np.ndarray]:
    """Eq. 22 for the paper's clearance pairs (Sec. 5.2): the signed distance of a link
    point to the plane ``x_axis = plane`` and its gradient.

    Eq. 22's fixed point p₂ is p₁'s foot on the plane, so ∂d/∂q = J₁ᵀ(p₁ − p₂)/d is row
    ``axis`` of J₁ while d > 0; the signed form keeps that direction when the point has
    crossed the plane (d ≤ 0), where the unsigned distance would push it further in.

    Args:
        p: the point p₁ (3,) [m] in the frame of the plane.
        J: its translational Jacobian (3, n) in the same frame.
        axis: the plane's normal axis (0, 1 or 2).
        plane: the plane's offset along that axis [m].

    Returns:
        ``(d, ∂d/∂q)``: d > 0 on the free side.
    """
    return float(p[axis] - plane), np.asarray(J[axis], dtype=float)


def combine(*weights: np.ndarray) -> np.ndarray:
    """Eq. 23 (and W = W_Jlim W_Col): product of diagonal weight vectors."""
    out = np.ones_like(np.asarray(weights[0], dtype=float))
    for w in weights:
        out = out * np.asarray(w, dtype=float)
    return out

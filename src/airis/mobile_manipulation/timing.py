"""Timing of the paper-01 planner: β(t) (Eq. 24), α(t) (Eqs. 25-30), trapezoidal ṡ(t).

The self-motion u_h is scaled by α(t)β(t) (Eq. 12). β rises from 0 to 1 over the blend
time t_b with the quintic 10τ³ − 15τ⁴ + 6τ⁵ (zero velocity and acceleration at both ends)
and falls back symmetrically before t_f, so the inputs are zero at t = 0 and t = t_f.
α keeps every input within its limit: |u_p,i + αβ u_h,i| ≤ u_i⁺ (Eq. 25).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


def beta(t: float | np.ndarray, t_f: float, t_b: float) -> np.ndarray:
    """Eq. 24: the self-motion variation factor β(t) ∈ [0, 1].

    Args:
        t: time(s) [s].
        t_f: trajectory duration [s].
        t_b: blend time [s], 0 < t_b ≤ t_f/2.
    """
    if not (0 < t_b <= t_f / 2):
        raise ValueError(f"need 0 < t_b <= t_f/2, got t_b={t_b}, t_f={t_f}")
    a3, a4, a5 = 10 / t_b**3, -15 / t_b**4, 6 / t_b**5
    if np.ndim(t) == 0:  # one control step: scalar arithmetic, no array overhead
        x = float(t)
        if x < t_b:
            x = max(x, 0.0)
            return np.float64(a3 * x**3 + a4 * x**4 + a5 * x**5)
        if x > t_f - t_b:
            x = min(x - t_f + t_b, t_b)
            return np.float64(1.0 - (a3 * x**3 + a4 * x**4 + a5 * x**5))
        return np.float64(1.0)
    t = np.asarray(t, dtype=float)

    def rise(x: np.ndarray) -> np.ndarray:
        return a3 * x**3 + a4 * x**4 + a5 * x**5

    out = np.ones_like(t)
    early = t < t_b
    late = t > t_f - t_b
    out[early] = rise(np.clip(t[early], 0.0, None))
    out[late] = 1.0 - rise(np.clip(t[late] - t_f + t_b, None, t_b))
    return out


class AlphaChoice(NamedTuple):
    """Result of :func:`select_alpha`.

    Attributes:
        alpha: the chosen α(t) (Eq. 30).
        alpha_min: lower bound (Eq. 29).
        alpha_max: upper bound (Eq. 28).
        feasible: False when α_max < α_min: even u_p violates a limit.
        limiting: index of the input whose bound is tightest (−1 if none binds).
    """

    alpha: float
    alpha_min: float
    alpha_max: float
    feasible: bool
    limiting: int


def select_alpha(
    u_p: np.ndarray, u_h: np.ndarray, beta_t: float, u_max: np.ndarray, alpha_s: float
) -> AlphaChoice:
    """Eqs. 26-30: the α closest to α_s that keeps |u_p + αβ u_h| ≤ u_max per input.

    Inputs with β·u_h = 0 constrain nothing (their bounds are ∓∞, the paper's remark
    after Eq. 30) unless u_p alone exceeds the limit, which makes the step infeasible.
    """
    u_p = np.asarray(u_p, dtype=float)
    bu = beta_t * np.asarray(u_h, dtype=float)
    u_max = np.asarray(u_max, dtype=float)
    lo = np.full(len(u_p), -np.inf)
    hi = np.full(len(u_p), np.inf)
    active = np.abs(bu) > 1e-15
    r1 = (u_max[active] - u_p[active]) / bu[active]  # Eq. 26/27 candidates
    r2 = (-u_max[active] - u_p[active]) / bu[active]
    hi[active] = np.maximum(r1, r2)
    lo[active] = np.minimum(r1, r2)
    a_max = float(np.min(hi))  # Eq. 28
    a_min = float(np.max(lo))  # Eq. 29
    passive_ok = bool(np.all(np.abs(u_p[~active]) <= u_max[~active] * (1 + 1e-12)))
    feasible = passive_ok and a_max >= a_min
    if alpha_s > a_max:  # Eq. 30
        alpha, limiting = a_max, int(np.argmin(hi))
    elif alpha_s < a_min:
        alpha, limiting = a_min, int(np.argmax(lo))
    else:
        alpha, limiting = float(alpha_s), -1
    if not passive_ok:
        limiting = int(np.flatnonzero(~active)[np.argmax(np.abs(u_p[~active]) / u_max[~active])])
    elif not feasible:
        limiting = int(np.argmin(hi))
    return AlphaChoice(alpha, a_min, a_max, feasible, limiting)


def trapezoidal_timing(
    t: np.ndarray, t_f: float, s_f: float, accel_fraction: float = 0.25
) -> tuple[np.ndarray, np.ndarray]:
    """A trapezoidal ṡ(t): s goes 0 → s_f in t_f, accelerating over accel_fraction·t_f.

    The paper's "trapezoidal velocity profile" (Sec. 5.4) without its parameters; the
    acceleration phase length is the documented option ``accel_fraction`` (default 1/4).

    Returns:
        (s, ṡ) at the times ``t``.
    """
    if not (0 < accel_fraction <= 0.5):
        raise ValueError("accel_fraction must be in (0, 0.5]")
    t = np.clip(np.asarray(t, dtype=float), 0.0, t_f)
    ta = accel_fraction * t_f
    v = s_f / (t_f - ta)  # cruise speed so the area is s_f
    a = v / ta
    s = np.where(
        t < ta,
        0.5 * a * t**2,
        np.where(t <= t_f - ta, 0.5 * a * ta**2 + v * (t - ta), s_f - 0.5 * a * (t_f - t) ** 2),
    )
    sd = np.where(t < ta, a * t, np.where(t <= t_f - ta, v, a * (t_f - t)))
    return s, sd

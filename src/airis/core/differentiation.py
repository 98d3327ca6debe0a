"""The differentiation scheme used for joint and tool trajectories.

Samples ``x[i]`` at strictly increasing times ``t[i]`` (the grid may be non-uniform)
are differentiated with second-order finite differences, as ``np.gradient(x, t,
edge_order=2)`` does:

* interior samples: the derivative at ``t[i]`` of the quadratic through samples
  ``i-1, i, i+1`` (the central difference on a uniform grid);
* first and last sample: the one-sided derivative of the quadratic through the
  three samples at that end.

The scheme is exact for polynomials of degree <= 2 and its error is O(dt^2) for smooth
signals. With only two samples the (exact for linear signals) first-order difference
is used for both; a single sample has derivative zero.

Second derivatives (:func:`velocity_acceleration`) apply the same scheme twice, so
they are exact for quadratics too, with an effective stencil of width ``2 dt``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["derivative", "velocity_acceleration"]


def _check_grid(t: np.ndarray, x: np.ndarray) -> None:
    if t.ndim != 1:
        raise ValueError(f"t must be 1-D, got shape {t.shape}")
    if x.ndim == 0 or x.shape[0] != t.shape[0]:
        raise ValueError(f"x must have {t.shape[0]} rows like t, got shape {x.shape}")
    if t.size > 1 and not np.all(np.diff(t) > 0.0):
        raise ValueError("t must be strictly increasing")


def derivative(t: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Time derivative of sampled values, second-order accurate.

    Args:
        t: sample times (N,) [s], strictly increasing, possibly non-uniform.
        x: samples (N, ...) [unit]; rows correspond to ``t``.

    Returns:
        dx/dt with the shape of ``x`` [unit/s].
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    _check_grid(t, x)
    n = t.shape[0]
    if n == 1:
        return np.zeros_like(x)
    if n == 2:
        slope = (x[1] - x[0]) / (t[1] - t[0])
        return np.stack([slope, slope])
    return np.gradient(x, t, axis=0, edge_order=2)


def velocity_acceleration(t: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """First and second time derivatives by applying :func:`derivative` twice.

    Args:
        t: sample times (N,) [s], strictly increasing.
        q: samples (N, ...) [unit], e.g. joint positions [rad].

    Returns:
        ``(qd, qdd)`` with the shape of ``q`` [unit/s], [unit/s^2].
    """
    qd = derivative(t, q)
    return qd, derivative(t, qd)

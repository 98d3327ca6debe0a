"""Shared test helpers for the mobile-manipulator and manipulability tests."""

import numpy as np

#: The arm start of paper 01 Sec. 5.3 [rad].
PAPER01_QA = np.deg2rad([0.0, -80.0, 110.0, -120.0, -90.0, 0.0])


def central_difference(f, q: np.ndarray, eps: float = 1e-6) -> np.ndarray:
    """(n, ...) stack of (f(q + eps e_i) - f(q - eps e_i)) / (2 eps)."""
    out = []
    for i in range(q.size):
        dq = np.zeros_like(q)
        dq[i] = eps
        out.append((f(q + dq) - f(q - dq)) / (2 * eps))
    return np.array(out)

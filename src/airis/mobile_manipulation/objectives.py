"""The manipulability objectives F of paper 01 (Sec. 3, Fig. 9) and their gradients ∇F.

``"mm"`` is the paper's Ω_MM = Ω̂_{p+a} Ω̂_a (Eq. 15, gradient Eq. 16); ``"arm"`` (Ω̂_a),
``"system"`` (Ω̂_{p+a}) and ``"linear"`` (0.5 Ω̂_{p+a} + 0.5 Ω̂_a) are the alternatives
Fig. 9 compares. Both controllers put the same ∇F into their self-motion term.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

Objective = Literal["mm", "arm", "system", "linear"]
OBJECTIVES: tuple[str, ...] = ("mm", "arm", "system", "linear")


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

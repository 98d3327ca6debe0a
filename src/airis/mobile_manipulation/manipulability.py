"""Yoshikawa manipulability and the mobile-manipulator measures of paper 01 (Sec. 4.1).

Implemented (Leoro & Hsiao, paper 01):

* Eq. 13: ``Ω = sqrt(det(J Jᵀ))`` (:func:`manipulability`), the product of the singular
  values of ``J``; it is exactly 0 when ``rank J < m`` (numerical rank, numpy's
  ``matrix_rank`` tolerance), so a singular configuration never gives NaN.
* Eq. 14 (:func:`manipulability_gradient`) with the ERRATA sign (the printed ``−½`` is a
  misprint, ``d√det A = ½ √det A tr(A⁻¹ dA)``)::

      ∂Ω/∂q_i = +½ Ω tr((JJᵀ)⁻¹ (∂J/∂q_i Jᵀ + J ∂J/∂q_iᵀ))

  evaluated in its equivalent singular-value form
  ``∂Ω/∂q_i = Σ_k (Π_{l≠k} σ_l) u_kᵀ ∂J/∂q_i v_k`` (``(JJᵀ)⁻¹ = U Σ⁻² Uᵀ``) from the
  one SVD that also gives Ω; no inverse is formed and it stays accurate close to a
  singularity (tested against the literal Eq. 14). At a singularity itself
  (``rank J < m``, Ω = 0) Ω has a kink and no gradient; the zero vector (a valid
  generalized gradient) is returned, never NaN.
* The three measures of the paper on a
  :class:`~airis.mobile_manipulation.mobile_manipulator.MobileManipulator`:
  ``Ω_a`` of the arm Jacobian ``J_a``, ``Ω_{p+a}`` of the reduced Jacobian ``J̄ = J S``
  (Eq. 5), and ``Ω_MM = Ω̂_{p+a} Ω̂_a`` (Eq. 15) with its gradient (Eq. 16), all
  gradients w.r.t. the generalized coordinates ``q`` (n,).
* The maxima ``Ω_{a,max}`` and ``Ω_{p+a,max}`` "over all possible configurations", which
  the paper does not give (ERRATA): :func:`maximum_manipulability` finds them by
  multi-start L-BFGS-B with the analytic gradient inside the joint limits.

``Ω_a`` and ``Ω_{p+a}`` do not depend on the platform pose ``(x_p, y_p, θ_p)``: a platform
translation does not change ``J``, and a platform rotation turns ``J_a`` not at all and
``J̄`` by a rotation, which leaves ``det(J̄ J̄ᵀ)`` unchanged. Their platform gradients are
therefore zero (ERRATA; a test), and the maxima are searched over the arm joints only.

Measured for :func:`~airis.mobile_manipulation.mobile_manipulator.itri_mobile_manipulator` (printed
``a_zpj = −0.049``, differential base, 16 starts): ``Ω_{a,max} = 0.119880`` at
``q_a2 = −0.602, q_a3 = 1.262, q_a5 = ±π/2`` (the closed-form UR5 ``|det J_a|`` agrees) and
``Ω_{p+a,max} = 2.53201`` with the arm stretched (``q_a2 = q_a3 = 0``, where ``Ω_a = 0``:
the paper's case for Ω_MM). ``Ω_{p+a,max}`` depends on the model: 2.61418 with
``a_zpj = +0.011``, 4.33664 for the omni base.

Example:
    >>> import numpy as np
    >>> manipulability(np.eye(6)), manipulability(np.zeros((6, 7)))
    (1.0, 0.0)
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import Literal, NamedTuple

import numpy as np
import scipy.linalg
import scipy.optimize
from numpy.typing import ArrayLike

from airis.errors import InputError
from airis.mobile_manipulation.mobile_manipulator import MobileManipulator

logger = logging.getLogger(__name__)

__all__ = [
    "ArmSystemMeasures",
    "Manipulabilities",
    "ManipulabilityMaximum",
    "MeasureSet",
    "ValueGradient",
    "arm_manipulability",
    "manipulabilities",
    "manipulability",
    "manipulability_gradient",
    "maximum_manipulability",
    "mm_manipulability",
    "system_manipulability",
]

Which = Literal["arm", "system"]


class ValueGradient(NamedTuple):
    """A measure and its gradient.

    Attributes:
        value: the measure Ω [unit of J^m].
        gradient: ∂Ω/∂q (n,).
    """

    value: float
    gradient: np.ndarray


class ArmSystemMeasures(NamedTuple):
    """``(Ω_a, Ω_{p+a}, ∇_q Ω_a, ∇_q Ω_{p+a})`` at one configuration.

    Attributes:
        omega_a: arm manipulability Ω_a.
        omega_pa: whole-system manipulability Ω_{p+a}.
        grad_a: ∇_q Ω_a (n,).
        grad_pa: ∇_q Ω_{p+a} (n,).
    """

    omega_a: float
    omega_pa: float
    grad_a: np.ndarray
    grad_pa: np.ndarray


class Manipulabilities(NamedTuple):
    """The three measures of paper 01 and their gradients w.r.t. ``q``.

    Attributes:
        omega_a: Ω_a (arm Jacobian J_a).
        omega_pa: Ω_{p+a} (reduced Jacobian J̄).
        omega_mm: Ω_MM = Ω̂_{p+a} Ω̂_a (Eq. 15) [-].
        grad_a: ∇_q Ω_a (n,).
        grad_pa: ∇_q Ω_{p+a} (n,).
        grad_mm: ∇_q Ω_MM (n,) (Eq. 16).
    """

    omega_a: float
    omega_pa: float
    omega_mm: float
    grad_a: np.ndarray
    grad_pa: np.ndarray
    grad_mm: np.ndarray


class ManipulabilityMaximum(NamedTuple):
    """Result of :func:`maximum_manipulability`.

    Attributes:
        value: the largest Ω found.
        q: a configuration (n,) where it is reached (platform at the origin).
    """

    value: float
    q: np.ndarray


# ----- Yoshikawa measure (Eqs. 13-14) -------------------------------------------------------
def _matrix(name: str, j: ArrayLike) -> np.ndarray:
    a = np.asarray(j, dtype=float)
    if a.ndim != 2 or a.size == 0:
        raise InputError(f"{name} must be a non-empty 2-d matrix, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise InputError(f"{name} must be finite")
    return a


def _singular_values(j: np.ndarray) -> np.ndarray:
    """Singular values of ``J`` (m,) with numerically zero ones set to exactly 0.

    ``m > k`` (fewer columns than rows) pads with zeros: ``rank J < m``.
    """
    m, k = j.shape
    s = np.linalg.svd(j, compute_uv=False)
    tol = (s[0] if s.size else 0.0) * max(m, k) * np.finfo(float).eps
    s = np.where(s > tol, s, 0.0)
    return np.concatenate([s, np.zeros(max(m - k, 0))])


def manipulability(J: ArrayLike) -> float:
    """Yoshikawa's measure ``Ω = sqrt(det(J Jᵀ))`` (Eq. 13).

    Computed as the product of the singular values of ``J`` (equal in exact arithmetic,
    better conditioned); 0.0 when ``rank J < m``.

    Args:
        J: Jacobian (m, k).

    Returns:
        Ω ≥ 0.

    Raises:
        InputError: ``J`` is not a finite 2-d matrix.
    """
    j = _matrix("J", J)
    return float(np.prod(_singular_values(j)))


def manipulability_gradient(J: ArrayLike, dJ: ArrayLike) -> np.ndarray:
    """Gradient of Ω from the Jacobian derivatives (Eq. 14, ERRATA sign).

    ``∂Ω/∂q_i = +½ Ω tr((JJᵀ)⁻¹(∂J_i Jᵀ + J ∂J_iᵀ))``, evaluated through one SVD
    ``J = U Σ Vᵀ`` in its equivalent form ``Σ_k (Π_{l≠k} σ_l) u_kᵀ ∂J_i v_k`` (since
    ``(JJᵀ)⁻¹ = U Σ⁻² Uᵀ``), which stays accurate close to a singularity. Where
    ``rank J < m`` (Ω = 0, see :func:`manipulability`) Ω is not differentiable and zeros
    are returned.

    Args:
        J: Jacobian (m, k).
        dJ: its derivatives (n, m, k), ``dJ[i] = ∂J/∂q_i``.

    Returns:
        ∂Ω/∂q (n,).

    Raises:
        InputError: non-finite input or mismatched shapes.
    """
    return manipulability_and_gradient(J, dJ)[1]


def manipulability_and_gradient(J: ArrayLike, dJ: ArrayLike) -> tuple[float, np.ndarray]:
    """``(Ω, ∂Ω/∂q)`` from one SVD: :func:`manipulability` and
    :func:`manipulability_gradient` without computing the decomposition twice."""
    j = _matrix("J", J)
    d = np.asarray(dJ, dtype=float)
    m, k = j.shape
    if d.ndim != 3 or d.shape[1:] != (m, k):
        raise InputError(f"dJ must have shape (n, {m}, {k}), got {d.shape}")
    if not np.all(np.isfinite(d)):
        raise InputError("dJ must be finite")
    if m > k:
        return 0.0, np.zeros(d.shape[0])  # rank J < m
    u, s, vt = np.linalg.svd(j, full_matrices=False)
    if s[-1] <= s[0] * max(m, k) * np.finfo(float).eps:
        return 0.0, np.zeros(d.shape[0])  # rank J < m: a kink of Ω, no gradient
    # ∂σ_k = u_kᵀ ∂J_i v_k: the diagonals of Uᵀ ∂J_i V (n, m)
    dsigma = np.diagonal(u.T @ d @ vt.T, axis1=1, axis2=2)
    omega = float(np.prod(s))
    return omega, dsigma @ (omega / s)  # Π_{l≠k} σ_l = Ω/σ_k (σ_k > 0); Eq. 14, ERRATA +½


# ----- the measures of paper 01 on a mobile manipulator ----------------------------------
def _check_robot(robot: object) -> MobileManipulator:
    if not isinstance(robot, MobileManipulator):
        raise InputError(f"expected a MobileManipulator, got {type(robot).__name__}")
    return robot


def arm_manipulability(robot: MobileManipulator, q: ArrayLike) -> ValueGradient:
    """Ω_a and ∇_q Ω_a (n,): Eq. 13/14 on the arm Jacobian ``J_a`` (paper 01 Sec. 5)."""
    robot = _check_robot(robot)
    return ValueGradient(
        *manipulability_and_gradient(robot.arm_jacobian(q), robot.arm_jacobian_derivatives(q))
    )


def system_manipulability(robot: MobileManipulator, q: ArrayLike) -> ValueGradient:
    """Ω_{p+a} and ∇_q Ω_{p+a} (n,): Eq. 13/14 on the reduced Jacobian ``J̄ = J S``."""
    robot = _check_robot(robot)
    jb, djb = robot.reduced_jacobian(q), robot.reduced_jacobian_derivatives(q)
    return ValueGradient(*manipulability_and_gradient(jb, djb))


def manipulabilities(robot: MobileManipulator, q: ArrayLike) -> ArmSystemMeasures:
    """``(Ω_a, Ω_{p+a}, ∇_q Ω_a, ∇_q Ω_{p+a})`` at ``q`` (the planner's measure callback).

    Same values as :func:`arm_manipulability` and :func:`system_manipulability`, from one
    shared Jacobian and Hessian.
    """
    k = _check_robot(robot).differential_kinematics(q)
    om_a, g_a = manipulability_and_gradient(k.J_a, k.dJ_a)
    om_pa, g_pa = manipulability_and_gradient(k.J_bar, k.dJ_bar)
    return ArmSystemMeasures(om_a, om_pa, g_a, g_pa)


def _positive(name: str, value: float) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be a number, got {value!r}") from exc
    if not (math.isfinite(x) and x > 0.0):
        raise InputError(f"{name} must be finite and > 0, got {x}")
    return x


def mm_manipulability(
    robot: MobileManipulator, q: ArrayLike, omega_a_max: float, omega_pa_max: float
) -> Manipulabilities:
    """All three measures at ``q``: Ω_a, Ω_{p+a}, Ω_MM (Eq. 15) and gradients (Eq. 16).

    Args:
        robot: the mobile manipulator.
        q: configuration (n,) [m, rad].
        omega_a_max: Ω_{a,max}, the normalizer of Ω_a (see :func:`maximum_manipulability`).
        omega_pa_max: Ω_{p+a,max}, the normalizer of Ω_{p+a}.

    Raises:
        InputError: a maximum that is not finite and positive, or a bad ``q``.
    """
    a_max = _positive("omega_a_max", omega_a_max)
    pa_max = _positive("omega_pa_max", omega_pa_max)
    om_a, om_pa, g_a, g_pa = manipulabilities(robot, q)
    scale = 1.0 / (pa_max * a_max)
    return Manipulabilities(
        omega_a=om_a,
        omega_pa=om_pa,
        omega_mm=om_pa * om_a * scale,  # Eq. 15
        grad_a=g_a,
        grad_pa=g_pa,
        grad_mm=scale * (om_a * g_pa + om_pa * g_a),  # Eq. 16
    )


@dataclass(frozen=True, eq=False)
class MeasureSet:
    """The paper's three measures on one robot, with their normalizers.

    Attributes:
        robot: the mobile manipulator.
        omega_a_max: Ω_{a,max} (> 0).
        omega_pa_max: Ω_{p+a,max} (> 0).

    Raises:
        InputError: ``robot`` is not a MobileManipulator or a maximum is not positive.
    """

    robot: MobileManipulator
    omega_a_max: float
    omega_pa_max: float

    def __post_init__(self) -> None:
        _check_robot(self.robot)
        object.__setattr__(self, "omega_a_max", _positive("omega_a_max", self.omega_a_max))
        object.__setattr__(self, "omega_pa_max", _positive("omega_pa_max", self.omega_pa_max))

    @classmethod
    def from_optimization(
        cls, robot: MobileManipulator, *, seed: int = 0, restarts: int = 16
    ) -> MeasureSet:
        """Normalizers from :func:`maximum_manipulability` (same ``seed``/``restarts``)."""
        arm = maximum_manipulability(robot, "arm", seed=seed, restarts=restarts)
        system = maximum_manipulability(robot, "system", seed=seed, restarts=restarts)
        return cls(robot, arm.value, system.value)

    def __call__(self, q: ArrayLike) -> Manipulabilities:
        """All measures and gradients at ``q`` (see :func:`mm_manipulability`)."""
        return mm_manipulability(self.robot, q, self.omega_a_max, self.omega_pa_max)

    def omega_mm(self, q: ArrayLike) -> ValueGradient:
        """Ω_MM (Eq. 15) and ∇_q Ω_MM (Eq. 16) at ``q``."""
        r = self(q)
        return ValueGradient(r.omega_mm, r.grad_mm)


# ----- maxima by optimization -------------------------------------------------------------
def maximum_manipulability(
    robot: MobileManipulator,
    which: Which,
    *,
    seed: int = 0,
    restarts: int = 16,
) -> ManipulabilityMaximum:
    """Largest Ω_a (``"arm"``) or Ω_{p+a} (``"system"``) within the joint limits.

    Paper 01 normalizes by the maxima "over all possible configurations" without giving
    them (ERRATA). Both measures are independent of ``(x_p, y_p, θ_p)`` (module doc), so
    the platform is held at the origin and the arm coordinates ``q[3:]`` are optimized:
    L-BFGS-B on ``−Ω`` with the analytic gradient (Eq. 14), inside the position limits,
    from ``restarts`` uniform random starts (``np.random.default_rng(seed)``; unbounded
    joints are started in [−π, π]); the best local maximum is returned. The result is
    deterministic for a given seed and a lower bound of the true maximum (for the ITRI
    robot, 16 starts found the same maximum for 20 seeds out of 20).

    Args:
        robot: the mobile manipulator.
        which: ``"arm"`` (Ω_a) or ``"system"`` (Ω_{p+a}).
        seed: seed of the random starts.
        restarts: number of random starts (≥ 1).

    Returns:
        The best value and a configuration (n,) reaching it.

    Raises:
        InputError: unknown ``which`` or ``restarts < 1``.
    """
    robot = _check_robot(robot)
    measures = {"arm": arm_manipulability, "system": system_manipulability}
    if which not in measures:
        raise InputError(f"which must be 'arm' or 'system', got {which!r}")
    if not isinstance(restarts, int) or restarts < 1:
        raise InputError(f"restarts must be an integer >= 1, got {restarts!r}")
    measure = measures[which]
    lo, hi = robot.lower[3:], robot.upper[3:]
    bounds = [
        (float(a) if math.isfinite(a) else None, float(b) if math.isfinite(b) else None)
        for a, b in zip(lo, hi, strict=True)
    ]
    lo_s = np.where(np.isfinite(lo), lo, np.where(np.isfinite(hi), hi - 2 * math.pi, -math.pi))
    hi_s = np.where(np.isfinite(hi), hi, lo_s + 2 * math.pi)
    rng = np.random.default_rng(seed)
    starts = rng.uniform(lo_s, hi_s, (restarts, lo.size))

    def full(x: np.ndarray) -> np.ndarray:
        return np.concatenate([np.zeros(3), x])

    scale = max(max(measure(robot, full(x)).value for x in starts), 1e-300)

    def objective(x: np.ndarray) -> tuple[float, np.ndarray]:
        value, grad = measure(robot, full(x))
        return -value / scale, -grad[3:] / scale

    best_value, best_q = -math.inf, full(starts[0])
    for x0 in starts:
        res = scipy.optimize.minimize(
            objective,
            x0,
            jac=True,
            method="L-BFGS-B",
            bounds=bounds,
            options={"maxiter": 1000, "ftol": 1e-15, "gtol": 1e-10},
        )
        x = np.clip(res.x, lo, hi)
        value = measure(robot, full(x)).value
        if value > best_value:
            best_value, best_q = value, full(x)
    logger.debug("max Ω (%s) = %.6g from %d starts", which, best_value, len(starts))
    return ManipulabilityMaximum(float(best_value), best_q)

"""CHARMIE's reactive navigation: the heading and speed dynamical systems of paper 03
(Ribeiro et al., Sec. 2.2.3 "Navigation", Eqs. 1–5; after Bicho & Schöner [48, 49]).

The behavioural variable is φ, the world-frame **direction of travel** [rad]; CHARMIE's
base is omnidirectional, so its yaw is steered apart (:func:`yaw_rate`). Each obstacle i,
seen from the robot's centre in direction ψ_i at distance d_i, is a repeller, the target
(direction ψ_tar) an attractor::

    f_obs,i(φ) = λ_i · (φ − ψ_i) · exp[−(φ − ψ_i)² / (2 σ_i²)]               # Eq. 1
    σ_i = arctan[tan(Δθ/2) + R / (R + d_i)]   (sigma="team", default)       # Eq. 2
    σ_i = arctan[tan(Δθ/2) + R / d_i]         (sigma="printed")             # Eq. 2
    λ_i = β1 · exp(−d_i / β2)                                               # Eq. 3
    f_tar(φ) = −λ_tar · sin(φ − ψ_tar)                                      # Eq. 4
    dφ/dt = Σ_i f_obs,i(φ) + f_tar(φ)                                       # Eq. 5

Angle differences φ − ψ are wrapped to [−π, π). ERRATA 03: the paper prints R/d_i in
Eq. 2, the team's code uses R/(R + d_i) (bounded as d_i → 0); both are offered, the
team's is the default. R is the robot radius, 0.27 m: half the octagon's 0.54 m across
corners (Sec. 2.1.1, "a regular octagonal shape with a 54 cm diameter").

**Obstacles (our reading).** Only obstacles within ``obstacle_range`` (1.50 m, Sec. 2.2.3)
act. Lidar points (K, 2) are binned, as in Bicho's sonar ring, into angular sectors of
width Δθ around the robot; the nearest point of each sector is one repeller, so Δθ is the
angle each virtual sensor covers and the total repulsion does not grow with the beam
density. Discs (K, 3) rows (x, y, radius), e.g. clusters or people, are one repeller each
at their centre's direction, d_i the distance to their rim (≥ 0), with Δθ_i =
max(Δθ, 2·arcsin(radius / centre distance)), the angle the disc occupies: a bigger
obstacle repels more widely (Fig. 11).

**Speed (ours: the paper shows a speed attractor in Fig. 11 but prints no equation)**::

    dv/dt = −c_v · (v − v_des(d_obs, d_goal))
    v_des = v_max · min(1, d_goal / d_slow) · clip((d_obs − d_safe) / (d_free − d_safe), 0, 1)

with d_goal the distance to the target and d_obs the distance of the nearest repeller
within ``speed_cone`` of the new heading (∞ when there is none).

**Integration (ours).** One :meth:`DSController.step` of length dt: (1) the heading by
the linearly implicit (Rosenbrock) Euler rule Δφ = dt·F / (1 + dt·max(0, −F′)), F = dφ/dt
(Eq. 5) and F′ its analytic derivative at φ_n, implicit only in the stable part (near a
stable fixed point the error relaxes as e/(1 + dt·|F′|): no overshoot and no instability
whatever dt, where explicit Euler oscillates beyond dt·|F′| > 1), Δφ clipped to
±``max_heading_rate``·dt; (2) the speed exactly for v_des held over the step,
v ← v_des + (v − v_des)·exp(−c_v·dt), with v_des at the new heading; (3) the position
semi-implicitly with the new φ and v, (x, y) ← (x, y) + dt·v·(cos φ, sin φ).

Defaults (the paper gives no values; ours, chosen so that one lidar point 0.8 m straight
ahead (λ_i = 2.0 s⁻¹) or a 0.35 m wide obstacle at 1 m destabilises the target attractor,
while walls beside the robot barely bend the heading): β1 = 10 s⁻¹,
β2 = 0.5 m, λ_tar = 1.5 s⁻¹, Δθ = 10°, v_max = 0.5 m/s, c_v = 2 s⁻¹, d_slow = 0.6 m,
d_safe = 0.35 m, d_free = 1.0 m, speed cone ±60°, yaw gain 2 s⁻¹ up to 1.5 rad/s.

Example:
    >>> ctrl = DSController()
    >>> out = ctrl.step([0.0, 0.0, 0.0, 0.0], np.zeros((0, 2)), [2.0, 2.0], 0.1)
    >>> round(out.heading_rate, 4), round(out.desired_speed, 2)
    (1.0607, 0.5)
    >>> lam, psi = 5.0, 0.0
    >>> f, df = obstacle_force(0.1, psi, lam, 0.3)  # a repeller pushes φ away from ψ
    >>> bool(f > 0), bool(df > 0)
    (True, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from airis.core.checks import require_choice, require_finite
from airis.errors import InputError

__all__ = [
    "ROBOT_RADIUS",
    "SIGMA_MODES",
    "DSController",
    "DSParams",
    "DSStep",
    "Repellers",
    "desired_speed",
    "heading_rate",
    "obstacle_force",
    "repulsion_strength",
    "repulsion_width",
    "target_force",
    "wrap_angle",
    "yaw_rate",
]

#: CHARMIE's radius: half the octagon's 0.54 m across corners (Sec. 2.1.1) [m].
ROBOT_RADIUS: float = 0.27
#: Eq. 2 variants (ERRATA 03): the team's R/(R + d_i) and the printed R/d_i.
SIGMA_MODES = ("team", "printed")
_TINY = 1e-9


@dataclass(frozen=True)
class DSParams:
    """Parameters of the heading (Eqs. 1–5) and speed (ours) dynamics.

    Attributes:
        beta1: β1, the largest repulsion strength (Eq. 3) [1/s].
        beta2: β2, the decay length of the repulsion with distance (Eq. 3) [m].
        lambda_tar: λ_tar, the target attraction strength (Eq. 4) [1/s].
        delta_theta: Δθ, the angle one virtual sensor (sector) occupies (Eq. 2) [rad].
        robot_radius: R_robot (Eq. 2) [m].
        sigma: Eq. 2 variant, "team" (R/(R + d), default) or "printed" (R/d).
        obstacle_range: only obstacles within this distance act (1.50 m, Sec. 2.2.3) [m].
        bin_sectors: bin point obstacles into Δθ sectors, nearest point per sector.
        max_heading_rate: bound on |Δφ| / dt in one step [rad/s].
        c_v: relaxation rate of the speed attractor [1/s].
        v_max: cruise speed [m/s].
        d_slow: distance to the goal below which v_des falls linearly to 0 [m].
        d_safe: obstacle distance (from the robot's centre) at which v_des is 0 [m].
        d_free: obstacle distance from which v_des is not reduced [m].
        speed_cone: half-angle about the heading in which obstacles slow the robot [rad].
        yaw_gain: proportional gain of :func:`yaw_rate` [1/s].
        yaw_rate_max: bound on the yaw rate [rad/s].
    """

    beta1: float = 10.0
    beta2: float = 0.5
    lambda_tar: float = 1.5
    delta_theta: float = math.radians(10.0)
    robot_radius: float = ROBOT_RADIUS
    sigma: Literal["team", "printed"] = "team"
    obstacle_range: float = 1.5
    bin_sectors: bool = True
    max_heading_rate: float = 3.0
    c_v: float = 2.0
    v_max: float = 0.5
    d_slow: float = 0.6
    d_safe: float = 0.35
    d_free: float = 1.0
    speed_cone: float = math.radians(60.0)
    yaw_gain: float = 2.0
    yaw_rate_max: float = 1.5

    def __post_init__(self) -> None:
        require_finite("beta1", self.beta1, lo=0.0)
        require_finite("beta2", self.beta2, lo=0.0, lo_open=True)
        require_finite("lambda_tar", self.lambda_tar, lo=0.0, lo_open=True)
        require_finite("delta_theta", self.delta_theta, lo=0.0, hi=math.pi, lo_open=True)
        require_finite("robot_radius", self.robot_radius, lo=0.0, lo_open=True)
        require_choice("sigma", self.sigma, SIGMA_MODES)
        require_finite("obstacle_range", self.obstacle_range, lo=0.0, lo_open=True)
        if not isinstance(self.bin_sectors, bool):
            raise InputError(
                f"must be true or false, got {self.bin_sectors!r}", param="bin_sectors"
            )
        require_finite("max_heading_rate", self.max_heading_rate, lo=0.0, lo_open=True)
        require_finite("c_v", self.c_v, lo=0.0, lo_open=True)
        require_finite("v_max", self.v_max, lo=0.0, lo_open=True)
        require_finite("d_slow", self.d_slow, lo=0.0, lo_open=True)
        require_finite("d_safe", self.d_safe, lo=0.0)
        require_finite("d_free", self.d_free, lo=self.d_safe, lo_open=True)
        require_finite("speed_cone", self.speed_cone, lo=0.0, hi=math.pi)
        require_finite("yaw_gain", self.yaw_gain, lo=0.0, lo_open=True)
        require_finite("yaw_rate_max", self.yaw_rate_max, lo=0.0, lo_open=True)


class Repellers(NamedTuple):
    """The obstacles acting on the heading, one entry per repeller.

    Attributes:
        psi: ψ_i, world-frame directions from the robot's centre [rad].
        distance: d_i, distances from the robot's centre (to a disc's rim) [m].
        width: Δθ_i, the angle each occupies [rad].
        sigma: σ_i (Eq. 2) [rad].
        strength: λ_i (Eq. 3) [1/s].
    """

    psi: np.ndarray
    distance: np.ndarray
    width: np.ndarray
    sigma: np.ndarray
    strength: np.ndarray


class DSStep(NamedTuple):
    """One controller step.

    Attributes:
        state: the new (x, y, φ, v) [m, m, rad, m/s].
        heading_rate: dφ/dt of Eq. 5 at the old state [rad/s].
        desired_speed: v_des the speed relaxed to [m/s].
        obstacle_distance: d_obs, the nearest repeller in the speed cone (∞: none) [m].
        repellers: the obstacles that acted.
    """

    state: np.ndarray
    heading_rate: float
    desired_speed: float
    obstacle_distance: float
    repellers: Repellers


def wrap_angle(a: ArrayLike) -> np.ndarray | float:
    """Angles wrapped to [−π, π) [rad]."""
    out = np.mod(np.asarray(a, float) + math.pi, 2.0 * math.pi) - math.pi
    return float(out) if out.ndim == 0 else out


def repulsion_width(
    distance: ArrayLike,
    delta_theta: ArrayLike,
    robot_radius: float = ROBOT_RADIUS,
    mode: str = "team",
) -> np.ndarray:
    """σ_i of Eq. 2 [rad] (``mode`` "team": R/(R + d), "printed": R/d; ERRATA 03).

    Args:
        distance: d_i [m] (≥ 0; the printed form is π/2 at 0).
        delta_theta: Δθ [rad].
        robot_radius: R [m].
        mode: "team" or "printed".
    """
    require_choice("sigma", mode, SIGMA_MODES)
    d = np.maximum(np.asarray(distance, float), 0.0)
    r = float(robot_radius)
    ratio = r / (r + d) if mode == "team" else r / np.maximum(d, _TINY)
    return np.arctan(np.tan(0.5 * np.asarray(delta_theta, float)) + ratio)  # Eq. 2


def repulsion_strength(distance: ArrayLike, beta1: float, beta2: float) -> np.ndarray:
    """λ_i = β1·exp(−d_i/β2) of Eq. 3 [1/s]."""
    return beta1 * np.exp(-np.asarray(distance, float) / beta2)  # Eq. 3


def obstacle_force(
    phi: ArrayLike, psi: ArrayLike, strength: ArrayLike, sigma: ArrayLike
) -> tuple[np.ndarray, np.ndarray]:
    """One repeller's contribution f_obs,i(φ) of Eq. 1 and its derivative ∂f/∂φ.

    Args:
        phi: φ [rad]. psi: ψ_i [rad]. strength: λ_i [1/s]. sigma: σ_i [rad].

    Returns:
        (f [rad/s], ∂f/∂φ [1/s]), broadcast over the inputs; u = wrap(φ − ψ_i),
        ∂f/∂φ = λ_i·exp(−u²/2σ²)·(1 − u²/σ²).
    """
    u = np.asarray(wrap_angle(np.asarray(phi, float) - np.asarray(psi, float)))
    s2 = np.asarray(sigma, float) ** 2
    g = np.asarray(strength, float) * np.exp(-(u * u) / (2.0 * s2))
    return u * g, g * (1.0 - u * u / s2)  # Eq. 1


def target_force(phi: float, psi_tar: float, lambda_tar: float) -> tuple[float, float]:
    """f_tar(φ) = −λ_tar·sin(φ − ψ_tar) of Eq. 4 and ∂f_tar/∂φ = −λ_tar·cos(φ − ψ_tar)."""
    e = phi - psi_tar
    return -lambda_tar * math.sin(e), -lambda_tar * math.cos(e)  # Eq. 4


def heading_rate(
    phi: float, repellers: Repellers, psi_tar: float, lambda_tar: float
) -> tuple[float, float]:
    """dφ/dt of Eq. 5 and its derivative with respect to φ.

    Args:
        phi: the heading φ [rad].
        repellers: the obstacles (:meth:`DSController.repellers`).
        psi_tar: the target direction [rad].
        lambda_tar: λ_tar [1/s].

    Returns:
        (dφ/dt [rad/s], ∂(dφ/dt)/∂φ [1/s]).
    """
    f, df = target_force(phi, psi_tar, lambda_tar)
    if repellers.psi.size:
        fo, dfo = obstacle_force(phi, repellers.psi, repellers.strength, repellers.sigma)
        f += float(fo.sum())  # Eq. 5
        df += float(dfo.sum())
    return f, df


def desired_speed(d_obs: float, d_goal: float, params: DSParams) -> float:
    """v_des(d_obs, d_goal) of the speed attractor (ours, module docstring) [m/s]."""
    goal = min(1.0, d_goal / params.d_slow)
    clear = (d_obs - params.d_safe) / (params.d_free - params.d_safe)
    return params.v_max * goal * min(1.0, max(0.0, clear))


def yaw_rate(yaw: float, desired: float, params: DSParams | None = None) -> float:
    """The base's yaw rate toward ``desired``: yaw_gain · wrap(desired − yaw), bounded by
    ±yaw_rate_max [rad/s] (the omni base steers its yaw apart from φ)."""
    p = DSParams() if params is None else params
    w = p.yaw_gain * wrap_angle(float(desired) - float(yaw))
    return max(-p.yaw_rate_max, min(p.yaw_rate_max, w))


def _obstacles(obstacles: ArrayLike) -> np.ndarray:
    a = np.asarray(obstacles, float)
    if a.size == 0:
        return np.zeros((0, 2))
    if a.ndim != 2 or a.shape[1] not in (2, 3):
        raise InputError(
            f"must be (K, 2) points or (K, 3) discs x, y, radius, got shape {a.shape}",
            param="obstacles",
        )
    if not np.isfinite(a).all() or (a.shape[1] == 3 and (a[:, 2] < 0).any()):
        raise InputError("must be finite with radius >= 0 [m]", param="obstacles")
    return a


@dataclass(frozen=True)
class DSController:
    """The reactive navigation controller of Eqs. 1–5 with our speed attractor.

    Attributes:
        params: the :class:`DSParams`.
    """

    params: DSParams = DSParams()

    def __post_init__(self) -> None:
        if not isinstance(self.params, DSParams):
            raise TypeError(f"params must be DSParams, got {type(self.params).__name__}")

    def repellers(self, xy: ArrayLike, obstacles: ArrayLike) -> Repellers:
        """The repellers acting at the robot position ``xy`` [m].

        Args:
            xy: robot centre (x, y) in the world frame [m].
            obstacles: (K, 2) world points (lidar hits) or (K, 3) discs x, y, radius [m].

        Returns:
            The :class:`Repellers` within ``obstacle_range`` (module docstring).
        """
        p = self.params
        obs = _obstacles(obstacles)
        x, y = (float(v) for v in np.asarray(xy, float).reshape(2))
        rel = obs[:, :2] - (x, y)
        centre = np.hypot(rel[:, 0], rel[:, 1])
        psi = np.arctan2(rel[:, 1], rel[:, 0])
        if obs.shape[1] == 3:
            radius = obs[:, 2]
            d = np.maximum(centre - radius, 0.0)
            half = np.arcsin(np.clip(radius / np.maximum(centre, _TINY), 0.0, 1.0))
            width = np.maximum(p.delta_theta, 2.0 * half)
            keep = d <= p.obstacle_range
            psi, d, width = psi[keep], d[keep], width[keep]
        else:
            keep = centre <= p.obstacle_range
            psi, d = psi[keep], centre[keep]
            if p.bin_sectors and d.size:
                n = max(1, math.ceil(2.0 * math.pi / p.delta_theta - 1e-9))
                sector = np.minimum((psi + math.pi) // p.delta_theta, n - 1).astype(np.int64)
                order = np.lexsort((d, sector))
                first = np.r_[True, sector[order][1:] != sector[order][:-1]]
                idx = order[first]
                psi, d = psi[idx], d[idx]
            width = np.full(d.shape, p.delta_theta)
        sigma = repulsion_width(d, width, p.robot_radius, p.sigma)  # Eq. 2
        strength = repulsion_strength(d, p.beta1, p.beta2)  # Eq. 3
        return Repellers(psi, d, width, sigma, strength)

    def obstacle_distance(self, phi: float, repellers: Repellers) -> float:
        """d_obs: the nearest repeller whose direction (widened by half its Δθ_i for a
        disc) lies within ``speed_cone`` of ``phi`` [m] (∞ when none)."""
        if not repellers.psi.size:
            return math.inf
        off = np.abs(np.asarray(wrap_angle(phi - repellers.psi)))
        extra = np.where(repellers.width > self.params.delta_theta, 0.5 * repellers.width, 0.0)
        ahead = off <= self.params.speed_cone + extra
        return float(repellers.distance[ahead].min()) if ahead.any() else math.inf

    def step(self, state: ArrayLike, obstacles: ArrayLike, target: ArrayLike, dt: float) -> DSStep:
        """Advance (x, y, φ, v) by ``dt`` (integration rule: module docstring).

        Args:
            state: (x, y, φ, v) [m, m, rad, m/s]; φ the direction of travel.
            obstacles: (K, 2) world points or (K, 3) discs [m] (may be empty).
            target: the target (x, y) in the world frame [m].
            dt: step [s] (> 0).

        Returns:
            A :class:`DSStep`.
        """
        p = self.params
        s = np.asarray(state, float)
        if s.shape != (4,) or not np.isfinite(s).all():
            raise InputError(f"must be 4 finite values x, y, phi, v, got {s.shape}", param="state")
        tgt = np.asarray(target, float)
        if tgt.shape != (2,) or not np.isfinite(tgt).all():
            raise InputError(f"must be 2 finite values x, y, got {tgt.shape}", param="target")
        dt = require_finite("dt", dt, lo=0.0, lo_open=True)
        x, y, phi, v = (float(c) for c in s)
        rep = self.repellers((x, y), obstacles)
        to_goal = tgt - (x, y)
        d_goal = float(np.hypot(*to_goal))
        psi_tar = math.atan2(to_goal[1], to_goal[0]) if d_goal > 0.0 else phi
        f, df = heading_rate(phi, rep, psi_tar, p.lambda_tar)  # Eq. 5
        dphi = dt * f / (1.0 + dt * max(0.0, -df))  # linearly implicit Euler
        bound = p.max_heading_rate * dt
        phi_new = float(wrap_angle(phi + min(bound, max(-bound, dphi))))
        d_obs = self.obstacle_distance(phi_new, rep)
        v_des = desired_speed(d_obs, d_goal, p)
        v_new = v_des + (v - v_des) * math.exp(-p.c_v * dt)  # exact for constant v_des
        x_new = x + dt * v_new * math.cos(phi_new)
        y_new = y + dt * v_new * math.sin(phi_new)
        return DSStep(np.array([x_new, y_new, phi_new, v_new]), f, v_des, d_obs, rep)

"""Fig. 11 of paper 03 (Ribeiro et al., Sec. 2.2.3) recomputed: the heading field of
Eqs. 1–5 and the speed attractor for two obstacle scenes, with both σ_i of Eq. 2.

The paper shows two screenshots: (a) three obstacles inside the 1.50 m security circle,
(b) another arrangement; each with the lidar scan, the repellers (middle graph), the
attractor, the sum of repellers and the resulting field dφ/dt over φ (top), and the speed
attractor (bottom). It gives no coordinates, so the two scenes are ours (reconstructions):

* ``a``: three round obstacles (0.30, 0.20 and 0.25 m radius) ahead-left, ahead-right and
  to the left, inside 1.50 m, target straight ahead 4 m away;
* ``b``: a 1.6 m wall segment across the way at 1.0 m and a pillar to the right, target
  beyond the wall.

Each scene is cast with the URG-04LX (:mod:`airis.core.lidar2d`, exact ranges) from the
robot at the origin, heading +x; the hit points go through the virtual obstacle map
(:func:`~airis.service_robot.obstacles.update_obstacle_map`): compact clusters act as
discs (their size widens the repeller, Fig. 11's "distance and size"), the wall's points
as point repellers, as the navigator does. Over φ ∈ [−π, π) we evaluate f_tar (Eq. 4),
Σ f_obs,i (Eqs. 1–3) and dφ/dt (Eq. 5); the **stable headings** are the zero crossings of
dφ/dt with negative slope, and the chosen heading is the attractor the robot's current
heading (0) relaxes to. The speed panel is dv/dt = −c_v (v − v_des) over v ∈ [0, v_max].

Example:
    >>> s = scene_field("a")
    >>> len(s.obstacles) >= 3, s.sigma
    (True, 'team')
    >>> bool(abs(s.chosen_heading) > 0.05)  # the obstacles ahead push the heading aside
    True
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from airis.core.checks import require_choice, require_int
from airis.core.lidar2d import LidarModel, cast, scan_points
from airis.core.occupancy_grid import grid_from_rectangles
from airis.service_robot.dynamical_system import (
    SIGMA_MODES,
    DSController,
    DSParams,
    Repellers,
    obstacle_force,
    target_force,
    wrap_angle,
)
from airis.service_robot.obstacles import update_obstacle_map

__all__ = ["SCENES", "SceneField", "scene_field", "stable_headings"]

#: the two scenes of Fig. 11 (ours: the paper gives no coordinates)
SCENES: tuple[str, ...] = ("a", "b")

#: scene → (discs (x, y, r) [m], wall rectangles (x0, y0, x1, y1) [m], target (x, y) [m])
_SCENES = {
    "a": (
        [(1.0, 0.35, 0.30), (1.1, -0.45, 0.20), (0.2, 1.0, 0.25)],
        [],
        (4.0, 0.0),
    ),
    "b": (
        [(0.6, -0.9, 0.15)],
        [(1.0, -0.5, 1.1, 1.1)],
        (3.5, 0.3),
    ),
}


class SceneField(NamedTuple):
    """One Fig. 11 panel set.

    Attributes:
        scene: ``a`` or ``b``.
        sigma: Eq. 2's variant.
        scan_xy: (K, 2) the lidar hit points in the robot frame [m].
        obstacles: the repellers' obstacles: (K, 2) points and (K, 3) discs stacked as
            rows (x, y, radius), radius 0 for a point [m].
        repellers: the :class:`~airis.service_robot.dynamical_system.Repellers`.
        phi: (M,) the heading grid [rad].
        attractor: f_tar over ``phi`` (Eq. 4) [rad/s].
        repulsion: Σ f_obs,i over ``phi`` (Eqs. 1–3) [rad/s].
        each: (n, M) every repeller's f_obs,i [rad/s].
        field: dφ/dt over ``phi`` (Eq. 5) [rad/s].
        stable: the stable headings [rad].
        chosen_heading: the attractor the current heading 0 relaxes to [rad].
        psi_target: the target's direction [rad].
        speed: (L,) the speed grid [m/s].
        speed_rate: dv/dt over ``speed`` [m/s²].
        v_des: the desired speed at the chosen heading [m/s].
    """

    scene: str
    sigma: str
    scan_xy: np.ndarray
    obstacles: np.ndarray
    repellers: Repellers
    phi: np.ndarray
    attractor: np.ndarray
    repulsion: np.ndarray
    each: np.ndarray
    field: np.ndarray
    stable: np.ndarray
    chosen_heading: float
    psi_target: float
    speed: np.ndarray
    speed_rate: np.ndarray
    v_des: float


def stable_headings(phi: np.ndarray, field: np.ndarray) -> np.ndarray:
    """The zero crossings of ``field`` from + to − on the periodic grid ``phi`` (linear
    interpolation) [rad]: the stable fixed points of dφ/dt."""
    f0, f1 = field, np.roll(field, -1)
    idx = np.flatnonzero((f0 > 0.0) & (f1 <= 0.0))
    step = phi[1] - phi[0]
    t = f0[idx] / np.maximum(f0[idx] - f1[idx], 1e-300)
    return np.asarray(wrap_angle(phi[idx] + t * step), float).reshape(-1)


def _relax(phi0: float, ctrl: DSController, rep: Repellers, psi_tar: float) -> float:
    """Integrate Eq. 5 from ``phi0`` until it settles (the chosen heading)."""
    from airis.service_robot.dynamical_system import heading_rate

    phi = phi0
    for _ in range(4000):
        f, df = heading_rate(phi, rep, psi_tar, ctrl.params.lambda_tar)
        step = 0.01 * f / (1.0 + 0.01 * max(0.0, -df))
        phi = float(wrap_angle(phi + step))
        if abs(f) < 1e-6:
            break
    return phi


def scene_field(
    scene: str, sigma: str = "team", params: DSParams | None = None, samples: int = 721
) -> SceneField:
    """Fig. 11's panels for ``scene`` with Eq. 2's ``sigma`` (module docstring).

    Args:
        scene: ``a`` or ``b`` (:data:`SCENES`).
        sigma: ``team`` or ``printed`` (ERRATA 03).
        params: the DS parameters (our defaults when None; ``sigma`` overrides theirs).
        samples: heading grid points over [−π, π).
    """
    require_choice("scene", scene, SCENES)
    require_choice("sigma", sigma, SIGMA_MODES)
    n = require_int("samples", samples, lo=8, hi=100_000)
    p = DSParams() if params is None else params
    p = DSParams(**{**p.__dict__, "sigma": sigma})
    ctrl = DSController(p)
    discs, walls, target = _SCENES[scene]
    grid = grid_from_rectangles((8.0, 8.0), 0.02, walls, origin=(-4.0, -4.0, 0.0))
    pose = np.zeros(3)
    scan = cast(grid, pose, LidarModel(), circles=np.array(discs, float))
    pts = scan_points(scan, pose)
    omap = update_obstacle_map(None, pts, pose[:2], 0.0)
    compact = [c for c in omap.clusters if c.size <= 0.4]
    long_ = [c for c in omap.clusters if c.size > 0.4]
    disc_rows = np.array([(*c.centre, c.size) for c in compact], float).reshape(-1, 3)
    point_rows = np.concatenate([c.points for c in long_]) if long_ else np.zeros((0, 2))
    rep_d = ctrl.repellers(pose[:2], disc_rows)
    rep_p = ctrl.repellers(pose[:2], point_rows)
    rep = Repellers(*(np.concatenate((a, b)) for a, b in zip(rep_d, rep_p, strict=True)))
    obstacles = np.vstack((disc_rows, np.column_stack((point_rows, np.zeros(len(point_rows))))))
    phi = -math.pi + 2.0 * math.pi * np.arange(n) / n
    psi_tar = math.atan2(target[1], target[0])
    attractor = np.array([target_force(float(f), psi_tar, p.lambda_tar)[0] for f in phi])
    if rep.psi.size:
        each = obstacle_force(phi[None, :], rep.psi[:, None], rep.strength[:, None],
                              rep.sigma[:, None])[0]  # fmt: skip
    else:
        each = np.zeros((0, n))
    repulsion = each.sum(axis=0)
    field = attractor + repulsion  # Eq. 5
    chosen = _relax(0.0, ctrl, rep, psi_tar)
    d_goal = float(np.hypot(*target))
    from airis.service_robot.dynamical_system import desired_speed

    v_des = desired_speed(ctrl.obstacle_distance(chosen, rep), d_goal, p)
    speed = np.linspace(0.0, p.v_max, 51)
    return SceneField(scene, sigma, pts, obstacles, rep, phi, attractor, repulsion, each, field,
                      stable_headings(phi, field), chosen, psi_tar, speed,
                      -p.c_v * (speed - v_des), v_des)  # fmt: skip

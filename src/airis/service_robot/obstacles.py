"""CHARMIE's virtual obstacle map from the 2-D lidar: paper 03 (Ribeiro et al., Sec. 2.2.3
"Navigation (Obstacle Detection and Avoidance)").

The paper checks for obstacles "inside a 1.50 m radius", computes each one's position
relative to the robot and its size, keeps them in "a temporary virtual obstacle map that
is constantly updated" and, "by applying this method in consecutive frames", adds the
direction of movement of dynamic obstacles. It gives no algorithm; ours:

1. **Range.** Keep the scan's map-frame hit points (:func:`airis.core.lidar2d.scan_points`)
   within ``obstacle_range`` (1.50 m) of the robot's centre.
2. **Clusters.** Euclidean single-linkage clustering: two points are linked when closer
   than ``cluster_gap`` (scipy ``cKDTree.query_pairs``, then connected components); a
   cluster of fewer than ``min_points`` points is dropped as noise.
3. **Centre and size.** ``centre="circle"`` (default): the algebraic (Kåsa) least-squares
   circle through the points, its centre and radius, when it has ≥ 3 points and a radius
   ≤ ``max_circle_radius``: people and round legs seen on one side get their true centre,
   not the centroid of the visible arc (which drifts as the bearing changes); otherwise,
   and with ``centre="centroid"``, the centroid and the largest centroid-to-point distance.
   A wall's disc is a poor outline: the heading dynamics should get the points of long
   clusters (:meth:`ObstacleMap.points`) and the discs of compact ones (people).
4. **Velocity.** Clusters are matched to the previous map's (their centres predicted
   forward by their velocity) by a minimum-total-distance assignment
   (``scipy.optimize.linear_sum_assignment``) with a ``gate`` [m]: a matched cluster keeps
   the old id and gets velocity (c − c_prev) / (t − t_prev), a new one a new id and zero
   velocity (``age`` 0).

Example:
    >>> pts = np.array([[1.0, 0.0], [1.0, 0.05], [1.0, 0.1], [0.0, 1.2], [0.05, 1.2],
    ...                 [0.1, 1.2]])
    >>> m = update_obstacle_map(None, pts, (0.0, 0.0), 0.0, ObstacleParams(centre="centroid"))
    >>> len(m.clusters), [round(float(v), 3) for v in m.clusters[0].centre]
    (2, [1.0, 0.05])
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, NamedTuple

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import linear_sum_assignment
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from airis.core.checks import require_choice, require_finite, require_int
from airis.errors import InputError

__all__ = [
    "CENTRE_MODES",
    "Cluster",
    "ObstacleMap",
    "ObstacleParams",
    "cluster_points",
    "fit_circle",
    "update_obstacle_map",
]

CENTRE_MODES = ("circle", "centroid")


@dataclass(frozen=True)
class ObstacleParams:
    """How the virtual obstacle map is built (module docstring; values ours).

    Attributes:
        obstacle_range: only points within this distance of the robot count (1.50 m,
            Sec. 2.2.3) [m].
        cluster_gap: single-linkage distance: closer points share a cluster [m].
        min_points: smallest cluster kept [-].
        centre: "circle" (least-squares circle, default) or "centroid".
        max_circle_radius: a fitted circle larger than this falls back to the centroid [m].
        gate: largest distance between a cluster and a previous one's predicted centre
            for them to match [m].
    """

    obstacle_range: float = 1.5
    cluster_gap: float = 0.15
    min_points: int = 3
    centre: Literal["circle", "centroid"] = "circle"
    max_circle_radius: float = 0.6
    gate: float = 0.5

    def __post_init__(self) -> None:
        require_finite("obstacle_range", self.obstacle_range, lo=0.0, lo_open=True)
        require_finite("cluster_gap", self.cluster_gap, lo=0.0, lo_open=True)
        require_int("min_points", self.min_points, lo=1)
        require_choice("centre", self.centre, CENTRE_MODES)
        require_finite("max_circle_radius", self.max_circle_radius, lo=0.0, lo_open=True)
        require_finite("gate", self.gate, lo=0.0)


class Cluster(NamedTuple):
    """One obstacle of the virtual obstacle map (map frame).

    Attributes:
        id: track id, kept while the obstacle is matched scan to scan.
        centre: (2,) centre [m].
        size: radius [m] (fitted circle, or the largest centroid-to-point distance).
        velocity: (2,) velocity [m/s] from the previous scan (zero when new).
        points: (n, 2) the scan points [m].
        age: number of consecutive earlier scans it was matched in.
    """

    id: int
    centre: np.ndarray
    size: float
    velocity: np.ndarray
    points: np.ndarray
    age: int


class ObstacleMap(NamedTuple):
    """The virtual obstacle map at one scan.

    Attributes:
        t: scan time [s].
        clusters: the obstacles.
        next_id: the id the next new obstacle gets.
    """

    t: float
    clusters: tuple[Cluster, ...]
    next_id: int

    def discs(self) -> np.ndarray:
        """(K, 3) rows centre x, y and size [m] (for the DS controller, or as circles)."""
        if not self.clusters:
            return np.zeros((0, 3))
        return np.array([(*c.centre, c.size) for c in self.clusters], float)

    def velocities(self) -> np.ndarray:
        """(K, 2) velocities [m/s]."""
        if not self.clusters:
            return np.zeros((0, 2))
        return np.array([c.velocity for c in self.clusters], float)

    def points(self) -> np.ndarray:
        """(M, 2) all clustered points [m]."""
        if not self.clusters:
            return np.zeros((0, 2))
        return np.concatenate([c.points for c in self.clusters])


def _points(points: ArrayLike) -> np.ndarray:
    p = np.asarray(points, float)
    if p.size == 0:
        return np.zeros((0, 2))
    if p.ndim != 2 or p.shape[1] != 2 or not np.isfinite(p).all():
        raise InputError(f"must be finite (K, 2) points, got shape {p.shape}", param="points")
    return p


def cluster_points(points: ArrayLike, gap: float) -> np.ndarray:
    """Single-linkage cluster labels: points closer than ``gap`` [m] share one.

    Args:
        points: (K, 2) points [m].
        gap: link distance [m] (> 0).

    Returns:
        (K,) int labels 0..n-1, numbered by each cluster's first point.
    """
    p = _points(points)
    gap = require_finite("cluster_gap", gap, lo=0.0, lo_open=True)
    k = p.shape[0]
    if k == 0:
        return np.zeros(0, np.int64)
    pairs = cKDTree(p).query_pairs(gap, output_type="ndarray")
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(k, k))
    _, labels = connected_components(graph, directed=False)
    _, first = np.unique(labels, return_index=True)
    rank = np.empty(first.size, np.int64)
    rank[np.argsort(np.argsort(first))] = np.arange(first.size)
    return rank[labels]


def fit_circle(points: ArrayLike) -> tuple[np.ndarray, float] | None:
    """Algebraic (Kåsa) least-squares circle through ≥ 3 points: (centre (2,), radius) [m],
    or None when the points are collinear or too few."""
    p = _points(points)
    if p.shape[0] < 3:
        return None
    mean = p.mean(axis=0)
    q = p - mean  # centred for conditioning
    a = np.column_stack((2.0 * q, np.ones(len(q))))
    b = (q * q).sum(axis=1)
    sol, _, rank, sv = np.linalg.lstsq(a, b, rcond=None)
    if rank < 3 or sv[-1] <= 1e-9 * sv[0]:
        return None
    c = sol[:2]
    r2 = sol[2] + c @ c
    if not r2 > 0.0:
        return None
    return c + mean, math.sqrt(r2)


def _centre_size(pts: np.ndarray, params: ObstacleParams) -> tuple[np.ndarray, float]:
    if params.centre == "circle":
        fit = fit_circle(pts)
        if fit is not None and fit[1] <= params.max_circle_radius:
            return fit
    c = pts.mean(axis=0)
    return c, float(np.sqrt(((pts - c) ** 2).sum(axis=1)).max())


def update_obstacle_map(
    previous: ObstacleMap | None,
    points: ArrayLike,
    robot_xy: ArrayLike,
    t: float,
    params: ObstacleParams | None = None,
) -> ObstacleMap:
    """The virtual obstacle map of one scan, tracked from ``previous``.

    Args:
        previous: the map of the previous scan, or None (every obstacle new).
        points: (K, 2) map-frame scan points [m] (``scan_points``).
        robot_xy: the robot's centre (x, y) [m].
        t: scan time [s] (after ``previous.t``).
        params: the :class:`ObstacleParams` (default values when None).

    Returns:
        The :class:`ObstacleMap`, clusters ordered by their first point.

    Raises:
        InputError: malformed points or a time not after the previous map's.
    """
    p = ObstacleParams() if params is None else params
    pts = _points(points)
    t = require_finite("t", t)
    xy = np.asarray(robot_xy, float).reshape(2)
    if previous is not None and not t > previous.t:
        raise InputError(
            f"must be after the previous scan's {previous.t:g} s, got {t:g}", param="t"
        )
    near = pts[np.hypot(*(pts - xy).T) <= p.obstacle_range] if len(pts) else pts
    labels = cluster_points(near, p.cluster_gap)
    groups = [near[labels == k] for k in range(int(labels.max()) + 1 if labels.size else 0)]
    groups = [g for g in groups if len(g) >= p.min_points]
    shapes = [_centre_size(g, p) for g in groups]
    ids = [-1] * len(groups)
    vel = [np.zeros(2) for _ in groups]
    ages = [0] * len(groups)
    if previous is not None and previous.clusters and groups:
        dt = t - previous.t
        pred = np.array([c.centre + c.velocity * dt for c in previous.clusters])
        cur = np.array([c for c, _ in shapes])
        dist = np.hypot(*(cur[:, None, :] - pred[None, :, :]).transpose(2, 0, 1))
        cost = np.where(dist <= p.gate, dist, 1e6 + dist)
        for i, j in zip(*linear_sum_assignment(cost), strict=True):
            if dist[i, j] <= p.gate:
                old = previous.clusters[j]
                ids[i] = old.id
                vel[i] = (cur[i] - old.centre) / dt
                ages[i] = old.age + 1
    next_id = 0 if previous is None else previous.next_id
    clusters = []
    for i, g in enumerate(groups):
        if ids[i] < 0:
            ids[i], next_id = next_id, next_id + 1
        c, size = shapes[i]
        clusters.append(Cluster(ids[i], np.asarray(c, float), float(size), vel[i], g, ages[i]))
    return ObstacleMap(t, tuple(clusters), next_id)

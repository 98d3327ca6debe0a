"""Exact shortest path on a polygon map by visibility graph (reference for paper 06).

Kang, Choi & Jung (2021) note that as ε → 0 the midpoint interpolation approaches the
visibility-graph path; this module computes that optimum to measure how close it gets.

The graph's nodes are the start, the goal and the obstacle vertices inside the bounds; two
nodes are joined when the open segment between them misses every obstacle's *interior*
(shapely ``relate_pattern(polygon, segment, "T********")`` is False). Segments that run
along an obstacle edge or touch a vertex are therefore allowed: the optimum is the
infimum over the closure of the free space. :class:`~airis.planning.collision.MapCollision`
treats boundaries as obstacles, so every path our planners return is strictly free and
never shorter than this optimum. Dijkstra (networkx) gives the shortest path.

Only supporting segments can be on a shortest path (at an obstacle vertex the path turns
around the obstacle, both neighbouring edges on one side), so pairs failing that local
test are dropped before the exact (vectorized) interior test; this keeps 50-gon maps fast
and does not change the optimum.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from airis.errors import InfeasibleError

if TYPE_CHECKING:
    from airis.planning.collision import MapCollision
    from airis.planning.polygon_map import PolygonMap


class OptimalPath(NamedTuple):
    """The shortest path: its ``length`` and the ``(k, 2)`` waypoints."""

    length: float
    path: np.ndarray


def _supporting(P: np.ndarray, prev: np.ndarray, nxt: np.ndarray, is_vertex: np.ndarray):
    """(n, n) bool: segment i → j is locally supporting at i (or i is start/goal)."""
    d = P[None, :, :] - P[:, None, :]  # d[i, j] = P[j] - P[i]
    a = prev - P
    b = nxt - P
    c1 = d[..., 0] * a[:, None, 1] - d[..., 1] * a[:, None, 0]
    c2 = d[..., 0] * b[:, None, 1] - d[..., 1] * b[:, None, 0]
    ok = (c1 * c2) >= 0.0
    return ok | ~is_vertex[:, None]


def shortest_path(m: PolygonMap, collision: MapCollision | None = None) -> OptimalPath:
    """The exact shortest start → goal path on ``m`` (see the module docstring).

    Args:
        m: the map.
        collision: unused (accepted for call symmetry with the planners).

    Raises:
        InfeasibleError: the goal is not reachable (``reason="unreachable"``).
    """
    del collision
    import networkx as nx
    import shapely

    lo = np.array(m.bounds[:2])
    hi = np.array(m.bounds[2:])
    pts = [m.start, m.goal]
    prev = [m.start, m.goal]
    nxt = [m.start, m.goal]
    is_v = [False, False]
    for poly in m.obstacles:
        pts.extend(poly)
        prev.extend(np.roll(poly, 1, axis=0))
        nxt.extend(np.roll(poly, -1, axis=0))
        is_v.extend([True] * len(poly))
    P = np.array(pts)
    prev_a, nxt_a, isv = np.array(prev), np.array(nxt), np.array(is_v)
    inside = np.all((P >= lo) & (P <= hi), axis=1)
    # the blocked region: the union of the obstacles and of everything outside the bounds
    # (a wall that touches the border closes it; a path may not slip along the border)
    x0, y0, x1, y1 = m.bounds
    pad = max(x1 - x0, y1 - y0)
    frame = shapely.Polygon(
        shapely.box(x0 - pad, y0 - pad, x1 + pad, y1 + pad).exterior.coords,
        holes=[shapely.box(x0, y0, x1, y1).exterior.coords],
    )
    blocked_region = shapely.union_all([frame, *(shapely.Polygon(p) for p in m.obstacles)])
    shapely.prepare(blocked_region)
    # vertices strictly inside the blocked region are never on a shortest path
    inside &= ~shapely.contains_properly(blocked_region, shapely.points(P))
    sup = _supporting(P, prev_a, nxt_a, isv)
    ok = sup & sup.T & inside[:, None] & inside[None, :]
    i_idx, j_idx = np.nonzero(np.triu(ok, k=1))
    lines = shapely.linestrings(np.stack([P[i_idx], P[j_idx]], axis=1))
    blocked = np.zeros(len(lines), dtype=bool)
    if len(lines):
        blocked = shapely.relate_pattern(blocked_region, lines, "T********")
    g = nx.Graph()
    w = np.linalg.norm(P[j_idx] - P[i_idx], axis=1)
    g.add_weighted_edges_from(
        (int(i), int(j), float(x))
        for i, j, x in zip(i_idx[~blocked], j_idx[~blocked], w[~blocked], strict=True)
    )
    try:
        length, nodes = nx.single_source_dijkstra(g, 0, 1)
    except (nx.NetworkXNoPath, nx.NodeNotFound):
        raise InfeasibleError(
            "the goal is not reachable from the start", reason="unreachable"
        ) from None
    return OptimalPath(float(length), P[nodes].copy())

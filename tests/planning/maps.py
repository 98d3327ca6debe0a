"""Random polygon maps for the planning property tests (non-overlapping boxes and triangles)."""

from __future__ import annotations

import numpy as np
import shapely

from airis.planning.collision import MapCollision
from airis.planning.polygon_map import PolygonMap


def random_map(seed: int, n: int = 8, size: float = 200.0) -> PolygonMap:
    """Up to ``n`` non-overlapping boxes/triangles in ``[0, size]²``; start/goal in corners."""
    rng = np.random.default_rng(seed)
    start, goal = np.array([5.0, 5.0]), np.array([size - 5, size - 5])
    keep_out = [shapely.Point(start).buffer(8), shapely.Point(goal).buffer(8)]
    polys: list[np.ndarray] = []
    shapes: list = []
    for _ in range(4 * n):
        if len(polys) >= n:
            break
        c = rng.uniform(0.15 * size, 0.85 * size, 2)
        r = rng.uniform(0.04, 0.12) * size
        if rng.random() < 0.5:
            w, h = r * rng.uniform(0.5, 1.5, 2)
            p = c + np.array([[-w, -h], [w, -h], [w, h], [-w, h]])
        else:
            a = rng.uniform(0, 2 * np.pi) + np.array([0, 2.1, 4.2]) + rng.uniform(-0.3, 0.3, 3)
            p = c + r * np.stack([np.cos(a), np.sin(a)], axis=1)
        g = shapely.Polygon(p)
        if not g.is_valid or any(g.buffer(2).intersects(s) for s in shapes + keep_out):
            continue
        shapes.append(g)
        polys.append(p)
    return PolygonMap((0.0, 0.0, size, size), tuple(polys), start, goal, name=f"random{seed}")


def shapely_path_free(m: PolygonMap, path: np.ndarray) -> bool:
    """Independent check: no segment meets a (closed) obstacle; all points in the bounds."""
    P = np.asarray(path)
    lo, hi = np.array(m.bounds[:2]), np.array(m.bounds[2:])
    if not np.all((P >= lo) & (P <= hi)):
        return False
    union = shapely.union_all([shapely.Polygon(o) for o in m.obstacles])
    return not union.intersects(shapely.LineString(P))


__all__ = ["MapCollision", "random_map", "shapely_path_free"]

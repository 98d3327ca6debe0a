"""Map collision checks against an independent shapely reference (closed obstacles, closed
bounds)."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from airis.planning.collision import MapCollision
from airis.planning.polygon_map import PolygonMap, circle_polygon, resolve_map


def reference_free(m: PolygonMap, a, b) -> bool:
    """Independent reference: closed obstacles (shapely), closed bounds."""
    lo, hi = np.array(m.bounds[:2]), np.array(m.bounds[2:])
    if not (np.all(a >= lo) and np.all(a <= hi) and np.all(b >= lo) and np.all(b <= hi)):
        return False
    line = shapely.LineString([a, b]) if np.any(a != b) else shapely.Point(a)
    return not any(shapely.Polygon(o).intersects(line) for o in m.obstacles)


def random_scene(rng) -> PolygonMap:
    obs = [
        circle_polygon(rng.uniform(100, 500, 2), rng.uniform(10, 50), n=int(rng.integers(3, 12)))
        for _ in range(6)
    ]
    obs.append(np.array([[10, 10], [120, 10], [120, 120], [60, 50], [10, 120.0]]))  # non-convex
    obs.append(np.array([[300, 300], [360, 300], [360, 360], [300, 360.0]]))
    obs.append(np.array([[330, 330], [400, 330], [400, 400], [330, 400.0]]))  # overlaps
    return PolygonMap((0, 0, 600, 600), tuple(obs), np.array([0.0, 599.0]), np.array([599.0, 0.0]))


@pytest.mark.parametrize("scale", [5.0, 60.0, 400.0])
def test_segments_match_shapely_reference(scale):
    rng = np.random.default_rng(1)
    m = random_scene(rng)
    col = MapCollision(m)
    A = rng.uniform(-10, 610, (600, 2))
    B = A + rng.normal(0, scale, (600, 2))
    # exact touching cases: through vertices, along edges, from vertices
    V = np.concatenate(m.obstacles)
    A[:40] = V[rng.integers(0, len(V), 40)]
    B[40:80] = V[rng.integers(0, len(V), 40)]
    sq = m.obstacles[-2]
    A[80], B[80] = sq[0] - [10, 0], sq[1] + [10, 0]  # along an edge
    A[81], B[81] = sq[0] - [10, 10], sq[0] - [5, 5]  # stops short of a vertex
    A[82], B[82] = sq[0] + [5, 5], sq[0] + [10, 10]  # inside
    ref = np.array([reference_free(m, a, b) for a, b in zip(A, B, strict=True)])
    np.testing.assert_array_equal(col.segments_free(A, B), ref)
    np.testing.assert_array_equal([col.segment_free(a, b) for a, b in zip(A, B, strict=True)], ref)
    # the prefiltered batch path (large batches) agrees too
    big_A, big_B = np.tile(A, (20, 1)), np.tile(B, (20, 1))
    np.testing.assert_array_equal(col.segments_free(big_A, big_B), np.tile(ref, 20))


def test_points_free_and_path_free():
    rng = np.random.default_rng(2)
    m = random_scene(rng)
    col = MapCollision(m)
    P = rng.uniform(-10, 610, (800, 2))
    P[:30] = np.concatenate(m.obstacles)[:30]  # vertices are in collision
    union = shapely.union_all([shapely.Polygon(o) for o in m.obstacles])
    inb = np.all((P >= 0) & (P <= 600), axis=1)
    ref = inb & ~shapely.intersects(union, shapely.points(P))
    np.testing.assert_array_equal(col.points_free(P), ref)
    assert col.path_free(np.array([[0.0, 599.0], [0.0, 590.0]]))
    sq = m.obstacles[-2]
    assert not col.path_free(np.array([sq[0] - 20, sq[2] + 20]))


def test_single_segment_check_is_fast():
    import time

    m = resolve_map("map3")  # 550 edges
    col = MapCollision(m)
    rng = np.random.default_rng(0)
    A = rng.uniform(0, 600, (2000, 2))
    B = A + rng.normal(0, 30, (2000, 2))
    t0 = time.perf_counter()
    for a, b in zip(A, B, strict=True):
        col.segment_free(a, b)
    per = (time.perf_counter() - t0) / len(A)
    assert per < 50e-6


def test_grid_path_matches_shapely_on_odd_bounds_and_protruding_obstacles():
    # non-square bounds (partial border cells), obstacles leaving the bounds, border contact
    rng = np.random.default_rng(3)
    obs = [
        circle_polygon(rng.uniform(40, 260, 2), rng.uniform(8, 40), n=int(rng.integers(3, 50)))
        for _ in range(5)
    ]
    obs += [
        np.array([[-50, 100], [80, 100], [80, 115], [-50, 115.0]]),
        np.array([[280, -30], [340, -30], [340, 330], [280, 330.0]]),
        np.array([[120, 0], [150, 0], [150, 40], [120, 40.0]]),
    ]
    m = PolygonMap((0, 0, 300, 310), tuple(obs), np.array([1.0, 309.0]), np.array([2.0, 309.0]))
    col = MapCollision(m)
    A = rng.uniform(-5, 315, (1500, 2))
    B = A + rng.normal(0, 60, (1500, 2))
    V = np.concatenate(m.obstacles)
    A[:100] = V[rng.integers(0, len(V), 100)]
    A[100:200] = np.round(A[100:200] / 12.5) * 12.5  # on grid lines
    ref = [reference_free(m, a, b) for a, b in zip(A, B, strict=True)]
    np.testing.assert_array_equal([col.segment_free(a, b) for a, b in zip(A, B, strict=True)], ref)
    np.testing.assert_array_equal([col.point_free(a) for a in A], col.points_free(A))

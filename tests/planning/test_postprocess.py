"""Post triangular processing and midpoint interpolation (paper 06, Algorithms 3-5)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from airis.planning.collision import MapCollision
from airis.planning.polygon_map import PolygonMap
from airis.planning.postprocess import (
    midpoint_interpolation,
    midpoint_interpolation_sweep,
    path_length,
    post_triangular,
    triangle_altitude,
)
from airis.planning.rrt import RRTOptions, rrt, rrt_map
from airis.planning.visibility import shortest_path
from tests.planning.maps import random_map, shapely_path_free


def test_altitude_matches_heron_eq1():
    rng = np.random.default_rng(0)
    for _ in range(50):
        q0, q1, q2 = rng.uniform(-10, 10, (3, 2))
        a, b, g = np.linalg.norm(q1 - q0), np.linalg.norm(q2 - q1), np.linalg.norm(q2 - q0)
        s = (a + b + g) / 2
        heron = 2 * np.sqrt(max(s * (s - a) * (s - b) * (s - g), 0)) / g  # Eq. 1, n = 0
        assert triangle_altitude(q0, q1, q2) == pytest.approx(heron, rel=1e-6, abs=1e-9)


def test_path_length():
    assert path_length(np.array([[0, 0], [3, 4], [3, 5]])) == pytest.approx(6.0)
    assert path_length(np.zeros((1, 2))) == 0.0


def test_post_triangular_in_free_space_is_a_straight_line():
    P = np.array([[0, 0], [1, 2], [2, -1], [3, 3], [4, 0.0]])
    out = post_triangular(P, lambda a, b: True)
    np.testing.assert_array_equal(out, [[0, 0], [4, 0]])


def test_interpolation_cuts_a_corner_around_a_box():
    # box [4, 6] x [0, 6]; path goes over it with a high apex
    m = PolygonMap(
        (0, 0, 10, 10),
        (np.array([[4, 0], [6, 0], [6, 6], [4, 6.0]]),),
        np.array([0.0, 0.0]),
        np.array([10.0, 0.0]),
    )
    col = MapCollision(m)
    P = np.array([[0, 0], [5, 9.5], [10, 0.0]])
    pt = post_triangular(P, col.segment_free)
    np.testing.assert_array_equal(pt, P)  # nothing to prune
    out = midpoint_interpolation(P, col.segment_free, 0.05)
    assert col.path_free(out)
    assert path_length(out) < path_length(P)
    opt = shortest_path(m).length
    assert opt <= path_length(out) <= 1.05 * opt
    # a larger epsilon stops earlier
    coarse = midpoint_interpolation(P, col.segment_free, 5.0)
    assert path_length(out) <= path_length(coarse) <= path_length(P)


def test_argument_errors():
    with pytest.raises(ValueError, match="epsilon"):
        midpoint_interpolation(np.zeros((3, 2)), lambda a, b: True, 0.0)
    with pytest.raises(ValueError, match="decreasing"):
        midpoint_interpolation_sweep(np.zeros((3, 2)), lambda a, b: True, [10, 30])
    with pytest.raises(ValueError, match="path"):
        post_triangular(np.zeros(3), lambda a, b: True)


def test_iteration_cap_is_respected():
    P = np.array([[0, 0], [1, 2], [2, -1], [3, 3], [4, 0.0]])
    out = post_triangular(P, lambda a, b: True, max_iterations=1)
    assert len(out) == 4


def test_batched_checks_give_the_same_paths():
    m = random_map(11)
    col = MapCollision(m)
    r = rrt_map(m, RRTOptions(step=10), np.random.default_rng(0), col)
    a = midpoint_interpolation_sweep(r.path, col.segment_free, [20, 5, 1])
    b = midpoint_interpolation_sweep(
        r.path, col.segment_free, [20, 5, 1], segments_free=col.segments_free
    )
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(map_seed=st.integers(0, 10_000), rrt_seed=st.integers(0, 10_000))
def test_properties_on_random_maps(map_seed, rrt_seed):
    m = random_map(map_seed)
    col = MapCollision(m)
    r = rrt_map(m, RRTOptions(step=10, max_samples=5000), np.random.default_rng(rrt_seed), col)
    if not r.success:
        return
    raw = path_length(r.path)
    opt = shortest_path(m).length
    pt = post_triangular(r.path, col.segment_free, segments_free=col.segments_free)
    sweep = midpoint_interpolation_sweep(r.path, col.segment_free, [50, 30, 10, 1])
    single = [midpoint_interpolation(r.path, col.segment_free, e) for e in (50, 10)]
    prev = raw
    for p in [*sweep]:
        L = path_length(p)
        assert L <= prev + 1e-9  # non-increasing as epsilon decreases
        prev = L
    for p in [pt, *sweep, *single]:
        np.testing.assert_array_equal(p[0], m.start)
        np.testing.assert_array_equal(p[-1], m.goal)
        assert shapely_path_free(m, p)  # independent collision check
        assert path_length(p) <= raw + 1e-9  # never longer than raw RRT
        assert path_length(p) >= opt - 1e-9  # never shorter than the optimum


def test_generic_3d_box_obstacle():
    lo, hi = np.array([40.0, 40, 0]), np.array([60.0, 60, 100])  # a pillar

    def free(a, b):  # exact segment-vs-box (slab test), boundary counts as collision
        d = b - a
        t0, t1 = 0.0, 1.0
        for k in range(3):
            if d[k] == 0:
                if not lo[k] <= a[k] <= hi[k]:
                    return True
                continue
            u, v = sorted(((lo[k] - a[k]) / d[k], (hi[k] - a[k]) / d[k]))
            t0, t1 = max(t0, u), min(t1, v)
            if t0 > t1:
                return True
        return False

    r = rrt(
        [10, 10, 50],
        [90, 90, 50],
        [0, 0, 0],
        [100, 100, 100],
        free,
        RRTOptions(step=10),
        np.random.default_rng(0),
    )
    assert r.success
    out = midpoint_interpolation_sweep(r.path, free, [10, 1])
    for p in out:
        assert all(free(a, b) for a, b in itertools.pairwise(p))
        assert path_length(p) <= path_length(r.path)
    # around a 20 x 20 pillar from (10,10) to (90,90): optimum = 2 * |(10,10)->(40,60)| etc.
    opt = 2 * np.hypot(30, 50)
    assert opt - 1e-9 <= path_length(out[-1]) <= 1.1 * opt

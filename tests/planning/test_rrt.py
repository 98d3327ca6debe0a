"""RRT (paper 06, Algorithms 1-2)."""

from __future__ import annotations

import numpy as np
import pytest

from airis.planning.collision import MapCollision
from airis.planning.polygon_map import resolve_map
from airis.planning.postprocess import path_length
from airis.planning.rrt import RRTOptions, rrt, rrt_map
from tests.planning.maps import random_map, shapely_path_free


def test_options_validation():
    with pytest.raises(ValueError, match="step"):
        RRTOptions(step=0)
    with pytest.raises(ValueError, match="max_samples"):
        RRTOptions(max_samples=0)
    with pytest.raises(ValueError, match="goal_bias"):
        RRTOptions(goal_bias=2)


def test_free_space_steps_and_goal_connection():
    r = rrt(
        [0, 0],
        [100, 0],
        [0, -50],
        [100, 50],
        lambda a, b: True,
        RRTOptions(step=10),
        np.random.default_rng(0),
    )
    assert r.success
    np.testing.assert_allclose(r.path[0], [0, 0])
    np.testing.assert_allclose(r.path[-1], [100, 0])
    steps = np.linalg.norm(np.diff(r.path, axis=0), axis=1)
    assert np.all(steps <= 10 + 1e-9)
    assert r.nodes == len(r.tree.nodes)
    assert r.tree.parents[0] == -1
    assert r.samples >= 1


def test_start_sees_goal_within_one_step():
    r = rrt([0, 0], [5, 0], [0, 0], [10, 10], lambda a, b: True, RRTOptions(step=10))
    assert r.success and r.samples == 0 and len(r.path) == 2


def test_goal_connection_is_collision_checked():
    # ERRATA 06: q_new -> q_goal must be checked; a wall right before the goal blocks it
    def free(a, b):
        return not (min(a[0], b[0]) <= 95 <= max(a[0], b[0]))  # wall x = 95

    r = rrt(
        [0, 0],
        [100, 0],
        [0, -50],
        [100, 50],
        free,
        RRTOptions(step=10, max_samples=2000),
        np.random.default_rng(1),
    )
    assert not r.success
    assert r.path.shape == (0, 2)
    assert r.samples == 2000


def test_seeded_reproducible_and_paths_free():
    m = random_map(3)
    col = MapCollision(m)
    a = rrt_map(m, RRTOptions(step=10), np.random.default_rng(7), col)
    b = rrt_map(m, RRTOptions(step=10), np.random.default_rng(7))
    assert a.success
    np.testing.assert_array_equal(a.path, b.path)
    assert col.path_free(a.path)
    assert shapely_path_free(m, a.path)


def test_triangular_rewiring_gives_shorter_paths_on_average():
    m = resolve_map("map2")
    col = MapCollision(m)
    plain, rew = [], []
    for i in range(8):
        plain.append(path_length(rrt_map(m, RRTOptions(), np.random.default_rng(i), col).path))
        r = rrt_map(m, RRTOptions(triangular_rewiring=True), np.random.default_rng(i), col)
        assert r.success and col.path_free(r.path)
        rew.append(path_length(r.path))
    assert np.mean(rew) < np.mean(plain)


def test_n_dimensional_box_obstacle():
    # 3-D: a slab z in [40, 60] with a hole near x, y in [80, 100]
    def free(a, b):
        ts = np.linspace(0, 1, 50)[:, None]
        p = a + ts * (b - a)
        in_slab = (p[:, 2] >= 40) & (p[:, 2] <= 60)
        in_hole = np.all((p[:, :2] >= 70) & (p[:, :2] <= 100), axis=1)
        return not np.any(in_slab & ~in_hole)

    r = rrt(
        [10, 10, 10],
        [90, 90, 90],
        [0, 0, 0],
        [100, 100, 100],
        free,
        RRTOptions(step=10, goal_bias=0.05),
        np.random.default_rng(0),
    )
    assert r.success
    assert r.path.shape[1] == 3
    assert all(free(a, b) for a, b in zip(r.path[:-1], r.path[1:], strict=True))


@pytest.mark.slow
@pytest.mark.parametrize("name", ["map1", "map2", "map3", "map4"])
def test_shipped_maps_solved_with_high_probability(name):
    m = resolve_map(name)
    col = MapCollision(m)
    ok = [rrt_map(m, RRTOptions(), np.random.default_rng(i), col).success for i in range(30)]
    assert np.mean(ok) >= 0.9


@pytest.mark.parametrize("name", ["map2", "map4"])
@pytest.mark.parametrize(
    "options",
    [RRTOptions(), RRTOptions(goal_bias=0.05), RRTOptions(triangular_rewiring=True)],
    ids=["paper", "bias", "rewire"],
)
def test_float_fast_path_equals_the_generic_loop(name, options):
    m = resolve_map(name)
    col = MapCollision(m)
    lo, hi = np.asarray(m.bounds[:2]), np.asarray(m.bounds[2:])
    for seed in range(4):
        fast = rrt_map(m, options, np.random.default_rng(seed), col)
        slow = rrt(m.start, m.goal, lo, hi, col.segment_free, options,
                   np.random.default_rng(seed))  # fmt: skip
        assert (fast.success, fast.samples, fast.nodes) == (slow.success, slow.samples, slow.nodes)
        np.testing.assert_allclose(fast.path, slow.path, rtol=0, atol=1e-9)
        np.testing.assert_array_equal(fast.tree.parents, slow.tree.parents)

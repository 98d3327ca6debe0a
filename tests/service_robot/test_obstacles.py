"""Tests of airis.service_robot.obstacles (paper 03, Sec. 2.2.3: the virtual obstacle map).

References: a brute-force union–find single linkage over all point pairs, synthetic moving
circles scanned by :func:`airis.core.lidar2d.cast` (their true centres, radii and
velocities), and exact circles for the Kåsa fit.
"""

from __future__ import annotations

import numpy as np
import pytest

from airis.core.lidar2d import LidarModel, cast, scan_points
from airis.core.occupancy_grid import grid_from_rectangles
from airis.errors import InputError
from airis.service_robot.obstacles import (
    ObstacleParams,
    cluster_points,
    fit_circle,
    update_obstacle_map,
)


def _brute_labels(points, gap):
    n = len(points)
    parent = list(range(n))

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i in range(n):
        for j in range(i + 1, n):
            if np.hypot(*(points[i] - points[j])) <= gap:
                parent[find(i)] = find(j)
    return np.array([find(i) for i in range(n)])


def test_clusters_equal_brute_force_single_linkage():
    rng = np.random.default_rng(0)
    for _ in range(5):
        pts = rng.uniform(0, 3, (150, 2))
        labels = cluster_points(pts, 0.2)
        ref = _brute_labels(pts, 0.2)
        # same partition: labels agree pairwise
        assert np.array_equal(labels[:, None] == labels[None, :], ref[:, None] == ref[None, :])
        _, first = np.unique(labels, return_index=True)
        assert np.all(np.diff(first) > 0)  # numbered by first point
    assert cluster_points(np.zeros((0, 2)), 0.1).shape == (0,)


def test_fit_circle_is_exact_on_an_arc_and_refuses_a_line():
    th = np.linspace(-1.0, 1.0, 30)
    c, r = fit_circle(np.column_stack((2.0 + 0.25 * np.cos(th), -1.0 + 0.25 * np.sin(th))))
    assert np.allclose(c, [2.0, -1.0], atol=1e-12) and r == pytest.approx(0.25, abs=1e-12)
    assert fit_circle(np.column_stack((np.linspace(0, 1, 10), np.zeros(10)))) is None
    assert fit_circle([[0.0, 0.0], [1.0, 0.0]]) is None


def _scene(t, people):
    """(K, 3) circles of people moving from centre c0 with velocity v."""
    return np.array([(*(np.asarray(c0) + t * np.asarray(v)), r) for c0, v, r in people])


PEOPLE = [((6.0, 5.0), (0.0, 0.5), 0.25), ((5.3, 6.0), (0.6, 0.0), 0.25)]


@pytest.mark.parametrize("noisy", [False, True])
def test_moving_circles_get_centre_size_and_velocity(noisy):
    grid = grid_from_rectangles((10.0, 10.0), 0.05, [])
    pose = (5.0, 5.0, 0.0)
    model = LidarModel() if noisy else LidarModel(noise="none")
    rng = np.random.default_rng(4)
    dt, prev = 0.1, None
    maps = []
    for k in range(6):
        t = k * dt
        circles = _scene(t, PEOPLE)
        scan = cast(grid, pose, model, circles=circles, rng=rng if noisy else None)
        prev = update_obstacle_map(prev, scan_points(scan, pose), pose[:2], t)
        maps.append(prev)
    tol_c, tol_v = (0.05, 0.25) if noisy else (1e-6, 1e-5)
    for m in maps:
        assert len(m.clusters) == 2
        assert [c.id for c in m.clusters] == [0, 1] or [c.id for c in m.clusters] == [1, 0]
        truth = _scene(m.t, PEOPLE)
        for c in m.clusters:
            j = int(np.argmin(np.hypot(*(truth[:, :2] - c.centre).T)))
            assert np.hypot(*(c.centre - truth[j, :2])) < tol_c
            assert c.size == pytest.approx(0.25, abs=tol_c)
            if m is not maps[0]:
                assert np.hypot(*(c.velocity - PEOPLE[j][1])) < tol_v
                assert c.age >= 1
            else:
                assert np.all(c.velocity == 0) and c.age == 0
    # averaged over the track, noisy velocities are close to the truth
    if noisy:
        by_id = {c.id: [] for c in maps[-1].clusters}
        for m in maps[1:]:
            for c in m.clusters:
                by_id[c.id].append(c.velocity)
        for track in by_id.values():
            mean = np.mean(track, axis=0)
            assert min(np.hypot(*(mean - np.asarray(v))) for _, v, _ in PEOPLE) < 0.08
    assert maps[-1].discs().shape == (2, 3) and maps[-1].velocities().shape == (2, 2)


def test_range_noise_gate_and_new_ids():
    p = ObstacleParams(centre="centroid", gate=0.3)
    line = np.column_stack((np.full(10, 1.0), np.linspace(0, 0.2, 10)))
    far = line + np.array([1.0, 0.0])  # 2 m away: beyond 1.5 m
    lone = np.array([[0.0, -1.0]])  # a single point: noise
    m0 = update_obstacle_map(None, np.vstack((line, far, lone)), (0, 0), 0.0, p)
    assert len(m0.clusters) == 1 and m0.clusters[0].id == 0 and m0.next_id == 1
    assert m0.clusters[0].points.shape == (10, 2)
    m1 = update_obstacle_map(
        m0, line + np.array([0.1, 0.0]), (0, 0), 0.5, p
    )  # moved 0.1 m: matched
    assert m1.clusters[0].id == 0 and np.allclose(m1.clusters[0].velocity, [0.2, 0.0])
    # predicted at x + 0.1; a 0.6 m sideways jump leaves the 0.3 m gate: a new obstacle
    m2 = update_obstacle_map(m1, line + np.array([0.1, 0.6]), (0, 0), 1.0, p)
    assert m2.clusters[0].id == 1 and np.all(m2.clusters[0].velocity == 0)
    empty = update_obstacle_map(m2, np.zeros((0, 2)), (0, 0), 1.5, p)
    assert empty.clusters == () and empty.next_id == 2 and empty.discs().shape == (0, 3)
    # a wall (collinear points) falls back to the centroid even in circle mode
    wall = update_obstacle_map(None, line, (0, 0), 0.0)
    assert np.allclose(wall.clusters[0].centre, [1.0, 0.1])


def test_bad_input():
    with pytest.raises(InputError):
        update_obstacle_map(None, np.zeros((4, 3)), (0, 0), 0.0)
    m = update_obstacle_map(None, np.zeros((0, 2)), (0, 0), 1.0)
    with pytest.raises(InputError, match="after"):
        update_obstacle_map(m, np.zeros((0, 2)), (0, 0), 1.0)
    with pytest.raises(InputError):
        ObstacleParams(centre="median")
    with pytest.raises(InputError):
        cluster_points([[0.0, 0.0]], 0.0)

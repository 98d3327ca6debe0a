"""Tests of the global route (paper 03, Sec. 2.2.3): inflated map, A*, carrot, blocking."""

import math

import numpy as np
import pytest

from airis.core.occupancy_grid import grid_from_rectangles
from airis.errors import InfeasibleError, InputError
from airis.service_robot.route import (
    RoutePlanner,
    blocked,
    carrot,
    route_from_points,
)
from airis.service_robot.world import load_world


def test_free_cells_match_world_free_mask():
    w = load_world("apartment")
    assert np.array_equal(RoutePlanner(w.grid).free, w.free_mask())


def test_free_cells_keep_the_disc_off_every_occupied_square_brute_force():
    grid = grid_from_rectangles((3.0, 3.0), 0.05, [(1.2, 1.2, 1.8, 1.8)])
    rp = RoutePlanner(grid)
    occ = np.argwhere(grid.occupancy != 0)  # (iy, ix)
    iy, ix = np.nonzero(rp.free)
    centres = grid.cell_center(np.column_stack((ix, iy)))
    lo = occ[:, ::-1] * 0.05
    for c in centres[::37]:
        d = np.hypot(*np.maximum(np.maximum(lo - c, c - (lo + 0.05)), 0.0).T).min()
        assert d > 0.27


def test_optimal_length_is_the_string_pulled_shortest_path():
    grid = grid_from_rectangles((5.0, 5.0), 0.05, [])
    rp = RoutePlanner(grid)
    a, b = (1.025, 1.025), (3.025, 2.025)
    # an empty map: the straight line (the octile grid path would be 8 % longer here)
    assert rp.optimal_length(a, b) == pytest.approx(math.hypot(2.0, 1.0), abs=1e-9)
    with pytest.raises(InputError):
        rp.optimal_length((0.05, 0.05), b)  # within the robot radius of the edge
    # a wall up to y = 2.6: every path crosses x = 3 above the wall tip + the radius
    grid = grid_from_rectangles((6.0, 4.0), 0.05, [(2.9, 0.0, 3.1, 2.6)])
    rp = RoutePlanner(grid)
    a, b = (1.0, 1.0), (5.0, 1.0)
    low = 2 * math.hypot(2.0, 2.6 + 0.27 - 1.0)
    length = rp.optimal_length(a, b)
    assert low <= length <= 1.04 * low
    from airis.core.grid_search import grid_search

    unit = np.where(rp.free, 0, 254).astype(np.uint8)
    s, g = tuple(grid.world_to_cell(a)), tuple(grid.world_to_cell(b))
    octile = grid_search(unit, s, g, move_cost=1.0, connectivity=8).cost * grid.resolution
    assert length < octile  # the pulled path is shorter than the grid path


def test_route_is_free_and_avoids_extra_obstacles():
    grid = grid_from_rectangles((6.0, 4.0), 0.05, [])
    rp = RoutePlanner(grid)
    disc = np.array([[3.0, 2.0, 0.3]])
    r0 = rp.plan((1.0, 2.0), (5.0, 2.0))
    assert np.allclose(r0.points[:, 1], 2.0, atol=0.03)  # straight: the corridor's middle
    r = rp.plan((1.0, 2.0), (5.0, 2.0), disc)
    gap = np.hypot(*(r.points[1:-1] - disc[0, :2]).T) - 0.3
    assert gap.min() > 0.27
    cells = grid.world_to_cell(r.points[1:-1])
    assert rp.free[cells[:, 1], cells[:, 0]].all()
    assert r.length == pytest.approx(np.hypot(*np.diff(r.points, axis=0).T).sum())


def test_no_route_and_snapping():
    grid = grid_from_rectangles((6.0, 4.0), 0.05, [(2.9, 0.0, 3.1, 4.0)])
    rp = RoutePlanner(grid)
    with pytest.raises(InfeasibleError) as e:
        rp.plan((1.0, 2.0), (5.0, 2.0))
    assert e.value.reason == "no route"
    r = rp.plan((2.7, 2.0), (1.0, 2.0))  # start 0.2 m from the wall: snapped
    assert r.points[0].tolist() == [2.7, 2.0] and r.length > 1.6


def test_carrot_closed_form_and_end():
    route = route_from_points([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]])
    c = carrot(route, (0.5, 0.3), 1.0)
    assert c.index == 0 and c.arclength == pytest.approx(0.5)
    assert c.offset == pytest.approx(0.3)
    np.testing.assert_allclose(c.point, [1.5, 0.0])
    c = carrot(route, (1.8, 0.1), 1.0)
    np.testing.assert_allclose(c.point, [2.0, 0.8])
    c = carrot(route, (2.1, 1.9), 1.0)
    np.testing.assert_allclose(c.point, [2.0, 2.0])
    # a window keeps the projection on the segments ahead
    c = carrot(route, (1.0, 1.0), 0.0, from_index=1)
    assert c.index == 1 and c.arclength == pytest.approx(3.0)


def test_blocked_against_brute_force():
    rng = np.random.default_rng(0)
    route = route_from_points(np.cumsum(rng.uniform(-0.2, 0.4, (30, 2)), axis=0))
    pts = rng.uniform(-1.0, 8.0, (200, 2))
    ends = zip(route.points[:-1], route.points[1:], strict=True)
    dense = np.vstack([np.linspace(a, b, 200) for a, b in ends])
    d = np.hypot(*(pts[:, None] - dense[None]).transpose(2, 0, 1)).min(axis=1)
    for clearance in (0.05, 0.2, 0.5):
        for k in range(len(pts)):
            want = d[k] < clearance - 1e-3
            if abs(d[k] - clearance) > 2e-3:
                assert blocked(route, 0, pts[k : k + 1], clearance) == want
    far = route.points[-1] + 0.1
    assert blocked(route, 0, far[None], 0.2)
    assert not blocked(route, 0, far[None], 0.2, horizon=1.0)
    assert not blocked(route, 0, np.zeros((0, 2)), 0.2)

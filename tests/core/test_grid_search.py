"""grid_search: Dijkstra and admissible A* equal scipy's csgraph optimum; paths are connected,
start to goal, never blocked; the lane rule (Eq. 4) on a hand-computed case."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from airis.core.grid_search import DIRS, grid_search, path_cost
from airis.errors import InputError

STEPS4 = ((-1, 0), (1, 0), (0, -1), (0, 1))
STEPS8 = (*STEPS4, (-1, -1), (1, -1), (-1, 1), (1, 1))


def oracle(costs, start, move_cost, connectivity, lethal=250, allow_unknown=False):
    """csgraph Dijkstra from ``start``: edge u → v weighs (M(v) + move_cost) · (1 or √2)."""
    h, w = costs.shape
    open_ = (costs < lethal) | (allow_unknown & (costs == 255))
    rows, cols, vals = [], [], []
    for dx, dy in STEPS4 if connectivity == 4 else STEPS8:
        f = math.sqrt(2.0) if dx and dy else 1.0
        for iy in range(h):
            for ix in range(w):
                vx, vy = ix + dx, iy + dy
                if 0 <= vx < w and 0 <= vy < h and open_[iy, ix] and open_[vy, vx]:
                    rows.append(iy * w + ix)
                    cols.append(vy * w + vx)
                    vals.append(f * (float(costs[vy, vx]) + move_cost))
    graph = coo_matrix((vals, (rows, cols)), shape=(h * w, h * w)).tocsr()
    return dijkstra(graph, indices=start[1] * w + start[0]).reshape(h, w)


def random_map(rng, h, w, p_block=0.25):
    costs = rng.choice(np.array([0, 10, 12, 100, 120, 200], np.uint8), size=(h, w))
    costs[rng.random((h, w)) < p_block] = 254
    return costs


def free_cells(costs, rng, k):
    cells = np.argwhere(costs < 250)[:, ::-1]
    return cells[rng.choice(len(cells), size=k, replace=False)]


def check_path(costs, r, start, goal, connectivity, lethal=250):
    path = r.path
    assert tuple(path[0]) == tuple(start) and tuple(path[-1]) == tuple(goal)
    steps = np.abs(np.diff(path, axis=0))
    assert np.all(steps.max(axis=1) == 1)
    if connectivity == 4:
        assert np.all(steps.sum(axis=1) == 1)
    assert np.all(costs[path[:, 1], path[:, 0]] < lethal)
    assert r.cost == pytest.approx(path_cost(costs, path, 50.0), rel=1e-12)


@pytest.mark.parametrize("connectivity", [4, 8])
@pytest.mark.parametrize("heuristic_weight", [0.0, 1.0])
def test_cost_equals_csgraph_optimum(connectivity, heuristic_weight):
    rng = np.random.default_rng(13 + connectivity)
    for _ in range(12):
        costs = random_map(rng, int(rng.integers(5, 25)), int(rng.integers(5, 25)))
        start, *goals = free_cells(costs, rng, 4)
        dist = oracle(costs, start, 50.0, connectivity)
        for goal in goals:
            r = grid_search(
                costs,
                start,
                goal,
                connectivity=connectivity,
                heuristic_weight=heuristic_weight,
                keep_potential=True,
            )
            best = dist[goal[1], goal[0]]
            assert r.found == np.isfinite(best)
            if not r.found:
                assert r.path.shape == (0, 2) and r.cost == math.inf
                continue
            assert r.cost == pytest.approx(best, rel=1e-9)
            assert r.potential == pytest.approx(best, rel=1e-9)
            check_path(costs, r, start, goal, connectivity)
            pm = r.potential_map
            assert pm[goal[1], goal[0]] == r.potential
            reached = np.isfinite(pm)
            assert np.all(pm[reached] >= dist[reached] * (1 - 1e-12))  # path costs
            if heuristic_weight == 0.0:  # Dijkstra settled every cell below the goal
                settled = pm < r.potential
                np.testing.assert_allclose(pm[settled], dist[settled], rtol=1e-9)


def test_unreachable_goal_counts_the_start_component():
    rng = np.random.default_rng(3)
    costs = random_map(rng, 20, 20, p_block=0.0)
    costs[:, 10] = 254  # a wall cuts the map in two
    r = grid_search(costs, (2, 3), (15, 4))
    assert not r.found and r.path.shape == (0, 2)
    assert r.cost == math.inf and r.potential == math.inf
    assert r.expanded == 20 * 10
    # the buffers are reset: the next query on the same size is exact
    dist = oracle(costs, (2, 3), 50.0, 4)
    r2 = grid_search(costs, (2, 3), (9, 19))
    assert r2.cost == pytest.approx(dist[19, 9], rel=1e-12)


def test_start_equals_goal():
    costs = np.zeros((4, 4), np.uint8)
    r = grid_search(costs, (1, 2), (1, 2))
    assert r.found and r.cost == 0.0 and r.potential == 0.0
    assert r.path.tolist() == [[1, 2]] and r.expanded == 1


def test_lethal_threshold_and_unknown():
    costs = np.zeros((3, 5), np.uint8)
    costs[:, 2] = 255
    assert not grid_search(costs, (0, 1), (4, 1)).found
    r = grid_search(costs, (0, 1), (4, 1), allow_unknown=True, move_cost=1.0)
    assert r.found and r.cost == 1.0 * 3 + 256.0
    costs[:, 2] = 200
    assert grid_search(costs, (0, 1), (4, 1)).found
    assert not grid_search(costs, (0, 1), (4, 1), lethal_threshold=200).found


@pytest.mark.parametrize(
    ("kwargs", "param", "text"),
    [
        ({"start": (5, 0)}, "start", "outside the map"),
        ({"goal": (0, -1)}, "goal", "outside the map"),
        ({"goal": (1, 1)}, "goal", r"blocked \(cost 254"),
        ({"connectivity": 6}, "connectivity", "4 or 8"),
        ({"move_cost": -1.0}, "move_cost", ">= 0"),
        ({"heuristic_weight": math.nan}, "heuristic_weight", "finite"),
    ],
)
def test_bad_input(kwargs, param, text):
    costs = np.zeros((3, 5), np.uint8)
    costs[1, 1] = 254
    args = {"start": (0, 0), "goal": (4, 2), **kwargs}
    with pytest.raises(InputError, match=text) as exc:
        grid_search(costs, args.pop("start"), args.pop("goal"), **args)
    assert exc.value.param == param


def test_lane_rule_follows_the_chain_with_hand_computed_potentials():
    """3 × 5 cells of cost 10, Ω_mv = 50 (step 60); the row iy = 0 cells ix = 1..4 list
    upstream codes (2: south, outside the map, skipped) then 0 (west), lane_step 2.5."""
    costs = np.full((3, 5), 10, np.uint8)
    lane = np.full((3, 5, 4), -1, np.int8)
    lane[0, 1:, 0] = 2
    lane[0, 1:, 1] = 0
    assert DIRS[0] == (-1, 0) and DIRS[2] == (0, -1)
    plain = grid_search(costs, (0, 1), (4, 1))
    assert plain.cost == plain.potential == 4 * 60.0
    r = grid_search(costs, (0, 1), (4, 1), lane_rule=lane, lane_step=2.5, keep_potential=True)
    assert r.path.tolist() == [[0, 1], [0, 0], [1, 0], [2, 0], [3, 0], [4, 0], [4, 1]]
    assert r.potential == 130.0  # Φ(4, 0) + 60
    assert r.cost == 6 * 60.0  # Eq. 3 along the path
    inf = math.inf
    expected = np.array(
        [
            [60.0, 62.5, 65.0, 67.5, 70.0],  # the lane: Φ(west) + 2.5 (Eq. 4)
            [0.0, 60.0, 120.0, 127.5, 130.0],
            [60.0, 120.0, 180.0, 187.5, inf],
        ]
    )
    np.testing.assert_array_equal(r.potential_map, expected)


def test_lane_rule_falls_back_to_eq3_without_an_upstream_potential():
    """A lane whose upstream (east) is never reached first: Eq. 3 applies unchanged."""
    costs = np.full((1, 6), 10, np.uint8)
    lane = np.full((1, 6, 4), -1, np.int8)
    lane[0, 1:5, 0] = 1  # upstream east: not yet reached when searching eastwards
    r = grid_search(costs, (0, 0), (5, 0), lane_rule=lane, lane_step=1.0)
    assert r.potential == r.cost == 5 * 60.0


def test_eight_connected_diagonal_cost():
    costs = np.zeros((5, 5), np.uint8)
    r = grid_search(costs, (0, 0), (4, 4), connectivity=8, heuristic_weight=1.0)
    assert r.cost == pytest.approx(4 * math.sqrt(2.0) * 50.0, rel=1e-12)
    assert len(r.path) == 5


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    connectivity=st.sampled_from([4, 8]),
    weight=st.sampled_from([0.0, 0.5, 1.0]),
)
def test_property_optimal_and_valid(seed, connectivity, weight):
    rng = np.random.default_rng(seed)
    costs = random_map(rng, int(rng.integers(2, 12)), int(rng.integers(2, 12)), p_block=0.3)
    if (costs < 250).sum() < 2:
        return
    start, goal = free_cells(costs, rng, 2)
    move_cost = float(rng.choice([1.0, 50.0]))
    best = oracle(costs, start, move_cost, connectivity)[goal[1], goal[0]]
    r = grid_search(
        costs,
        start,
        goal,
        connectivity=connectivity,
        heuristic_weight=weight,
        move_cost=move_cost,
    )
    assert r.found == np.isfinite(best)
    if r.found:
        assert r.cost == pytest.approx(best, rel=1e-9)
        assert r.cost == pytest.approx(path_cost(costs, r.path, move_cost), rel=1e-12)


def test_bucket_queue_runs_astar_and_dijkstra_to_the_heaps_answer():
    """The integer-cost bucket queue (Dial) completes A* and Dijkstra on a large map (no
    fall-back to the heap) and finds the heap kernel's optimum."""
    from airis.core import grid_search as gs

    rng = np.random.default_rng(5)
    costs = rng.choice(
        np.array([0, 10, 100, 254], np.uint8), size=(300, 300), p=[0.4, 0.3, 0.25, 0.05]
    )
    costs[5, 5] = costs[290, 280] = 0
    flat = np.ascontiguousarray(costs).reshape(-1)
    for h_scale in (0, 50):
        ws = gs._Workspace(costs.size)
        found, expanded, _ = gs._search_buckets(
            flat, 300, 300, 5 * 300 + 5, 290 * 300 + 280, 50, h_scale, 250, False,
            gs._NO_LANE, False, 0, ws.pot, ws.parent, ws.closed, ws.touched, ws.nxt, ws.cell,
        )  # fmt: skip
        assert found and expanded > 0, (h_scale, expanded)
        bucket = ws.pot[290 * 300 + 280]
        heap = grid_search(costs, (5, 5), (280, 290), move_cost=50.5 - 0.5,
                           heuristic_weight=h_scale / 50.0, connectivity=4)  # fmt: skip
        assert bucket == pytest.approx(heap.potential, rel=1e-12)

"""Christofides' tour (paper 02, Algorithm 2; airis.core.tours.christofides) against the
exact Held–Karp tour and against networkx's own Christofides."""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest

from airis.core.tours import (
    ChristofidesSolver,
    christofides_cycle,
    christofides_tsp,
    distance_matrix,
    held_karp_tsp,
    tour_length,
)
from airis.errors import InputError

CASES = [(closed, start) for closed in (False, True) for start in (None, "point")]


def instances(seed, count, n_max=11):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        n = int(rng.integers(1, n_max + 1))
        yield rng.uniform(0, 100, (n, 2)), rng.uniform(0, 100, 2)


@pytest.mark.parametrize("with_start", [False, True])
def test_closed_tour_within_three_halves_of_the_exact_tour(with_start):
    worst = 1.0
    for pts, s in instances(11, 40):
        s = s if with_start else None
        opt = held_karp_tsp(pts, start=s, closed=True).length
        tour = christofides_tsp(pts, start=s, closed=True)
        assert sorted(tour.order.tolist()) == list(range(len(pts)))
        assert tour.length == pytest.approx(tour_length(pts, tour.order, True, s))
        assert opt - 1e-9 <= tour.length <= 1.5 * opt + 1e-9
        worst = max(worst, tour.length / max(opt, 1e-12))
    assert worst > 1.0  # the bound is exercised, not trivially met by optimal tours


@pytest.mark.parametrize("closed,start", CASES)
def test_improvement_never_longer_and_close_to_exact(closed, start):
    for pts, s in instances(12, 25):
        s = s if start else None
        plain = christofides_tsp(pts, start=s, closed=closed)
        better = christofides_tsp(pts, start=s, closed=closed, improve=True)
        opt = held_karp_tsp(pts, start=s, closed=closed).length
        assert sorted(better.order.tolist()) == list(range(len(pts)))
        assert better.length <= plain.length + 1e-9
        assert opt - 1e-9 <= better.length <= 1.1 * opt + 1e-9


def test_cycle_is_networkx_christofides_from_the_root():
    pts = np.random.default_rng(2).uniform(0, 10, (30, 2))
    D = distance_matrix(pts)
    cyc = christofides_cycle(D, root=4)
    assert cyc[0] == 4 and sorted(cyc.tolist()) == list(range(30))
    G = nx.complete_graph(30)
    for i, j in G.edges:
        G[i][j]["weight"] = D[i, j]
    ref = nx.algorithms.approximation.christofides(G)
    assert tour_length(pts, cyc, closed=True) == pytest.approx(tour_length(pts, ref[:-1], True))


def test_duplicate_points_and_tiny_sets():
    pts = np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    assert christofides_tsp(pts, closed=True).length == pytest.approx(4.0)
    for n in (1, 2, 3):
        assert christofides_tsp(pts[:n]).order.shape == (n,)


def test_open_path_from_a_fixed_start():
    line = np.array([[3.0, 0.0], [1.0, 0.0], [2.0, 0.0], [4.0, 0.0]])
    tour = christofides_tsp(line, start=(0.0, 0.0), improve=True)
    assert tour.order.tolist() == [1, 2, 0, 3] and tour.length == pytest.approx(4.0)


def test_solver_protocol():
    pts = np.random.default_rng(3).uniform(0, 1, (25, 3))
    for improve, name in ((False, "christofides"), (True, "christofides+2opt")):
        solve = ChristofidesSolver(improve=improve)
        assert solve.name == name
        tour = solve(pts, time_limit_s=0.1, seed=9, closed=True)
        ref = christofides_tsp(pts, closed=True, improve=improve, kicks=200, seed=9)
        assert tour.order.tolist() == ref.order.tolist()
    with pytest.raises(InputError):
        ChristofidesSolver(kicks=-1)

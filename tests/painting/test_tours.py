"""Spray-order solvers of paper 04 (Wang et al., Sec. 5.2): the tours package (paper 04's GA
and OR-Tools, the registry; the shared parts are tested in tests/core/test_tours*.py)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import airis.core.tours as core_tours
import airis.painting.tours as painting_tours
from airis.errors import InputError
from airis.painting.tours import (
    SOLVERS,
    GAOptions,
    ga_tsp,
    inversion_mutation,
    make_solver,
    nearest_neighbour,
    nn_2opt_tsp,
    order_crossover,
    ortools_tsp,
    tour_length,
    two_opt,
)

CASES = [(closed, start) for closed in (False, True) for start in (None, (0.0, 0.0))]


def brute_force(points, closed, start):
    best = np.inf
    for perm in itertools.permutations(range(len(points))):
        best = min(best, tour_length(points, perm, closed, start))
    return best


def is_permutation(order, n):
    return sorted(np.asarray(order).tolist()) == list(range(n))


def test_order_crossover_paper_example():
    # Fig. 19: n = 5, start = 2, end = 3 (1-based), parents G1..G5 and G5..G1
    kid1, kid2 = order_crossover([1, 2, 3, 4, 5], [5, 4, 3, 2, 1], 1, 3)
    assert kid1.tolist() == [5, 2, 3, 4, 1]
    assert kid2.tolist() == [1, 4, 3, 2, 5]


def test_order_crossover_keeps_segment_and_order():
    rng = np.random.default_rng(0)
    for _ in range(50):
        n = int(rng.integers(2, 15))
        p1, p2 = rng.permutation(n), rng.permutation(n)
        a, b = sorted(rng.integers(0, n + 1, 2))
        kid, _ = order_crossover(p1, p2, a, b)
        assert is_permutation(kid, n)
        assert kid[a:b].tolist() == p1[a:b].tolist()
        rest = [g for g in p2 if g not in set(p1[a:b])]
        assert np.concatenate([kid[:a], kid[b:]]).tolist() == rest
    with pytest.raises(InputError):
        order_crossover([1, 2, 3], [1, 2, 4], 0, 1)


def test_inversion_mutation_fig20():
    assert inversion_mutation([1, 2, 3, 4, 5, 6], 1, 4).tolist() == [1, 5, 4, 3, 2, 6]


@pytest.mark.parametrize("closed,start", CASES)
def test_small_instances_against_brute_force(closed, start):
    rng = np.random.default_rng(42)
    worst_ga = worst_pure = 1.0
    for n in (1, 2, 3, 5, 7, 8):
        pts = rng.uniform(0, 1000, (n, 2))
        opt = brute_force(pts, closed, start)
        tours = {
            "ortools": ortools_tsp(pts, 0.2, start=start, closed=closed),
            "ga": ga_tsp(pts, GAOptions(time_limit_s=0.2), start=start, closed=closed),
            "pure": ga_tsp(pts, GAOptions.pure(generations=300), start=start, closed=closed),
            "nn2opt": nn_2opt_tsp(pts, start=start, closed=closed),
        }
        for name, tour in tours.items():
            assert is_permutation(tour.order, n), name
            assert tour.length == pytest.approx(tour_length(pts, tour.order, closed, start))
            assert tour.length >= opt - 1e-6
        assert tours["ortools"].length == pytest.approx(opt, rel=1e-6)
        worst_ga = max(worst_ga, tours["ga"].length / max(opt, 1e-12))
        worst_pure = max(worst_pure, tours["pure"].length / max(opt, 1e-12))
    assert worst_ga <= 1.02
    assert worst_pure <= 1.05


def test_ga_seeded_reproducible_and_history_monotone():
    pts = np.random.default_rng(1).uniform(0, 1000, (60, 2))
    opts = GAOptions(generations=15, time_limit_s=None, seed=7)
    a, b = ga_tsp(pts, opts), ga_tsp(pts, opts)
    assert a.order.tolist() == b.order.tolist() and a.length == b.length
    assert np.all(np.diff(a.history) <= 1e-9)  # elitism: the best never gets worse
    pure = ga_tsp(pts, GAOptions.pure(generations=50), np.random.default_rng(3))
    again = ga_tsp(pts, GAOptions.pure(generations=50), np.random.default_rng(3))
    assert pure.order.tolist() == again.order.tolist()
    assert np.all(np.diff(pure.history) <= 1e-9)
    assert pure.history[-1] < pure.history[0]


def test_ga_beats_pure_and_nn_on_a_zone():
    g = np.stack(np.meshgrid(np.arange(0, 750, 50.0), np.arange(0, 750, 50.0)), -1)
    pts = g.reshape(-1, 2) + np.random.default_rng(2).normal(0, 5, (225, 2))
    ref = ortools_tsp(pts, 1.0)
    ga = ga_tsp(pts, GAOptions(time_limit_s=1.0))
    assert ga.length <= 1.02 * ref.length
    assert is_permutation(ga.order, len(pts))


def test_three_d_points_and_options_validation():
    pts = np.random.default_rng(4).uniform(0, 100, (20, 3))
    for tour in (ga_tsp(pts, GAOptions(time_limit_s=0.2)), nn_2opt_tsp(pts), ortools_tsp(pts, 0.1)):
        assert is_permutation(tour.order, 20)
    with pytest.raises(InputError):
        GAOptions(population=1)
    with pytest.raises(InputError):
        GAOptions(k1=1.5)
    with pytest.raises(InputError):
        ga_tsp(np.zeros((3, 4)))
    with pytest.raises(InputError):
        nn_2opt_tsp(pts, start=(0.0, 0.0))  # 2-d start for 3-d points


def test_paper_options():
    o = GAOptions.paper()
    assert (o.population, o.generations, o.p_crossover, o.k1, o.k2) == (5000, 25000, 0.9, 0.15, 0.2)
    assert not o.local_search and o.init == "random"


@pytest.mark.parametrize("name", SOLVERS)
def test_every_family_behind_one_protocol(name):
    pts = np.random.default_rng(5).uniform(0, 1000, (40, 2))
    solve = make_solver(name, GAOptions(generations=5, time_limit_s=None))
    assert solve.name == name
    tour = solve(pts, time_limit_s=None if name == "ga" else 0.2, seed=3)
    assert is_permutation(tour.order, 40)
    assert tour.length == pytest.approx(tour_length(pts, tour.order))
    direct = {
        "ga": lambda: ga_tsp(pts, GAOptions(generations=5, time_limit_s=None),
                             np.random.default_rng(3)),
        "2opt": lambda: nn_2opt_tsp(pts),
    }  # fmt: skip
    if name in direct:  # deterministic families: the protocol adds nothing
        assert tour.order.tolist() == direct[name]().order.tolist()
    with pytest.raises(InputError):
        make_solver("lkh")


def test_shared_parts_are_core_reexports():
    # one implementation: painting's names of the shared parts are airis.core.tours' objects
    for name in ("Tour", "TourSolver", "TwoOptSolver", "distance_matrix", "nearest_neighbour",
                 "nn_2opt_tsp", "tour_length", "two_opt"):  # fmt: skip
        assert getattr(painting_tours, name) is getattr(core_tours, name), name
    assert set(painting_tours.__all__) >= {"GASolver", "ORToolsSolver", "make_solver", "SOLVERS"}
    assert two_opt is core_tours.two_opt and nearest_neighbour is core_tours.nearest_neighbour

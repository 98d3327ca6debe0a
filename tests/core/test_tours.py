"""The shared tour parts (airis.core.tours base, moves, nn2opt): path model, length, 2-opt."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from airis.core.tours import (
    CycleProblem,
    TwoOptSolver,
    check_order,
    distance_matrix,
    double_bridge,
    iterated_local_search,
    nearest_neighbour,
    nn_2opt_tsp,
    tour_length,
    two_opt,
)
from airis.errors import InputError

CASES = [(closed, start) for closed in (False, True) for start in (None, (0.0, 0.0))]


def is_permutation(order, n):
    return sorted(np.asarray(order).tolist()) == list(range(n))


def test_tour_length_by_hand():
    pts = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 4.0]])
    assert tour_length(pts, [0, 1, 2]) == 7.0
    assert tour_length(pts, [0, 1, 2], closed=True) == 12.0
    assert tour_length(pts, [1, 2], start=(0.0, 0.0)) == 7.0  # start not in the order
    assert tour_length(pts[1:], [0, 1], closed=True, start=(0.0, 0.0)) == 12.0
    assert distance_matrix(pts)[0, 2] == 5.0


@pytest.mark.parametrize("closed,start", CASES)
def test_cycle_problem_lengths_and_round_trip(closed, start):
    rng = np.random.default_rng(0)
    pts = rng.uniform(0, 10, (7, 2))
    prob = CycleProblem(pts, None if start is None else np.asarray(start), closed)
    pop = np.array([rng.permutation(7) for _ in range(5)])
    ref = [tour_length(pts, o, closed, start) for o in pop]
    assert np.allclose(prob.lengths(pop), ref)
    for o in pop:
        assert prob.from_cycle(prob.to_cycle(o)).tolist() == o.tolist()


def test_input_errors():
    with pytest.raises(InputError):
        tour_length(np.zeros((3, 4)), [0, 1, 2])
    with pytest.raises(InputError):
        nn_2opt_tsp(np.zeros((0, 2)))
    with pytest.raises(InputError):
        nn_2opt_tsp(np.array([[0.0, np.nan]]))
    with pytest.raises(InputError):
        nn_2opt_tsp(np.zeros((3, 3)), start=(0.0, 0.0))  # 2-d start for 3-d points
    with pytest.raises(InputError):
        check_order([0, 0, 1], 3)


def test_nearest_neighbour_from_start():
    pts = np.array([[5.0, 0.0], [1.0, 0.0], [3.0, 0.0]])
    assert nearest_neighbour(pts, start=(0.0, 0.0)).tolist() == [1, 2, 0]
    assert nearest_neighbour(pts).tolist() == [0, 2, 1]


@pytest.mark.parametrize("closed,start", CASES)
def test_nn_2opt_small_instances_never_below_brute_force(closed, start):
    rng = np.random.default_rng(42)
    for n in (1, 2, 3, 5, 7):
        pts = rng.uniform(0, 1000, (n, 2))
        best = min(tour_length(pts, p, closed, start) for p in itertools.permutations(range(n)))
        tour = TwoOptSolver()(pts, start=start, closed=closed)
        assert is_permutation(tour.order, n)
        assert tour.length == pytest.approx(tour_length(pts, tour.order, closed, start))
        assert best - 1e-9 <= tour.length <= 1.2 * best + 1e-9


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(1, 40),
    closed=st.booleans(),
    with_start=st.booleans(),
    or_opt=st.booleans(),
    neighbours=st.sampled_from([None, 3, 8]),
)
def test_two_opt_never_lengthens(seed, n, closed, with_start, or_opt, neighbours):
    rng = np.random.default_rng(seed)
    pts = rng.uniform(0, 1000, (n, 2))
    start = rng.uniform(0, 1000, 2) if with_start else None
    order = rng.permutation(n)
    new = two_opt(pts, order, start=start, closed=closed, or_opt=or_opt, neighbours=neighbours)
    assert is_permutation(new, n)
    before = tour_length(pts, order, closed, start)
    assert tour_length(pts, new, closed, start) <= before + 1e-9 * max(before, 1.0)


def test_two_opt_untangles_a_crossing():
    sq = np.array([[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]])  # 0-1-2-3 crosses
    new = two_opt(sq, [0, 1, 2, 3], closed=True)
    assert tour_length(sq, new, closed=True) == pytest.approx(4.0)


def test_iterated_local_search_never_longer_and_seeded():
    rng = np.random.default_rng(8)
    pts = rng.uniform(0, 100, (60, 2))
    prob = CycleProblem(pts, None, True)
    order = rng.permutation(60)
    nbr = prob.neighbours(8)
    ls = iterated_local_search(prob, order, nbr, 0, np.random.default_rng(0))
    ils = iterated_local_search(prob, order, nbr, 100, np.random.default_rng(0))
    again = iterated_local_search(prob, order, nbr, 100, np.random.default_rng(0))
    assert ils.tolist() == again.tolist() and is_permutation(ils, 60)
    lengths = [tour_length(pts, o, True) for o in (order, ls, ils)]
    assert lengths[2] <= lengths[1] <= lengths[0]
    kid = double_bridge(np.random.default_rng(1), np.arange(20))
    assert is_permutation(kid, 20) and kid.tolist() != list(range(20))

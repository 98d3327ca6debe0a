"""The Held–Karp DP (airis.core.tours.exact) against brute-force enumeration."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from airis.core.tours import MAX_POINTS, HeldKarpSolver, held_karp_tsp, tour_length
from airis.errors import InputError

CASES = [(closed, start) for closed in (False, True) for start in (None, "point")]


def brute_force(points, closed, start):
    """The shortest length over all n! orders, in one numpy expression."""
    perms = np.array(list(itertools.permutations(range(len(points)))))
    seq = points[perms]  # (P, n, dim)
    if start is not None:
        seq = np.concatenate([np.broadcast_to(start, (len(seq), 1, len(start))), seq], axis=1)
    if closed:
        seq = np.concatenate([seq, seq[:, :1]], axis=1)
    return float(np.linalg.norm(np.diff(seq, axis=1), axis=2).sum(axis=1).min())


@pytest.mark.parametrize("closed,start", CASES)
def test_held_karp_equals_brute_force(closed, start):
    rng = np.random.default_rng(7)
    for n in range(1, 9):
        for dim in (2, 3):
            pts = rng.uniform(-50, 50, (n, dim))
            s = rng.uniform(-50, 50, dim) if start else None
            tour = held_karp_tsp(pts, start=s, closed=closed)
            assert sorted(tour.order.tolist()) == list(range(n))
            assert tour.length == pytest.approx(tour_length(pts, tour.order, closed, s), abs=1e-12)
            assert tour.length == pytest.approx(brute_force(pts, closed, s), rel=1e-12, abs=1e-12)


def test_held_karp_on_a_known_instance():
    # points on a circle: the optimum closed tour is the polygon in angular order
    ang = np.random.default_rng(3).permutation(
        np.linspace(0, 2 * np.pi, MAX_POINTS, endpoint=False)
    )
    pts = np.c_[np.cos(ang), np.sin(ang)]
    polygon = MAX_POINTS * 2 * np.sin(np.pi / MAX_POINTS)
    assert held_karp_tsp(pts, closed=True).length == pytest.approx(polygon, rel=1e-12)
    # open path: the polygon minus one side
    assert held_karp_tsp(pts).length == pytest.approx(
        polygon * (MAX_POINTS - 1) / MAX_POINTS, rel=1e-12
    )


def test_solver_protocol_and_limit():
    pts = np.random.default_rng(1).uniform(0, 1, (6, 2))
    solve = HeldKarpSolver()
    assert solve.name == "exact"
    assert solve(pts, time_limit_s=1.0, seed=5).length == held_karp_tsp(pts).length
    with pytest.raises(InputError, match="at most 12"):
        held_karp_tsp(np.zeros((MAX_POINTS + 1, 2)))

"""LKH-3 through elkai (airis.core.tours.lkh) against the exact Held–Karp tour."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("elkai")

from airis.core.tours import (
    ChristofidesSolver,
    LKHSolver,
    christofides_tsp,
    held_karp_tsp,
    lkh_tsp,
    tour_length,
)
from airis.errors import InputError

CASES = [(closed, start) for closed in (False, True) for start in (None, "point")]


@pytest.mark.parametrize("closed,start", CASES)
@pytest.mark.parametrize("polish", [False, True])
def test_lkh_equals_the_exact_tour_on_small_instances(closed, start, polish):
    rng = np.random.default_rng(21)
    for _ in range(12):
        n = int(rng.integers(1, 12))
        pts = rng.uniform(0, 1000, (n, 2))
        s = rng.uniform(0, 1000, 2) if start else None
        tour = lkh_tsp(pts, start=s, closed=closed, polish=polish)
        assert sorted(tour.order.tolist()) == list(range(n))
        assert tour.length == pytest.approx(tour_length(pts, tour.order, closed, s))
        opt = held_karp_tsp(pts, start=s, closed=closed).length
        assert tour.length == pytest.approx(opt, rel=1e-6, abs=1e-9)


def waypoint_grid(nx_, ny_, spacing=0.05):
    g = np.stack(np.meshgrid(np.arange(nx_) * spacing, np.arange(ny_) * spacing), -1)
    g = g.reshape(-1, 2)
    return np.c_[g, 0.1 * np.sin(5 * g[:, 0]) + 0.05 * g[:, 1] ** 2]  # a curved surface


@pytest.mark.parametrize("closed", [True, False])
def test_improved_christofides_within_two_percent_of_lkh(closed):
    rng = np.random.default_rng(4)
    for pts in (waypoint_grid(9, 14), waypoint_grid(12, 12)[:, :2], rng.uniform(0, 1, (130, 3))):
        lkh = lkh_tsp(pts, closed=closed)
        plain = christofides_tsp(pts, closed=closed)
        improved = ChristofidesSolver(improve=True)(pts, closed=closed)
        assert lkh.length <= improved.length + 1e-9 <= plain.length + 2e-9
        assert improved.length <= 1.02 * lkh.length


def test_solver_protocol_and_options():
    pts = np.random.default_rng(5).uniform(0, 1, (15, 3))
    solve = LKHSolver()
    assert solve.name == "lkh"
    assert solve(pts, time_limit_s=0.1, seed=3).length == lkh_tsp(pts).length
    with pytest.raises(InputError):
        LKHSolver(runs=0)

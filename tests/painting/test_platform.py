"""Platform planning of paper 04 (Wang et al.): envelope, Eq. 30 cover, partition, stop order."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from airis.errors import InfeasibleError, InputError
from airis.painting.platform import (
    PAPER_STOP_SEQUENCE,
    TABLE2_CENTRES_XY,
    assign_zones,
    circle_cover,
    circles_per_axis,
    envelope_rectangle,
    partition,
    principal_axis,
    stop_distances,
    stop_order,
    stop_path_length,
)

R_UR5 = 727.6  # Eq. 13, ERRATA "04"


def rect_of(length: float, width: float):
    corners = np.array([[0, 0], [length, 0], [length, width], [0, width]], dtype=float)
    return envelope_rectangle(corners)


def test_eq30_circle_counts_for_the_roof():
    # the roof's envelope is 2635 x 1959 mm (Sec. 6.2): 3 circles along 2635, 2 along 1959
    assert circles_per_axis(2635.0, R_UR5) == 3
    assert circles_per_axis(1959.0, R_UR5) == 2
    cover = circle_cover(rect_of(2635.0, 1959.0), R_UR5)
    assert len(cover.centres_xy) == 6  # C1..C6 of Table 2
    # h1 ≈ 980 mm (Sec. 6.2), the cell size across the 1959 mm side
    assert cover.h[0] == pytest.approx(980.0, abs=1.0)
    # with the paper's r = 727 mm the cell length is Table 2's 1074 mm row spacing
    cover727 = circle_cover(rect_of(2635.0, 1959.0), 727.0, h=[980.0, 980.0])
    assert cover727.l[0] == pytest.approx(1074.0, abs=0.5)
    assert np.diff(TABLE2_CENTRES_XY[:3, 1]) == pytest.approx([-1074, -1074], abs=1)


def test_circle_cover_cells_inside_circles_and_cover_rectangle():
    rect = rect_of(2635.0, 1959.0)
    cover = circle_cover(rect, R_UR5)
    assert np.all(cover.l[:, None] ** 2 + cover.h[None, :] ** 2 <= 4 * R_UR5**2 + 1e-6)
    rng = np.random.default_rng(0)
    uv = rng.uniform(-0.5, 0.5, (2000, 2)) * [rect.length, rect.width]
    d = np.linalg.norm(uv[:, None, :] - cover.centres_uv[None], axis=2).min(axis=1)
    assert d.max() <= R_UR5
    with pytest.raises(InputError):
        circle_cover(rect, R_UR5, h=[700.0, 700.0])  # does not span 1959 mm


@pytest.mark.parametrize("angle", [0.0, 0.3, -1.1, 1.5])
def test_envelope_recovers_rotated_rectangle(angle):
    u, v = np.meshgrid(np.linspace(-1317.5, 1317.5, 54), np.linspace(-979.5, 979.5, 40))
    uv = np.column_stack([u.ravel(), v.ravel()])
    c, s = math.cos(angle), math.sin(angle)
    xy = uv @ np.array([[c, -s], [s, c]]).T + [500.0, -200.0]
    for method in ("principal", "min_area"):
        rect = envelope_rectangle(xy, method)
        assert rect.length == pytest.approx(2635.0, abs=1e-6)
        assert rect.width == pytest.approx(1959.0, abs=1e-6)
        assert rect.centre == pytest.approx([500.0, -200.0], abs=1e-6)
        assert math.cos(2 * (rect.angle - angle)) == pytest.approx(1.0, abs=1e-9)
    assert math.cos(2 * (principal_axis(xy).angle - angle)) == pytest.approx(1.0, abs=1e-9)


def test_min_area_never_larger_than_principal():
    rng = np.random.default_rng(3)
    for _ in range(10):
        xy = rng.normal(size=(50, 2)) * [300.0, 100.0]
        assert envelope_rectangle(xy, "min_area").area <= envelope_rectangle(xy).area + 1e-6


def brute_force(stops, start, metric, closed):
    best = math.inf
    for perm in itertools.permutations(range(len(stops))):
        best = min(best, stop_path_length(stops, perm, start, metric, closed))
    return best


@pytest.mark.parametrize("metric", ["euclidean", "manhattan", "chebyshev"])
@pytest.mark.parametrize("closed", [False, True])
def test_stop_order_is_optimal(metric, closed):
    rng = np.random.default_rng(11)
    for k in (1, 2, 5, 7):
        stops = rng.uniform(-2000, 2000, (k, 2))
        res = stop_order(stops, (100.0, -50.0), metric, closed)
        assert sorted(res.order.tolist()) == list(range(k))
        assert res.length == pytest.approx(
            stop_path_length(stops, res.order, (100.0, -50.0), metric, closed)
        )
        assert res.length == pytest.approx(brute_force(stops, (100.0, -50.0), metric, closed))


@pytest.mark.parametrize("metric", ["euclidean", "manhattan", "chebyshev"])
@pytest.mark.parametrize("closed", [False, True])
def test_paper_sequence_is_not_optimal(metric, closed):
    # ERRATA "04": C1 C2 C3 C6 C5 C4 is not the shortest from (0, 0) under these metrics
    best = stop_order(TABLE2_CENTRES_XY, (0.0, 0.0), metric, closed)
    paper = stop_path_length(TABLE2_CENTRES_XY, PAPER_STOP_SEQUENCE, (0.0, 0.0), metric, closed)
    assert best.length < paper - 100.0
    assert tuple(best.order) != PAPER_STOP_SEQUENCE


def test_stop_distances_and_errors():
    assert stop_distances([0, 0], [3, 4]) == pytest.approx(5.0)
    assert stop_distances([0, 0], [3, 4], "manhattan") == pytest.approx(7.0)
    assert stop_distances([0, 0], [3, 4], "chebyshev") == pytest.approx(4.0)
    with pytest.raises(InputError, match="halton"):
        stop_order(TABLE2_CENTRES_XY, metric="halton")  # type: ignore[arg-type]
    with pytest.raises(InputError):
        stop_order(np.zeros((10, 2)))


def cylinder(radius: float, core: float = 75.5):
    def in_recommended(points, stop):
        r = np.hypot(points[:, 0] - stop[0], points[:, 1] - stop[1])
        return (r <= radius) & (r >= core)

    return in_recommended


def roof_points(seed=0):
    g = np.stack(np.meshgrid(np.arange(0, 1959, 50.0), np.arange(0, 2635, 50.0)), -1)
    g = g.reshape(-1, 2) + np.random.default_rng(seed).normal(0, 3, (g.size // 2, 2))
    return np.column_stack([g, np.full(len(g), 1000.0)])


def test_partition_of_roof_like_points():
    pts = roof_points()
    part = partition(pts, R_UR5, cylinder(R_UR5), step=40.0)
    # Table 2's structure: six stops, two columns across the width, three rows
    assert part.stops.shape == (6, 3)
    assert part.cover.n_long == 3 and part.cover.n_short == 2
    # every point in exactly one zone, from a stop that reaches it
    assert part.zone_of_point.shape == (len(pts),)
    assert part.zone_of_point.min() >= 0 and part.zone_of_point.max() < 6
    d = np.hypot(*(pts[:, :2] - part.stops[part.zone_of_point, :2]).T)
    assert d.max() <= R_UR5
    assert part.n_nonrecommended == int((~part.recommended).sum())
    assert np.all(part.stops[:, 2] == 1000.0)


def nonrecommended(pts, rec, centres_xy):
    ok = np.zeros(len(pts), bool)
    for c in centres_xy:
        ok |= rec(pts, np.array([c[0], c[1], 0.0]))
    return int((~ok).sum())


def centred_grid(slack, step):
    k = np.arange(-100, 101)
    g = slack / 2 + step * k
    return g[(g >= -1e-9) & (g <= slack + 1e-9)]


def test_partition_minimises_nonrecommended_over_search_space():
    # toy case: a 1500 x 300 mm strip, 2 x 1 circles of r = 800 mm with a large 200 mm
    # core, so the offsets matter; an independent loop over the same (h, P_u, P_v) grid
    rng = np.random.default_rng(5)
    xy = rng.uniform([0, 0], [1500, 300], (300, 2))
    xy[:4] = [[0, 0], [1500, 0], [1500, 300], [0, 300]]
    pts = np.column_stack([xy, np.zeros(len(xy))])
    r, step = 800.0, 50.0
    rec = cylinder(r, core=200.0)
    part = partition(pts, r, rec, step=step)
    rect = part.rectangle
    assert part.n_nonrecommended == nonrecommended(pts, rec, part.cover.centres_xy)
    h_cap = math.sqrt(4 * r**2 - (rect.length / 2) ** 2)
    best = math.inf
    for h in rect.width + step * np.arange(0, 100):
        if h > h_cap:
            break
        l = math.sqrt(4 * r**2 - h**2)
        for pu in centred_grid(2 * l - rect.length, step):
            for pv in centred_grid(h - rect.width, step):
                cover = circle_cover(rect, r, h=[h], offset=(pu, pv))
                best = min(best, nonrecommended(pts, rec, cover.centres_xy))
    assert part.n_nonrecommended == best
    # the search found something better than the default centred cover
    assert best < nonrecommended(pts, rec, circle_cover(rect, r).centres_xy)


def test_assign_zones_greedy_and_leftovers():
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [9.0, 0.0]])
    rec = np.array([[1, 1, 0, 0], [0, 1, 1, 0]], dtype=bool)
    reach = np.array([[1, 1, 1, 0], [0, 1, 1, 1]], dtype=bool)
    zone = assign_zones(pts, rec, reach, np.array([[0.0, 0.0], [2.0, 0.0]]))
    assert zone.tolist() == [0, 0, 1, 1]


def test_partition_unreachable_raises():
    pts = roof_points()

    def nowhere(points, stop):
        return np.zeros(len(points), dtype=bool)

    with pytest.raises(InfeasibleError) as err:
        partition(pts, R_UR5, nowhere, in_reach=nowhere, step=80.0)
    assert err.value.reason == "reach"

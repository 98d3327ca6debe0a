"""costmap: Eq. 1 and Eq. 2 mappings, polygon masks, the guard-rail band, Nav2's inflation
formula, Bresenham ray clearing and the protecting layer order, on hand-computed cases."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from matplotlib.path import Path as MplPath

from airis.core.costmap import (
    FREE,
    INSCRIBED,
    LETHAL,
    UNKNOWN,
    Layer,
    band_inside,
    combine,
    inflation,
    obstacle_costs,
    obstacle_layer,
    polygon_mask,
    static_layer,
)
from airis.core.occupancy_grid import OccupancyGrid
from airis.errors import InputError


def test_static_layer_eq1():
    occ = np.array([[0, 100, -1], [50, 99, 0]], np.int8)
    g = OccupancyGrid(occ, 0.1)
    assert static_layer(g).tolist() == [[0, 254, 255], [0, 0, 0]]
    assert static_layer(occ, lethal_threshold=50).tolist() == [[0, 254, 255], [254, 254, 0]]
    assert static_layer(g).dtype == np.uint8
    assert (FREE, INSCRIBED, LETHAL, UNKNOWN) == (0, 253, 254, 255)


def test_polygon_mask_rectangle_and_origin():
    # a 1.0 x 0.5 m rectangle from (0.2, 0.1) on a 0.1 m grid with origin (-0.5, -0.5)
    m = polygon_mask((20, 30), 0.1, (-0.5, -0.5), [[0.2, 0.1], [1.2, 0.1], [1.2, 0.6], [0.2, 0.6]])
    iy, ix = np.nonzero(m)
    assert (ix.min(), ix.max(), iy.min(), iy.max()) == (7, 16, 6, 10)
    assert m.sum() == 10 * 5


def test_polygon_mask_matches_an_independent_point_in_polygon():
    rng = np.random.default_rng(2)
    poly = np.array([[0.3, 0.2], [3.1, 0.7], [2.2, 2.9], [1.4, 1.5], [0.2, 2.4]])
    poly += rng.normal(0.0, 0.01, poly.shape)
    shape, res, origin = (35, 40), 0.083, (-0.1, -0.2)
    m = polygon_mask(shape, res, origin, poly)
    iy, ix = np.mgrid[0 : shape[0], 0 : shape[1]]
    centres = np.stack([origin[0] + (ix + 0.5) * res, origin[1] + (iy + 0.5) * res], -1)
    ref = MplPath(poly).contains_points(centres.reshape(-1, 2)).reshape(shape)
    np.testing.assert_array_equal(m, ref)
    assert m.any()


def test_polygon_mask_clips_to_the_map_and_takes_shapely_holes():
    m = polygon_mask((4, 4), 1.0, (0.0, 0.0), [[-5, -5], [2, -5], [2, 2], [-5, 2]])
    assert m.tolist() == [
        [True, True, False, False],
        [True, True, False, False],
        [False] * 4,
        [False] * 4,
    ]
    assert not polygon_mask((4, 4), 1.0, (0.0, 0.0), [[10, 10], [11, 10], [11, 11]]).any()
    ring = shapely.Polygon([(0, 0), (5, 0), (5, 5), (0, 5)], [[(1, 1), (4, 1), (4, 4), (1, 4)]])
    m = polygon_mask((5, 5), 1.0, (0.0, 0.0), ring)
    assert m.sum() == 25 - 9 and not m[2, 2]


@pytest.mark.parametrize(
    ("poly", "text"),
    [
        ([[0, 0], [1, 1]], "at least 3"),
        ([[0, 0], [1, 1], [2, 2]], "no area"),
        ([[0, 0], [2, 2], [2, 0], [0, 2]], "is invalid"),
        ([[0, 0], [1, math.nan], [2, 0]], "finite"),
    ],
)
def test_polygon_errors(poly, text):
    with pytest.raises(InputError, match=text) as exc:
        polygon_mask((5, 5), 1.0, (0.0, 0.0), poly)
    assert exc.value.param == "polygon"


def test_band_inside_is_the_inner_ring():
    mask = np.zeros((12, 14), bool)
    mask[2:10, 3:12] = True  # 8 x 9 block
    band = band_inside(mask, 0.2, 0.1)  # two cells wide
    inner = np.zeros_like(mask)
    inner[4:8, 5:10] = True
    np.testing.assert_array_equal(band, mask & ~inner)
    assert not band_inside(mask, 0.0, 0.1).any()
    # the map's edge is a border too
    full = np.ones((5, 5), bool)
    b = band_inside(full, 0.1, 0.1)
    assert b.sum() == 25 - 9 and not b[2, 2]


def test_band_inside_uses_euclidean_distance():
    # an L-shaped inner corner: the cell diagonal to the notch is sqrt(2) cells from it
    mask = np.ones((6, 6), bool)
    mask[0, 0] = False
    # (1, 1) is sqrt(2) cells from the notch (0, 0) and 2 from the map's edge
    assert not band_inside(mask, 0.1, 0.1)[1, 1]
    assert band_inside(mask, 0.15, 0.1)[1, 1]
    assert band_inside(mask, 0.1, 0.1)[0, 1] and band_inside(mask, 0.1, 0.1)[1, 0]


def nav2_cost(d: float, radius: float, scaling: float, inscribed: float) -> int:
    """Nav2 InflationLayer::computeCost with the distance in metres (ties at the
    inscribed radius and the radius taken inside, up to float rounding)."""
    if d == 0.0:
        return 254
    if d <= inscribed + 1e-12:
        return 253
    if d > radius + 1e-12:
        return 0
    return int(252 * math.exp(-scaling * (d - inscribed)))


@pytest.mark.parametrize(("scaling", "inscribed"), [(3.0, 0.0), (10.0, 0.12), (1.0, 0.3)])
def test_inflation_is_nav2s_formula(scaling, inscribed):
    lethal = np.zeros((15, 17), bool)
    lethal[7, 8] = True
    lethal[2, 2] = True
    res, radius = 0.05, 0.45
    out = inflation(lethal, res, radius, scaling, inscribed)
    pts = np.argwhere(lethal)
    for iy in range(15):
        for ix in range(17):
            d = min(math.hypot(ix - px, iy - py) for py, px in pts) * res
            assert out[iy, ix] == nav2_cost(d, radius, scaling, inscribed), (ix, iy, d)
    assert out[7, 8] == LETHAL and out[~lethal].max() <= INSCRIBED


def test_inflation_hand_values():
    lethal = np.zeros((1, 6), bool)
    lethal[0, 0] = True
    out = inflation(lethal, 0.1, 0.35, 2.0, inscribed_radius=0.1)
    # d = 0, 0.1 (inscribed), 0.2, 0.3, 0.4 (> radius), 0.5
    e = [254, 253, math.floor(252 * math.exp(-0.2)), math.floor(252 * math.exp(-0.4)), 0, 0]
    assert out[0].tolist() == e == [254, 253, 206, 168, 0, 0]
    assert not inflation(np.zeros((3, 3), bool), 0.1, 1.0, 1.0).any()


def test_obstacle_layer_ray_clearing():
    # 0.1 m cells, origin (0, 0); sensor in cell (1, 1)
    pts = np.array([[0.65, 0.15], [0.15, 0.55], [0.55, 0.45], [5.0, 5.0], [-0.1, 0.2]])
    obs = obstacle_layer((7, 8), 0.1, (0.0, 0.0), pts, sensor_xy=(0.15, 0.15))
    assert obs.dtype == np.int8
    expected = np.full((7, 8), -1)
    expected[1, 1:6] = 0  # ray east to (6, 1)
    expected[1:5, 1] = 0  # ray north to (1, 5)
    for x, y in [(1, 1), (2, 2), (3, 3), (4, 3)]:  # Bresenham (1, 1) → (5, 4)
        expected[y, x] = 0
    expected[1, 6] = expected[5, 1] = expected[4, 5] = 1
    np.testing.assert_array_equal(obs, expected)
    # without a sensor: hits only; outside points are ignored
    hits = obstacle_layer((7, 8), 0.1, (0.0, 0.0), pts)
    assert sorted(map(tuple, np.argwhere(hits == 1))) == [(1, 6), (4, 5), (5, 1)]
    assert (hits == 0).sum() == 0
    assert obstacle_costs(obs)[1, 6] == LETHAL and obstacle_costs(obs)[1, 2] == FREE
    assert obstacle_costs(obs)[6, 7] == UNKNOWN


def test_obstacle_layer_hit_wins_over_a_crossing_ray_and_sensor_outside():
    pts = np.array([[0.25, 0.05], [0.55, 0.05]])
    obs = obstacle_layer((1, 6), 0.1, (0.0, 0.0), pts, sensor_xy=(-0.35, 0.05))
    assert obs[0].tolist() == [0, 0, 1, 0, 0, 1]


def test_combine_order_and_protection():
    static = np.array([[0, 254, 255, 0]], np.uint8)
    everywhere = np.ones((1, 4), bool)
    corridor = Layer("corridor", everywhere, 10)
    station = Layer("station", np.array([[False, False, False, True]]), 120)
    master = combine(static, [corridor, station])
    assert master.tolist() == [[10, 254, 255, 120]]
    assert static.tolist() == [[0, 254, 255, 0]]  # not modified
    # an unprotected layer (obstacles, Eq. 2) writes anywhere
    clear = Layer("clear", np.array([[False, True, True, False]]), 0, protect=False)
    assert combine(static, [corridor, clear]).tolist() == [[10, 0, 0, 10]]
    # array costs and max: inflation keeps the larger cost
    infl = np.array([[200, 254, 0, 5]], np.uint8)
    layer = Layer("inflation", infl > 0, infl, method="max")
    assert combine(static, [corridor, station, layer]).tolist() == [[200, 254, 255, 120]]
    with pytest.raises(ValueError, match=r"cost must be in 0\.\.255"):
        Layer("bad", everywhere, 300)
    with pytest.raises(ValueError, match="mask"):
        combine(static, [Layer("wrong", np.ones((2, 2), bool), 1)])


def test_band_inside_crop_equals_the_full_map_edt():
    from scipy import ndimage

    rng = np.random.default_rng(5)
    mask = ndimage.binary_opening(rng.random((60, 70)) < 0.7, iterations=2)
    mask[:, :5] = False
    for width in (0.1, 0.25, 0.4):
        full = ndimage.distance_transform_edt(np.pad(mask, 1))[1:-1, 1:-1]
        np.testing.assert_array_equal(
            band_inside(mask, width, 0.05), mask & (full <= width / 0.05 + 1e-9)
        )

"""lidar2d: exact casts against an independent slab (segment–box) reference on random maps,
walls at known distances, circles against the closed form and dense ray marching, beam
layout, range limits, and the seeded noise statistics of the documented accuracy reading."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from airis.core.lidar2d import LidarModel, Scan, cast, cast_many, occupied_mask, scan_points
from airis.core.occupancy_grid import OccupancyGrid, grid_from_rectangles
from airis.errors import InputError

URG = LidarModel()


def slab_reference(grid, pose, angles, range_min, range_max, unknown_is_obstacle=False):
    """First hit of each beam with the closed boxes of the obstacle cells (slab method),
    plus, when unknown is an obstacle, four large boxes around the map."""
    occ = grid.occupancy
    res, (ox, oy, _) = grid.resolution, grid.origin
    mask = (occ >= 65) | ((occ < 0) & unknown_is_obstacle)
    iy, ix = np.nonzero(mask)
    boxes = [np.c_[ox + ix * res, oy + iy * res, ox + (ix + 1) * res, oy + (iy + 1) * res]]
    if unknown_is_obstacle:
        big, (sx, sy) = 1e3, grid.size_xy
        boxes.append(
            np.array(
                [
                    [ox - big, oy - big, ox, oy + sy + big],
                    [ox + sx, oy - big, ox + sx + big, oy + sy + big],
                    [ox - big, oy - big, ox + sx + big, oy],
                    [ox - big, oy + sy, ox + sx + big, oy + sy + big],
                ]
            )
        )
    b = np.concatenate(boxes)
    x, y, yaw = pose
    th = yaw + np.asarray(angles)
    dx, dy = np.cos(th)[:, None], np.sin(th)[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        tx1, tx2 = (b[:, 0] - x) / dx, (b[:, 2] - x) / dx
        ty1, ty2 = (b[:, 1] - y) / dy, (b[:, 3] - y) / dy
    t_in = np.maximum(np.minimum(tx1, tx2), np.minimum(ty1, ty2))
    t_out = np.minimum(np.maximum(tx1, tx2), np.maximum(ty1, ty2))
    hit = (t_in <= t_out) & (t_out >= 0.0)
    t = (
        np.where(hit, np.maximum(t_in, 0.0), np.inf).min(axis=1)
        if b.size
        else np.full(th.size, np.inf)
    )
    return np.where((t >= range_min) & (t <= range_max), t, np.inf)


def random_grid(rng, unknown=False):
    h, w = rng.integers(15, 40, size=2)
    res = float(rng.choice([0.05, 0.1, 0.137]))
    p = rng.random((h, w))
    occ = np.where(p < 0.12, 100, 0).astype(np.int8)
    occ[(p > 0.12) & (p < 0.18)] = 70  # occupied by the 65 threshold
    occ[(p > 0.18) & (p < 0.22)] = 40  # free by it
    if unknown:
        occ[(p > 0.22) & (p < 0.3)] = -1
    origin = (float(rng.uniform(-3, 3)), float(rng.uniform(-3, 3)), 0.0)
    return OccupancyGrid(occ, res, origin)


def free_poses(rng, grid, n):
    occ = grid.occupancy
    iy, ix = np.nonzero(occ == 0)
    k = rng.integers(0, iy.size, n)
    xy = grid.cell_center(np.c_[ix[k], iy[k]]) + rng.uniform(-0.49, 0.49, (n, 2)) * grid.resolution
    return np.c_[xy, rng.uniform(-math.pi, math.pi, n)]


def box_room(size=8.0, res=0.05):
    """A closed square room, walls one cell thick, inner faces at res and size - res."""
    return grid_from_rectangles(
        (size, size),
        res,
        [
            (0, 0, size, res),
            (0, size - res, size, size),
            (0, 0, res, size),
            (size - res, 0, size, size),
        ],
    )


# --- the beam layout -------------------------------------------------------------------


def test_urg_beam_count_and_angle_order():
    a = URG.angles()
    assert URG.beams == 667 == a.size  # floor(240 / 0.36 + 1e-9) + 1
    assert a[0] == -math.radians(120.0) and a[-1] == math.radians(120.0)
    assert np.all(np.diff(a) > 0)
    np.testing.assert_allclose(np.diff(a), math.radians(240.0) / 666, rtol=0, atol=1e-15)
    assert URG.angle_increment >= URG.angle_step
    assert URG.period == 0.1


@pytest.mark.parametrize("n", [2, 3, 181, 667, 682, 683, 1081])
def test_with_beams_round_trips(n):
    m = URG.with_beams(n)
    assert m.beams == n and m.angles().size == n
    assert m.angles()[0] == -URG.fov / 2 and m.angles()[-1] == URG.fov / 2


def test_first_beam_is_minus_half_fov_from_yaw_counter_clockwise():
    # fov 180°: beam 0 looks to the right of the heading, the last to its left
    model = LidarModel(fov=math.pi, angle_step=math.radians(1.0), range_max=10.0)
    assert model.beams == 181
    grid = grid_from_rectangles((6.0, 6.0), 0.1, [(0.0, 0.0, 6.0, 1.0)])  # floor wall y < 1
    for yaw, first in [(0.0, 2.05), (math.pi, None)]:
        # at yaw 0 beam 0 points to −y (the wall 2.05 m away); at yaw π it points to +y
        r = cast(grid, (3.05, 3.05, yaw), model).ranges
        if first is None:
            assert np.isinf(r[0]) and r[-1] == pytest.approx(2.05, abs=1e-12)
        else:
            assert r[0] == pytest.approx(first, abs=1e-12) and np.isinf(r[-1])
    # yaw +π/2 (north): beam 0 looks east, beam 90 north, the last west
    grid = grid_from_rectangles((6.0, 6.0), 0.1, [(5.0, 0.0, 6.0, 6.0)])  # east wall x >= 5
    r = cast(grid, (3.05, 3.05, math.pi / 2), model).ranges
    assert r[0] == pytest.approx(1.95, abs=1e-12)
    assert np.isinf(r[90:]).all()


# --- exact casts against the reference ------------------------------------------------


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("unknown_is_obstacle", [False, True])
def test_exact_cast_equals_slab_reference(seed, unknown_is_obstacle):
    rng = np.random.default_rng(seed)
    grid = random_grid(rng, unknown=True)
    model = LidarModel(range_max=float(rng.uniform(1.0, 6.0)))
    poses = free_poses(rng, grid, 6)
    ranges = cast_many(grid, poses, model, unknown_is_obstacle=unknown_is_obstacle)
    hits = 0
    for pose, r in zip(poses, ranges, strict=True):
        ref = slab_reference(
            grid, pose, model.angles(), model.range_min, model.range_max, unknown_is_obstacle
        )
        np.testing.assert_array_equal(np.isinf(r), np.isinf(ref))
        fin = np.isfinite(ref)
        np.testing.assert_allclose(r[fin], ref[fin], rtol=0, atol=1e-9)
        hits += fin.sum()
        one = cast(grid, pose, model, unknown_is_obstacle=unknown_is_obstacle)
        np.testing.assert_array_equal(one.ranges, r)
    assert hits > 0.3 * ranges.size  # the maps are cluttered enough to test something


def test_random_maps_many_beams_tiny_range_min():
    rng = np.random.default_rng(42)
    grid = random_grid(rng)
    model = LidarModel(fov=2 * math.pi, angle_step=math.radians(0.1), range_min=0.0, range_max=50)
    for pose in free_poses(rng, grid, 4):
        r = cast(grid, pose, model).ranges
        ref = slab_reference(grid, pose, model.angles(), 0.0, 50.0)
        np.testing.assert_array_equal(np.isinf(r), np.isinf(ref))
        fin = np.isfinite(ref)
        np.testing.assert_allclose(r[fin], ref[fin], rtol=0, atol=1e-9)


@pytest.mark.parametrize("x0, y0", [(0.37, 2.51), (1.234, 3.9), (2.6, 1.05)])
@pytest.mark.parametrize("yaw", [0.0, 0.3, -0.45, 1.2])
def test_wall_at_known_distance(x0, y0, yaw):
    # a wall filling x >= 3 over y in [-20, 25]: beam θ hits it at (3 - x0) / cos θ
    grid = grid_from_rectangles((5.0, 45.0), 0.05, [(3.0, -20.0, 5.0, 25.0)], (0.0, -20.0, 0.0))
    model = LidarModel(range_max=12.0)
    r = cast(grid, (x0, y0, yaw), model).ranges
    th = yaw + model.angles()
    expect = (3.0 - x0) / np.cos(th)
    ok = (np.cos(th) > 0) & (expect <= 12.0)
    np.testing.assert_allclose(r[ok], expect[ok], rtol=0, atol=1e-12)
    assert np.isinf(r[~ok]).all()  # beams away from it leave the free map: no return


# --- circles --------------------------------------------------------------------------


def march(x, y, th, circles, step=1e-4, s_max=6.0):
    """The first 1e-4 m sample of the ray inside any disc (dense ray marching)."""
    s = np.arange(0.0, s_max, step)
    px, py = x + s * math.cos(th), y + s * math.sin(th)
    inside = np.zeros(s.size, bool)
    for cx, cy, cr in circles:
        inside |= np.hypot(px - cx, py - cy) <= cr
    return s[np.argmax(inside)] if inside.any() else math.inf


def test_circles_against_closed_form_and_marching():
    rng = np.random.default_rng(7)
    grid = grid_from_rectangles((10.0, 10.0), 0.05)
    circles = np.c_[rng.uniform(2, 8, (6, 2)), rng.uniform(0.1, 0.4, 6)]
    pose = (5.0, 5.0, 0.3)
    model = LidarModel(fov=2 * math.pi, angle_step=math.radians(2.0), range_min=0.0)
    scan = cast(grid, pose, model, circles=circles)
    th = pose[2] + scan.angles
    hits = 0
    for r, t in zip(scan.ranges, th, strict=True):
        ref = march(pose[0], pose[1], t, circles)
        if math.isinf(ref) or ref > model.range_max:
            assert math.isinf(r)
            continue
        hits += 1
        assert ref - 1e-4 <= r <= ref + 1e-12
        p = np.array([pose[0] + r * math.cos(t), pose[1] + r * math.sin(t)])
        gap = np.hypot(*(p - circles[:, :2]).T) - circles[:, 2]
        assert abs(gap.min()) < 1e-12  # the hit lies on a circle
    assert hits > 5


def test_circle_and_wall_nearest_wins_and_inside_is_no_return():
    grid = grid_from_rectangles((6.0, 4.0), 0.05, [(4.0, 0.0, 6.0, 4.0)])
    model = LidarModel()
    mid = model.beams // 2
    r = cast(grid, (1.0, 2.0, 0.0), model, circles=[(2.5, 2.0, 0.25)]).ranges
    assert r[mid] == pytest.approx(1.25, abs=1e-12)
    r = cast(grid, (1.0, 2.0, 0.0), model, circles=[(4.5, 2.0, 0.25)]).ranges  # behind wall
    assert r[mid] == pytest.approx(3.0, abs=1e-12)
    r = cast(grid, (1.0, 2.0, 0.0), model, circles=[(1.0, 2.0, 0.3)]).ranges  # sensor inside
    assert np.isinf(r).all()
    r = cast(grid, (1.0, 2.0, 0.0), model, circles=[(0.5, 2.0, 0.2)]).ranges  # behind sensor
    assert r[mid] == pytest.approx(3.0, abs=1e-12)


# --- range limits ---------------------------------------------------------------------


def test_range_limits_and_inf():
    model = LidarModel()
    mid = model.beams // 2
    for d, finite in [(5.5, True), (5.55, True), (5.65, False), (5.75, False)]:
        grid = grid_from_rectangles((8.0, 2.0), 0.05, [(1.0 + d, 0.0, 8.0, 2.0)])
        r = cast(grid, (1.0, 1.0, 0.0), model).ranges[mid]
        assert (r == pytest.approx(d, abs=1e-12)) if finite else math.isinf(r)
    empty = grid_from_rectangles((3.0, 3.0), 0.05)
    assert np.isinf(cast(empty, (1.5, 1.5, 0.0), model).ranges).all()  # nothing to hit
    # a circle 0.01 m away is below range_min: no return; 0.03 m away is one
    for gap, finite in [(0.01, False), (0.03, True)]:
        r = cast(empty, (1.5, 1.5, 0.0), model, circles=[(1.6 + gap, 1.5, 0.1)]).ranges[mid]
        assert (r == pytest.approx(gap, abs=1e-12)) if finite else math.isinf(r)
    # a sensor in an occupied cell sees 0 everywhere: no return
    wall = grid_from_rectangles((3.0, 3.0), 0.05, [(1.0, 1.0, 2.0, 2.0)])
    assert np.isinf(cast(wall, (1.5, 1.5, 0.0), model).ranges).all()


def test_unknown_cells_and_map_border():
    occ = np.full((40, 40), -1, np.int8)
    occ[10:30, 10:30] = 0
    grid = OccupancyGrid(occ, 0.1)
    model = LidarModel()
    mid = model.beams // 2
    assert np.isinf(cast(grid, (2.05, 2.05, 0.0), model).ranges).all()
    r = cast(grid, (2.05, 2.05, 0.0), model, unknown_is_obstacle=True).ranges
    assert r[mid] == pytest.approx(0.95, abs=1e-12) and np.isfinite(r).all()
    # the map's outside is an obstacle when unknown is
    free = OccupancyGrid(np.zeros((20, 30), np.int8), 0.1)
    r = cast(free, (1.0, 1.0, 0.0), model, unknown_is_obstacle=True).ranges
    assert r[mid] == pytest.approx(2.0, abs=1e-12)
    assert np.isinf(cast(free, (1.0, 1.0, 0.0), model).ranges).all()
    # the threshold: 64 is free, 65 stops a beam
    occ = np.zeros((10, 30), np.int8)
    occ[:, 20] = 64
    occ[:, 25] = 65
    r = cast(OccupancyGrid(occ, 0.1), (0.55, 0.55, 0.0), model).ranges[mid]
    assert r == pytest.approx(1.95, abs=1e-12)
    m = occupied_mask(OccupancyGrid(occ, 0.1), occupied_threshold=64)
    assert m[:, 20].all() and m.sum() == 20


# --- noise ----------------------------------------------------------------------------


def noisy_errors(model, scans=150, seed=3):
    """Errors e = r - s over many seeded scans in an 8 m room (s from 0.5 to 5.6 m)."""
    grid = box_room()
    rng = np.random.default_rng(seed)
    poses = np.c_[rng.uniform(0.55, 7.45, (scans, 2)), rng.uniform(-math.pi, math.pi, scans)]
    s_all, e_all = [], []
    exact_model = LidarModel(range_min=0.0, range_max=20.0)
    for pose in poses:
        s = cast(grid, pose, exact_model).ranges
        r = cast(grid, pose, model, rng=rng).ranges
        keep = np.isfinite(r)
        assert np.all(s[keep] <= model.range_max)
        s_all.append(s[keep])
        e_all.append(r[keep] - s[keep])
    return np.concatenate(s_all), np.concatenate(e_all)


def bound(s):
    return np.where(s <= 1.0, 0.03, 0.03 * s)  # the datasheet, written independently


def test_gaussian_unbounded_sigma_is_half_the_accuracy_bound():
    s, e = noisy_errors(LidarModel(bound="none"))
    near, far = s <= 1.0, s > 1.5
    assert near.sum() > 2000 and far.sum() > 20000
    assert np.std(e[near]) == pytest.approx(0.015, rel=0.05)
    assert np.std(e[far] / s[far]) == pytest.approx(0.015, rel=0.03)
    assert abs(np.mean(e / bound(s))) < 0.01
    assert (np.abs(e) > bound(s)).mean() == pytest.approx(2 * stats.norm.sf(2.0), rel=0.15)


def test_truncated_gaussian_never_beyond_the_bound():
    s, e = noisy_errors(LidarModel())  # the default: truncate
    z = e / bound(s)
    assert np.abs(z).max() <= 1.0 + 1e-12
    assert np.std(z) == pytest.approx(0.5 * stats.truncnorm(-2, 2).std(), rel=0.02)
    assert abs(np.mean(z)) < 0.01
    assert (np.abs(z) > 0.999).mean() < 1e-3  # no point mass at the bound


def test_clipped_gaussian_piles_at_the_bound():
    s, e = noisy_errors(LidarModel(bound="clip"))
    z = e / bound(s)
    assert np.abs(z).max() <= 1.0 + 1e-12
    at_bound = np.isclose(np.abs(z), 1.0, rtol=0, atol=1e-9).mean()
    assert at_bound == pytest.approx(2 * stats.norm.sf(2.0), rel=0.15)


def test_uniform_and_none():
    s, e = noisy_errors(LidarModel(noise="uniform"), scans=60)
    z = e / bound(s)
    assert np.abs(z).max() <= 1.0 + 1e-12
    assert np.var(z) == pytest.approx(1 / 3, rel=0.03)
    s, e = noisy_errors(LidarModel(noise="none"), scans=5)
    np.testing.assert_allclose(e, 0.0, atol=1e-15)


def test_noise_is_seeded_and_clipped_to_the_range_window():
    grid = grid_from_rectangles((8.0, 2.0), 0.05, [(6.58, 0.0, 8.0, 2.0)])
    model = LidarModel()
    a = cast(grid, (1.0, 1.0, 0.0), model, rng=5).ranges
    b = cast(grid, (1.0, 1.0, 0.0), model, rng=np.random.default_rng(5)).ranges
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, cast(grid, (1.0, 1.0, 0.0), model, rng=6).ranges)
    # a wall 5.58 m ahead (bound 0.167 m): about half the central returns fall beyond 5.6
    exact = cast(grid, (1.0, 1.0, 0.0), model).ranges
    central = np.isfinite(exact) & (exact > 5.55)
    rs = np.array([cast(grid, (1.0, 1.0, 0.0), model, rng=k).ranges for k in range(40)])
    fin = np.isfinite(rs)
    assert np.all((rs[fin] >= model.range_min) & (rs[fin] <= model.range_max))
    lost = np.isinf(rs[:, central]).mean()
    assert 0.3 < lost < 0.8


def test_dropout_fraction():
    grid = box_room()
    model = LidarModel(dropout=0.2, noise="none")
    exact = cast(grid, (4.0, 4.0, 0.0), model).ranges
    assert np.isfinite(exact).all()
    rs = np.array([cast(grid, (4.0, 4.0, 0.0), model, rng=k).ranges for k in range(30)])
    assert np.isinf(rs).mean() == pytest.approx(0.2, abs=0.01)
    np.testing.assert_array_equal(
        rs[np.isfinite(rs)], np.broadcast_to(exact, rs.shape)[np.isfinite(rs)]
    )


# --- points, batches and errors -------------------------------------------------------


def test_scan_points_lie_on_the_wall():
    grid = grid_from_rectangles((5.0, 45.0), 0.05, [(3.0, -20.0, 5.0, 25.0)], (0.0, -20.0, 0.0))
    pose = (1.3, 2.2, 0.4)
    scan = cast(grid, pose, LidarModel(), rng=1)
    pts = scan_points(scan, pose)
    assert pts.shape == (np.isfinite(scan.ranges).sum(), 2) and pts.shape[0] > 100
    np.testing.assert_allclose(
        np.hypot(pts[:, 0] - 1.3, pts[:, 1] - 2.2), scan.ranges[np.isfinite(scan.ranges)]
    )
    exact = cast(grid, pose, LidarModel())
    np.testing.assert_allclose(scan_points(exact, pose)[:, 0], 3.0, atol=1e-12)
    empty = Scan(np.full(3, np.inf), np.zeros(3))
    assert scan_points(empty, pose).shape == (0, 2)


def test_cast_many_rows_equal_cast_and_circles():
    rng = np.random.default_rng(11)
    grid = random_grid(rng)
    poses = free_poses(rng, grid, 8)
    circles = np.array([[grid.size_xy[0] / 2 + grid.origin[0], grid.origin[1] + 0.5, 0.2]])
    many = cast_many(grid, poses, circles=circles)
    assert many.shape == (8, 667)
    for pose, row in zip(poses, many, strict=True):
        np.testing.assert_array_equal(cast(grid, pose, circles=circles).ranges, row)


def test_bad_input():
    grid = grid_from_rectangles((3.0, 2.0), 0.05, origin=(1.0, -1.0, 0.0))
    with pytest.raises(InputError, match=r"pose \(0\.5, 0\) is outside the map \[1, 4\)") as e:
        cast(grid, (0.5, 0.0, 0.0))
    assert e.value.param == "pose"
    with pytest.raises(InputError, match="pose 1 "):
        cast_many(grid, [(1.5, 0.0, 0.0), (1.5, 1.0, 0.0)])  # y = 1 is the open top edge
    with pytest.raises(InputError, match="pose"):
        cast(grid, (1.5, 0.0))
    with pytest.raises(InputError, match="finite"):
        cast(grid, (1.5, np.nan, 0.0))
    with pytest.raises(InputError, match="radius"):
        cast(grid, (1.5, 0.0, 0.0), circles=[(2.0, 0.0, -0.1)])
    with pytest.raises(InputError, match="circles"):
        cast(grid, (1.5, 0.0, 0.0), circles=[(2.0, 0.0)])
    for kw, param in [
        ({"fov": 7.0}, "lidar.fov"),
        ({"angle_step": 0.0}, "lidar.angle_step"),
        ({"range_max": 0.01}, "lidar.range_max"),
        ({"noise": "laplace"}, "lidar.noise"),
        ({"bound": "wrap"}, "lidar.bound"),
        ({"dropout": 1.5}, "lidar.dropout"),
        ({"rate_hz": 0.0}, "lidar.rate_hz"),
    ]:
        with pytest.raises(InputError) as e:
            LidarModel(**kw)
        assert e.value.param == param
    with pytest.raises(InputError):
        URG.with_beams(1)

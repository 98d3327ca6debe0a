"""Range image, ground, segmentation, Eq. 4 and feature selection on analytic scenes."""

from __future__ import annotations

import time

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from airis.core.pointcloud import POINT_DTYPE
from airis.errors import InputError
from airis.slam.features import (
    FeatureOptions,
    extract,
    mark_ground,
    project,
    row_curvature,
    segment,
)


def _scan(boxes=(), floor=None, R=None, o=(0.0, 0.0, 0.0), noise=0.0, seed=0):
    """A static VLP-16 sweep (16 x 1800) of solid axis-aligned boxes and a floor z = floor.

    Returns the structured points (lidar frame) and the id of the object hit (-1 floor).
    """
    o = np.asarray(o, dtype=np.float64)
    R = np.eye(3) if R is None else R
    el = np.deg2rad(-15.0 + 2.0 * np.arange(16))
    az = 2 * np.pi * np.arange(1800) / 1800
    E, A = np.meshgrid(el, az, indexing="ij")
    ds = np.stack([np.cos(E) * np.cos(A), np.cos(E) * np.sin(A), np.sin(E)], -1).reshape(-1, 3)
    d = ds @ R.T
    r = np.full(len(d), np.inf)
    hit = np.full(len(d), -2)
    with np.errstate(divide="ignore", invalid="ignore"):
        if floor is not None:
            t = (floor - o[2]) / d[:, 2]
            m = (t > 0) & (t < r)
            r[m], hit[m] = t[m], -1
        inv = 1.0 / d
        for k, (lo, hi) in enumerate(boxes):
            a, b = (np.asarray(lo) - o) * inv, (np.asarray(hi) - o) * inv
            tin, tout = np.minimum(a, b).max(axis=1), np.maximum(a, b).min(axis=1)
            m = (tin <= tout) & (tin > 0) & (tin < r)
            r[m], hit[m] = tin[m], k
    r += np.random.default_rng(seed).normal(0.0, noise, r.size)
    keep = np.isfinite(r) & (r < 100.0)
    pts = np.zeros(int(keep.sum()), POINT_DTYPE)
    p = ds[keep] * r[keep, None]
    pts["x"], pts["y"], pts["z"] = p.T
    pts["ring"] = np.repeat(np.arange(16), 1800)[keep]
    pts["time"] = np.tile(np.arange(1800) / 18000.0, 16)[keep]
    return pts, hit[keep]


def test_project_nearest_and_columns():
    pts = np.zeros(4, POINT_DTYPE)
    az = np.deg2rad([0.0, 0.04, 90.0, 359.95])  # 0.04 deg rounds to column 0, as 359.95 does
    rr = [5.0, 3.0, 2.0, 7.0]
    pts["x"], pts["y"] = rr * np.cos(az), rr * np.sin(az)
    pts["ring"] = [4, 4, 15, 4]
    img = project(pts)
    assert img.valid.sum() == 2
    assert img.index[4, 0] == 1 and img.range[4, 0] == pytest.approx(3.0)  # nearest kept
    assert img.index[15, 450] == 2
    assert np.allclose(img.xyz[15, 450], [0.0, 2.0, 0.0], atol=1e-6)
    # deskewed coordinates: stored and ranged, the pixel still from the measured azimuth
    p = np.stack([pts["x"], pts["y"], pts["z"]], -1).astype(float)
    img2 = project(pts, xyz=p + np.array([0.0, -1.5, 0.0]))
    assert img2.index[15, 450] == 2 and img2.range[15, 450] == pytest.approx(0.5)


def test_flat_floor_is_all_ground():
    pts, hit = _scan(floor=0.0, o=(0, 0, 1.9), noise=0.015)
    assert (hit == -1).all() and len(pts) > 10000
    f = extract(pts)
    v = f.image.valid
    assert f.ground_mask[v].all()
    assert (f.labels[v] == 0).all()
    assert len(f.edges) == 0 and len(f.planes) > 100
    # voxel thinning: no two planar points share a 0.2 m voxel
    keys = np.floor(f.planes / 0.2).astype(int)
    assert len(np.unique(keys, axis=0)) == len(keys)


def test_walls_are_not_ground():
    # sensor 1.9 m above the floor, a wall 3 m ahead: wall returns are never ground
    pts, hit = _scan(boxes=[((3.0, -20, -5), (4.0, 20, 10))], floor=0.0, o=(0, 0, 1.9))
    img = project(pts)
    g = mark_ground(img)
    lab_hit = np.full(img.valid.shape, -3)
    lab_hit[img.valid] = hit[img.index[img.valid]]
    assert g[lab_hit == 0].mean() < 0.01  # a few floor-wall junction pairs at most
    assert g[lab_hit == -1].mean() > 0.97


def test_tilted_lidar_ground_with_R_up():
    R = Rotation.from_euler("y", -77.94, degrees=True).as_matrix()  # L2 mount
    pts, hit = _scan(boxes=[((3.0, -20, -5), (4.0, 20, 10))], floor=0.0, R=R, o=(0, 0, 1.7))
    img = project(pts)
    lab_hit = np.full(img.valid.shape, -3)
    lab_hit[img.valid] = hit[img.index[img.valid]]
    g = mark_ground(img, R_up=R)
    assert g[lab_hit == -1].mean() > 0.9  # floor found
    assert g[lab_hit == 0].mean() < 0.02  # wall not
    # the level-lidar ring test on this tilted sensor marks the wall: why "normal" exists
    g_rings = mark_ground(img, FeatureOptions(ground_method="rings"), R_up=R)
    assert g_rings[lab_hit == 0].mean() > 0.1


def test_segmentation_separates_objects_and_drops_small():
    boxes = [
        ((3.0, -1.0, 0.0), (3.5, 1.0, 2.5)),  # near box, in front of ...
        ((8.0, -3.0, 0.0), (9.0, 3.0, 3.0)),  # ... a far one
        ((5.0, 4.95, 1.97), (5.1, 5.05, 2.07)),  # a 10 cm cube on ring 8 (+1 deg) only
        ((0.0, -10.02, 0.0), (0.04, -9.98, 3.0)),  # a 4 cm pole at 10 m: < 30 returns
    ]
    pts, hit = _scan(boxes=boxes, floor=0.0, o=(0, 0, 1.9))
    img = project(pts)
    ground = mark_ground(img)
    labels = segment(img, ground)
    lab_hit = np.full(img.valid.shape, -3)
    lab_hit[img.valid] = hit[img.index[img.valid]]
    near = labels[lab_hit == 0]
    far = labels[lab_hit == 1]
    assert (near == near[0]).mean() > 0.99 and near[0] >= 1
    # the far box is seen left and right of the near one: two segments, none the near one's
    assert (far >= 1).all() and near[0] not in set(far.tolist())
    assert len(np.unique(far)) == 2
    assert 0 < (lab_hit == 2).sum() < 30 and (labels[lab_hit == 2] == -1).all()  # noise
    n_pole = (lab_hit == 3).sum()
    assert 5 <= n_pole < 30
    assert (labels[lab_hit == 3] >= 1).all()  # kept by the ring-span rule (>= 3 rings)
    no_rule = segment(img, ground, FeatureOptions(min_cluster_rings=0))
    assert (no_rule[lab_hit == 3] == -1).all()
    assert (no_rule[lab_hit == 0] >= 1).all()


def test_row_curvature_equals_eq4():
    rng = np.random.default_rng(3)
    r = rng.uniform(2.0, 10.0, 60)
    w = 5
    for mode in ("loam", "printed", "lego"):
        got = row_curvature(r, w, mode)
        ref = np.full(r.size, np.nan)
        for t in range(w, r.size - w):
            s = sum(r[lam] - r[t] for lam in range(t - w, t + w + 1) if lam != t)
            ref[t] = {"loam": abs(s) / ((2 * w + 1) * r[t]),
                      "printed": s / ((2 * w + 1) * r[t]), "lego": s * s}[mode]  # fmt: skip
        assert np.allclose(got, ref, equal_nan=True, rtol=1e-12, atol=1e-12)
    rows = np.repeat([0, 1], 30)
    e = row_curvature(r, w, "loam", rows)
    assert np.isnan(e[25:35]).all() and np.isfinite(e[5:25]).all()


@pytest.mark.parametrize(
    "opts",
    [FeatureOptions(curvature="lego"), FeatureOptions(curvature="loam", edge_threshold=0.004)],
)
def test_box_corner_gives_edges_planes_elsewhere(opts):
    # a box whose vertical edge at (3, 3) points at the sensor, faces at 45 deg incidence
    pts, _hit = _scan(boxes=[((3.0, 3.0, -3.0), (8.0, 8.0, 3.0))], o=(0, 0, 0), noise=0.002)
    f = extract(pts, opts)
    assert len(f.edges) >= 8
    d_corner = np.hypot(f.edges[:, 0] - 3.0, f.edges[:, 1] - 3.0)
    assert np.all(d_corner < 0.1)
    assert len(np.unique(pts["ring"][f.edge_idx])) >= 8  # on many rings
    assert len(f.planes) > 50
    d_plane = np.hypot(f.planes[:, 0] - 3.0, f.planes[:, 1] - 3.0)
    assert np.median(d_plane) > 0.5
    assert np.allclose(f.edges, np.stack([pts["x"], pts["y"], pts["z"]], -1)[f.edge_idx])
    # default loam threshold 0.1: that corner is too gentle (E ~ 0.0095), no edges
    assert len(extract(pts).edges) == 0


def test_flat_wall_is_planar_only():
    wall = [((4.0, -6.0, -30.0), (5.0, 6.0, 30.0))]  # incidence < 56 deg (see below)
    # the unnormalised "lego" form passes range noise: at sigma 0.015 m and 4 m about 5 % of
    # a plane's returns exceed 0.1 (E ~ 110 sigma^2), so it is checked at a lower noise; it
    # also grows with the plane's range curvature (E > 0.1 past ~75 deg incidence at 4 m)
    for opts, noise in ((FeatureOptions(), 0.015), (FeatureOptions(curvature="lego"), 0.004)):
        pts, _ = _scan(boxes=wall, noise=noise)
        f = extract(pts, opts)
        assert len(f.edges) == 0
        assert len(f.planes) > 100


def test_occluded_returns_excluded():
    # a near box in front of a wall: the wall returns just beside the box edge are excluded
    boxes = [((2.0, -0.5, -5.0), (2.5, 0.5, 5.0)), ((6.0, -30.0, -30.0), (7.0, 30.0, 30.0))]
    pts, _hit = _scan(boxes=boxes)
    f = extract(pts, FeatureOptions(plane_voxel=0.0))
    img = f.image
    ev = np.isfinite(f.curvature)
    # column of the box border on ring 8 and the wall returns right next to it
    row = 8
    cols = np.flatnonzero(img.valid[row] & (img.range[row] < 3.0))
    c_edge = cols[cols < 900].max() + 1  # first wall column after the box (ccw)
    planar_idx = set(f.plane_idx.tolist())
    beside = [img.index[row, c] for c in range(c_edge, c_edge + 5)]
    assert ev[row, c_edge : c_edge + 5].all()
    assert not any(i in planar_idx for i in beside)
    assert img.index[row, c_edge + 20] in planar_idx


def test_speed_full_sweep():
    boxes = [
        ((-10, -6, -1), (-9, 6, 4)),
        ((9, -6, -1), (10, 6, 4)),
        ((-10, -6, -1), (10, -5, 4)),
        ((-10, 5, -1), (10, 6, 4)),
        ((2, 1, 0), (3, 2, 1.5)),
        ((-4, -3, 0), (-3, -1, 2)),
    ]
    pts, _ = _scan(boxes=boxes, floor=0.0, o=(0, 0, 1.9), noise=0.015)
    pts = np.concatenate([pts, pts[: 28800 - len(pts)]]) if len(pts) < 28800 else pts
    extract(pts)
    times = []
    for _ in range(7):
        t0 = time.perf_counter()
        extract(pts)
        times.append(time.perf_counter() - t0)
    assert np.median(times) < 0.06  # target 15 ms; loose bound for loaded CI machines


def test_bad_options_and_points():
    with pytest.raises(InputError, match="curvature"):
        FeatureOptions(curvature="cubic")
    with pytest.raises(InputError, match="segment_theta_deg"):
        FeatureOptions(segment_theta_deg=95.0)
    with pytest.raises(InputError, match="ring"):
        project(np.zeros((3, 3)))

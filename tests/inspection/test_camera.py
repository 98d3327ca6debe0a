"""Simulated RGB-D clouds and user clouds (paper 02 Sec. 2.3.1, 3.2)."""

from __future__ import annotations

import numpy as np
import pytest

from airis.core.pointcloud import write_cloud
from airis.errors import InputError
from airis.inspection.camera import (
    Camera,
    camera_above,
    crop,
    scan_cloud,
    simulate_cloud,
    user_cloud,
)
from airis.inspection.mould import blade_tip_height, blade_tip_mesh

MESH = blade_tip_mesh()
LO, HI = np.array([0.05, 0.3]), np.array([0.45, 0.95])


def test_camera_looks_down_and_sees_the_whole_area():
    cam = Camera()
    t = camera_above(LO, HI, 0.8, cam, margin=0.05)
    np.testing.assert_allclose(t[:3, 2], [0, 0, -1])
    np.testing.assert_allclose(t[:3, :3].T @ t[:3, :3], np.eye(3), atol=1e-12)
    assert np.linalg.det(t[:3, :3]) == pytest.approx(1.0)
    scan = scan_cloud(MESH, LO, HI, rng=1, margin=0.05)
    p = scan.points
    # the crop box: area + margin, floor dropped, and the view fills it to its corners
    assert np.all(p[:, :2] >= LO - 0.05 - 1e-12) and np.all(p[:, :2] <= HI + 0.05 + 1e-12)
    assert p[:, 2].min() > 0.7 and scan.n_raw > len(p)
    for corner in ([LO[0], LO[1]], [LO[0], HI[1]], [HI[0], LO[1]], [HI[0], HI[1]]):
        assert np.min(np.linalg.norm(p[:, :2] - corner, axis=1)) < 0.01


def test_noise_is_sigma_along_the_ray_and_seeded():
    cam0 = Camera(noise=0.0)
    cam1 = Camera(noise=0.001)
    t = camera_above(LO, HI, 0.8, cam0)
    exact = simulate_cloud(MESH, t, cam0, rng=0)
    noisy = simulate_cloud(MESH, t, cam1, rng=0)
    again = simulate_cloud(MESH, t, cam1, rng=0)
    np.testing.assert_array_equal(noisy, again)
    on_top = exact[:, 2] > 0.5
    # noiseless returns lie on the mesh's top; noisy ones differ along the ray by sigma
    np.testing.assert_allclose(exact[on_top, 2], blade_tip_height(*exact[on_top, :2].T),
                               atol=3e-4)  # fmt: skip
    d = noisy - exact
    ray = exact - t[:3, 3]
    ray /= np.linalg.norm(ray, axis=1, keepdims=True)
    along = np.sum(d * ray, axis=1)
    np.testing.assert_allclose(np.linalg.norm(np.cross(d, ray), axis=1), 0.0, atol=1e-9)
    assert np.std(along) == pytest.approx(0.001, rel=0.05) and abs(np.mean(along)) < 1e-4
    # the floor beside the mould is seen (then cropped)
    assert (exact[:, 2] < 1e-6).any()


def test_crop_box():
    p = np.array([[0.0, 0.0, 0.5], [0.0, 0.0, 0.01], [1.0, 0.0, 0.5]])
    assert crop(p, (0, 0), (0.1, 0.1), margin=0.05, z_min=0.05).tolist() == [[0.0, 0.0, 0.5]]


@pytest.mark.parametrize("suffix", ["pcd", "ply"])
def test_user_cloud(tmp_path, suffix):
    pts = scan_cloud(MESH, LO, HI, rng=2).points
    floor = np.column_stack([np.full(5, 0.2), np.full(5, 0.5), np.zeros(5)])
    all_pts = np.vstack([pts, floor])
    arr = np.zeros(len(all_pts), dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4")])
    arr["x"], arr["y"], arr["z"] = all_pts.T
    path = write_cloud(tmp_path / f"c.{suffix}", arr)
    scan = user_cloud(path, LO, HI)
    assert scan.n_raw == len(pts) + 5 and len(scan.points) == len(pts)
    np.testing.assert_allclose(scan.points, pts, atol=1e-6)
    with pytest.raises(InputError, match="crop box") as exc:
        user_cloud(path, (5.0, 5.0), (6.0, 6.0))
    assert str(path) in str(exc.value)


def test_bad_cloud_files(tmp_path):
    bad = tmp_path / "x.xyz"
    bad.write_text("1 2 3\n")
    with pytest.raises(InputError, match="format"):
        user_cloud(bad)
    empty = tmp_path / "e.pcd"
    empty.write_bytes(b"")
    with pytest.raises(InputError, match="empty"):
        user_cloud(empty)


def test_camera_validation():
    with pytest.raises(InputError, match="noise"):
        Camera(noise=-1.0)
    with pytest.raises(InputError, match="resolution"):
        Camera(resolution=(1, 10))

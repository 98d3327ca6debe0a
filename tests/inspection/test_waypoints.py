"""Surface-orthogonal waypoints (paper 02 Sec. 2.3.2), checked against the true mesh."""

from __future__ import annotations

import numpy as np
import pytest

from airis.core.geometry import quat_to_matrix
from airis.core.raycast import RayCaster
from airis.errors import InputError
from airis.inspection.accuracy import closest_on_mesh
from airis.inspection.camera import Camera, scan_cloud
from airis.inspection.mould import load_mesh
from airis.inspection.program import Arm
from airis.inspection.segmentation import segment_workpiece
from airis.inspection.surface import fit_surface
from airis.inspection.waypoints import grid_waypoints, surface_frames
from airis.inspection.workspace import box_from_size


def test_frames_are_surface_orthogonal_and_right_handed():
    rng = np.random.default_rng(0)
    n = rng.normal(size=(50, 3)) + np.array([0.0, 0.0, 3.0])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    s = rng.uniform(size=(50, 3))
    wp = surface_frames(s, n, 0.1)
    np.testing.assert_allclose(wp.positions, s + 0.1 * n)
    r = wp.rotations
    np.testing.assert_allclose(np.swapaxes(r, 1, 2) @ r, np.tile(np.eye(3), (50, 1, 1)),
                               atol=1e-12)  # fmt: skip
    np.testing.assert_allclose(np.linalg.det(r), 1.0)
    np.testing.assert_allclose(r[:, :, 2], -n, atol=1e-12)  # z = -normal
    # x: the row direction (mesh x) in the tangent plane
    x = np.array([1.0, 0.0, 0.0]) - n[:, [0]] * n
    np.testing.assert_allclose(r[:, :, 0], x / np.linalg.norm(x, axis=1, keepdims=True))
    np.testing.assert_allclose(quat_to_matrix(wp.quaternions), r, atol=1e-12)
    assert np.all(wp.quaternions[:, 3] >= 0)
    with pytest.raises(InputError, match="row direction"):
        surface_frames(s[:1], [[1.0, 0.0, 0.0]], 0.1)


def test_grid_outside_the_cloud_is_refused():
    mesh = load_mesh("blade_tip")
    fit = fit_surface(scan_cloud(mesh, (0.1, 0.1), (0.3, 0.3), rng=0).points)
    with pytest.raises(InputError, match="outside the scanned cloud"):
        grid_waypoints(fit, [[0.2, 0.2], [0.8, 0.2]], 0.1)


def test_waypoints_at_one_mm_noise_against_the_true_mesh():
    """Must show: at σ = 1 mm every waypoint is at the standoff ± 2 mm from the true mesh
    and within 2° of −(true normal)."""
    mesh = load_mesh("blade_tip")
    caster = RayCaster(mesh)
    box = box_from_size((0.45, 0.7, 0.1), x_min=0.3)
    seg = segment_workpiece(mesh, box, max_reach=0.55, arm=Arm(), d_rpf=0.2, d_pfw=0.1,
                            caster=caster)  # fmt: skip
    rng = np.random.default_rng(7)
    cam = Camera(noise=0.001)
    n_wp, worst_d, worst_a = 0, 0.0, 0.0
    for sub in seg.subsegments:
        cloud = scan_cloud(mesh, sub.scan_lower, sub.scan_upper, camera=cam, rng=rng,
                           caster=caster)  # fmt: skip
        wp = grid_waypoints(fit_surface(cloud.points), seg.grid_xy[sub.points], 0.1)
        _, dist, face = closest_on_mesh(mesh, wp.positions)
        cos = np.sum(wp.rotations[:, :, 2] * -mesh.face_normals[face], axis=1)
        worst_d = max(worst_d, float(np.abs(dist - 0.1).max()))
        worst_a = max(worst_a, float(np.degrees(np.arccos(np.clip(cos, -1, 1))).max()))
        n_wp += len(wp.positions)
    assert n_wp == 720
    assert worst_d <= 0.002
    assert worst_a <= 2.0

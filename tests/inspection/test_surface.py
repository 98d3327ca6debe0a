"""The B-spline surface reconstruction (paper 02 Sec. 2.3.1)."""

from __future__ import annotations

import numpy as np
import pytest

from airis.errors import InputError
from airis.inspection.camera import scan_cloud
from airis.inspection.mould import blade_tip_height, blade_tip_mesh
from airis.inspection.surface import fit_frame, fit_surface


def _analytic_normals(f, xy, h=1e-6):
    x, y = xy[:, 0], xy[:, 1]
    fx = (f(x + h, y) - f(x - h, y)) / (2 * h)
    fy = (f(x, y + h) - f(x, y - h)) / (2 * h)
    n = np.column_stack([-fx, -fy, np.ones(len(x))])
    return n / np.linalg.norm(n, axis=1, keepdims=True)


def test_fit_of_a_smooth_surface_heights_derivatives_normals():
    rng = np.random.default_rng(0)

    def f(x, y):
        return 0.7 + 0.05 * np.sin(4 * x) * np.cos(3 * y) + 0.02 * x

    xy = rng.uniform(0, 0.6, (6000, 2))
    pts = np.column_stack([xy, f(*xy.T) + 0.0005 * rng.standard_normal(len(xy))])
    fit = fit_surface(pts, voxel=0.0, knot_spacing=0.1)
    assert fit.rms == pytest.approx(0.0005, rel=0.1)
    q = rng.uniform(0.05, 0.55, (200, 2))
    proj = fit.project(np.column_stack([q, np.full(len(q), 2.0)]))
    assert proj.inside.all()
    np.testing.assert_allclose(proj.points[:, :2], q, atol=1e-9)  # straight down
    np.testing.assert_allclose(proj.points[:, 2], f(*q.T), atol=3e-4)
    ang = np.degrees(np.arccos(np.clip(np.sum(proj.normals * _analytic_normals(f, q), 1), -1, 1)))
    assert ang.max() < 0.5
    # derivatives against finite differences of the fitted height
    u, v = proj.uv[:, 0], proj.uv[:, 1]
    fu, fv = fit.derivatives(u, v)
    h = 1e-5
    np.testing.assert_allclose(fu, (fit.height(u + h, v) - fit.height(u - h, v)) / (2 * h),
                               atol=1e-6)  # fmt: skip
    np.testing.assert_allclose(fv, (fit.height(u, v + h) - fit.height(u, v - h)) / (2 * h),
                               atol=1e-6)  # fmt: skip


def test_tilted_plane_frame_and_oblique_projection():
    rng = np.random.default_rng(1)
    n = np.array([0.3, -0.2, 1.0])
    n /= np.linalg.norm(n)
    xy = rng.uniform(-0.3, 0.3, (3000, 2))
    pts = np.column_stack([xy, 0.5 - (n[0] * xy[:, 0] + n[1] * xy[:, 1]) / n[2]])
    t = fit_frame(pts)
    np.testing.assert_allclose(t[:3, 2], n, atol=1e-9)
    u = np.array([1.0, 0.0, 0.0]) - n[0] * n  # the mesh x axis in the plane
    np.testing.assert_allclose(t[:3, 0], u / np.linalg.norm(u), atol=1e-9)
    fit = fit_surface(pts, voxel=0.0)
    np.testing.assert_allclose(fit.normal(np.zeros((1, 2)))[0], n, atol=1e-9)
    d = np.array([0.2, 0.1, -1.0])
    p0 = np.array([[0.05, 0.02, 1.5]])
    pr = fit.project(p0, direction=d)
    # the hit is on the plane and on the line
    assert (pr.points[0] - [0, 0, 0.5]) @ n == pytest.approx(0.0, abs=1e-10)
    w = pr.points[0] - p0[0]
    np.testing.assert_allclose(np.cross(w, d), 0.0, atol=1e-10)


def test_mould_cloud_fit_at_one_mm_noise():
    mesh = blade_tip_mesh()
    lo, hi = np.array([0.05, 1.0]), np.array([0.45, 1.6])
    scan = scan_cloud(mesh, lo, hi, rng=4)
    fit = fit_surface(scan.points)
    assert fit.n_points < len(scan.points)  # down-sampled
    assert fit.rms < 0.0015
    gx, gy = np.meshgrid(np.linspace(lo[0], hi[0], 9), np.linspace(lo[1], hi[1], 13))
    g = np.column_stack([gx.ravel(), gy.ravel()])
    pr = fit.project(np.column_stack([g, np.ones(len(g))]))
    np.testing.assert_allclose(pr.points[:, 2], blade_tip_height(*g.T), atol=1e-3)
    cos = np.sum(pr.normals * _analytic_normals(blade_tip_height, g), axis=1)
    assert np.degrees(np.arccos(np.clip(cos, -1, 1))).max() < 1.5


def test_too_few_or_degenerate_points():
    with pytest.raises(InputError, match="too few"):
        fit_surface(np.zeros((5, 3)))
    line = np.column_stack([np.linspace(0, 1, 50), np.zeros(50), np.zeros(50)])
    with pytest.raises(InputError, match="degenerate"):
        fit_surface(line, voxel=0.0)

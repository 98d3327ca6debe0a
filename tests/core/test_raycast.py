"""Tests for airis.core.raycast against analytic and brute-force intersections."""

from __future__ import annotations

import numpy as np
import pytest

from airis.core.raycast import RayCaster
from airis.core.scene import Box, Cylinder, Mover, Scene, load_scene

trimesh = pytest.importorskip("trimesh")


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _rays_at(rng, target: np.ndarray, spread: float, n: int, r_origin: float = 6.0):
    """Rays from random origins around ``target`` aimed near it."""
    o = target + _unit(rng.normal(size=(n, 3))) * r_origin
    d = _unit(target + rng.uniform(-spread, spread, (n, 3)) - o)
    return o, d


def _slab(o, d, box: Box):
    """Reference ray/box entry distance and normal by the slab method, in the box frame."""
    ol = (o - box.center) @ box.R
    dl = d @ box.R
    half = 0.5 * box.size
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = (-half - ol) / dl
        t2 = (half - ol) / dl
    tn = np.minimum(t1, t2)
    tf = np.maximum(t1, t2)
    t_in = tn.max(axis=1)
    axis = tn.argmax(axis=1)
    hit = (t_in <= tf.min(axis=1)) & (t_in > 0)
    nl = np.zeros_like(o)
    nl[np.arange(len(o)), axis] = -np.sign(dl[np.arange(len(o)), axis])
    return np.where(hit, t_in, np.inf), nl @ box.R.T


def _bisect_cylinder(o, d, base, radius, height, t_hi=20.0, samples=20000):
    """Reference first entry into a vertical cylinder: dense march, then bisection."""
    ts = np.linspace(0.0, t_hi, samples)

    def inside(p):
        rel = p - base
        return (
            (np.hypot(rel[..., 0], rel[..., 1]) <= radius)
            & (rel[..., 2] >= 0)
            & (rel[..., 2] <= height)
        )

    out = np.full(len(o), np.inf)
    for i in range(len(o)):
        mask = inside(o[i] + ts[:, None] * d[i])
        if not mask.any():
            continue
        k = int(np.argmax(mask))
        lo, hi = ts[k - 1], ts[k]
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            lo, hi = (lo, mid) if inside(o[i] + mid * d[i]) else (mid, hi)
        out[i] = hi
    return out


def test_box_hits_match_the_slab_method():
    rng = np.random.default_rng(0)
    box = Box.from_rpy([2.0, -1.0, 0.7], [1.5, 0.8, 0.5], [15.0, -25.0, 70.0])
    o, d = _rays_at(rng, box.center, 1.2, 2000)
    hits = RayCaster(Scene(boxes=(box,))).cast(o, d)
    t_ref, n_ref = _slab(o, d, box)
    hit = np.isfinite(t_ref)
    assert 0.2 < hit.mean() < 0.95
    np.testing.assert_array_equal(np.isfinite(hits.distance), hit)
    np.testing.assert_allclose(hits.distance[hit], t_ref[hit], atol=1e-6)
    np.testing.assert_allclose(hits.normal[hit], n_ref[hit], atol=1e-9)
    assert np.all(hits.index[hit] == 0) and np.all(hits.index[~hit] == -1)
    assert np.all(hits.normal[~hit] == 0.0)


def test_cylinder_and_mover_hits_match_bisection():
    rng = np.random.default_rng(1)
    cyl = Cylinder([0.0, 0.0, 0.0], 0.4, 1.5)
    o, d = _rays_at(rng, np.array([0.0, 0.0, 0.75]), 0.9, 300)
    hits = RayCaster(Scene(cylinders=(cyl,))).cast(o, d)
    ref = _bisect_cylinder(o, d, cyl.base, cyl.radius, cyl.height)
    hit = np.isfinite(ref)
    assert 0.2 < hit.mean() < 0.95
    np.testing.assert_array_equal(np.isfinite(hits.distance), hit)
    np.testing.assert_allclose(hits.distance[hit], ref[hit], atol=1e-6)
    # the normal is the cylinder's: radial on the side, vertical on the caps, facing the ray
    p = o[hit] + hits.distance[hit, None] * d[hit]
    assert np.all(np.einsum("ij,ij->i", hits.normal[hit], d[hit]) < 0)
    side = np.abs(np.hypot(p[:, 0], p[:, 1]) - 0.4) < 1e-7
    radial = _unit(np.column_stack([p[side, 0], p[side, 1], 0 * p[side, 0]]))
    np.testing.assert_allclose(hits.normal[hit][side], radial, atol=1e-9)
    assert side.any() and (~side).any()

    # a mover, at each ray's own time: base at (t, 0, 0) moving along +x at 1 m/s
    mover = Mover(0.25, 1.75, [[0, 0], [100, 0]], 1.0, loop=False)
    times = rng.uniform(0.0, 3.0, len(o))
    target = np.column_stack([times, np.zeros_like(times), np.full_like(times, 0.9)])
    o2 = target + _unit(rng.normal(size=(len(o), 3))) * 5.0
    d2 = _unit(target + rng.uniform(-0.5, 0.5, (len(o), 3)) - o2)
    hits = RayCaster(Scene(), movers=[mover]).cast(o2, d2, times)
    ref = np.array(
        [
            _bisect_cylinder(o2[i : i + 1], d2[i : i + 1], [times[i], 0, 0], 0.25, 1.75)[0]
            for i in range(len(o2))
        ]
    )
    hit = np.isfinite(ref)
    assert 0.1 < hit.mean() < 0.9
    np.testing.assert_array_equal(np.isfinite(hits.distance), hit)
    np.testing.assert_allclose(hits.distance[hit], ref[hit], atol=1e-6)
    assert np.all(hits.index[hit] == 0)


def test_nearest_of_box_cylinder_and_mover_wins_and_max_range():
    box = Box.from_rpy([10.0, 0, 0], [1, 4, 4])
    cyl = Cylinder([6.0, 0, -1], 0.5, 2)
    mover = Mover(0.3, 1.8, [[3, -5], [3, 5]], 1.0, loop=False)  # crosses y = 0 at t = 5
    scene = Scene(boxes=(box,), cylinders=(cyl,), movers=(mover,))
    rc = RayCaster(scene)
    o = np.zeros((4, 3))
    d = np.tile([1.0, 0, 0], (4, 1))
    d[3] = _unit(np.array([1.0, 0.15, 0]))  # passes beside the cylinder (y = 0.9 at x = 6)
    hits = rc.cast(o, d, np.array([5.0, 0.0, 0.0, 0.0]))
    np.testing.assert_allclose(hits.distance[:3], [2.7, 5.5, 5.5], atol=1e-9)
    assert hits.index.tolist()[:3] == [2, 1, 1]
    assert scene.primitive_name(hits.index[0]) == "movers[0]"
    np.testing.assert_allclose(hits.distance[3], 9.5 / d[3, 0], atol=1e-9)
    assert hits.index[3] == 0
    short = rc.cast(o, d, 0.0, max_range=5.0)
    assert np.all(np.isinf(short.distance)) and np.all(short.index == -1)


def test_origins_on_a_surface_do_not_self_hit():
    box = Box.from_rpy([0, 0, 0], [2, 2, 2])
    rc = RayCaster(Scene(boxes=(box,)))
    rng = np.random.default_rng(3)
    o = np.column_stack([np.ones(200), rng.uniform(-0.9, 0.9, (200, 2))])  # on the x = 1 face
    d = _unit(np.column_stack([rng.uniform(0.2, 1, 200), rng.normal(size=(200, 2))]))
    assert np.all(np.isinf(rc.cast(o, d).distance))
    inward = rc.cast(o, -d)  # through the box: the far side, not the start face
    assert np.all(inward.distance > 0.1)


def test_mesh_caster_matches_moller_trumbore():
    mesh = trimesh.creation.icosphere(subdivisions=2, radius=1.3)
    mesh.apply_translation([0.5, 0.2, -0.1])
    rng = np.random.default_rng(4)
    o, d = _rays_at(rng, np.array([0.5, 0.2, -0.1]), 1.6, 1000)
    hits = RayCaster(mesh).cast(o, d)
    # reference: Moller-Trumbore over every (ray, triangle) pair, in float64
    tri = mesh.triangles
    e1 = tri[:, 1] - tri[:, 0]
    e2 = tri[:, 2] - tri[:, 0]
    pv = np.cross(d[:, None, :], e2[None])
    det = np.einsum("fk,rfk->rf", e1, pv)
    s_ = o[:, None, :] - tri[None, :, 0]
    u = np.einsum("rfk,rfk->rf", s_, pv) / det
    qv = np.cross(s_, e1[None])
    v = np.einsum("rk,rfk->rf", d, qv) / det
    t = np.einsum("fk,rfk->rf", e2, qv) / det
    ok = (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0)
    t = np.where(ok, t, np.inf)
    ref = t.min(axis=1)
    ref_tri = t.argmin(axis=1)
    hit = np.isfinite(ref)
    np.testing.assert_array_equal(np.isfinite(hits.distance), hit)
    np.testing.assert_allclose(hits.distance[hit], ref[hit], atol=1e-6)
    np.testing.assert_array_equal(hits.index[hit], ref_tri[hit])
    # origins outside the sphere: the normal facing them is the outward face normal
    np.testing.assert_allclose(hits.normal[hit], mesh.face_normals[ref_tri[hit]], atol=1e-9)


def _lidar(scene: Scene, frac: float):
    traj = scene.trajectory
    i = int(frac * (traj.n - 1))
    from scipy.spatial.transform import Rotation

    R = Rotation.from_quat(traj.quaternions[i]).as_matrix()
    el = np.radians(-15 + 2 * np.arange(16))
    az = 2 * np.pi * np.arange(1800) / 1800
    E, A = np.meshgrid(el, az, indexing="ij")
    d = np.stack([np.cos(E) * np.cos(A), np.cos(E) * np.sin(A), np.sin(E)], -1).reshape(-1, 3)
    t = traj.t[i] + np.tile(np.arange(1800) / 18000.0, 16)
    return traj.positions[i], d @ R.T, t


@pytest.mark.parametrize("name", ["corridor", "stairs", "street"])
def test_hits_lie_on_the_shipped_scene_surfaces(name):
    scene = load_scene(name)
    rc = RayCaster(scene)
    o, d, t = _lidar(scene, 0.37)
    hits = rc.cast(o, d, t, max_range=100.0)
    hit = np.isfinite(hits.distance)
    assert hit.mean() > (0.9 if name == "street" else 0.999)
    p = o + hits.distance[hit, None] * d[hit]
    assert scene.distance(p, t[hit]).max() < 1e-5
    assert np.all(np.einsum("ij,ij->i", hits.normal[hit], d[hit]) < 0)
    np.testing.assert_allclose(np.linalg.norm(hits.normal[hit], axis=1), 1.0, atol=1e-12)
    assert not scene.inside_solid(o[None], t[0])[0]


def test_rays_through_a_prism_corner_but_outside_the_cylinder_hit_what_is_behind():
    # the Embree prism is circumscribed (vertex radius r / cos(pi / 48)); rays passing
    # 0.3 mm outside the true cylinder clip the prism near its vertex at 90 deg
    cyl = Cylinder([0.0, 0.0, 0.0], 0.5, 1.0)
    box = Box.from_rpy([3.0, 0.0, 0.5], [0.2, 4.0, 4.0])
    scene = Scene(boxes=(box,), cylinders=(cyl,))
    ys = np.array([0.4999, 0.5003, -0.5003, 0.51])
    o = np.column_stack([np.full(4, -5.0), ys, np.full(4, 0.5)])
    d = np.tile([1.0, 0.0, 0.0], (4, 1))
    hits = RayCaster(scene).cast(o, d)
    np.testing.assert_allclose(hits.distance[0], 5.0 - np.sqrt(0.25 - 0.4999**2), atol=1e-9)
    np.testing.assert_allclose(hits.distance[1:], 7.9, atol=1e-9)
    assert hits.index.tolist() == [1, 0, 0, 0]
    mesh = scene.static_mesh()
    assert len(mesh.faces) == 12 + 4 * 48  # a box, and the prism's sides and caps
    assert mesh.face_attributes["primitive"].tolist().count(1) == 4 * 48
    prism = cyl.mesh()
    assert prism.is_watertight and box.mesh().is_watertight
    assert np.hypot(*prism.vertices[:, :2].T).max() == pytest.approx(0.5 / np.cos(np.pi / 48))

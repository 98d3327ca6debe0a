"""Triangle filling (Eqs. 1-3, ERRATA 04) and normals (Sec. 2.3, Eq. 4) of paper 04."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from airis.errors import InputError
from airis.painting.mesh import DEFAULT_ROOF, load_mesh, select_faces
from airis.painting.surface import (
    fill_triangles,
    min_altitude,
    orient_outward,
    subdivide,
    vertex_normals_pca,
)

PAPER_TRIANGLE = np.array([[[10.0, 10.0, 0.0], [520.0, 100.0, 0.0], [260.0, 410.0, 0.0]]])


def _children(s: np.ndarray) -> np.ndarray:
    o = s.mean(axis=1)
    v0, v1, v2 = s[:, 0], s[:, 1], s[:, 2]
    return np.concatenate(
        [np.stack([o, v0, v1], 1), np.stack([o, v1, v2], 1), np.stack([o, v2, v0], 1)]
    )


def _leaves(tri: np.ndarray, h_min: float) -> tuple[np.ndarray, np.ndarray]:
    """Leaves and their parents' altitudes by an independent recursive (DFS) reference."""
    leaves, parent_alt = [], []

    def rec(t, parent):
        h = min_altitude(t[None])[0]
        if h >= h_min:
            for c in _children(t[None]):
                rec(c, h)
        else:
            leaves.append(t)
            parent_alt.append(parent)

    for t in tri:
        rec(t, np.inf)
    return np.array(leaves), np.array(parent_alt)


def _winding(mesh: trimesh.Trimesh, q: np.ndarray) -> np.ndarray:
    """Generalized winding number (Van Oosterom-Strackee solid angles), an inside test."""
    out = np.zeros(len(q))
    for lo in range(0, len(q), 256):
        a, b, c = (mesh.triangles[None, :, i] - q[lo : lo + 256, None] for i in range(3))
        la, lb, lc = (np.linalg.norm(v, axis=2) for v in (a, b, c))
        det = np.einsum("qfi,qfi->qf", a, np.cross(b, c))
        den = (
            la * lb * lc
            + np.einsum("qfi,qfi->qf", a, b) * lc
            + np.einsum("qfi,qfi->qf", b, c) * la
            + np.einsum("qfi,qfi->qf", c, a) * lb
        )
        out[lo : lo + 256] = np.arctan2(det, den).sum(axis=1) / (2 * np.pi)
    return out


def test_min_altitude():
    tri = np.array([[[0.0, 0, 0], [4, 0, 0], [0, 3, 0]]])
    assert min_altitude(tri)[0] == pytest.approx(12.0 / 5.0)  # 2S / longest side


@given(
    pts=st.lists(st.floats(-100, 100), min_size=9, max_size=9),
    h_min=st.floats(2.0, 20.0),
)
@settings(max_examples=30, deadline=None)
def test_subdivision_invariants(pts, h_min):
    tri = np.array(pts).reshape(1, 3, 3)
    levels, _ = subdivide(tri, h_min)
    for s in levels:
        assert np.all(min_altitude(s) >= h_min)  # every split triangle passed the test
    leaves, parent = _leaves(tri, h_min)
    alt = min_altitude(leaves)
    assert np.all(alt < h_min)  # every leaf failed it
    below_root = np.isfinite(parent)
    # a leaf below the root keeps a third of its parent's area and no longer sides
    assert np.all(alt[below_root] >= h_min / 3.0 * (1 - 1e-9))
    assert np.all(alt[below_root] >= parent[below_root] / 3.0 * (1 - 1e-9))
    # the level-wise recursion finds exactly the reference's split triangles
    assert sum(len(s) for s in levels) == (len(leaves) - 1) // 2


def test_paper_triangle_dfs_and_linear():
    mesh = trimesh.Trimesh(PAPER_TRIANGLE[0], [[0, 1, 2]], process=False)
    dfs = fill_triangles(mesh, [0], 5.0, "dfs", include_vertices=False)
    lin = fill_triangles(mesh, [0], 5.0, "linear", include_vertices=False)
    assert len(lin.points) > 5 * len(dfs.points)  # linear filling is much denser (Fig. 4b)
    ref = trimesh.sample.sample_surface_even(mesh, 5000, seed=3)[0]
    from scipy.spatial import cKDTree

    gap_dfs = cKDTree(dfs.points).query(ref)[0].max()
    gap_lin = cKDTree(lin.points).query(ref)[0].max()
    assert gap_lin < 5.0 < gap_dfs  # the "unfilled lines" of point filling
    for sp in (dfs, lin):
        assert np.allclose(sp.points[:, 2], 0.0)
        assert np.allclose(sp.normals, [0, 0, 1])


@pytest.fixture(scope="module")
def roof():
    mesh = load_mesh("car")
    faces = select_faces(mesh, DEFAULT_ROOF)
    return mesh, faces, fill_triangles(mesh, faces, 14.0, "linear")


def test_roof_points_lie_on_the_selected_faces(roof):
    mesh, faces, sp = roof
    assert set(np.unique(sp.face)) <= set(faces)
    tri = mesh.triangles[sp.face]
    bary = trimesh.triangles.points_to_barycentric(tri, sp.points)
    assert np.all(bary > -1e-9)
    # distance to the source facet's plane (rtree-free stand-in for trimesh.proximity)
    dist = np.abs(np.sum((sp.points - tri[:, 0]) * mesh.face_normals[sp.face], axis=1))
    assert dist.max() < 1e-6


def test_roof_normals_unit_and_outward(roof):
    mesh, _, sp = roof
    assert np.allclose(np.linalg.norm(sp.normals, axis=1), 1.0)
    filled = ~sp.is_vertex
    assert np.allclose(sp.normals[filled], mesh.face_normals[sp.face[filled]])
    # PCA vertex normals (Eq. 4) agree in sign with the mesh's outward vertex normals
    vn = sp.normals[sp.is_vertex]
    pts = sp.points[sp.is_vertex]
    vid = mesh.kdtree.query(pts)[1]
    assert np.all(np.sum(vn * mesh.vertex_normals[vid], axis=1) > 0.5)
    # outward: a small step along the normal leaves the closed body (winding number 0)
    step = 2.0
    assert np.all(np.abs(_winding(mesh, sp.points[::50] + step * sp.normals[::50])) < 0.5)
    assert np.all(np.abs(_winding(mesh, sp.points[::50] - step * sp.normals[::50]) - 1) < 0.5)


def test_pca_flat_patch_and_sphere():
    rng = np.random.default_rng(1)
    plane = np.column_stack([rng.uniform(-50, 50, (2000, 2)), np.zeros(2000)])
    n = vertex_normals_pca(plane, 12, reference=np.array([0.0, 0.0, -10.0]))
    assert np.allclose(n, [0, 0, 1], atol=1e-9)
    sphere = trimesh.creation.icosphere(subdivisions=4, radius=300.0)
    pts = sphere.vertices
    n = vertex_normals_pca(pts, 12)  # reference: the centre
    assert np.min(np.sum(n * pts / 300.0, axis=1)) > 0.995


def test_orient_outward_eq4():
    p = np.array([[0.0, 0, 10], [0, 0, -10]])
    n = np.array([[0.0, 0, -1], [0, 0, -1]])
    out = orient_outward(p, n, np.zeros(3))
    assert np.array_equal(out, [[0, 0, 1], [0, 0, -1]])


def test_fill_rejects_bad_options():
    mesh = trimesh.Trimesh(PAPER_TRIANGLE[0], [[0, 1, 2]], process=False)
    for kwargs in ({"h_min": 0.0}, {"h_min": -1.0}, {"h_min": float("nan")}):
        with pytest.raises(InputError):
            fill_triangles(mesh, [0], **kwargs)
    with pytest.raises(InputError):
        fill_triangles(mesh, [0], 5.0, "bfs")  # type: ignore[arg-type]
    with pytest.raises(InputError, match="too small"):
        fill_triangles(mesh, [0], 0.01, max_points=1000)

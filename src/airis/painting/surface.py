"""Triangle filling and target normals for paper 04 (Wang et al., Appl. Sci. 12, 7219).

Sec. 2.2 turns each STL facet into target points by centroid subdivision: a triangle S
with centroid o is split into (o, v1, v2), (o, v2, v3), (o, v3, v1), recursively, until
the triangle's minimum altitude falls below ``h_min``.

* Stop test (Eqs. 1-3; ERRATA 04): Eq. 1 (S > max(l)·h_min/2) and Eq. 3
  (S ≥ 2·max(l)·h_min) differ by a factor of 4. We use the minimum-altitude test as the
  text states it: a triangle is split while its minimum altitude 2S/max(l) ≥ h_min.
  The area comes from the cross product, which equals Heron's formula (Eq. 2).
* ``method="dfs"`` is the paper's point filling: the centroid of every split triangle
  is a target (Fig. 4a, with its unfilled lines along centroid-vertex segments).
  ``method="linear"`` is the paper's linear filling (Fig. 4b): instead of the centroid
  alone, points along the three segments from the centroid to the vertices, spaced at
  most ``h_min`` apart (the spacing is not given in the paper; ``h_min`` is our choice).
* The recursion is run level by level over all triangles at once (numpy); it gives the
  same point set as the paper's depth-first recursion, ordered by facet.
* Invariants: every split triangle has minimum altitude ≥ h_min; every leaf has minimum
  altitude < h_min; a leaf below the root has minimum altitude ≥ h_min/3 (its area is
  a third of its parent's and its sides are no longer than the parent's longest side).
* Normals (Sec. 2.3): filled points take their facet's normal; the original vertices
  take a PCA normal of their k nearest neighbours (k-d tree, :func:`vertex_normals_pca`)
  turned outward by Eq. 4 (:func:`orient_outward`, reference = centre of all target
  points). ``orientation="mesh"`` instead turns each PCA normal towards the mesh's
  area-weighted vertex normal (robust for concave regions, our option).

Units: mm.
"""

from __future__ import annotations

import math
from typing import Literal, NamedTuple

import numpy as np
import trimesh
from scipy.spatial import cKDTree

from airis.errors import InputError

#: default neighbourhood size for PCA normals (not given in the paper)
DEFAULT_PCA_K = 16
#: refuse to create more target points than this (h_min too small for the region)
MAX_POINTS = 5_000_000


class SurfacePoints(NamedTuple):
    """Target points on the surface.

    Attributes:
        points: (N, 3) positions [mm].
        normals: (N, 3) unit outward normals.
        face: (N,) source facet index (for an original vertex: the lowest-index selected
            facet that uses it).
        is_vertex: (N,) True for the original mesh vertices (PCA normals).
    """

    points: np.ndarray
    normals: np.ndarray
    face: np.ndarray
    is_vertex: np.ndarray


def min_altitude(tri: np.ndarray) -> np.ndarray:
    """Minimum altitude 2S/max(l1, l2, l3) of triangles (T, 3, 3) [mm]."""
    e = tri[:, [1, 2, 0]] - tri
    lmax = np.linalg.norm(e, axis=2).max(axis=1)
    area2 = np.linalg.norm(np.cross(e[:, 0], -e[:, 2]), axis=1)  # 2S (= Heron, Eq. 2)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(lmax > 0.0, area2 / lmax, 0.0)


def subdivide(
    tri: np.ndarray, h_min: float, *, max_triangles: int = MAX_POINTS
) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Centroid subdivision of triangles with the minimum-altitude stop test.

    Args:
        tri: (T, 3, 3) triangles [mm].
        h_min: minimum altitude [mm]; a triangle is split while its altitude ≥ h_min.
        max_triangles: largest number of split triangles allowed.

    Returns:
        ``(split, origin)``: per level, the (S, 3, 3) triangles that were split and the
        (S,) index of the root triangle each came from.

    Raises:
        InputError: more than ``max_triangles`` triangles would be split.
    """
    cur = np.asarray(tri, dtype=float)
    origin = np.arange(len(cur))
    split_levels: list[np.ndarray] = []
    origin_levels: list[np.ndarray] = []
    total = 0
    while len(cur):
        mask = min_altitude(cur) >= h_min  # ERRATA 04: split while altitude ≥ h_min
        s, o_idx = cur[mask], origin[mask]
        if not len(s):
            break
        total += len(s)
        if total > max_triangles:
            raise InputError(
                f"h_min = {h_min:g} mm is too small for this region "
                f"(more than {max_triangles} target points); choose a larger h_min"
            )
        split_levels.append(s)
        origin_levels.append(o_idx)
        o = s.mean(axis=1)
        v0, v1, v2 = s[:, 0], s[:, 1], s[:, 2]
        cur = np.concatenate(
            [np.stack([o, v0, v1], 1), np.stack([o, v1, v2], 1), np.stack([o, v2, v0], 1)]
        )
        origin = np.concatenate([o_idx, o_idx, o_idx])
    return split_levels, origin_levels


def _linear_points(s: np.ndarray, h_min: float) -> tuple[np.ndarray, np.ndarray]:
    """Centroid plus points on the three centroid-vertex segments, spaced ≤ h_min."""
    o = s.mean(axis=1)  # (S, 3)
    seg = s - o[:, None, :]  # (S, 3, 3): o -> v_i
    m = np.maximum(1, np.ceil(np.linalg.norm(seg, axis=2) / h_min).astype(np.int64)).ravel()
    cnt = m - 1  # interior points per segment (the vertex end is excluded)
    seg_id = np.repeat(np.arange(len(m)), cnt)
    start = np.repeat(np.cumsum(cnt) - cnt, cnt)
    j = np.arange(len(seg_id)) - start + 1
    t = (j / m[seg_id])[:, None]
    tri_id = seg_id // 3
    pts = o[tri_id] + t * seg.reshape(-1, 3)[seg_id]
    return np.concatenate([o, pts]), np.concatenate([np.arange(len(s)), tri_id])


def orient_outward(points: np.ndarray, normals: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """Turn normals outward by the paper's Eq. 4.

    n is kept when ‖(p + n) − p̄‖ ≥ ‖(p − n) − p̄‖, i.e. (p − p̄)·n ≥ 0, and flipped
    otherwise.

    Args:
        points: (N, 3) points p [mm].
        normals: (N, 3) normals n.
        reference: (3,) centre p̄ of all target points [mm].

    Returns:
        (N, 3) oriented normals.
    """
    p = np.asarray(points, float)
    n = np.asarray(normals, float)
    ref = np.asarray(reference, float)
    keep = np.linalg.norm(p + n - ref, axis=1) >= np.linalg.norm(p - n - ref, axis=1)  # Eq. 4
    return np.where(keep[:, None], n, -n)


def vertex_normals_pca(
    points: np.ndarray,
    k: int = DEFAULT_PCA_K,
    *,
    query: np.ndarray | None = None,
    reference: np.ndarray | None = None,
) -> np.ndarray:
    """PCA normals from k-nearest-neighbour planes (Sec. 2.3, Figs. 5-6).

    The normal is the eigenvector of the smallest eigenvalue of the covariance of the
    ``k`` nearest cloud points (k-d tree), oriented by Eq. 4.

    Args:
        points: (N, 3) point cloud [mm].
        k: neighbourhood size (at least 3, at most N).
        query: (Q, 3) points to estimate normals at (default: ``points``).
        reference: (3,) centre p̄ for Eq. 4 (default: the mean of ``points``).

    Returns:
        (Q, 3) unit normals.
    """
    pts = np.asarray(points, float)
    q = pts if query is None else np.asarray(query, float)
    if k < 3 or k > len(pts):
        raise InputError(f"PCA needs 3 <= k <= number of points ({len(pts)}), got k = {k}")
    _, idx = cKDTree(pts).query(q, k=k)
    nb = pts[idx]  # (Q, k, 3)
    c = nb - nb.mean(axis=1, keepdims=True)
    cov = np.einsum("qki,qkj->qij", c, c)
    _, vec = np.linalg.eigh(cov)
    n = vec[:, :, 0]
    ref = pts.mean(axis=0) if reference is None else np.asarray(reference, float)
    return orient_outward(q, n, ref)


def fill_triangles(
    mesh: trimesh.Trimesh,
    faces: np.ndarray,
    h_min: float,
    method: Literal["dfs", "linear"] = "dfs",
    *,
    k: int = DEFAULT_PCA_K,
    include_vertices: bool = True,
    orientation: Literal["eq4", "mesh"] = "eq4",
    max_points: int = MAX_POINTS,
) -> SurfacePoints:
    """Fill the selected facets with target points (Sec. 2.2) and give them normals (2.3).

    Args:
        mesh: the object [mm].
        faces: (K,) indices of the facets to fill.
        h_min: minimum triangle altitude [mm] of the stop test (ERRATA 04).
        method: ``"dfs"`` (point filling, Fig. 4a) or ``"linear"`` (Fig. 4b).
        k: PCA neighbourhood for the vertex normals.
        include_vertices: add the facets' original vertices (PCA normals).
        orientation: ``"eq4"`` (the paper's criterion) or ``"mesh"`` for the PCA normals.
        max_points: refuse to produce more points than this.

    Returns:
        The target points, ordered by facet (vertices last).

    Raises:
        InputError: bad ``h_min``/``method``/``orientation``, no faces, or too many points.
    """
    if not (math.isfinite(h_min) and h_min > 0.0):
        raise InputError(f"h_min must be a positive length in mm, got {h_min!r}")
    if method not in ("dfs", "linear"):
        raise InputError(f"unknown filling method {method!r}; choose 'dfs' or 'linear'")
    if orientation not in ("eq4", "mesh"):
        raise InputError(f"unknown orientation {orientation!r}; choose 'eq4' or 'mesh'")
    faces = np.unique(np.asarray(faces, dtype=np.int64))
    if len(faces) == 0:
        raise InputError("no faces to fill")
    tri = mesh.triangles[faces]
    levels, origins = subdivide(tri, h_min, max_triangles=max_points)
    pts_l, fid_l = [], []
    for s, o_idx in zip(levels, origins, strict=True):
        if method == "dfs":
            pts_l.append(s.mean(axis=1))
            fid_l.append(o_idx)
        else:
            p, t_id = _linear_points(s, h_min)
            pts_l.append(p)
            fid_l.append(o_idx[t_id])
    pts = np.concatenate(pts_l) if pts_l else np.empty((0, 3))
    root = np.concatenate(fid_l) if fid_l else np.empty(0, np.int64)
    if len(pts) > max_points:
        raise InputError(
            f"h_min = {h_min:g} mm gives more than {max_points} target points; choose a "
            "larger h_min"
        )
    order = np.argsort(root, kind="stable")
    pts, root = pts[order], root[order]
    fnormals = mesh.face_normals[faces]
    nrm = fnormals[root]
    face = faces[root]
    is_vertex = np.zeros(len(pts), bool)
    if include_vertices:
        vid, first = np.unique(mesh.faces[faces].ravel(), return_index=True)
        vpts = mesh.vertices[vid]
        vface = faces[first // 3]
        cloud = np.concatenate([pts, vpts])
        kk = min(k, len(cloud))
        if orientation == "eq4":
            vn = vertex_normals_pca(cloud, kk, query=vpts, reference=cloud.mean(axis=0))
        else:
            vn = vertex_normals_pca(cloud, kk, query=vpts)
            ref_n = mesh.vertex_normals[vid]
            vn = np.where((np.sum(vn * ref_n, axis=1) < 0.0)[:, None], -vn, vn)
        pts = cloud
        nrm = np.concatenate([nrm, vn])
        face = np.concatenate([face, vface])
        is_vertex = np.concatenate([is_vertex, np.ones(len(vpts), bool)])
    return SurfacePoints(pts, nrm, face, is_vertex)

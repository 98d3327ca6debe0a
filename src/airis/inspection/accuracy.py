"""How surface-orthogonal the mission's waypoints are, judged on the true mesh (paper 02,
Engemann et al., Sec. 2.3.2: p = s + standoff · n, z = −n): each waypoint's distance to the
mesh against the standoff, and the angle between its z axis and the negated normal of the
closest facet. The closest points come from trimesh's per-triangle closest point over the
facets near each waypoint (no spatial index package needed).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import trimesh


class Accuracy(NamedTuple):
    """Per-waypoint errors: ``standoff_m`` (|distance − standoff|) [m], ``normal_deg``
    (angle of z to −normal) [deg]."""

    standoff_m: np.ndarray
    normal_deg: np.ndarray


def closest_on_mesh(mesh: trimesh.Trimesh, points: np.ndarray, radius: float = 0.3):
    """Closest mesh points (N, 3), distances (N,) and facet ids (N,) of ``points``.

    Facets that come within ``radius`` of a point are searched (judged by their centre and
    size); a point with none that near searches all facets.
    """
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    tri = mesh.triangles
    centres = mesh.triangles_center
    # a facet's points lie within its centre's largest vertex distance: admit facets whose
    # nearest possible point is within the radius, so large facets are never missed
    reach = radius + np.linalg.norm(tri - centres[:, None, :], axis=2).max(axis=1)
    out_p = np.empty_like(p)
    out_d = np.empty(len(p))
    out_f = np.empty(len(p), dtype=np.int64)
    for lo in range(0, len(p), 256):
        q = p[lo : lo + 256]
        near = np.linalg.norm(q[:, None, :] - centres[None], axis=2) < reach[None]
        for i, row in enumerate(near):
            faces = np.flatnonzero(row) if row.any() else np.arange(len(tri))
            cp = trimesh.triangles.closest_point(tri[faces], np.repeat(q[i : i + 1], len(faces), 0))
            d = np.linalg.norm(cp - q[i], axis=1)
            k = int(np.argmin(d))
            out_p[lo + i], out_d[lo + i], out_f[lo + i] = cp[k], d[k], faces[k]
    return out_p, out_d, out_f


def waypoint_accuracy(
    mesh: trimesh.Trimesh, positions: np.ndarray, z_axes: np.ndarray, standoff: float
) -> Accuracy:
    """Standoff and orthogonality errors of sensor poses against the true ``mesh``.

    Args:
        mesh: the true workpiece (mesh frame).
        positions: (N, 3) sensor positions [m].
        z_axes: (N, 3) sensor z axes (unit).
        standoff: the commanded standoff [m].
    """
    if len(positions) == 0:
        return Accuracy(np.zeros(0), np.zeros(0))
    p = np.asarray(positions, dtype=float).reshape(-1, 3)
    closest, dist, faces = closest_on_mesh(mesh, p)
    n = mesh.face_normals[faces].copy()
    n[np.einsum("ij,ij->i", n, p - closest) < 0] *= -1.0  # the side the sensor is on
    cos = np.clip(np.einsum("ij,ij->i", np.asarray(z_axes, dtype=float), -n), -1.0, 1.0)
    return Accuracy(np.abs(dist - standoff), np.degrees(np.arccos(cos)))

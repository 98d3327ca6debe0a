"""The blade-tip mould of paper 02 (Engemann et al., Sec. 3.2, Fig. 13), made in code, and
the workpiece mesh loader.

Sec. 3.2 inspects the tip of a rotor-blade form of 2.0 × 0.8 × 0.9 m (L × H × W); its
top surface, the one scanned, has concave and convex parts (Fig. 20). The paper gives no
shape, so :func:`blade_tip_mesh` builds one: a block on the floor whose top is a trough
(the aeroshell cavity) running along the length,

    z(x, y) = H − b·(2y/L − 1)² − d(y)·(1 + cos(π u))/2   for |u| < 1, u = (x − W/2)/w(y),
    z(x, y) = H − b·(2y/L − 1)²                            beside the cavity (the flanges),

with the cavity's half-width ``w(y)`` narrowing linearly by 20 % towards the tip (y = L)
and its depth ``d(y) = 2 κ w(y)² / π²``, so that the curvature at the trough bottom is
``κ`` everywhere (1.5 1/m: radius 0.67 m, far larger than the standoff). The trough is
concave in the middle and convex at its shoulders (|u| > 1/2); the ``b`` term makes the
form a gentle convex hump along its length. The profile is C¹ (zero slope at |u| = 1).

Workpiece (mesh) frame, our choice: origin at a floor corner, **x across the form**
(0 … W = 0.9 m), y along it (0 … L = 2.0 m, the tip at y = L), z up (floor z = 0, top
at most H = 0.8 m). Sec. 2.3.4 shifts the platform poses along the workpiece x axis
(x⁺ or x⁻ by approach side), so the platform works from the two long sides and reaches
``max_reach`` (Eq. 6) into the form from each; whatever lies deeper, the middle of the
form, stays uncovered (the paper's Fig. 20).

The mesh is a watertight triangulated height field (42 × 40 top cells, side walls, a fan
bottom), 3852 facets, written as a 192 684-byte binary STL by :func:`write_blade_tip`
(shipped as ``data/inspection/blade_tip.stl``; a test checks the file equals the
generator byte for byte). :func:`load_mesh` reads it or the user's STL/OBJ/PLY.

Example:
    >>> mesh = blade_tip_mesh()
    >>> bool(mesh.is_watertight), [round(float(v), 3) for v in mesh.extents]
    (True, [0.9, 2.0, 0.8])
"""

from __future__ import annotations

import logging
import struct
from pathlib import Path

import numpy as np
import trimesh

from airis.core.io import data_path
from airis.core.mesh import MESH_SUFFIXES, read_mesh
from airis.core.results import atomic_write

__all__ = [
    "MOULD_H",
    "MOULD_L",
    "MOULD_W",
    "blade_tip_height",
    "blade_tip_mesh",
    "blade_tip_path",
    "blade_tip_stl_bytes",
    "load_mesh",
    "write_blade_tip",
]

logger = logging.getLogger(__name__)

#: Sec. 3.2: the tip's length (y), height (z) and width (x) [m]
MOULD_L, MOULD_H, MOULD_W = 2.0, 0.8, 0.9
#: cavity half-width at the root end y = 0 [m] and its taper towards the tip (share)
_HALF_WIDTH, _TAPER = 0.42, 0.2
#: curvature of the trough bottom [1/m] and depth of the lengthwise hump [m]
_KAPPA, _HUMP = 1.5, 0.015
#: top-surface cells across (x) and along (y)
_NX, _NY = 42, 40
_HEADER = b"airis blade-tip mould, paper 02 Sec. 3.2, made by airis.inspection.mould"


def blade_tip_height(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Analytic height of the mould's top surface z(x, y) [m] (module docstring)."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    w = _HALF_WIDTH * (1.0 - _TAPER * y / MOULD_L)
    depth = 2.0 * _KAPPA * w * w / np.pi**2
    u = (x - 0.5 * MOULD_W) / w
    cavity = np.where(np.abs(u) < 1.0, 0.5 * depth * (1.0 + np.cos(np.pi * u)), 0.0)
    return MOULD_H - _HUMP * (2.0 * y / MOULD_L - 1.0) ** 2 - cavity


def _ring(nx: int, ny: int) -> np.ndarray:
    """Indices (row-major ``iy * (nx + 1) + ix``) of the top grid's border, counter-clockwise
    seen from above, starting at the corner (0, 0)."""
    cols = nx + 1
    bottom = [ix for ix in range(nx)]
    right = [iy * cols + nx for iy in range(ny)]
    top = [ny * cols + ix for ix in range(nx, 0, -1)]
    left = [iy * cols for iy in range(ny, 0, -1)]
    return np.array(bottom + right + top + left, dtype=np.int64)


def blade_tip_mesh() -> trimesh.Trimesh:
    """The blade-tip mould as a watertight mesh in the workpiece frame [m]."""
    xs = np.linspace(0.0, MOULD_W, _NX + 1)
    ys = np.linspace(0.0, MOULD_L, _NY + 1)
    gx, gy = np.meshgrid(xs, ys)  # [iy, ix]
    top = np.column_stack([gx.ravel(), gy.ravel(), blade_tip_height(gx, gy).ravel()])
    cols = _NX + 1
    iy, ix = np.meshgrid(np.arange(_NY), np.arange(_NX), indexing="ij")
    a = (iy * cols + ix).ravel()
    b, c, d = a + 1, a + cols + 1, a + cols
    faces = [np.column_stack([a, b, c]), np.column_stack([a, c, d])]  # upward normals
    ring = _ring(_NX, _NY)
    n_top, n_ring = len(top), len(ring)
    floor = top[ring].copy()
    floor[:, 2] = 0.0
    centre = np.array([[0.5 * MOULD_W, 0.5 * MOULD_L, 0.0]])
    vertices = np.vstack([top, floor, centre])
    up = ring
    down = n_top + np.arange(n_ring)
    nxt = np.roll(np.arange(n_ring), -1)
    faces.append(np.column_stack([up, down, down[nxt]]))  # side walls, outward
    faces.append(np.column_stack([up, down[nxt], up[nxt]]))
    mid = n_top + n_ring
    faces.append(np.column_stack([np.full(n_ring, mid), down[nxt], down]))  # bottom, down
    mesh = trimesh.Trimesh(vertices, np.vstack(faces), process=False)
    return mesh


def blade_tip_stl_bytes(mesh: trimesh.Trimesh | None = None) -> bytes:
    """The binary STL of ``mesh`` (default: :func:`blade_tip_mesh`), deterministic: a fixed
    header, float32 facet normals and vertices, zero attributes."""
    mesh = blade_tip_mesh() if mesh is None else mesh
    tri = np.asarray(mesh.triangles, dtype=np.float32)
    normals = np.asarray(mesh.face_normals, dtype=np.float32)
    rec = np.zeros(len(tri), dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    rec["n"] = normals
    rec["v"] = tri
    return _HEADER.ljust(80, b" ") + struct.pack("<I", len(tri)) + rec.tobytes()


def blade_tip_path() -> Path:
    """The shipped mould STL (``airis/data/inspection/blade_tip.stl``)."""
    return data_path("inspection", "blade_tip.stl")


def write_blade_tip(path: str | Path | None = None) -> Path:
    """Write the mould's binary STL atomically (default: the shipped file); returns the path."""
    path = blade_tip_path() if path is None else Path(path)
    with atomic_write(path, "wb") as fh:
        fh.write(blade_tip_stl_bytes())
    return path


def load_mesh(source: str | Path) -> trimesh.Trimesh:
    """The workpiece mesh in its frame [m] (floor z = 0), read by
    :func:`airis.core.mesh.read_mesh`.

    Args:
        source: ``"blade_tip"`` (the shipped mould) or the path of an STL, OBJ or PLY mesh.

    Raises:
        InputError: unknown suffix, missing, unreadable or empty file, not a mesh (no
            facets, e.g. a point cloud), or non-finite vertices; the message names the file.
    """
    path = blade_tip_path() if str(source) == "blade_tip" else Path(source)
    return read_mesh(path, suffixes=MESH_SUFFIXES, param="mesh")

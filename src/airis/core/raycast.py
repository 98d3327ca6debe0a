"""First-hit ray casting against a scene: Embree for triangles, exact vertical cylinders.

:class:`RayCaster` answers, for each ray ``o + t d`` (``|d| = 1``, ``t`` in
``(epsilon, max_range]``), the nearest surface hit: its distance, the unit world normal
turned to face the ray origin and the primitive id (the scene's order: boxes, cylinders,
meshes, movers; -1 on a miss).

- Triangles (boxes, user meshes, or any ``trimesh.Trimesh``): Embree through ``embreex``
  (float32, coordinates re-centred on the scene) finds the triangle; the distance is then
  recomputed in float64 from the triangle's plane, so hits lie on the surface to ~1e-9 m.
  Without ``embreex`` trimesh's pure-numpy ``ray_triangle`` is used (much slower, and it
  needs ``rtree``); install the ``slam`` extra.
- Cylinders (static trees, pillars) and movers (pedestrians at each ray's time) are solved
  analytically (side: a quadratic in t; caps: a plane and a disc test). To keep this cheap,
  the Embree scene holds each cylinder as a circumscribed 8-gon prism (it contains the
  cylinder): a ray whose first hit is a prism is re-cast against the scene without prisms
  and tested exactly against every cylinder; movers are culled the same way by boxes swept
  over the batch's time span, built per call, cut off at the static hit.
- Origins are moved ``epsilon`` (1e-4 m) along the ray, so a ray that starts on a surface
  does not hit it again.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np

from airis.core.scene import Mover, Scene

__all__ = ["HAVE_EMBREE", "RayCaster", "RayHits"]

logger = logging.getLogger(__name__)

try:  # pragma: no cover - depends on the environment
    from embreex import rtcore_scene as _rtcore_scene
    from embreex.mesh_construction import TriangleMesh as _EmbreeTriangles

    HAVE_EMBREE = True
except ImportError:  # pragma: no cover
    HAVE_EMBREE = False

_EXACT_CHUNK = 8192

# sides of the circumscribed prism that culls rays for the exact cylinder test
_CULL_SECTIONS = 8


class RayHits(NamedTuple):
    """Result of :meth:`RayCaster.cast`.

    Attributes:
        distance: (N,) [m] along the ray, ``np.inf`` on a miss or beyond ``max_range``.
        normal: (N, 3) unit world normal facing the ray origin (zeros on a miss).
        index: (N,) primitive id (-1 on a miss).
    """

    distance: np.ndarray
    normal: np.ndarray
    index: np.ndarray


class _TriangleScene:
    """First hits on a triangle soup; Embree if available, float64 distance refinement."""

    def __init__(self, vertices: np.ndarray, faces: np.ndarray, shift: np.ndarray | None = None):
        self.vertices = np.asarray(vertices, dtype=float)
        self.faces = np.asarray(faces, dtype=np.int64)
        self.empty = len(self.faces) == 0
        self.normals = np.zeros((0, 3))
        if shift is None:
            lo_hi = (
                (self.vertices.min(axis=0), self.vertices.max(axis=0))
                if len(self.vertices)
                else (0, 0)
            )
            shift = 0.5 * (lo_hi[0] + lo_hi[1]) * np.ones(3)
        self.shift = np.asarray(shift, dtype=float)
        if self.empty:
            return
        tri = self.vertices[self.faces]
        n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        norm = np.linalg.norm(n, axis=1)
        self.normals = n / np.where(norm > 0, norm, 1.0)[:, None]
        self.offset = np.einsum("ij,ij->i", self.normals, tri[:, 0])  # plane: n . p = offset
        if HAVE_EMBREE:
            self.scene = _rtcore_scene.EmbreeScene()
            _EmbreeTriangles(
                scene=self.scene,
                vertices=(self.vertices - self.shift).astype(np.float32),
                indices=self.faces.astype(np.int32),
            )
        else:  # pragma: no cover
            import trimesh
            from trimesh.ray.ray_triangle import RayMeshIntersector

            self.intersector = RayMeshIntersector(
                trimesh.Trimesh(self.vertices, self.faces, process=False)
            )

    def prepare(self, o: np.ndarray, d: np.ndarray, tmax: np.ndarray):
        """Rays in Embree's form (float32, origins shifted), for :meth:`triangle_ids`."""
        return (
            (o - self.shift).astype(np.float32),
            d.astype(np.float32),
            np.minimum(tmax, 3.0e38).astype(np.float32),
        )

    def triangle_ids(self, o, d, tmax, prepared=None) -> np.ndarray:
        """First triangle hit by each ray within ``tmax`` (-1: none).

        ``prepared``: :meth:`prepare` of the same rays by a scene with the same ``shift``.
        """
        if self.empty or len(o) == 0:
            return np.full(len(o), -1, dtype=np.int64)
        if HAVE_EMBREE:
            o32, d32, t32 = self.prepare(o, d, tmax) if prepared is None else prepared
            return self.scene.run(o32, d32, dists=t32).astype(np.int64)
        tri, ray, loc = self.intersector.intersects_id(  # pragma: no cover
            o, d, multiple_hits=True, return_locations=True
        )
        ids = np.full(len(o), -1, dtype=np.int64)  # pragma: no cover
        if len(tri):  # pragma: no cover
            t = np.einsum("ij,ij->i", loc - o[ray], d[ray])
            ok = (t > 0) & (t <= tmax[ray])
            order = np.lexsort((t[ok], ray[ok]))
            r, first = np.unique(ray[ok][order], return_index=True)
            ids[r] = tri[ok][order][first]
        return ids

    def first_hit(self, o, d, tmax, prepared=None) -> tuple[np.ndarray, np.ndarray]:
        """(triangle id, float64 distance from ``o``) of the first hit; inf on a miss."""
        ids = self.triangle_ids(o, d, tmax, prepared)
        t = np.full(len(o), np.inf)
        hit = np.flatnonzero(ids >= 0)
        if len(hit):
            f = ids[hit]
            n = self.normals[f]
            den = np.einsum("ij,ij->i", n, d[hit])
            num = self.offset[f] - np.einsum("ij,ij->i", n, o[hit])
            with np.errstate(divide="ignore", invalid="ignore"):
                th = num / den
            # a ray parallel to the triangle's plane only grazes it: no hit
            ok = (np.abs(den) > 1e-12) & np.isfinite(th)
            ids[hit[~ok]] = -1
            t[hit[ok]] = np.maximum(th[ok], 0.0)
        return ids, t


def _box_triangles(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Axis-aligned boxes (K, 3) corners -> vertices (8K, 3), faces (12K, 3)."""
    corners = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)], dtype=float)
    verts = lo[:, None, :] + corners[None, :, :] * (hi - lo)[:, None, :]
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    tri = np.array([t for a, b, c, e in quads for t in ((a, b, c), (a, c, e))])
    faces = tri[None, :, :] + 8 * np.arange(len(lo))[:, None, None]
    return verts.reshape(-1, 3), faces.reshape(-1, 3)


def _ray_vertical_cylinders(o, d, base, radius, height, eps):
    """Exact ray / vertical-cylinder distances (K, C); inf where missed.

    Args:
        o, d: (K, 3) ray origins and unit directions.
        base: (K, C, 3) bottom centres.
        radius, height: (C,).
        eps: smallest accepted distance.
    """
    K, C = base.shape[:2]
    px = o[:, None, 0] - base[..., 0]
    py = o[:, None, 1] - base[..., 1]
    dx = np.broadcast_to(d[:, None, 0], (K, C))
    dy = np.broadcast_to(d[:, None, 1], (K, C))
    a = dx * dx + dy * dy
    b = px * dx + py * dy
    c = px * px + py * py - radius * radius
    disc = b * b - a * c
    vertical = a <= 1e-18
    # only pairs whose 2-D line passes within the radius can hit
    kr, kc = np.nonzero((disc >= 0.0) & ~vertical | vertical & (c <= 0.0))
    best = np.full((K, C), np.inf)
    if len(kr) == 0:
        return best
    px, py, a, b, disc, vert = (
        px[kr, kc],
        py[kr, kc],
        a[kr, kc],
        b[kr, kc],
        disc[kr, kc],
        vertical[kr, kc],
    )
    dx, dy, dz = d[kr, 0], d[kr, 1], d[kr, 2]
    oz = o[kr, 2]
    z0 = base[kr, kc, 2]
    z1 = z0 + height[kc]
    r2 = radius[kc] ** 2
    out = np.full(len(kr), np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        sq = np.sqrt(np.maximum(disc, 0.0))
        inv_a = np.where(vert, np.inf, 1.0 / np.where(vert, 1.0, a))
        for root in ((-b - sq) * inv_a, (-b + sq) * inv_a):
            z = oz + root * dz
            ok = ~vert & (root > eps) & (z >= z0) & (z <= z1) & (root < out)
            out[ok] = root[ok]
        inv_dz = np.where(np.abs(dz) > 1e-18, 1.0 / np.where(dz == 0.0, 1.0, dz), np.inf)
        for zc in (z0, z1):
            tc = (zc - oz) * inv_dz
            qx = px + tc * dx
            qy = py + tc * dy
            ok = np.isfinite(tc) & (tc > eps) & (qx * qx + qy * qy <= r2) & (tc < out)
            out[ok] = tc[ok]
    best[kr, kc] = out
    return best


def _cylinder_normal(p: np.ndarray, base: np.ndarray, radius, height) -> np.ndarray:
    """Outward normals (K, 3) at surface points ``p`` of cylinders ``base`` (K, 3)."""
    rel = p - base
    radial = np.hypot(rel[:, 0], rel[:, 1])
    # which face is the point on: the nearest of side, bottom, top
    e_side = np.abs(radial - radius)
    e_bot = np.abs(rel[:, 2])
    e_top = np.abs(rel[:, 2] - height)
    n = np.zeros_like(p)
    side = (e_side <= e_bot) & (e_side <= e_top)
    r = np.where(radial > 0, radial, 1.0)
    n[side, 0] = rel[side, 0] / r[side]
    n[side, 1] = rel[side, 1] / r[side]
    n[~side, 2] = np.where(e_bot[~side] < e_top[~side], -1.0, 1.0)
    return n


class RayCaster:
    """Casts rays against a :class:`~airis.core.scene.Scene` or a triangle mesh.

    Args:
        scene_or_mesh: a Scene (boxes and meshes as triangles, cylinders and movers exact)
            or a ``trimesh.Trimesh`` (all triangles; ids are triangle indices).
        movers: extra movers (pedestrians) beside a Scene's own, or with a mesh.
        epsilon: origin offset along each ray against self-hits [m].
    """

    def __init__(
        self,
        scene_or_mesh: Scene | Any,
        movers: Sequence[Mover] = (),
        *,
        epsilon: float = 1e-4,
    ):
        self.epsilon = float(epsilon)
        if isinstance(scene_or_mesh, Scene):
            scene = scene_or_mesh
            solid = [b.mesh() for b in scene.boxes] + [m.mesh for m in scene.meshes]
            first_mesh = len(scene.boxes) + len(scene.cylinders)
            solid_ids = list(range(len(scene.boxes)))
            solid_ids += [first_mesh + i for i in range(len(scene.meshes))]
            prisms = [c.mesh(_CULL_SECTIONS) for c in scene.cylinders]
            prism_ids = [len(scene.boxes) + i for i in range(len(scene.cylinders))]
            cyl = scene.cylinders
            self._cyl_base = np.array([c.base for c in cyl]).reshape(-1, 3)
            self._cyl_r = np.array([c.radius for c in cyl], dtype=float)
            self._cyl_h = np.array([c.height for c in cyl], dtype=float)
            self._cyl_id0 = len(scene.boxes)
            self.movers = tuple(scene.movers) + tuple(movers)
            self._mover_id0 = scene.n_static
        else:
            solid, solid_ids, prisms, prism_ids = [scene_or_mesh], [0], [], []
            self._cyl_base = np.zeros((0, 3))
            self._cyl_r = np.zeros(0)
            self._cyl_h = np.zeros(0)
            self._cyl_id0 = 0
            self.movers = tuple(movers)
            self._mover_id0 = len(scene_or_mesh.faces)
        # one Embree scene with everything static (cylinders as circumscribed prisms);
        # a second without the prisms, for the rays that hit a prism first
        per_face = not isinstance(scene_or_mesh, Scene)
        v, f, pid = _soup(solid + prisms, solid_ids + prism_ids, per_face=per_face)
        self._tri = _TriangleScene(v, f)
        shift = self._shift = self._tri.shift
        self._tri_prim = pid
        self._tri_prism = np.zeros(len(pid), dtype=bool)
        if prisms:
            n_solid = sum(len(m.faces) for m in solid)
            self._tri_prism[n_solid:] = True
            v, f, pid = _soup(solid, solid_ids)
            self._solid = _TriangleScene(v, f, shift)
            self._solid_prim = pid
        self._mov_r = np.array([m.radius for m in self.movers], dtype=float)
        self._mov_h = np.array([m.height for m in self.movers], dtype=float)
        logger.debug(
            "ray caster: %d triangles, %d cylinders, %d movers, embree=%s",
            len(self._tri.faces),
            len(self._cyl_r),
            len(self.movers),
            HAVE_EMBREE,
        )

    def _mover_bounds(self, times: np.ndarray) -> _TriangleScene:
        """Axis-aligned boxes around each mover over [min(times), max(times)]."""
        t0, t1 = float(times.min()), float(times.max())
        lo, hi = [], []
        for m in self.movers:
            k = 2 + math.ceil(m.speed * (t1 - t0) / 0.05)
            p = m.position(np.linspace(t0, t1, k))
            slack = m.speed * (t1 - t0) / (k - 1) + 1e-6
            pad = m.radius + slack
            lo.append(p.min(axis=0) - np.array([pad, pad, 1e-6]))
            hi.append(p.max(axis=0) + np.array([pad, pad, m.height + 1e-6]))
        return _TriangleScene(*_box_triangles(np.array(lo), np.array(hi)), self._shift)

    def cast(
        self,
        origins: np.ndarray,
        directions: np.ndarray,
        times: np.ndarray | float | None = None,
        max_range: float = math.inf,
    ) -> RayHits:
        """First hits of rays ``origins + t directions``.

        Args:
            origins: (N, 3) or (3,) [m].
            directions: (N, 3) unit vectors (not re-normalised).
            times: time of each ray (N,) or one time [s], for the movers; None = 0.
            max_range: longest accepted distance [m].

        Returns:
            :class:`RayHits`.
        """
        d = np.asarray(directions, dtype=float).reshape(-1, 3)
        n = len(d)
        o = np.broadcast_to(np.asarray(origins, dtype=float), (n, 3))
        tt = np.broadcast_to(np.asarray(0.0 if times is None else times, dtype=float), (n,))
        eps = self.epsilon
        o_eps = o + eps * d
        tmax = np.full(n, max(float(max_range) - eps, 0.0))
        # static triangles: Embree, then the exact distance from the triangle's plane
        prepared = self._tri.prepare(o_eps, d, tmax) if HAVE_EMBREE else None
        tri, t = self._tri.first_hit(o_eps, d, tmax, prepared)
        hit = tri >= 0
        prim = np.full(n, -1, dtype=np.int64)
        prim[hit] = self._tri_prim[tri[hit]]
        normal = np.zeros((n, 3))
        normal[hit] = self._tri.normals[tri[hit]]
        cand = np.zeros(n, dtype=bool)
        if len(self._cyl_r):
            # a prism first: the true cylinder may be missed, so find the solid behind it
            cand[hit] = self._tri_prism[tri[hit]]
            idx = np.flatnonzero(cand)
            if len(idx):
                tri2, t2 = self._solid.first_hit(o_eps[idx], d[idx], tmax[idx])
                t[idx] = t2
                h2 = tri2 >= 0
                prim[idx] = -1
                prim[idx[h2]] = self._solid_prim[tri2[h2]]
                normal[idx] = 0.0
                normal[idx[h2]] = self._solid.normals[tri2[h2]]
        best = t + eps
        if self.movers and n:
            # Embree's own cut-off: a mover behind the nearest static hit cannot be seen
            if prepared is not None:
                cut = np.minimum(np.minimum(tmax, t), 3.0e38).astype(np.float32)
                prepared = (prepared[0], prepared[1], cut)
            movers = self._mover_bounds(tt)
            cand |= movers.triangle_ids(o_eps, d, np.minimum(tmax, t), prepared) >= 0
        # cylinders and movers, exactly, for the rays that touch one's bounds
        idx = np.flatnonzero(cand)
        for a in range(0, len(idx), _EXACT_CHUNK):
            self._exact(idx[a : a + _EXACT_CHUNK], o, d, tt, best, prim, normal)
        best[best > max_range] = np.inf
        miss = ~np.isfinite(best)
        prim[miss] = -1
        normal[miss] = 0.0
        # face the ray origin
        flip = np.einsum("ij,ij->i", normal, d) > 0.0
        normal[flip] *= -1.0
        return RayHits(best, normal, prim)

    def _exact(self, idx, o, d, tt, best, prim, normal) -> None:
        """Exact cylinder and mover hits for rays ``idx``; updates the arrays in place."""
        oi, di = o[idx], d[idx]
        parts = []  # (distances (K, C), bases (K, C, 3), radii, heights, ids)
        if len(self._cyl_r):
            base = np.broadcast_to(self._cyl_base, (len(idx), *self._cyl_base.shape))
            t = _ray_vertical_cylinders(oi, di, base, self._cyl_r, self._cyl_h, self.epsilon)
            parts.append((t, base, self._cyl_r, self._cyl_h, self._cyl_id0))
        if self.movers:
            base = np.stack([m.position(tt[idx]) for m in self.movers], axis=1)  # (K, M, 3)
            t = _ray_vertical_cylinders(oi, di, base, self._mov_r, self._mov_h, self.epsilon)
            parts.append((t, base, self._mov_r, self._mov_h, self._mover_id0))
        for t, base, radius, height, id0 in parts:
            j = np.argmin(t, axis=1)
            tj = t[np.arange(len(idx)), j]
            win = tj < best[idx]
            if not np.any(win):
                continue
            rows, jw = idx[win], j[win]
            best[rows] = tj[win]
            prim[rows] = id0 + jw
            p = o[rows] + tj[win, None] * d[rows]
            normal[rows] = _cylinder_normal(p, base[win, jw], radius[jw], height[jw])


def _soup(parts, ids, per_face: bool = False):
    """Concatenate trimeshes: vertices, faces and the primitive id of each face."""
    verts, faces, prim = [], [], []
    offset = 0
    for pid, part in zip(ids, parts, strict=True):
        verts.append(np.asarray(part.vertices, dtype=float))
        faces.append(np.asarray(part.faces, dtype=np.int64) + offset)
        nf = len(part.faces)
        prim.append(np.arange(nf, dtype=np.int64) if per_face else np.full(nf, pid, dtype=np.int64))
        offset += len(part.vertices)
    if not verts:
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64), np.zeros(0, dtype=np.int64)
    return np.vstack(verts), np.vstack(faces), np.concatenate(prim)

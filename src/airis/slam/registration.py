"""Scan-to-map registration of HSDLIO (paper 05, Sec. 3.2 and Eq. 8; issue 11 item 4): LOAM-style
point-to-line and point-to-plane residuals, Levenberg–Marquardt on SE(3) with degeneracy
detection and solution remapping (Zhang, Kaess & Singh 2016).

Correspondences (recomputed whenever the pose moved more than ``reassociate_*`` since the
last search; a KD-tree query of all points at once):

* edge point p: its 5 nearest map edge points; if their covariance has one dominant
  eigenvalue (``λ₁ > edge_eigen_ratio · λ₂``) they define the line through their centroid
  c along the principal eigenvector u; the residual is the 2-vector of the offset
  ``p_W − c`` along two unit normals b₁, b₂ ⊥ u (its norm is the point-to-line distance);
* planar point p: its 5 nearest map planar points; least-squares plane through their
  centroid (normal n = eigenvector of the smallest eigenvalue), rejected if any of the 5
  is more than ``plane_tolerance`` off the plane or the 5 are nearly collinear (middle
  eigenvalue ≤ ``plane_eigen_ratio`` × smallest); residual ``n·p_W + d``.

Neighbour sets whose 5th point is farther than ``max_neighbor_distance`` are dropped
(LOAM's 1 m). Every residual row has the form r = nᵀ(R p + t) + d, so with the right
perturbation T·Exp(ξ), ξ = (ω, v) (gtsam Pose3's tangent: rotation first)::

    ∂r/∂ω = (p × Rᵀn)ᵀ,    ∂r/∂v = (Rᵀn)ᵀ.

Robust weighting: a Cauchy kernel on each correspondence's distance s,
ρ(s) = c²/2 · log(1 + s²/c²), IRLS weight w = 1 / (1 + s²/c²), c = ``robust_scale``
(0.1 m). We chose it over LOAM's ``1 − 0.9|s|/√range`` because it is the weight of a real
cost, so the LM step acceptance and the information matrix are consistent with it.

Solver: each iteration forms H = JᵀWJ and g = JᵀWr in a scaled tangent
ξ_s = (ℓ ω, v) (ℓ = ``rotation_scale``, 1 m: a rotation counts as the displacement it
causes at 1 m, as in LOAM's unscaled JᵀJ; scaling by the mean range instead flags the roll
of a narrow corridor, which its walls do fix), and takes
the Levenberg step δ_s = −(H_s + μ λ_max I)⁻¹ g_s restricted to the well-conditioned
eigenvectors of H_s. μ grows ×10 while a step does not lower the robust cost with the
current correspondences, and shrinks ×10 after a success. The update is
T ← (R Exp(ω), t + R v), which agrees with T·Exp(ξ) to first order (the same Jacobian) and
keeps a step with no component along a pure-translation direction from moving along it.
Convergence: |Δrot| < 0.05° and |Δtrans| < 0.05 cm (LIO-SAM's), at most 30 iterations.

Degeneracy (Zhang et al. 2016, as in LOAM/LIO-SAM): at the first iteration the
eigenvalues of H_s / Σw (Σw: the weight sum of all residual rows, so a value is the share
of the correspondences constraining that direction; a room gives ≈ 0.1–0.5 for each
translation and more for rotation, a corridor ≈ 0.002 along its axis) below
``degeneracy_threshold`` (0.03, about LIO-SAM's 100 at its ~3000 unit-weight features)
mark degenerate directions. Their number k is kept and every later step is
projected off the k weakest eigenvectors of the current H_s; that equals the solution
remapping P = V_f⁻¹ V_u (V orthogonal for symmetric H). The returned ``information`` is
JᵀWJ / ``residual_sigma``² at the solution with the k weakest (scaled) eigenvalues set to
1e-9 × the largest, so a smoother's IMU factor governs those directions: the Gaussian
form of Eq. 8's lidar terms Σ‖u_φ‖² (point-to-plane residuals with a covariance "determined
by the lidar accuracy") as one lidar-odometry factor on the pose, as in LIO-SAM.

ERRATA 05: the paper names scan-to-map matching but none of its thresholds; every value
here is LOAM's / LIO-SAM's or documented above.

Example:
    >>> import numpy as np
    >>> from airis.slam.local_map import make_map_view
    >>> g = np.arange(-3.0, 3.01, 0.25)
    >>> X, Y = np.meshgrid(g, g)
    >>> floor = np.c_[X.ravel(), Y.ravel(), np.zeros(X.size)]
    >>> view = make_map_view(np.zeros((0, 3)), floor)
    >>> T0 = np.eye(4); T0[2, 3] = 0.1
    >>> reg = register(np.zeros((0, 3)), floor[::3], view, T0)
    >>> bool(reg.degenerate), round(float(reg.T[2, 3]), 6)
    (True, 0.0)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from airis.core.checks import require_finite, require_int
from airis.errors import InputError
from airis.slam.local_map import MapView

__all__ = [
    "Registration",
    "RegistrationOptions",
    "plane_residuals",
    "register",
]

#: eigenvalue given to a degenerate direction in ``information``, relative to the largest
DEGENERATE_FLOOR = 1e-9


@dataclass(frozen=True)
class RegistrationOptions:
    """Thresholds of :func:`register` (LOAM's / LIO-SAM's where they have one).

    Attributes:
        max_iterations: most LM iterations.
        neighbors: map points per correspondence (LOAM: 5).
        max_neighbor_distance: the farthest neighbour must be closer than this [m].
        edge_eigen_ratio: a line needs λ₁ > ratio · λ₂ of the neighbours' covariance.
        plane_tolerance: every neighbour within this of the fitted plane [m] (LOAM's 0.2 lets
            a 16 cm ceiling-luminaire step through as a tilted plane, which biases a corridor
            walk along the corridor; 0.08 is over 5σ of the lidar noise).
        plane_eigen_ratio: a plane needs λ₂ > ratio · λ₃ (the neighbours not collinear).
        plane_min_extent: ... and √λ₂ at least this [m]: neighbours along one ring line,
            spread only by the range noise, are not a plane.
        max_normal_angle_deg: largest angle between a map plane and the scan's own surface
            normal at the point (with ``plane_normals``).
        robust_scale: Cauchy kernel scale c [m].
        rotation_tolerance_deg: convergence when the rotation step is below this [deg] ...
        translation_tolerance: ... and the translation step below this [m].
        degeneracy_threshold: eigenvalue below which a direction is degenerate.
        degeneracy_per_weight: compare the eigenvalues per unit weight (the sum of the
            robust weights), or as they are (``False``: the information in a direction,
            ~ the number of unit-weight residual rows along it, whatever else the scan
            holds -- many points that say nothing about a direction do not make it weaker).
        reassociate_translation: search correspondences again after this motion [m] ...
        reassociate_rotation_deg: ... or this rotation [deg] since the last search.
        residual_sigma: residual standard deviation [m] that scales ``information``.
        rotation_scale: ℓ [m]: a rotation ω counts as the displacement ℓ·ω in the
            degeneracy test (1 m: LOAM's/LIO-SAM's unscaled JᵀJ).
        min_correspondences: fewer correspondences than this: no registration.
        workers: KD-tree query threads (-1: all cores).
    """

    max_iterations: int = 30
    neighbors: int = 5
    max_neighbor_distance: float = 1.0
    edge_eigen_ratio: float = 3.0
    plane_tolerance: float = 0.08
    plane_eigen_ratio: float = 3.0
    plane_min_extent: float = 0.05
    max_normal_angle_deg: float = 30.0
    robust_scale: float = 0.1
    rotation_tolerance_deg: float = 0.05
    translation_tolerance: float = 5e-4
    degeneracy_threshold: float = 0.03
    degeneracy_per_weight: bool = True
    reassociate_translation: float = 0.01
    reassociate_rotation_deg: float = 0.1
    residual_sigma: float = 0.05
    rotation_scale: float = 1.0
    min_correspondences: int = 30
    workers: int = 1

    def __post_init__(self) -> None:
        ints = {"max_iterations": 1, "neighbors": 3, "min_correspondences": 6}
        for name, lo in ints.items():
            object.__setattr__(self, name, require_int(name, getattr(self, name), lo=lo))
        positive = (
            "max_neighbor_distance",
            "plane_tolerance",
            "robust_scale",
            "rotation_tolerance_deg",
            "translation_tolerance",
            "reassociate_translation",
            "reassociate_rotation_deg",
            "residual_sigma",
            "rotation_scale",
        )
        for name in positive:
            v = require_finite(name, getattr(self, name), lo=0.0, lo_open=True, hi=1e4)
            object.__setattr__(self, name, v)
        for name in ("edge_eigen_ratio", "plane_eigen_ratio"):
            v = require_finite(name, getattr(self, name), lo=1.0, hi=1e6)
            object.__setattr__(self, name, v)
        v = require_finite("degeneracy_threshold", self.degeneracy_threshold, lo=0.0, hi=1e9)
        object.__setattr__(self, "degeneracy_threshold", v)
        w = require_int("workers", self.workers, lo=-1)
        if w == 0:
            raise InputError("must be -1 (all cores) or >= 1, got 0", param="workers")
        object.__setattr__(self, "workers", w)


@dataclass(frozen=True)
class Registration:
    """The result of :func:`register`.

    Attributes:
        T: the registered pose ``T_W_L1`` (4, 4).
        converged: the step fell below the tolerances within ``max_iterations``.
        iterations: linearisations done.
        degenerate: some direction was degenerate at the first iteration.
        degenerate_axes: mask (6,) over the tangent [rot x y z, trans x y z] at the
            solution: the axes that lie mostly (> 50 %) in the degenerate subspace.
        degenerate_directions: unit vectors (k, 6) spanning the degenerate subspace at the
            solution (the k weakest eigenvectors of the scaled JᵀWJ there), in the
            tangent (ω [rad], v [m]).
        eigenvalues: the first iteration's normalised eigenvalues of the scaled JᵀWJ (6,),
            ascending (compared with ``degeneracy_threshold``).
        n_edge: edge correspondences at the solution.
        n_plane: plane correspondences at the solution.
        rms: RMS point-to-line/plane distance at the solution [m].
        information: JᵀWJ / σ² (6, 6) at the solution in gtsam Pose3's tangent (rotation,
            translation; right perturbation T·Exp(ξ)), degenerate directions ≈ 0.
    """

    T: np.ndarray
    converged: bool
    iterations: int
    degenerate: bool
    degenerate_axes: np.ndarray
    degenerate_directions: np.ndarray
    eigenvalues: np.ndarray
    n_edge: int
    n_plane: int
    rms: float
    information: np.ndarray


# --------------------------------------------------------------------------- geometry


def _eigvals3(C: np.ndarray) -> np.ndarray:
    """Eigenvalues (n, 3) ascending of symmetric 3x3 matrices C (n, 3, 3), closed form."""
    a00, a11, a22 = C[:, 0, 0], C[:, 1, 1], C[:, 2, 2]
    a01, a02, a12 = C[:, 0, 1], C[:, 0, 2], C[:, 1, 2]
    q = (a00 + a11 + a22) / 3.0
    p1 = a01 * a01 + a02 * a02 + a12 * a12
    b00, b11, b22 = a00 - q, a11 - q, a22 - q
    p = np.sqrt((b00 * b00 + b11 * b11 + b22 * b22 + 2.0 * p1) / 6.0)
    safe = np.where(p > 0.0, p, 1.0)
    det = (
        b00 * (b11 * b22 - a12 * a12)
        - a01 * (a01 * b22 - a12 * a02)
        + a02 * (a01 * a12 - b11 * a02)
    )
    r = np.clip(det / (2.0 * safe**3), -1.0, 1.0)
    phi = np.arccos(r) / 3.0
    hi = q + 2.0 * p * np.cos(phi)
    lo = q + 2.0 * p * np.cos(phi + 2.0 * np.pi / 3.0)
    return np.stack([lo, 3.0 * q - hi - lo, hi], axis=1)


def _eigvec3(C: np.ndarray, lam: np.ndarray) -> np.ndarray:
    """Unit eigenvectors (n, 3) of C (n, 3, 3) for simple eigenvalues lam (n,)."""
    M = C - lam[:, None, None] * np.eye(3)
    c = np.stack([_cross(M[:, 0], M[:, 1]), _cross(M[:, 0], M[:, 2]), _cross(M[:, 1], M[:, 2])], 1)
    norm2 = np.einsum("nij,nij->ni", c, c)
    best = np.argmax(norm2, axis=1)
    rows = np.arange(len(C))
    v = c[rows, best]
    n = np.sqrt(norm2[rows, best])
    return v / np.where(n > 0.0, n, 1.0)[:, None]


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise a × b of (n, 3) arrays (faster than ``np.cross`` on short rows)."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


def _skew_exp(w: np.ndarray) -> np.ndarray:
    """Rodrigues: the rotation matrix of rotation vector w (3,)."""
    th = float(np.linalg.norm(w))
    K = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
    if th < 1e-8:
        return np.eye(3) + K + 0.5 * K @ K
    return np.eye(3) + np.sin(th) / th * K + (1.0 - np.cos(th)) / th**2 * K @ K


def _retract(T: np.ndarray, xi: np.ndarray) -> np.ndarray:
    """(R Exp(ω), t + R v): equals T·Exp(ξ) to first order."""
    out = T.copy()
    out[:3, :3] = T[:3, :3] @ _skew_exp(xi[:3])
    out[:3, 3] = T[:3, 3] + T[:3, :3] @ xi[3:]
    return out


def plane_residuals(
    T: np.ndarray, points: np.ndarray, normals: np.ndarray, offsets: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Residual rows r = nᵀ(R p + t) + d and their Jacobian in the right perturbation.

    Point-to-plane rows, and the two rows of a point-to-line residual (normals b₁, b₂ ⊥ the
    line, d = −bᵢ·c), share this form.

    Args:
        T: pose ``T_W_L1`` (4, 4).
        points: points p (K, 3) [m] in L1.
        normals: unit normals n (K, 3) in the world.
        offsets: d (K,) [m].

    Returns:
        r (K,) [m] and J (K, 6) = ∂r/∂ξ at ξ = 0 for T·Exp(ξ), ξ = (ω, v).
    """
    R = T[:3, :3]
    r = np.einsum("ij,ij->i", normals, points @ R.T + T[:3, 3]) + offsets
    nb = normals @ R  # rows Rᵀn
    return r, np.concatenate([_cross(points, nb), nb], axis=1)


# --------------------------------------------------------------------------- correspondences


@dataclass
class _Rows:
    points: np.ndarray  # (K, 3) scan points in L1, one per residual row
    normals: np.ndarray  # (K, 3) world normals
    offsets: np.ndarray  # (K,)
    group: np.ndarray  # (K,) correspondence of each row
    n_edge: int
    n_plane: int

    @property
    def n(self) -> int:
        return self.n_edge + self.n_plane


def _fit_planes(nb: np.ndarray, opts: RegistrationOptions):
    """Least-squares planes of neighbour sets nb (n, k, 3): ok (n,), normals (n, 1, 3), d (n, 1)."""
    c = nb.mean(axis=1)
    dd = nb - c[:, None, :]
    C = dd.transpose(0, 2, 1) @ dd / nb.shape[1]
    lam = _eigvals3(C)
    n = _eigvec3(C, lam[:, 0])
    dev = np.abs(dd @ n[:, :, None])[:, :, 0].max(axis=1)
    # (the 1e-6 λ₁ term: exactly collinear neighbours have λ₂ ≈ λ₃ ≈ the closed form's error)
    planar = lam[:, 1] > opts.plane_eigen_ratio * lam[:, 0] + 1e-6 * lam[:, 2]
    # a patch, not a ring line thickened by range noise (whose "plane" stands on the line
    # and faces the sensor: it would pull every scan back to the keyframe's pose)
    wide = lam[:, 1] >= opts.plane_min_extent**2
    ok = planar & wide & (dev <= opts.plane_tolerance)
    return ok, n[:, None, :], -np.einsum("ij,ij->i", n, c)[:, None]


def _fit_lines(nb: np.ndarray, opts: RegistrationOptions):
    """Lines of neighbour sets nb (n, k, 3) as two planes each: ok, normals (n, 2, 3), d (n, 2)."""
    c = nb.mean(axis=1)
    dd = nb - c[:, None, :]
    C = dd.transpose(0, 2, 1) @ dd / nb.shape[1]
    lam = _eigvals3(C)
    ok = lam[:, 2] > opts.edge_eigen_ratio * lam[:, 1]
    u = _eigvec3(C, lam[:, 2])
    # two unit normals of the line: b1 = u × (the axis least parallel to u), b2 = u × b1
    axis = np.eye(3)[np.argmin(np.abs(u), axis=1)]
    b1 = _cross(u, axis)
    b1 /= np.maximum(np.linalg.norm(b1, axis=1, keepdims=True), 1e-300)
    b2 = _cross(u, b1)
    d = -np.stack([np.einsum("ij,ij->i", b1, c), np.einsum("ij,ij->i", b2, c)], axis=1)
    return ok, np.stack([b1, b2], axis=1), d


class _Fits:
    """One feature kind's per-point line/plane fits, kept while a neighbour set is unchanged."""

    def __init__(self, points: np.ndarray, view_pts: np.ndarray, tree, fit, rows: int, k: int):
        m = len(points)
        self.points, self.view_pts, self.tree, self.fit = points, view_pts, tree, fit
        self.idx = np.full((m, k), -1, dtype=np.int64)
        self.ok = np.zeros(m, dtype=bool)
        self.normals = np.zeros((m, rows, 3))
        self.offsets = np.zeros((m, rows))
        #: the scan's own surface normals (planes only; nan: unknown) and cos of the largest
        #: accepted angle to the map plane's normal
        self.scan_normals: np.ndarray | None = None
        self.min_cos = 0.0

    def update(self, T: np.ndarray, opts: RegistrationOptions) -> np.ndarray:
        """Search the neighbours at pose T, refit the changed sets; the matched point rows."""
        k = opts.neighbors
        if len(self.points) == 0 or len(self.view_pts) < k:
            return np.zeros(0, dtype=int)
        p_w = self.points @ T[:3, :3].T + T[:3, 3]
        dist, idx = self.tree.query(
            p_w, k=k, distance_upper_bound=opts.max_neighbor_distance, workers=opts.workers
        )
        valid = np.isfinite(dist[:, -1])
        changed = np.flatnonzero(valid & np.any(idx != self.idx, axis=1))
        self.ok &= valid
        if changed.size:
            ok, normals, offsets = self.fit(self.view_pts[idx[changed]], opts)
            if self.scan_normals is not None:
                n_w = self.scan_normals[changed] @ T[:3, :3].T
                agree = np.abs(np.einsum("ij,ij->i", n_w, normals[:, 0]))
                ok &= agree >= self.min_cos  # nan (unknown normal) fails
            self.ok[changed] = ok
            self.normals[changed] = normals
            self.offsets[changed] = offsets
        self.idx = idx
        return np.flatnonzero(self.ok)


def _associate(T: np.ndarray, planes: _Fits, edges: _Fits, opts: RegistrationOptions) -> _Rows:
    """Correspondences at pose T as residual rows (planes first, then both rows per edge)."""
    p_sel = planes.update(T, opts)
    e_sel = edges.update(T, opts)
    npl, ne = len(p_sel), len(e_sel)
    e_pts = edges.points[e_sel]
    en, eo = edges.normals[e_sel], edges.offsets[e_sel]
    points = np.concatenate([planes.points[p_sel], e_pts, e_pts])
    normals = np.concatenate([planes.normals[p_sel, 0], en[:, 0], en[:, 1]])
    offsets = np.concatenate([planes.offsets[p_sel, 0], eo[:, 0], eo[:, 1]])
    ge = npl + np.arange(ne)
    group = np.concatenate([np.arange(npl), ge, ge])
    return _Rows(points, normals, offsets, group, ne, npl)


def _fits(
    edges: np.ndarray, planes: np.ndarray, view: MapView, opts: RegistrationOptions
) -> tuple[_Fits, _Fits]:
    k = opts.neighbors
    return (
        _Fits(planes, view.planes_world, view.plane_tree, _fit_planes, 1, k),
        _Fits(edges, view.edges_world, view.edge_tree, _fit_lines, 2, k),
    )


def _match(
    T: np.ndarray,
    edges_L1: np.ndarray,
    planes_L1: np.ndarray,
    view: MapView,
    opts: RegistrationOptions,
) -> _Rows:
    """The correspondences of a scan at pose T (one search, no reuse)."""
    e = np.asarray(edges_L1, dtype=float).reshape(-1, 3)
    p = np.asarray(planes_L1, dtype=float).reshape(-1, 3)
    return _associate(T, *_fits(e, p, view, opts), opts)


def _distances(rows: _Rows, r: np.ndarray) -> np.ndarray:
    """Point-to-plane/line distance (n,) of each correspondence from its rows' residuals."""
    return np.sqrt(np.bincount(rows.group, weights=r * r, minlength=rows.n))


def _cost(s: np.ndarray, c: float) -> float:
    return float(0.5 * c * c * np.sum(np.log1p((s / c) ** 2)))


def _angle(R: np.ndarray) -> float:
    cos = np.clip(0.5 * (np.trace(R) - 1.0), -1.0, 1.0)
    sin = 0.5 * np.linalg.norm([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return float(np.arctan2(sin, cos))


# --------------------------------------------------------------------------- solver


def _normal_equations(
    rows: _Rows, T: np.ndarray, c: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    r, J = plane_residuals(T, rows.points, rows.normals, rows.offsets)
    s = _distances(rows, r)
    w = (1.0 / (1.0 + (s / c) ** 2))[rows.group]
    Jw = J * w[:, None]
    return Jw.T @ J, Jw.T @ r, s, float(w.sum())


def _empty(T: np.ndarray, iterations: int, rows: _Rows | None) -> Registration:
    return Registration(
        T=T,
        converged=False,
        iterations=iterations,
        degenerate=False,
        degenerate_axes=np.zeros(6, dtype=bool),
        degenerate_directions=np.zeros((0, 6)),
        eigenvalues=np.zeros(6),
        n_edge=0 if rows is None else rows.n_edge,
        n_plane=0 if rows is None else rows.n_plane,
        rms=float("nan"),
        information=np.zeros((6, 6)),
    )


def register(
    edges_L1: np.ndarray,
    planes_L1: np.ndarray,
    map_view: MapView,
    T_init: np.ndarray,
    options: RegistrationOptions | None = None,
    plane_normals: np.ndarray | None = None,
) -> Registration:
    """Register a scan's features to the local map (LM on SE(3) with degeneracy remapping).

    Args:
        edges_L1: edge points (N, 3) [m] of the (deskewed) scan in L1.
        planes_L1: planar points (M, 3) [m] in L1.
        map_view: the local map (:meth:`~airis.slam.local_map.LocalMap.build`).
        T_init: the start pose ``T_W_L1`` (4, 4), e.g. the IMU prediction.
        options: thresholds (defaults: :class:`RegistrationOptions`).
        plane_normals: the scan's own surface normals (M, 3) at ``planes_L1`` (nan where
            unknown: no correspondence): a map plane more than ``max_normal_angle_deg`` off is no
            correspondence (neighbours from one scan line of a sparse map can be coplanar in
            a plane that is not the surface, e.g. a vertical lidar's floor slice).

    Returns:
        The :class:`Registration`; with fewer than ``min_correspondences`` matches it keeps
        ``T_init``, ``converged=False`` and a zero information matrix.
    """
    opts = RegistrationOptions() if options is None else options
    T = np.array(T_init, dtype=float)
    if T.shape != (4, 4) or not np.all(np.isfinite(T)):
        raise ValueError(f"T_init must be a finite (4, 4) transform, got shape {T.shape}")
    edges = np.asarray(edges_L1, dtype=float).reshape(-1, 3)
    planes = np.asarray(planes_L1, dtype=float).reshape(-1, 3)
    c = opts.robust_scale
    tol_rot = np.deg2rad(opts.rotation_tolerance_deg)
    re_rot = np.deg2rad(opts.reassociate_rotation_deg)

    fit_planes, fit_edges = _fits(edges, planes, map_view, opts)
    if plane_normals is not None:
        pn = np.asarray(plane_normals, dtype=float).reshape(-1, 3)
        if len(pn) != len(planes):
            raise ValueError(f"{len(pn)} plane normals for {len(planes)} planar points")
        fit_planes.scan_normals = pn
        fit_planes.min_cos = float(np.cos(np.deg2rad(opts.max_normal_angle_deg)))
    rows: _Rows | None = None
    T_assoc = T
    scale = np.ones(6)  # ξ = scale * ξ_s: 1/ℓ for rotation
    k_deg = 0
    eig0 = np.zeros(6)
    mu = 1e-6
    converged = False
    iterations = 0
    for iterations in range(1, opts.max_iterations + 1):
        moved = rows is None or (
            np.linalg.norm(T[:3, 3] - T_assoc[:3, 3]) > opts.reassociate_translation
            or _angle(T_assoc[:3, :3].T @ T[:3, :3]) > re_rot
        )
        if moved:
            rows = _associate(T, fit_planes, fit_edges, opts)
            T_assoc = T
            if rows.n < opts.min_correspondences:
                return _empty(np.array(T_init, dtype=float), iterations, rows)
        H, g, s, wsum = _normal_equations(rows, T, c)
        if iterations == 1:
            # scaled tangent (ℓ ω, v); degenerate directions of H_s / Σw (Zhang et al.)
            scale[:3] = 1.0 / opts.rotation_scale
        Hs = H * np.outer(scale, scale)
        gs = g * scale
        lam, V = np.linalg.eigh(Hs)
        if iterations == 1:
            eig0 = lam / wsum if opts.degeneracy_per_weight else lam.copy()
            k_deg = int(np.sum(eig0 < opts.degeneracy_threshold))
        Vf, lf = V[:, k_deg:], lam[k_deg:]
        if lf.size == 0 or lam[-1] <= 0.0:
            break
        cost0 = _cost(s, c)
        accepted = False
        for _ in range(12):
            step = -scale * (Vf @ ((Vf.T @ gs) / (lf + mu * lam[-1])))
            T_new = _retract(T, step)
            r_new, _ = plane_residuals(T_new, rows.points, rows.normals, rows.offsets)
            if _cost(_distances(rows, r_new), c) <= cost0:
                accepted = True
                mu = max(mu / 10.0, 1e-9)
                break
            mu *= 10.0
        if not accepted:
            converged = True  # no descent with the current correspondences: a minimum
            break
        T = T_new
        if (
            np.linalg.norm(step[:3]) < tol_rot
            and np.linalg.norm(step[3:]) < opts.translation_tolerance
        ):
            converged = True
            break

    # information at the solution, degenerate directions floored
    if (
        np.linalg.norm(T[:3, 3] - T_assoc[:3, 3]) > opts.reassociate_translation
        or _angle(T_assoc[:3, :3].T @ T[:3, :3]) > re_rot
    ):
        rows = _associate(T, fit_planes, fit_edges, opts)
        if rows.n < opts.min_correspondences:
            return _empty(T, iterations, rows)
    H, _, s, _ = _normal_equations(rows, T, c)
    lam, V = np.linalg.eigh(H * np.outer(scale, scale))
    lam = np.maximum(lam, 0.0)
    Vd = V[:, :k_deg]
    axes = np.sum(Vd**2, axis=1) > 0.5
    d = Vd * scale[:, None]
    dirs = (d / np.linalg.norm(d, axis=0)).T
    lam[:k_deg] = DEGENERATE_FLOOR * lam[-1]
    info = (V * lam) @ V.T / np.outer(scale, scale) / opts.residual_sigma**2
    return Registration(
        T=T,
        converged=converged,
        iterations=iterations,
        degenerate=k_deg > 0,
        degenerate_axes=axes,
        degenerate_directions=dirs,
        eigenvalues=eig0,
        n_edge=rows.n_edge,
        n_plane=rows.n_plane,
        rms=float(np.sqrt(np.mean(s**2))),
        information=0.5 * (info + info.T),
    )

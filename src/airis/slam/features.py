"""Range image, ground marking, segmentation and edge/planar features (paper Sec. 2.2).

The LeGO-LOAM front end the paper adopts, vectorized over the 16 x 1800 range image of one
VLP-16 sweep:

1. **Range image** (:func:`project`): row = ring, column = round(azimuth / 0.2 deg) mod 1800;
   of several points in one pixel the nearest is kept. The pixel value r is the range.
2. **Ground** (:func:`mark_ground`), LeGO-LOAM: in each column, two vertically adjacent returns
   below the horizon whose connecting vector lies within ``ground_angle_deg`` of horizontal are
   ground. The angle is measured in a gravity-aligned frame given by ``R_up`` (rotation lidar ->
   level frame, e.g. the extrinsic rotation of L1_L2 for L2). For a strongly tilted lidar (L2 at
   -77.94 deg about y) adjacent rings on a wall are also horizontal neighbours, so the ring test
   marks walls: there (``ground_method="normal"``, chosen by ``"auto"`` when the tilt exceeds
   ``ground_tilt_switch_deg``) a pixel is ground when the normal from its ring and column
   neighbours is within ``ground_angle_deg`` of vertical and it lies below the sensor.
3. **Segmentation** (:func:`segment`), Bogoslavskyi & Stachniss (LeGO-LOAM [17]): 4-connected
   neighbours (columns wrap around) of the non-ground returns are joined when
   ``beta = atan2(d2 sin(alpha), d1 - d2 cos(alpha)) > segment_theta_deg`` (d1 >= d2 the two
   ranges, alpha the beam step: 0.2 deg across columns, 2 deg across rings), connected
   components by ``scipy.sparse.csgraph``. Clusters of fewer than ``min_cluster`` points are
   noise, except (as LeGO-LOAM) clusters of at least ``min_cluster_small`` points that span at
   least ``min_cluster_rings`` rings (thin vertical things: poles, door frames).
4. **Curvature**, Eq. 4, on the segmented row (ground + kept clusters, in column order, as
   LeGO-LOAM's ``segmentedCloud``), S = ``curvature_window`` returns each side plus the point
   itself (the printed sum runs over lambda in S, lambda != tau, so |S| = 2 w + 1):

   * ``"loam"`` (default; ERRATA: LOAM uses the norm): E = |sum (r_l - r_t)| / (|S| r_t);
   * ``"printed"``: Eq. 4 as printed, the signed sum, E = sum (r_l - r_t) / (|S| r_t);
   * ``"lego"``: LeGO-LOAM/LIO-SAM's code, E = (sum (r_l - r_t))^2, not normalised.

   Note: the normalised forms are scale free: a 90 deg box corner seen at 45 deg incidence has
   E ~ 0.0095 whatever its range, noise sigma 0.015 m at 5 m gives ~0.003, so the issue's
   ``edge_threshold`` 0.1 only passes near-grazing surfaces; 0.1 is the threshold of the
   ``"lego"`` form (where that corner gives ~0.28 at any range and noise ~0.03).
5. **Exclusions** (LOAM/LIO-SAM): returns next to an occlusion (range jump > ``occlusion_gap``
   between column neighbours less than ``occlusion_max_cols`` apart: the farther side's w
   returns), on beams nearly parallel to the surface (both neighbour jumps > ``parallel_ratio``
   r), and those whose window crosses a cluster border: a depth jump (the occlusion rule) or a
   gap of ``occlusion_max_cols`` or more missing columns (a removed noise cluster, dropouts).
   A change of label alone is no border: with theta = 60 deg a wall seen at more than 30 deg
   incidence breaks into one-column segments (kept by the ring-span rule), as in LeGO-LOAM,
   whose curvature likewise runs over the segmented row regardless of labels.
6. **Selection**: each row's valid span is cut into ``subimages`` equal parts; in each, the
   ``edges_per_subimage`` largest E > ``edge_threshold`` among non-ground returns (after
   non-maximum suppression over the window, the vectorized form of LOAM's neighbour picking)
   are edges (LeGO-LOAM's "less sharp" set, the one its mapping uses); every return with
   E < ``edge_threshold`` (ground or segmented) is planar, then voxel-thinned to
   ``plane_voxel`` (one original return per voxel, the first in scan order, so
   ``plane_idx`` stays an index into the input).
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Literal, NamedTuple

import numpy as np
from scipy.ndimage import maximum_filter1d
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from airis.core.pointcloud import voxel_keys
from airis.errors import InputError

__all__ = [
    "FeatureOptions",
    "Features",
    "RangeImage",
    "extract",
    "mark_ground",
    "project",
    "row_curvature",
    "segment",
]


@dataclass(frozen=True)
class FeatureOptions:
    """Constants of the front end (Sec. 2.2); the paper gives only E_th, the issue the rest.

    Attributes:
        n_rows: rings of the lidar (VLP-16: 16).
        n_cols: columns per sweep (0.2 deg at 10 Hz: 1800).
        v_step_deg: elevation step between rings [deg] (alpha across rows).
        min_range, max_range: accepted ranges [m] (VLP-16: 0.4-100).
        ground_method: "auto" (rings unless ``R_up`` tilts more than
            ``ground_tilt_switch_deg``), "rings" (LeGO-LOAM), "normal" (tilted lidar), "off".
        ground_angle_deg: largest slope of a ground step [deg] (LeGO-LOAM 10).
        ground_rows: rows below the horizon tested for ground (LeGO-LOAM's groundScanInd 7
            pairs: rings 0-7 of a VLP-16, elevations -15 to -1 deg).
        ground_tilt_switch_deg: tilt of ``R_up`` above which "auto" uses "normal" [deg].
        ground_max_step: largest neighbour distance for the normal test [m].
        segment_theta_deg: the angle beta above which neighbours join a segment [deg].
        min_cluster: smallest kept cluster [points] (LeGO-LOAM 30).
        min_cluster_small: smallest cluster kept by the ring-span rule [points] (LeGO 5).
        min_cluster_rings: rings such a small cluster must span (LeGO 3); 0 disables the rule.
        curvature: "loam" | "printed" | "lego", see the module docstring.
        curvature_window: returns on each side in Eq. 4's S (LOAM 5).
        subimages: equal sub-images per row (LeGO-LOAM 6).
        edge_threshold: E_th between edge and planar returns.
        edges_per_subimage: largest-E edges kept per sub-image (LeGO-LOAM's less-sharp 20).
        occlusion_gap: range jump marking an occlusion [m] (LOAM 0.3).
        occlusion_max_cols: neighbours further apart (columns) are no occlusion (LIO-SAM 10).
        parallel_ratio: relative jump to both neighbours marking a parallel beam (LOAM 0.02).
        edge_parallel_ratio: no edge where both neighbour jumps exceed this fraction of the
            range (incidence beyond ~60° at 0.2° columns): grazing returns on a plain wall
            have a large Eq. 4 curvature but lie where the beam meets the wall, a place
            fixed to the sensor, and would pin a corridor walk to zero motion.
        plane_voxel: voxel of the planar thinning [m]; 0 keeps every planar return.
    """

    n_rows: int = 16
    n_cols: int = 1800
    v_step_deg: float = 2.0
    min_range: float = 0.4
    max_range: float = 100.0
    ground_method: Literal["auto", "rings", "normal", "off"] = "auto"
    ground_angle_deg: float = 10.0
    ground_rows: int = 8
    ground_tilt_switch_deg: float = 30.0
    ground_max_step: float = 1.0
    segment_theta_deg: float = 60.0
    min_cluster: int = 30
    min_cluster_small: int = 5
    min_cluster_rings: int = 3
    curvature: Literal["loam", "printed", "lego"] = "loam"
    curvature_window: int = 5
    subimages: int = 6
    edge_threshold: float = 0.1
    edges_per_subimage: int = 20
    occlusion_gap: float = 0.3
    occlusion_max_cols: int = 10
    parallel_ratio: float = 0.02
    edge_parallel_ratio: float = 0.006
    plane_voxel: float = 0.2

    def __post_init__(self):
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, bool) or (f.type in ("int", "float") and not np.isfinite(v)):
                raise InputError(f"{f.name} must be a finite number", param=f.name)
        choices = {
            "ground_method": ("auto", "rings", "normal", "off"),
            "curvature": ("loam", "printed", "lego"),
        }
        for name, ok in choices.items():
            if getattr(self, name) not in ok:
                raise InputError(f"must be one of {', '.join(ok)}", param=name)
        positive = ("n_rows", "n_cols", "v_step_deg", "max_range", "curvature_window", "subimages")
        for name in positive:
            if getattr(self, name) <= 0:
                raise InputError("must be > 0", param=name)
        nonneg = (
            "min_range", "ground_angle_deg", "ground_rows", "min_cluster", "min_cluster_small",
            "min_cluster_rings", "edges_per_subimage", "occlusion_gap", "occlusion_max_cols",
            "parallel_ratio", "edge_parallel_ratio", "plane_voxel", "ground_max_step",
        )  # fmt: skip
        for name in nonneg:
            if getattr(self, name) < 0:
                raise InputError("must be >= 0", param=name)
        if not 0 < self.segment_theta_deg < 90:
            raise InputError("must be in (0, 90) deg", param="segment_theta_deg")
        if self.min_range >= self.max_range:
            raise InputError("must be below max_range", param="min_range")


class RangeImage(NamedTuple):
    """One sweep as an (n_rows, n_cols) image; invalid pixels have range 0 and index -1."""

    range: np.ndarray  # (R, C) float64 [m]
    xyz: np.ndarray  # (R, C, 3) float64, lidar frame
    index: np.ndarray  # (R, C) int64 index into the input points, -1 where empty
    valid: np.ndarray  # (R, C) bool


class Features(NamedTuple):
    """Features of one sweep; indices refer to the input points."""

    edges: np.ndarray  # (N, 3)
    planes: np.ndarray  # (M, 3), voxel-thinned
    edge_idx: np.ndarray  # (N,) int64
    plane_idx: np.ndarray  # (M,) int64
    ground_mask: np.ndarray  # (R, C) bool
    labels: np.ndarray  # (R, C) int32: -1 empty/noise, 0 ground, k >= 1 segment k
    curvature: np.ndarray  # (R, C) float64 E of Eq. 4, nan where not evaluated
    image: RangeImage
    plane_normals: np.ndarray | None = None  # (M, 3) unit, nan where unknown


def surface_normals(img: RangeImage, pixels: np.ndarray, h_step: int = 10) -> np.ndarray:
    """Unit surface normals (K, 3) at flat pixel indices from the range image: the cross
    product of the tangents to ``h_step`` columns either side and to the rings above and
    below (one-sided at the image's edge); nan where a tangent is missing. Registration
    compares them with its map plane fits."""
    nr, nc = img.range.shape
    row, col = pixels // nc, pixels % nc
    xyz, valid = img.xyz, img.valid

    def tangent(r0, c0, r1, c1):
        ok = valid[r0, c0] & valid[r1, c1]
        t = xyz[r1, c1] - xyz[r0, c0]
        t[~ok] = np.nan
        return t

    th = tangent(row, (col - h_step) % nc, row, (col + h_step) % nc)
    up = np.minimum(row + 1, nr - 1)
    down = np.maximum(row - 1, 0)
    tv = tangent(down, col, up, col)
    n = np.cross(th, tv)
    norm = np.linalg.norm(n, axis=1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return n / norm


def _xyz_of(points) -> np.ndarray:
    return np.stack([points["x"], points["y"], points["z"]], axis=-1).astype(np.float64)


def project(points, options: FeatureOptions | None = None, *, xyz=None) -> RangeImage:
    """Project one sweep onto its range image.

    Args:
        points: structured array with x, y, z, ring (``POINT_DTYPE``), in the lidar frame.
        options: image size and range gate.
        xyz: optional (N, 3) coordinates to store instead of the points' own (e.g. the
            deskewed ones); the pixel still comes from the measured ring and azimuth.
    """
    o = options or FeatureOptions()
    names = getattr(getattr(points, "dtype", None), "names", None) or ()
    if not {"x", "y", "z", "ring"} <= set(names):
        raise InputError("points need fields x, y, z and ring", param="points")
    raw = _xyz_of(points)
    p = raw if xyz is None else np.asarray(xyz, dtype=np.float64)
    if p.shape != raw.shape:
        raise InputError(f"xyz has shape {p.shape}, expected {raw.shape}", param="xyz")
    r = np.sqrt(np.einsum("ij,ij->i", p, p))
    ring = points["ring"].astype(np.int64)
    ok = np.isfinite(r) & (r >= o.min_range) & (r <= o.max_range) & (ring < o.n_rows)
    idx = np.flatnonzero(ok)
    az = np.arctan2(raw[idx, 1], raw[idx, 0])
    col = np.rint(az * (o.n_cols / (2.0 * np.pi))).astype(np.int64) % o.n_cols
    pix = ring[idx] * o.n_cols + col
    # nearest return per pixel: sort by (pixel, range), keep each pixel's first
    order = np.argsort(pix + r[idx] / (2.0 * o.max_range), kind="stable")
    ps = pix[order]
    first = np.ones(ps.size, dtype=bool)
    first[1:] = ps[1:] != ps[:-1]
    sel = idx[order[first]]
    pix = ps[first]
    n = o.n_rows * o.n_cols
    rng = np.zeros(n)
    rng[pix] = r[sel]
    xyz_img = np.zeros((n, 3))
    xyz_img[pix] = p[sel]
    index = np.full(n, -1, dtype=np.int64)
    index[pix] = sel
    shape = (o.n_rows, o.n_cols)
    return RangeImage(rng.reshape(shape), xyz_img.reshape(*shape, 3), index.reshape(shape),
                      (index >= 0).reshape(shape))  # fmt: skip


def _tilt_deg(R_up: np.ndarray) -> float:
    z = R_up.T @ np.array([0.0, 0.0, 1.0])  # gravity-up in the lidar frame
    return float(np.rad2deg(np.arccos(np.clip(z[2], -1.0, 1.0))))


def mark_ground(
    image: RangeImage, options: FeatureOptions | None = None, R_up: np.ndarray | None = None
) -> np.ndarray:
    """Ground pixels (R, C) bool, LeGO-LOAM's ring test or the tilted-lidar normal test."""
    o = options or FeatureOptions()
    R = np.eye(3) if R_up is None else np.asarray(R_up, dtype=np.float64)
    if R.shape != (3, 3):
        raise InputError(f"R_up must be 3x3, got {R.shape}", param="R_up")
    method = o.ground_method
    if method == "auto":
        method = "normal" if _tilt_deg(R) > o.ground_tilt_switch_deg else "rings"
    ground = np.zeros(image.valid.shape, dtype=bool)
    if method == "off":
        return ground
    tan_th = np.tan(np.deg2rad(o.ground_angle_deg))
    xyz_up = image.xyz @ R.T
    v = image.valid
    if method == "rings":
        k = min(o.ground_rows, o.n_rows) - 1
        if k < 1:
            return ground
        d = xyz_up[1 : k + 1] - xyz_up[:k]
        flat = np.abs(d[..., 2]) <= tan_th * np.hypot(d[..., 0], d[..., 1])
        pair = flat & v[:k] & v[1 : k + 1]
        ground[:k] |= pair
        ground[1 : k + 1] |= pair
        return ground
    # normal test: n = (ring neighbour step) x (column neighbour step), in the level frame
    dv = np.zeros_like(xyz_up)
    dv[:-1] = xyz_up[1:] - xyz_up[:-1]
    dv[-1] = xyz_up[-1] - xyz_up[-2]
    vv = np.zeros_like(v)
    vv[:-1] = v[1:] & v[:-1]
    vv[-1] = v[-1] & v[-2]
    dh = np.roll(xyz_up, -1, axis=1) - xyz_up
    vh = v & np.roll(v, -1, axis=1)
    n = np.cross(dv, dh)
    nn = np.linalg.norm(n, axis=-1)
    short = (np.linalg.norm(dv, axis=-1) < o.ground_max_step) & (
        np.linalg.norm(dh, axis=-1) < o.ground_max_step
    )
    with np.errstate(invalid="ignore", divide="ignore"):
        up = np.abs(n[..., 2]) >= np.cos(np.deg2rad(o.ground_angle_deg)) * nn
    return vv & vh & short & up & (nn > 0) & (xyz_up[..., 2] < 0.0)


def segment(
    image: RangeImage, ground: np.ndarray, options: FeatureOptions | None = None
) -> np.ndarray:
    """Labels (R, C) int32: -1 empty or noise, 0 ground, 1..K kept segments."""
    o = options or FeatureOptions()
    nr, nc = image.range.shape
    r = image.range
    cand = image.valid & ~ground
    tan_th = np.tan(np.deg2rad(o.segment_theta_deg))

    def joined(r1, r2, alpha):
        d1, d2 = np.maximum(r1, r2), np.minimum(r1, r2)
        # beta > theta  <=>  d2 sin(a) > tan(theta) (d1 - d2 cos(a)) (beta in (0, pi))
        num, den = d2 * np.sin(alpha), d1 - d2 * np.cos(alpha)
        return (den <= 0) | (num > tan_th * den)

    ids = np.arange(nr * nc).reshape(nr, nc)
    r_h = np.roll(r, -1, axis=1)
    eh = cand & np.roll(cand, -1, axis=1) & joined(r, r_h, 2 * np.pi / nc)
    ev = cand[:-1] & cand[1:] & joined(r[:-1], r[1:], np.deg2rad(o.v_step_deg))
    src = np.concatenate([ids[eh], ids[:-1][ev]])
    dst = np.concatenate([np.roll(ids, -1, axis=1)[eh], ids[1:][ev]])
    g = coo_matrix((np.ones(src.size, dtype=np.int8), (src, dst)), shape=(nr * nc, nr * nc))
    _, comp = connected_components(g, directed=False)
    flat_cand = cand.ravel()
    comp_c = comp[flat_cand]
    rows_c = (ids.ravel()[flat_cand]) // nc
    ncomp = int(comp.max()) + 1
    size = np.bincount(comp_c, minlength=ncomp)
    if o.min_cluster_rings > 0:
        spans = np.bincount(comp_c * nr + rows_c, minlength=ncomp * nr).reshape(ncomp, nr)
        n_rings = (spans > 0).sum(axis=1)
        small_ok = (size >= o.min_cluster_small) & (n_rings >= o.min_cluster_rings)
    else:
        small_ok = np.zeros(ncomp, dtype=bool)
    keep = (size >= o.min_cluster) | small_ok
    new_id = np.full(ncomp, -1, dtype=np.int32)
    new_id[keep] = np.arange(1, int(keep.sum()) + 1, dtype=np.int32)
    labels = np.full(nr * nc, -1, dtype=np.int32)
    labels[flat_cand] = new_id[comp_c]
    labels[ground.ravel() & image.valid.ravel()] = 0
    return labels.reshape(nr, nc)


def row_curvature(
    r: np.ndarray, window: int = 5, mode: str = "loam", row: np.ndarray | None = None
) -> np.ndarray:
    """Eq. 4 along a sequence of ranges (one or several rows concatenated).

    Args:
        r: (K,) ranges in column order.
        window: neighbours on each side (|S| = 2 window + 1).
        mode: "loam", "printed" or "lego" (module docstring).
        row: (K,) row id of each range (non-decreasing); windows crossing rows give nan.

    Returns:
        (K,) E, nan where the window leaves the sequence or its row.
    """
    r = np.asarray(r, dtype=np.float64)
    k = r.size
    out = np.full(k, np.nan)
    w = int(window)
    if k < 2 * w + 1:
        return out
    cs = np.concatenate([[0.0], np.cumsum(r)])
    c = np.arange(w, k - w)
    s = cs[c + w + 1] - cs[c - w] - (2 * w + 1) * r[c]  # sum_{l != t} (r_l - r_t)
    if mode == "loam":
        e = np.abs(s) / ((2 * w + 1) * r[c])
    elif mode == "printed":
        e = s / ((2 * w + 1) * r[c])
    elif mode == "lego":
        e = s * s
    else:
        raise InputError("must be one of loam, printed, lego", param="curvature")
    if row is not None:
        row = np.asarray(row)
        e = np.where((row[c - w] == row[c]) & (row[c + w] == row[c]), e, np.nan)
    out[c] = e
    return out


def _window_any(flag: np.ndarray, lo: int, hi: int) -> np.ndarray:
    """out[k] = any(flag[k + lo .. k + hi]) (clipped at the ends)."""
    k = flag.size
    cs = np.concatenate([[0], np.cumsum(flag, dtype=np.int64)])
    a = np.clip(np.arange(k) + lo, 0, k)
    b = np.clip(np.arange(k) + hi + 1, 0, k)
    return cs[b] - cs[a] > 0


def _voxel_first(p: np.ndarray, size: float) -> np.ndarray:
    """Indices of one point per voxel (the first), sorted."""
    if size <= 0 or p.shape[0] == 0:
        return np.arange(p.shape[0])
    q = voxel_keys(p, size)  # floor(p / size), the voxel map's keys
    q -= q.min(axis=0)
    dims = q.max(axis=0) + 1
    key = (q[:, 0] * dims[1] + q[:, 1]) * dims[2] + q[:, 2]
    _, first = np.unique(key, return_index=True)
    return np.sort(first)


def extract(
    points,
    options: FeatureOptions | None = None,
    *,
    xyz=None,
    R_up: np.ndarray | None = None,
) -> Features:
    """Range image -> ground -> segments -> Eq. 4 -> edge and planar features of one sweep.

    Args:
        points: structured sweep (``POINT_DTYPE``) in the lidar frame.
        options: :class:`FeatureOptions`.
        xyz: optional (N, 3) deskewed coordinates (features are returned in them).
        R_up: rotation lidar -> gravity-aligned frame for the ground test (default identity).
    """
    o = options or FeatureOptions()
    img = project(points, o, xyz=xyz)
    ground = mark_ground(img, o, R_up)
    labels = segment(img, ground, o)
    nr, nc = labels.shape
    w = o.curvature_window

    # the segmented rows (LeGO-LOAM's segmentedCloud): ground + kept segments, column order
    flat = np.flatnonzero(labels.ravel() >= 0)
    row, col = flat // nc, flat % nc
    r = img.range.ravel()[flat]
    lab = labels.ravel()[flat]
    e = row_curvature(r, w, o.curvature, row)

    # exclusions: occlusions, parallel beams, cluster borders and column gaps (LOAM rules)
    same = row[1:] == row[:-1]
    gap = col[1:] - col[:-1]
    close = same & (gap < o.occlusion_max_cols)
    far_side = np.zeros(flat.size, dtype=bool)  # r_k - r_k+1 > gap: k-w..k are occluded
    far_side[:-1] = close & (r[:-1] - r[1:] > o.occlusion_gap)
    near_side = np.zeros(flat.size, dtype=bool)  # r_k+1 - r_k > gap: k+1..k+1+w occluded
    near_side[:-1] = close & (r[1:] - r[:-1] > o.occlusion_gap)
    bad = _window_any(far_side, 0, w) | _window_any(near_side, -1 - w, -1)
    dprev = np.full(flat.size, np.inf)
    dnext = np.full(flat.size, np.inf)
    dprev[1:] = np.abs(r[1:] - r[:-1])
    dnext[:-1] = dprev[1:]
    bad |= (dprev > o.parallel_ratio * r) & (dnext > o.parallel_ratio * r)
    border = np.zeros(flat.size, dtype=bool)  # between k-1 and k: new label or missing columns
    border[1:] = same & (gap >= o.occlusion_max_cols)
    bad |= _window_any(border, -w + 1, w)
    ok = np.isfinite(e) & ~bad

    # sub-images: each row's evaluated span split in `subimages` equal parts
    starts = np.searchsorted(row, np.arange(nr), side="left") + w
    ends = np.searchsorted(row, np.arange(nr), side="right") - w  # exclusive
    span = np.maximum(ends - starts, 1)
    pos = np.arange(flat.size) - starts[row]
    sub = np.clip(pos * o.subimages // span[row], 0, o.subimages - 1)
    group = row * o.subimages + sub

    # edges: non-ground, E > E_th, local maximum over the window, the largest per sub-image
    grazing = (dprev > o.edge_parallel_ratio * r) & (dnext > o.edge_parallel_ratio * r)
    cand = ok & ~grazing & (lab >= 1) & (e > o.edge_threshold)
    ev = np.where(cand, e, -np.inf)
    cand &= ev >= maximum_filter1d(ev, size=2 * w + 1, mode="nearest")
    ci = np.flatnonzero(cand)
    order = ci[np.lexsort((-e[ci], group[ci]))]
    g = group[order]
    rank = np.arange(order.size) - np.searchsorted(g, g, side="left")
    edge_k = np.sort(order[rank < o.edges_per_subimage])

    # planar: every evaluated return (ground or segment) with E < E_th, voxel-thinned
    plane_k = np.flatnonzero(ok & (e < o.edge_threshold))
    pxyz = img.xyz.reshape(-1, 3)
    plane_k = plane_k[_voxel_first(pxyz[flat[plane_k]], o.plane_voxel)]

    curv = np.full(nr * nc, np.nan)
    curv[flat] = e
    index = img.index.ravel()
    return Features(
        edges=pxyz[flat[edge_k]],
        planes=pxyz[flat[plane_k]],
        edge_idx=index[flat[edge_k]],
        plane_idx=index[flat[plane_k]],
        ground_mask=ground & img.valid,
        labels=labels,
        curvature=curv.reshape(nr, nc),
        image=img,
        plane_normals=surface_normals(img, flat[plane_k]),
    )

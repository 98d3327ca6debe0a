"""Simulated RGB-D point clouds of a local scan area, paper 02 (Engemann et al., Sec. 2.3.1
and 3.2, Fig. 16).

At each stop the paper's RGB-D camera (an Intel RealSense D435 on the arm) looks at the
scan area; a crop box removes the points of the ground and of the robot, an HSV filter
the vacuum tape and a Euclidean clustering what is not the scanned surface. Here:

* **Camera**: a pinhole depth camera (D435-like field of view 87° × 58°, a reduced
  image of 212 × 120 rays) placed above the centre of the scan area, looking straight
  down (camera z = −z of the mesh frame), its wide image axis along the area's longer
  side, high enough that its view covers the area plus ``margin`` at the mesh's top.
* **Rays** are cast against the mesh (Embree, :class:`airis.core.raycast.RayCaster`)
  and, where they miss it, against the floor plane z = 0; the range along each ray
  gets Gaussian noise of σ = ``noise`` (seeded ``numpy.random.Generator``), constant
  with depth (our simplification).
* **Crop box**: the scan area grown by ``margin`` (10 cm, so that the fit has context
  beyond the outermost grid points) in x and y, and z above the floor by
  ``floor_margin`` (drops the floor; the robot is not simulated, so there is nothing of
  it to drop). No HSV filter or clustering is needed on a simulated cloud.

:func:`user_cloud` takes a PCD/PLY cloud of the workpiece (mesh frame) instead, cropped
the same way. Every cloud is an (N, 3) float array in the mesh frame [m].

Example:
    >>> from airis.inspection.mould import blade_tip_mesh
    >>> scan = scan_cloud(blade_tip_mesh(), (0.1, 0.1), (0.4, 0.6), rng=0)
    >>> scan.points.shape[1], bool(scan.points[:, 2].min() > 0.7)
    (3, True)
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np
import trimesh

from airis.core.checks import require_finite, require_int
from airis.core.pointcloud import read_cloud, xyz
from airis.core.raycast import RayCaster
from airis.errors import InputError

__all__ = ["Camera", "CloudScan", "camera_above", "crop", "scan_cloud", "simulate_cloud",
           "user_cloud"]  # fmt: skip

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class Camera:
    """A pinhole depth camera.

    Attributes:
        fov_deg: (horizontal, vertical) field of view [deg] (D435 depth: 87 × 58).
        resolution: (width, height) in rays (pixels).
        noise: σ of the range noise along each ray [m].
        max_range: farthest return [m].
    """

    fov_deg: tuple[float, float] = (87.0, 58.0)
    resolution: tuple[int, int] = (212, 120)
    noise: float = 0.001
    max_range: float = 5.0

    def __post_init__(self) -> None:
        fov = tuple(require_finite("fov_deg", float(v), lo=1.0, hi=170.0) for v in self.fov_deg)
        res = tuple(require_int("resolution", v, lo=2, hi=4096) for v in self.resolution)
        if len(fov) != 2 or len(res) != 2:
            raise InputError("fov_deg and resolution need two values each", param="camera")
        object.__setattr__(self, "fov_deg", fov)
        object.__setattr__(self, "resolution", res)
        object.__setattr__(self, "noise", require_finite("noise", self.noise, lo=0.0, hi=0.1))
        object.__setattr__(self, "max_range", require_finite("max_range", self.max_range,
                                                             lo=0.0, lo_open=True))  # fmt: skip

    def ray_directions(self) -> np.ndarray:
        """Unit ray directions (H·W, 3) in the camera frame (z forward, x right, y down)."""
        w, h = self.resolution
        tx, ty = (math.tan(math.radians(a) / 2.0) for a in self.fov_deg)
        u = ((np.arange(w) + 0.5) / w * 2.0 - 1.0) * tx
        v = ((np.arange(h) + 0.5) / h * 2.0 - 1.0) * ty
        gu, gv = np.meshgrid(u, v)
        d = np.column_stack([gu.ravel(), gv.ravel(), np.ones(gu.size)])
        return d / np.linalg.norm(d, axis=1, keepdims=True)


class CloudScan(NamedTuple):
    """A cropped cloud of one stop.

    Attributes:
        points: (N, 3) points in the mesh frame [m].
        T_mesh_camera: the camera pose (4, 4) (None for a user cloud).
        n_raw: points before the crop.
    """

    points: np.ndarray
    T_mesh_camera: np.ndarray | None
    n_raw: int


def camera_above(lower_xy, upper_xy, top_z: float, camera: Camera,
                 margin: float = 0.05) -> np.ndarray:  # fmt: skip
    """Pose (4, 4) of a camera looking straight down at the x-y area, its view covering the
    area grown by ``margin`` at height ``top_z`` [m]."""
    lo = np.asarray(lower_xy, dtype=float)[:2] - margin
    hi = np.asarray(upper_xy, dtype=float)[:2] + margin
    half = 0.5 * (hi - lo)
    long_axis = int(half[1] > half[0])
    tx, ty = (math.tan(math.radians(a) / 2.0) for a in camera.fov_deg)
    height = max(half[long_axis] / tx, half[1 - long_axis] / ty)
    z = np.array([0.0, 0.0, -1.0])
    x = np.eye(3)[long_axis]
    t = np.eye(4)
    t[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    t[:2, 3] = 0.5 * (lo + hi)
    t[2, 3] = float(top_z) + height
    return t


def simulate_cloud(mesh: trimesh.Trimesh, T_mesh_camera: np.ndarray, camera: Camera,
                   rng: np.random.Generator | int, *, caster: RayCaster | None = None,
                   floor_z: float = 0.0) -> np.ndarray:  # fmt: skip
    """Every return (N, 3) [m] of one depth image: first hits on the mesh, else the floor
    plane, with range noise σ = ``camera.noise`` along the ray."""
    gen = np.random.default_rng(rng)
    caster = RayCaster(mesh) if caster is None else caster
    rot, origin = np.asarray(T_mesh_camera)[:3, :3], np.asarray(T_mesh_camera)[:3, 3]
    d = camera.ray_directions() @ rot.T
    o = np.tile(origin, (len(d), 1))
    dist = caster.cast(o, d, max_range=camera.max_range).distance
    miss = ~np.isfinite(dist)
    with np.errstate(divide="ignore", invalid="ignore"):
        t_floor = (floor_z - origin[2]) / d[:, 2]
    floor = miss & (t_floor > 0) & (t_floor <= camera.max_range)
    dist = np.where(floor, t_floor, dist)
    keep = np.isfinite(dist)
    r = dist[keep] + camera.noise * gen.standard_normal(int(keep.sum()))
    return o[keep] + r[:, None] * d[keep]


def crop(points: np.ndarray, lower_xy, upper_xy, *, margin: float = 0.05,
         z_min: float = 0.05) -> np.ndarray:  # fmt: skip
    """The points (M, 3) inside the crop box: the x-y area grown by ``margin``, z ≥ ``z_min``."""
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    lo = np.asarray(lower_xy, dtype=float)[:2] - margin
    hi = np.asarray(upper_xy, dtype=float)[:2] + margin
    inside = np.all((p[:, :2] >= lo) & (p[:, :2] <= hi), axis=1) & (p[:, 2] >= z_min)
    return p[inside]


def scan_cloud(
    mesh: trimesh.Trimesh,
    lower_xy,
    upper_xy,
    *,
    camera: Camera = Camera(),
    rng: np.random.Generator | int = 0,
    margin: float = 0.1,
    floor_margin: float = 0.05,
    caster: RayCaster | None = None,
) -> CloudScan:
    """Sec. 3.2's point cloud of one scan area: camera above it, rays, crop box.

    Args:
        mesh: the workpiece (mesh frame, floor z = 0).
        lower_xy: smallest x, y of the scan area [m].
        upper_xy: largest x, y of the scan area [m].
        camera: the depth camera (its ``noise`` is σ).
        rng: a generator or a seed.
        margin: the crop box (and the view) extend this far beyond the area [m].
        floor_margin: points lower than this above the floor are dropped [m].
        caster: a ray caster of ``mesh`` to reuse.
    """
    margin = require_finite("margin", margin, lo=0.0)
    t_cam = camera_above(lower_xy, upper_xy, float(mesh.bounds[1, 2]), camera, margin)
    raw = simulate_cloud(mesh, t_cam, camera, rng, caster=caster)
    pts = crop(raw, lower_xy, upper_xy, margin=margin, z_min=float(floor_margin))
    logger.debug("camera at %s: %d returns, %d after the crop", t_cam[:3, 3], len(raw), len(pts))
    return CloudScan(pts, t_cam, len(raw))


def user_cloud(path: str | Path, lower_xy=None, upper_xy=None, *, margin: float = 0.1,
               floor_margin: float = 0.05) -> CloudScan:  # fmt: skip
    """The user's PCD/PLY cloud of the workpiece (mesh frame), cropped to a scan area when
    one is given.

    Raises:
        InputError: unreadable or malformed file, no x/y/z fields, or no point left in the
            crop box (naming the file).
    """
    pts = xyz(read_cloud(path), path)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    n_raw = len(pts)
    if lower_xy is not None and upper_xy is not None:
        pts = crop(pts, lower_xy, upper_xy, margin=margin, z_min=float(floor_margin))
    if len(pts) == 0:
        raise InputError("no point of the cloud lies in the scan area's crop box", path,
                         param="cloud")  # fmt: skip
    return CloudScan(pts, None, n_raw)

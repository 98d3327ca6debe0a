"""The UR5's inspection workspace of paper 02 (Engemann et al., Sec. 2.3.4 and 3.2, Fig. 14,
Eq. 6): reachability voxels, the chosen box and the maximum reach.

* **Voxels** (Sec. 3.2): cubes of 50 mm in the robot base frame R (the UR5's
  ``base_link``; x forward, z up). x-y voxel centres sit at multiples of the edge, so a
  row of voxels lies on R's x axis (for ``D_MW``); the z layers are centred on ``z_r``
  (two layers: [z_r − 50 mm, z_r] and [z_r, z_r + 50 mm]).
* **Downward hemisphere** (Sec. 3.2, after [29]): per voxel centre ``n_dirs`` tool z
  directions spread evenly (a Fibonacci spiral, equal solid angle per sample) over the
  cap of half-angle ``cone_deg`` about −z; 90° is the whole downward hemisphere. The
  sensor point (``tool_offset_m`` along tool0's z axis) is put at the voxel centre. The
  roll about the tool axis is not sampled: it only changes q6, whose ±2π range always
  takes it. Our choice (the paper names the primitive, not its sampling).
* **Reachability** of a voxel: the share of its samples with at least one analytic IK
  solution (:class:`airis.core.ur_ik.URKinematics`, all 8 branches) inside the model's
  joint limits. No collision check (the paper's method [29] is not spelled out).
* **Box** (Fig. 14c): voxels with reachability ≥ ``threshold`` (50 %) in every one of the
  ``layers`` z layers at ``z_r`` whose centres lie at x ≥ ``x_min`` (where the workpiece
  can be: ``d_RPF + d_PFW`` by default); the largest axis-aligned rectangle of them on the
  x-y grid (maximal-rectangle algorithm, a histogram stack per row) gives the box. The
  paper's box is 0.45 × 0.7 × 0.1 m; ours is what :func:`analyse_workspace` reports.
* **Eq. 6**: ``max_reach = D_MW − (d_RPF + d_PFW)``, with ``D_MW`` the x of the farthest
  reachable voxel centre (all layers) on R's x axis.

A box of a given size (the mission's ``--workspace``) is placed by :func:`box_from_size`:
its near x face at ``x_min``, centred on y = 0 and on ``z_r``.

Example:
    >>> box = box_from_size((0.45, 0.7, 0.1), x_min=0.3, z_r=0.1)
    >>> [round(float(v), 3) for v in box.lower], [round(float(v), 3) for v in box.upper]
    ([0.3, -0.35, 0.05], [0.75, 0.35, 0.15])
"""

from __future__ import annotations

import functools
import logging
import math
import time
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from airis.core.checks import require_finite, require_finite_vector, require_int
from airis.core.robot import load_example_robot
from airis.core.ur_ik import URKinematics

__all__ = [
    "ReachabilityMap",
    "WorkspaceAnalysis",
    "WorkspaceBox",
    "analyse_workspace",
    "box_from_size",
    "hemisphere_directions",
    "largest_rectangle",
    "max_reach",
    "reachability_map",
    "ur_kinematics",
    "within_limits",
]

logger = logging.getLogger(__name__)

_CHUNK = 65536  # poses per IK call (bounds the temporaries)


@dataclass(frozen=True)
class WorkspaceBox:
    """An axis-aligned box in the robot base frame R.

    Attributes:
        size: (x, y, z) edge lengths [m].
        centre: (x, y, z) of its centre in R [m].
    """

    size: tuple[float, float, float]
    centre: tuple[float, float, float]

    def __post_init__(self) -> None:
        size = require_finite_vector("workspace", self.size, size=3)
        for v in size:
            require_finite("workspace", v, lo=0.0, lo_open=True)
        object.__setattr__(self, "size", size)
        object.__setattr__(self, "centre", require_finite_vector("workspace", self.centre,
                                                                 size=3))  # fmt: skip

    @property
    def lower(self) -> np.ndarray:
        """Corner with the smallest coordinates (3,) [m]."""
        return np.asarray(self.centre) - 0.5 * np.asarray(self.size)

    @property
    def upper(self) -> np.ndarray:
        """Corner with the largest coordinates (3,) [m]."""
        return np.asarray(self.centre) + 0.5 * np.asarray(self.size)

    def contains(self, points_R: np.ndarray, tol: float = 1e-9) -> np.ndarray:
        """Which points (N, 3) in R lie inside (within ``tol`` [m]): (N,) bool."""
        p = np.asarray(points_R, dtype=float).reshape(-1, 3)
        return np.all((p >= self.lower - tol) & (p <= self.upper + tol), axis=1)


@dataclass(frozen=True, eq=False)
class ReachabilityMap:
    """Reachability of voxels in R.

    Attributes:
        x, y, z: voxel centres along each axis [m].
        reach: (len(x), len(y), len(z)) share of reachable hemisphere samples [0, 1].
        voxel: voxel edge [m].
        n_dirs: samples per voxel.
        cone_deg: half-angle of the sampled cap about −z [deg].
        tool_offset_m: sensor offset along tool0's z [m].
    """

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    reach: np.ndarray
    voxel: float
    n_dirs: int
    cone_deg: float
    tool_offset_m: float


class WorkspaceAnalysis(NamedTuple):
    """Result of :func:`analyse_workspace`.

    Attributes:
        map: the voxel reachability.
        box: the largest box of reachable voxels at ``z_r`` (Fig. 14c).
        d_mw: Eq. 6's D_MW [m].
        max_reach: Eq. 6's max_reach [m].
        threshold: reachability threshold used.
        time_s: wall time of the analysis [s].
    """

    map: ReachabilityMap
    box: WorkspaceBox
    d_mw: float
    max_reach: float
    threshold: float
    time_s: float


@functools.lru_cache(maxsize=4)
def ur_kinematics(robot: str = "ur5") -> URKinematics:
    """The analytic IK of an example-robot-data UR arm (``base_link`` → ``tool0``), cached."""
    return URKinematics.from_robot(load_example_robot(robot, with_collision=False), robot)


@functools.lru_cache(maxsize=4)
def _joint_limits(robot: str) -> tuple[np.ndarray, np.ndarray]:
    lim = load_example_robot(robot, with_collision=False).limits
    return lim.lower.copy(), lim.upper.copy()


def within_limits(q: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Whether joint values (..., 6) [rad] (NaN: no solution) lie within the limits, each
    joint as given or shifted by ±2π: (...) bool."""
    q = np.asarray(q, dtype=float)
    ok = np.zeros(q.shape, dtype=bool)
    for k in (-1.0, 0.0, 1.0):
        qk = q + 2.0 * math.pi * k
        ok |= (qk >= lower) & (qk <= upper)
    return np.all(ok, axis=-1)


def hemisphere_directions(n: int, cone_deg: float = 90.0) -> np.ndarray:
    """``n`` unit directions (n, 3) spread evenly (Fibonacci spiral, equal solid angle)
    over the cap of half-angle ``cone_deg`` about −z; the first is the nearest to −z."""
    n = require_int("n_dirs", n, lo=1)
    cone = math.radians(require_finite("cone_deg", cone_deg, lo=0.0, hi=180.0))
    i = np.arange(n) + 0.5
    c = 1.0 - (1.0 - math.cos(cone)) * i / n  # cos of the angle to −z, uniform in area
    phi = i * math.pi * (3.0 - math.sqrt(5.0))
    s = np.sqrt(np.maximum(1.0 - c * c, 0.0))
    return np.column_stack([s * np.cos(phi), s * np.sin(phi), -c])


def _frames(z_axes: np.ndarray) -> np.ndarray:
    """Rotations (n, 3, 3) with the given unit z axes (x: any perpendicular)."""
    z = z_axes / np.linalg.norm(z_axes, axis=1, keepdims=True)
    ref = np.where(np.abs(z[:, [0]]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    x = ref - np.sum(ref * z, axis=1, keepdims=True) * z
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    return np.stack([x, np.cross(z, x), z], axis=2)


def reachability_map(
    *,
    robot: str = "ur5",
    tool_offset_m: float = 0.1,
    voxel: float = 0.05,
    extent: float = 1.0,
    z_centres: np.ndarray | None = None,
    n_dirs: int = 32,
    cone_deg: float = 90.0,
) -> ReachabilityMap:
    """Reachability of voxels in R on the downward hemisphere (module docstring).

    Args:
        robot: example-robot-data UR arm.
        tool_offset_m: sensor point along tool0's z axis [m].
        voxel: voxel edge [m].
        extent: x and y voxel centres span [−extent, extent] [m].
        z_centres: voxel centres in z [m] (default: the two layers at z_r = 0.1).
        n_dirs: hemisphere samples per voxel.
        cone_deg: half-angle of the sampled cap about −z [deg].
    """
    voxel = require_finite("voxel", voxel, lo=0.005, hi=1.0)
    extent = require_finite("extent", extent, lo=voxel, hi=5.0)
    kin = ur_kinematics(robot)
    lo, hi = _joint_limits(robot)
    k = math.floor(extent / voxel + 1e-9)
    xy = voxel * np.arange(-k, k + 1)
    z = np.array([0.075, 0.125]) if z_centres is None else np.asarray(z_centres, float)
    rot = _frames(hemisphere_directions(n_dirs, cone_deg))
    gx, gy, gz = np.meshgrid(xy, xy, z, indexing="ij")
    centres = np.column_stack([gx.ravel(), gy.ravel(), gz.ravel()])
    reach = np.empty(len(centres))
    per = max(_CHUNK // len(rot), 1)  # voxels per IK call
    for s in range(0, len(centres), per):
        c = centres[s : s + per]
        poses = np.zeros((len(c), len(rot), 4, 4))
        poses[..., :3, :3] = rot[None]
        poses[..., :3, 3] = c[:, None, :] - tool_offset_m * rot[None, :, :, 2]  # sensor at c
        poses[..., 3, 3] = 1.0
        q = kin.ik(poses.reshape(-1, 4, 4))
        ok = within_limits(q, lo, hi).any(axis=-1).reshape(len(c), len(rot))
        reach[s : s + per] = ok.mean(axis=1)
    reach = reach.reshape(gx.shape)
    return ReachabilityMap(xy, xy.copy(), z, reach, voxel, int(n_dirs), float(cone_deg),
                           float(tool_offset_m))  # fmt: skip


def largest_rectangle(mask: np.ndarray) -> tuple[int, int, int, int] | None:
    """Largest-area all-True axis-aligned rectangle of a boolean grid [ix, iy].

    Maximal-rectangle algorithm: per row ``ix`` the column heights of consecutive True
    cells, then the largest rectangle under that histogram with a stack. Ties: the first
    found (smallest ``ix`` end, then smallest ``iy``).

    Returns:
        ``(ix0, ix1, iy0, iy1)`` inclusive index ranges, or None if no cell is True.
    """
    g = np.asarray(mask, dtype=bool)
    nx, ny = g.shape
    height = np.zeros(ny, dtype=np.int64)
    best_area, best = 0, None
    for ix in range(nx):
        height = np.where(g[ix], height + 1, 0)
        stack: list[tuple[int, int]] = []  # (start column, height)
        for iy in range(ny + 1):
            h = int(height[iy]) if iy < ny else 0
            start = iy
            while stack and stack[-1][1] >= h:
                s, sh = stack.pop()
                area = sh * (iy - s)
                if area > best_area:
                    best_area, best = area, (ix - sh + 1, ix, s, iy - 1)
                start = s
            stack.append((start, h))
    return best


def max_reach(d_mw: float, d_rpf: float, d_pfw: float) -> float:
    """Eq. 6: how far the arm reaches into the workpiece along R's x axis [m]."""
    return round(float(d_mw) - (float(d_rpf) + float(d_pfw)), 12)  # Eq. 6


def box_from_size(size: tuple[float, float, float], *, x_min: float, z_r: float = 0.1,
                  y_centre: float = 0.0) -> WorkspaceBox:  # fmt: skip
    """A box of the given (x, y, z) size in R: near x face at ``x_min``, centred on
    ``y_centre`` and ``z_r`` [m]."""
    sx, sy, sz = require_finite_vector("workspace", size, size=3)
    return WorkspaceBox((sx, sy, sz), (float(x_min) + 0.5 * sx, float(y_centre), float(z_r)))


@functools.lru_cache(maxsize=16)
def analyse_workspace(
    *,
    robot: str = "ur5",
    tool_offset_m: float = 0.1,
    voxel: float = 0.05,
    z_r: float = 0.1,
    layers: int = 2,
    threshold: float = 0.5,
    n_dirs: int = 32,
    cone_deg: float = 90.0,
    extent: float = 1.0,
    d_rpf: float = 0.3,
    d_pfw: float = 0.1,
    x_min: float | None = None,
) -> WorkspaceAnalysis:
    """Sec. 3.2's workspace analysis: reachability at ``z_r``, the box and Eq. 6 (cached).

    Args:
        robot: example-robot-data UR arm.
        tool_offset_m: sensor point along tool0's z axis [m].
        voxel: voxel edge [m] (50 mm in the paper).
        z_r: height of the box's centre in R [m] (0.1 m in the paper).
        layers: voxel layers of the box in z (2 in the paper).
        threshold: reachability threshold (0.5 in the paper).
        n_dirs: hemisphere samples per voxel.
        cone_deg: half-angle of the sampled cap about −z [deg] (90: the hemisphere).
        extent: voxel centres span [−extent, extent] in x and y [m].
        d_rpf: Eq. 6's distance from R's origin to the platform front [m].
        d_pfw: Eq. 6's safety distance from the platform front to the workpiece [m].
        x_min: the box lies at x ≥ x_min in R (default ``d_rpf + d_pfw``) [m].

    Returns:
        :class:`WorkspaceAnalysis`. With no reachable voxel at x ≥ ``x_min`` its box is a
        single voxel at (x_min, 0, z_r).
    """
    t0 = time.perf_counter()
    layers = require_int("layers", layers, lo=1, hi=40)
    threshold = require_finite("threshold", threshold, lo=0.0, hi=1.0)
    z = z_r + voxel * (np.arange(layers) - 0.5 * (layers - 1))
    rmap = reachability_map(robot=robot, tool_offset_m=tool_offset_m, voxel=voxel,
                            extent=extent, z_centres=z, n_dirs=n_dirs,
                            cone_deg=cone_deg)  # fmt: skip
    good = np.all(rmap.reach >= threshold, axis=2)  # [ix, iy], every layer
    x_lo = d_rpf + d_pfw if x_min is None else float(x_min)
    front = good & (rmap.x[:, None] >= x_lo - 1e-9)
    rect = largest_rectangle(front)
    if rect is None:
        box = WorkspaceBox((voxel, voxel, voxel * layers), (x_lo, 0.0, z_r))
    else:
        ix0, ix1, iy0, iy1 = rect
        size = ((ix1 - ix0 + 1) * voxel, (iy1 - iy0 + 1) * voxel, layers * voxel)
        centre = (0.5 * (rmap.x[ix0] + rmap.x[ix1]), 0.5 * (rmap.y[iy0] + rmap.y[iy1]), z_r)
        box = WorkspaceBox(tuple(round(v, 9) for v in size), tuple(round(v, 9) for v in centre))
    axis = int(np.argmin(np.abs(rmap.y)))
    on_axis = good[:, axis] & (rmap.x > 0.0)
    d_mw = round(float(rmap.x[on_axis].max()), 9) if on_axis.any() else 0.0
    reach = max_reach(d_mw, d_rpf, d_pfw)  # Eq. 6
    dt = time.perf_counter() - t0
    logger.debug("workspace: box %s at %s, D_MW %.3f m, max_reach %.3f m (%.2f s)",
                 box.size, box.centre, d_mw, reach, dt)  # fmt: skip
    return WorkspaceAnalysis(rmap, box, d_mw, reach, threshold, dt)

"""Workpiece segmentation and platform poses of paper 02 (Engemann et al., Sec. 2.3.4,
Algorithm 3, Fig. 9 and 15).

Steps (Sec. 2.3.4):

1. a sampling grid S over the mesh's x-y bounding box at ``spacing`` (cell centres,
   centred in the box; rows run along x);
2. each grid point projected onto the surface: a ray straight down from above the mesh,
   the first hit and its facet normal (pointing up, to the ray's origin);
3. reflected along that normal to the standoff ``d`` (the sensor positions);
4. Algorithm 3 clusters the pairs into subsegments whose reflected points fit the
   workspace box Y (:func:`algorithm3`).

Algorithm 3 as we read it: ``L_PR`` sorted by the projected point's distance to the
workpiece frame I; a cluster starts with the first pair; the filter (an x-y rectangle in
the reflected points' domain, first one cell around the seed) is extended by one
``spacing`` in the current search direction, cycling +x, +y, −x, −y over those not yet
exhausted (line 26); an extension past the bounding box of Ψ (grown by the standoff, as
reflected points may stand out of it) exhausts its direction and is undone (lines
14-16); otherwise the pairs L_i still in L_PR whose reflected points lie in the filter
are taken if the bounding box B of the cluster's and their reflected points fits Y in
size (B ⊆ Y, line 20), else the extension is undone and the direction exhausted. The
cluster is complete when all four directions are exhausted.

Approach sides (our reading of "translated along the x-axes of I, x⁺ or x⁻ by approach
direction"): a grid point belongs to the side whose x face of the bounding box is
nearer; the points of a side farther than ``max_reach`` (Eq. 6) from that face, or whose
reflected point lies outside the box's z band at the platform's fixed mount height, stay
uncovered. Each side is segmented on its own, in its own frame I: origin at that side's
corner (x_min or x_max, y_min, floor), x pointing into the workpiece.

Platform poses (Sec. 2.3.4): the centre l_i of a subsegment (of its reflected points'
bounding box) is put at the box centre r_i by shifting the platform along the
workpiece's x axis; θ = 0 facing +x from the x⁻ side, θ = π from the x⁺ side. If the
platform front (``d_rpf`` ahead of the robot base) would then be nearer than ``d_pfw``
to the workpiece face, the platform backs off as far as the box still holds the
subsegment (our addition; the remaining clearance is reported). Also ours: with
``check_ik`` a subsegment's points whose sensor pose on the mesh has no IK solution at
the stop are left uncovered (the box's 50 % hemisphere reachability does not promise a
near-vertical tool at its far corners).

Example:
    >>> import numpy as np
    >>> x, y = np.meshgrid(np.arange(4) * 0.1 + 0.05, np.arange(2) * 0.1 + 0.05)
    >>> p = np.column_stack([x.ravel(), y.ravel(), np.zeros(8)])
    >>> [c.tolist() for c in algorithm3(p, p, (0.15, 0.2, 0.1), (0, 0), (0.4, 0.2), 0.1)]
    [[0, 1, 4, 5], [2, 3, 6, 7]]
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import trimesh

from airis.core.checks import require_finite, require_size
from airis.core.raycast import RayCaster
from airis.errors import InputError
from airis.inspection.program import Arm, reachable
from airis.inspection.waypoints import surface_frames
from airis.inspection.workspace import WorkspaceBox

__all__ = [
    "SIDES",
    "GridProjection",
    "PlatformPose",
    "Segmentation",
    "Subsegment",
    "algorithm3",
    "project_grid",
    "sampling_grid",
    "segment_workpiece",
]

logger = logging.getLogger(__name__)

#: approach sides: the platform stands beyond x_min (facing +x) or beyond x_max
SIDES: tuple[str, ...] = ("x-", "x+")
_TOL = 1e-9
# search directions of Algorithm 3 in its frame I: (axis, sign), cycled in this order
_DIRECTIONS = ((0, 1.0), (1, 1.0), (0, -1.0), (1, -1.0))


class PlatformPose(NamedTuple):
    """A 2-D platform pose in the mesh frame: position [m] and heading θ [rad]."""

    x: float
    y: float
    theta: float


class GridProjection(NamedTuple):
    """The sampling grid projected onto the mesh (steps 1-2).

    Attributes:
        grid_xy: (N, 2) grid points [m], rows along x (x varies fastest).
        hit: (N,) whether the downward ray hit the mesh.
        projected: (N, 3) surface points (NaN where no hit) [m].
        normals: (N, 3) unit facet normals pointing up (NaN where no hit).
    """

    grid_xy: np.ndarray
    hit: np.ndarray
    projected: np.ndarray
    normals: np.ndarray


@dataclass(frozen=True, eq=False)
class Subsegment:
    """One local scan area and its platform stop.

    Attributes:
        index: position in :attr:`Segmentation.subsegments`.
        side: approach side, ``"x-"`` or ``"x+"``.
        points: indices of its grid points (into :attr:`Segmentation.grid_xy`).
        centre: l_i, centre of the bounding box of its reflected points as Algorithm 3
            found them (the platform is placed by it) (3,) [m].
        dims: size of its reflected points' bounding box (3,) [m] (ScanArea_Dim).
        scan_lower: smallest x, y of its grid points (2,) [m] (the camera's crop).
        scan_upper: largest x, y of its grid points (2,) [m].
        pose: the platform's stop (x, y, θ) in the mesh frame.
        T_mesh_base: pose of the robot base frame R at the stop (4, 4).
        clearance_m: distance from the platform front to the workpiece face [m].
    """

    index: int
    side: str
    points: np.ndarray
    centre: np.ndarray
    dims: np.ndarray
    scan_lower: np.ndarray
    scan_upper: np.ndarray
    pose: PlatformPose
    T_mesh_base: np.ndarray
    clearance_m: float


class Segmentation(NamedTuple):
    """Result of :func:`segment_workpiece`.

    Attributes:
        grid_xy: (N, 2) sampling grid [m].
        hit: (N,) grid points on the mesh.
        projected: (N, 3) projected points [m] (NaN off the mesh).
        normals: (N, 3) unit surface normals, up (NaN off the mesh).
        reflected: (N, 3) projected + standoff · normal [m].
        label: (N,) subsegment of each grid point; −1 uncovered or off the mesh.
        subsegments: the subsegments, x⁻ side first, each in Algorithm 3's order.
        coverage: covered / on-mesh grid points.
        max_reach: Eq. 6's value used [m].
        box: the workspace box Y in R.
    """

    grid_xy: np.ndarray
    hit: np.ndarray
    projected: np.ndarray
    normals: np.ndarray
    reflected: np.ndarray
    label: np.ndarray
    subsegments: tuple[Subsegment, ...]
    coverage: float
    max_reach: float
    box: WorkspaceBox


def sampling_grid(lower: np.ndarray, upper: np.ndarray, spacing: float) -> np.ndarray:
    """Cell centres (N, 2) of a grid of ``spacing`` over the x-y box, centred in it; rows
    along x (x varies fastest)."""
    spacing = require_finite("spacing", spacing, lo=1e-4, lo_open=False)
    lo = np.asarray(lower, dtype=float)[:2]
    hi = np.asarray(upper, dtype=float)[:2]
    ext = hi - lo
    n = np.maximum(np.floor(ext / spacing + 1e-6).astype(np.int64), 1)  # float32 meshes
    require_size("spacing", float(n[0]) * float(n[1]), limit=4_000_000, what="grid points")
    start = lo + 0.5 * (ext - n * spacing) + 0.5 * spacing
    xs = start[0] + spacing * np.arange(n[0])
    ys = start[1] + spacing * np.arange(n[1])
    gx, gy = np.meshgrid(xs, ys)
    return np.column_stack([gx.ravel(), gy.ravel()])


def project_grid(mesh: trimesh.Trimesh, grid_xy: np.ndarray,
                 caster: RayCaster | None = None) -> GridProjection:  # fmt: skip
    """Step 2: project grid points straight down onto the mesh (first hit from above)."""
    xy = np.asarray(grid_xy, dtype=float).reshape(-1, 2)
    caster = RayCaster(mesh) if caster is None else caster
    top = float(mesh.bounds[1, 2]) + 1.0
    origins = np.column_stack([xy, np.full(len(xy), top)])
    down = np.tile([0.0, 0.0, -1.0], (len(xy), 1))
    hits = caster.cast(origins, down)
    hit = np.isfinite(hits.distance)
    projected = np.full((len(xy), 3), np.nan)
    normals = np.full((len(xy), 3), np.nan)
    projected[hit] = origins[hit] + hits.distance[hit, None] * down[hit]
    normals[hit] = hits.normal[hit]
    return GridProjection(xy, hit, projected, normals)


def algorithm3(
    projected: np.ndarray,
    reflected: np.ndarray,
    box_size: tuple[float, float, float],
    bbox_lower: tuple[float, float],
    bbox_upper: tuple[float, float],
    step: float,
) -> list[np.ndarray]:
    """Algorithm 3: cluster projected/reflected pairs into subsegments fitting Y.

    All coordinates are in the workpiece frame I (the order of ``L_PR`` is by the
    projected points' distance to its origin; search directions are its axes).

    Args:
        projected: (N, 3) projected points [m].
        reflected: (N, 3) reflected points [m].
        box_size: size of the workspace Y (x, y, z) [m].
        bbox_lower: (x, y) lower corner of Ψ's bounding box (the filter's limit) [m].
        bbox_upper: (x, y) upper corner [m].
        step: filter extension per step [m] (the grid spacing).

    Returns:
        The clusters, each a sorted array of pair indices, in the order found.
    """
    proj = np.asarray(projected, dtype=float).reshape(-1, 3)
    refl = np.asarray(reflected, dtype=float).reshape(-1, 3)
    size = np.asarray(box_size, dtype=float)
    b_lo = np.asarray(bbox_lower, dtype=float)[:2]
    b_hi = np.asarray(bbox_upper, dtype=float)[:2]
    rxy = refl[:, :2]
    order = np.argsort(np.linalg.norm(proj, axis=1), kind="stable")  # line 6
    remaining = np.ones(len(proj), dtype=bool)
    clusters: list[np.ndarray] = []
    for seed in order:  # line 7: while L_PR not empty
        if not remaining[seed]:
            continue
        remaining[seed] = False  # line 9
        members = [int(seed)]
        c_lo, c_hi = refl[seed].copy(), refl[seed].copy()
        f_lo, f_hi = rxy[seed] - 0.5 * step, rxy[seed] + 0.5 * step  # line 10
        exhausted = [False] * 4
        d = 0  # line 11: I_x
        while not all(exhausted):  # line 12
            axis, sign = _DIRECTIONS[d]
            lo, hi = f_lo.copy(), f_hi.copy()
            if sign > 0:  # line 13
                hi[axis] += step
            else:
                lo[axis] -= step
            if hi[axis] > b_hi[axis] + _TOL or lo[axis] < b_lo[axis] - _TOL:  # line 14
                exhausted[d] = True  # lines 15-16 (the extension is not kept)
            else:
                inside = remaining & np.all((rxy >= lo - _TOL) & (rxy <= hi + _TOL), axis=1)
                new = np.flatnonzero(inside)  # line 18
                n_lo = np.minimum(c_lo, refl[new].min(axis=0)) if len(new) else c_lo
                n_hi = np.maximum(c_hi, refl[new].max(axis=0)) if len(new) else c_hi
                if np.all(n_hi - n_lo <= size + _TOL):  # line 20: B ⊆ Y
                    remaining[new] = False  # line 21
                    members.extend(int(i) for i in new)
                    c_lo, c_hi, f_lo, f_hi = n_lo, n_hi, lo, hi
                else:
                    exhausted[d] = True  # lines 23-24
            for k in range(1, 5):  # line 26: switch search direction
                if not exhausted[(d + k) % 4]:
                    d = (d + k) % 4
                    break
        clusters.append(np.array(sorted(members), dtype=np.int64))  # line 28
    return clusters


def _rot2(theta: float) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


def segment_workpiece(
    mesh: trimesh.Trimesh,
    box: WorkspaceBox,
    *,
    spacing: float = 0.05,
    standoff: float = 0.1,
    max_reach: float = math.inf,
    arm: Arm | None = None,
    d_rpf: float = 0.3,
    d_pfw: float = 0.1,
    sides: tuple[str, ...] = SIDES,
    check_ik: bool = True,
    reach_margin: float = 0.01,
    caster: RayCaster | None = None,
) -> Segmentation:
    """Sec. 2.3.4: grid, projection, reflection, Algorithm 3 per side, platform poses.

    Args:
        mesh: the workpiece in its frame (floor z = 0) [m].
        box: the workspace Y in the robot base frame R.
        spacing: sampling grid spacing [m].
        standoff: reflection distance d along the normal [m].
        max_reach: Eq. 6's reach into the workpiece from its x face [m].
        arm: the UR5 on the platform (default: ``Arm()``); the z of its ``mount_xyz``
            fixes the box's z band in the mesh frame (the platform stands on the floor).
        d_rpf: robot base to platform front [m].
        d_pfw: the platform front's safety distance to the workpiece [m].
        sides: approach sides to use (``"x-"``, ``"x+"``); with one side all points
            belong to it.
        check_ik: drop (leave uncovered) the points of a subsegment whose sensor pose on
            the mesh (reflected point, z = −normal) has no IK solution at its stop, also
            when moved ``reach_margin`` away from the base axis (our addition: the box's
            50 % reachability does not promise a near-vertical tool at its far corners).
        reach_margin: see ``check_ik`` [m].
        caster: a ray caster of ``mesh`` to reuse.

    Raises:
        InputError: bad side name or spacing; no grid point on the mesh.
    """
    for s in sides:
        if s not in SIDES:
            raise InputError(f"unknown side {s!r}; choose from {', '.join(SIDES)}", param="sides")
    if not sides:
        raise InputError("no approach side given", param="sides")
    standoff = require_finite("standoff", standoff, lo=0.0)
    arm = Arm() if arm is None else arm
    mount = np.asarray(arm.mount_xyz, dtype=float)
    lo3, hi3 = np.asarray(mesh.bounds[0], float), np.asarray(mesh.bounds[1], float)
    grid = sampling_grid(lo3, hi3, spacing)
    proj = project_grid(mesh, grid, caster)
    if not proj.hit.any():
        raise InputError("no sampling grid point lies on the mesh (seen from above)",
                         param="mesh")  # fmt: skip
    reflected = proj.projected + standoff * proj.normals  # step 3
    n = len(grid)
    label = np.full(n, -1, dtype=np.int64)
    z_band = mount[2] + box.lower[2], mount[2] + box.upper[2]
    minus_half = grid[:, 0] <= 0.5 * (lo3[0] + hi3[0])
    r_xy = np.asarray(box.centre[:2])
    subsegments: list[Subsegment] = []
    for side in sides:
        sign = 1.0 if side == "x-" else -1.0
        face = lo3[0] if side == "x-" else hi3[0]
        mine = proj.hit & (minus_half == (side == "x-")) if len(set(sides)) == 2 else proj.hit
        depth = sign * (reflected[:, 0] - face)
        with np.errstate(invalid="ignore"):
            ok = mine & (depth <= max_reach + _TOL)
            ok &= (reflected[:, 2] >= z_band[0] - _TOL) & (reflected[:, 2] <= z_band[1] + _TOL)
        idx = np.flatnonzero(ok)
        if len(idx) == 0:
            continue
        # frame I of this side: origin at (face, y_min, 0), x into the workpiece
        to_i = np.array([sign, 1.0, 1.0])
        origin = np.array([face, lo3[1], 0.0])
        p_i = (proj.projected[idx] - origin) * to_i
        r_i = (reflected[idx] - origin) * to_i
        b_lo = np.array([-standoff, -standoff])
        b_hi = np.array([hi3[0] - lo3[0], hi3[1] - lo3[1]]) + standoff
        clusters = algorithm3(p_i, r_i, box.size, b_lo, b_hi, spacing)  # step 4
        theta = 0.0 if side == "x-" else math.pi
        rot = _rot2(theta)
        approach = rot[:, 0]
        for members in clusters:
            pts = idx[members]
            c_lo, c_hi = reflected[pts].min(axis=0), reflected[pts].max(axis=0)
            centre = 0.5 * (c_lo + c_hi)
            base = centre[:2] - rot @ r_xy  # l_i at r_i
            front = base + d_rpf * approach
            clearance = float((np.array([face, front[1]]) - front) @ approach)
            if clearance < d_pfw:
                in_r = (reflected[pts, :2] - base) @ rot  # rows: R-frame x, y
                slack = float(box.upper[0] - in_r[:, 0].max())
                shift = min(d_pfw - clearance, max(slack, 0.0))
                base = base - shift * approach
                clearance += shift
            platform = base - rot @ mount[:2]
            pose = PlatformPose(float(platform[0]), float(platform[1]), theta)
            if check_ik:
                wp = surface_frames(proj.projected[pts], proj.normals[pts], standoff)
                t_s = np.tile(np.eye(4), (len(pts), 1, 1))
                t_s[:, :3, :3], t_s[:, :3, 3] = wp.rotations, wp.positions
                keep = reachable(arm, pose, t_s, margin=reach_margin)
                if not keep.all():
                    logger.debug("subsegment %d: %d of %d points out of IK reach",
                                 len(subsegments), int((~keep).sum()), len(pts))  # fmt: skip
                pts = pts[keep]
                if len(pts) == 0:
                    continue
            t = arm.T_mesh_base(pose)
            label[pts] = len(subsegments)
            subsegments.append(Subsegment(
                len(subsegments), side, pts, centre, np.ptp(reflected[pts], axis=0),
                grid[pts].min(axis=0), grid[pts].max(axis=0), pose, t, clearance,
            ))  # fmt: skip
    covered = int((label >= 0).sum())
    coverage = covered / int(proj.hit.sum())
    logger.debug("segmentation: %d subsegments, coverage %.3f", len(subsegments), coverage)
    return Segmentation(grid, proj.hit, proj.projected, proj.normals, reflected, label,
                        tuple(subsegments), coverage, float(max_reach), box)  # fmt: skip

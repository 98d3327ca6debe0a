"""The keyframe local map of HSDLIO's scan-to-map stage (paper 05, Sec. 3.2; issue 11 item 4).

Keyframes are the lidar poses ``T_W_L1`` at which the pose moved at least
``keyframe_distance`` [m] or turned at least ``keyframe_angle`` [rad] since the last
keyframe (LIO-SAM's rule with a geodesic angle instead of per-axis roll/pitch/yaw). Each
keyframe keeps its edge and planar feature points in its own L1 frame, voxel-filtered, so a
smoother that corrects a keyframe pose (:meth:`LocalMap.update_poses`) moves its points
with it. The map for one registration (:meth:`LocalMap.build`) is the union of the
keyframes within ``map_radius`` of the current position among the last ``max_keyframes``
(LIO-SAM uses a 50 m radius search plus the recent keyframes; a walking backpack at
~1.2 m/s drops a keyframe every ~0.4 s, so 50 keyframes are the last ~20 m / ~20 s of
path), voxel-filtered again in the world frame and indexed by KD-trees. It is rebuilt only
when that set of keyframes or one of their poses changed.

ERRATA 05: the paper gives neither the keyframe rule nor the voxel sizes; the values here
are LIO-SAM's (0.2 m edge / 0.4 m planar voxels, 1 m / 0.2 rad keyframes with 0.5 m for a
walking sensor).

Example:
    >>> import numpy as np
    >>> m = LocalMap()
    >>> m.is_keyframe(np.eye(4))
    True
    >>> m.add_keyframe(0.0, np.eye(4), np.zeros((0, 3)), np.array([[1.0, 2.0, 3.0]]))
    >>> T = np.eye(4); T[0, 3] = 0.3
    >>> m.is_keyframe(T)
    False
    >>> view = m.build(T)
    >>> view.planes_world.tolist()
    [[1.0, 2.0, 3.0]]
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from scipy.spatial import cKDTree

from airis.core.checks import require_choice, require_finite, require_int
from airis.core.pointcloud import voxel_downsample

__all__ = ["LocalMap", "MapOptions", "MapView", "make_map_view"]


@dataclass(frozen=True)
class MapOptions:
    """Keyframe rule, map window and voxel sizes of :class:`LocalMap`.

    Attributes:
        keyframe_distance: a new keyframe after this much translation [m].
        keyframe_angle: ... or after this much rotation (geodesic angle) [rad].
        map_radius: keyframes farther than this from the current position [m] are left
            out of the registration map.
        max_keyframes: only the last ``max_keyframes`` keyframes can be in the map.
        edge_voxel: voxel edge for a keyframe's edge points (keyframe frame) [m].
        plane_voxel: voxel edge for a keyframe's planar points (keyframe frame) [m].
        map_edge_voxel: voxel edge of the assembled map's edge points (world) [m].
        map_plane_voxel: voxel edge of the assembled map's planar points (world) [m].
        output_voxel: voxel edge of :meth:`LocalMap.points_world` (the final map) [m].
        voxel_mode: how the keyframe and map voxel filters pick a voxel's point: ``"first"``
            (a measured point) or ``"centroid"`` (the mean: in a voxel that holds two
            surfaces, e.g. floor and wall, a point on neither, which tilts the planes fitted
            there; in a corridor it biased a standstill scan's pitch by ~0.2°, i.e. the
            accelerometer bias the smoother then infers, 0.04 m/s² along the walk).
    """

    keyframe_distance: float = 0.5
    keyframe_angle: float = 0.2
    map_radius: float = 30.0
    max_keyframes: int = 50
    edge_voxel: float = 0.2
    plane_voxel: float = 0.4
    map_edge_voxel: float = 0.2
    map_plane_voxel: float = 0.4
    output_voxel: float = 0.1
    voxel_mode: str = "first"

    def __post_init__(self) -> None:
        for name in (
            "keyframe_distance",
            "keyframe_angle",
            "map_radius",
            "edge_voxel",
            "plane_voxel",
            "map_edge_voxel",
            "map_plane_voxel",
            "output_voxel",
        ):
            hi = np.pi if name == "keyframe_angle" else 1e4
            object.__setattr__(
                self, name, require_finite(name, getattr(self, name), lo=0.0, lo_open=True, hi=hi)
            )
        object.__setattr__(
            self, "max_keyframes", require_int("max_keyframes", self.max_keyframes, lo=1)
        )
        require_choice("voxel_mode", self.voxel_mode, ("first", "centroid"))


class MapView(NamedTuple):
    """The registration map: world points and their KD-trees (read-only arrays).

    Attributes:
        edges_world: edge points (Ne, 3) [m] in the world.
        planes_world: planar points (Np, 3) [m] in the world.
        edge_tree: ``cKDTree`` over ``edges_world``.
        plane_tree: ``cKDTree`` over ``planes_world``.
    """

    edges_world: np.ndarray
    planes_world: np.ndarray
    edge_tree: cKDTree
    plane_tree: cKDTree


def _points(name: str, value: np.ndarray) -> np.ndarray:
    p = np.asarray(value, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"{name} must have shape (N, 3), got {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError(f"{name} must be finite")
    return p


def _pose(name: str, value: np.ndarray) -> np.ndarray:
    T = np.array(value, dtype=float)
    if T.shape != (4, 4) or not np.all(np.isfinite(T)):
        raise ValueError(f"{name} must be a finite (4, 4) transform, got shape {T.shape}")
    return T


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=float)
    a.flags.writeable = False
    return a


def _tree(points: np.ndarray) -> cKDTree:
    # unbalanced, uncompacted trees build ~2x faster and query as fast on scan-like data
    return cKDTree(points, balanced_tree=False, compact_nodes=False)


def make_map_view(edges_world: np.ndarray, planes_world: np.ndarray) -> MapView:
    """A :class:`MapView` over given world points (no voxel filter).

    Args:
        edges_world: edge points (Ne, 3) [m].
        planes_world: planar points (Np, 3) [m].
    """
    e = _frozen(_points("edges_world", edges_world))
    p = _frozen(_points("planes_world", planes_world))
    return MapView(e, p, _tree(e), _tree(p))


def _transform(T: np.ndarray, p: np.ndarray) -> np.ndarray:
    return p @ T[:3, :3].T + T[:3, 3]


@dataclass
class _Keyframe:
    t: float
    T_W_L1: np.ndarray
    edges_L1: np.ndarray  # float32 (N, 3)
    planes_L1: np.ndarray  # float32 (M, 3)
    version: int = 0

    def world(self) -> tuple[np.ndarray, np.ndarray]:
        """Edges and planes in the world with the current pose."""
        e = _transform(self.T_W_L1, self.edges_L1.astype(float))
        p = _transform(self.T_W_L1, self.planes_L1.astype(float))
        return e, p


class LocalMap:
    """Keyframes with their feature points, and the voxel map of the recent ones.

    Args:
        options: keyframe rule, window and voxel sizes (defaults: :class:`MapOptions`).
    """

    def __init__(self, options: MapOptions | None = None):
        self.options = MapOptions() if options is None else options
        self._keyframes: list[_Keyframe] = []
        self._index: dict[float, int] = {}
        self._cache_key: tuple[tuple[int, int], ...] | None = None
        self._cache: MapView | None = None
        # world points of the keyframes of the last window: index -> (version, edges, planes)
        self._world: dict[int, tuple[int, np.ndarray, np.ndarray]] = {}
        #: how many times :meth:`build` assembled a new map (for tests and timing)
        self.rebuilds = 0

    def __len__(self) -> int:
        return len(self._keyframes)

    @property
    def keyframe_times(self) -> np.ndarray:
        """Stamps (K,) [s] of the keyframes, in insertion order."""
        return np.array([k.t for k in self._keyframes], dtype=float)

    @property
    def keyframe_poses(self) -> np.ndarray:
        """Poses (K, 4, 4) ``T_W_L1`` of the keyframes (copies)."""
        if not self._keyframes:
            return np.zeros((0, 4, 4))
        return np.stack([k.T_W_L1 for k in self._keyframes])

    def is_keyframe(self, T_W_L1: np.ndarray) -> bool:
        """Whether a pose is far enough from the last keyframe to become one.

        True for the first pose, or when the translation from the last keyframe is at
        least ``keyframe_distance`` or the relative rotation angle at least
        ``keyframe_angle``.
        """
        T = _pose("T_W_L1", T_W_L1)
        if not self._keyframes:
            return True
        last = self._keyframes[-1].T_W_L1
        if np.linalg.norm(T[:3, 3] - last[:3, 3]) >= self.options.keyframe_distance:
            return True
        R = last[:3, :3].T @ T[:3, :3]
        cos = np.clip(0.5 * (np.trace(R) - 1.0), -1.0, 1.0)
        sin = 0.5 * np.linalg.norm([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
        return bool(np.arctan2(sin, cos) >= self.options.keyframe_angle)

    def add_keyframe(
        self, t: float, T_W_L1: np.ndarray, edges_L1: np.ndarray, planes_L1: np.ndarray
    ) -> None:
        """Store a keyframe: its pose and its feature points in its own L1 frame.

        The points are voxel-filtered (``edge_voxel`` / ``plane_voxel``) and kept as float32.

        Args:
            t: the keyframe's stamp [s], unique (it is the key of :meth:`update_poses`).
            T_W_L1: the pose (4, 4).
            edges_L1: edge points (N, 3) [m] in the keyframe's L1 frame.
            planes_L1: planar points (M, 3) [m] in the keyframe's L1 frame.

        Raises:
            ValueError: a stamp already used, or badly shaped arrays.
        """
        t = float(t)
        if t in self._index:
            raise ValueError(f"a keyframe at t={t} already exists")
        T = _pose("T_W_L1", T_W_L1)
        mode = self.options.voxel_mode
        e = voxel_downsample(_points("edges_L1", edges_L1), self.options.edge_voxel, mode=mode)
        p = voxel_downsample(_points("planes_L1", planes_L1), self.options.plane_voxel, mode=mode)
        self._index[t] = len(self._keyframes)
        self._keyframes.append(_Keyframe(t, T, e.astype(np.float32), p.astype(np.float32)))

    def update_poses(self, poses: Mapping[float, np.ndarray]) -> int:
        """Replace keyframe poses (the smoother's corrections).

        Args:
            poses: stamp [s] -> corrected ``T_W_L1`` (4, 4); stamps that are not keyframes
                are ignored.

        Returns:
            How many keyframe poses changed (a map holding one of them is rebuilt).
        """
        changed = 0
        for t, T in poses.items():
            i = self._index.get(float(t))
            if i is None:
                continue
            kf = self._keyframes[i]
            T = _pose("pose", T)
            if not np.array_equal(T, kf.T_W_L1):
                kf.T_W_L1 = T
                kf.version += 1
                changed += 1
        return changed

    def window(self, T_W_L1: np.ndarray) -> np.ndarray:
        """Indices of the keyframes of the map at a pose.

        The last ``max_keyframes`` keyframes within ``map_radius`` of the pose's
        position; the newest keyframe alone if none is that close.
        """
        T = _pose("T_W_L1", T_W_L1)
        n = len(self._keyframes)
        first = max(0, n - self.options.max_keyframes)
        if n == 0:
            return np.zeros(0, dtype=int)
        pos = np.array([k.T_W_L1[:3, 3] for k in self._keyframes[first:]])
        near = np.linalg.norm(pos - T[:3, 3], axis=1) <= self.options.map_radius
        idx = first + np.flatnonzero(near)
        return idx if idx.size else np.array([n - 1])

    def build(self, T_W_L1: np.ndarray) -> MapView:
        """The registration map at the current pose (cached while its keyframes are unchanged).

        Args:
            T_W_L1: the current (predicted) pose (4, 4).

        Returns:
            The window's points in the world, voxel-filtered (``map_edge_voxel`` /
            ``map_plane_voxel``), with KD-trees; empty arrays before the first keyframe.
        """
        idx = self.window(T_W_L1)
        key = tuple((int(i), self._keyframes[i].version) for i in idx)
        if self._cache is not None and key == self._cache_key:
            return self._cache
        edges, planes = self._gather(idx, keep=True)
        mode = self.options.voxel_mode
        e = voxel_downsample(edges, self.options.map_edge_voxel, mode=mode)
        p = voxel_downsample(planes, self.options.map_plane_voxel, mode=mode)
        self._cache = make_map_view(e, p)
        self._cache_key = key
        self.rebuilds += 1
        return self._cache

    def points_world(self) -> np.ndarray:
        """Every keyframe's edge and planar points in the world (the final map).

        Returns:
            Points (N, 3) [m], voxel-filtered with ``output_voxel``.
        """
        edges, planes = self._gather(np.arange(len(self._keyframes)))
        return voxel_downsample(np.concatenate([edges, planes]), self.options.output_voxel)

    def _gather(self, idx: np.ndarray, *, keep: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """World points of keyframes ``idx``; ``keep``: cache them as the current window's."""
        if len(idx) == 0:
            return np.zeros((0, 3)), np.zeros((0, 3))
        world = {}
        for i in idx:
            kf = self._keyframes[i]
            hit = self._world.get(int(i))
            world[int(i)] = (
                hit if hit is not None and hit[0] == kf.version else (kf.version, *kf.world())
            )
        if keep:
            self._world = world
        edges = np.concatenate([w[1] for w in world.values()])
        planes = np.concatenate([w[2] for w in world.values()])
        return edges, planes

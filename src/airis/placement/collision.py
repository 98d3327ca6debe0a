"""Collision checking between a robot, itself and its cell, via coal (through Pinocchio).

The robot's collision geometry comes from its URDF; the environment is a list of
primitives in the world frame (:class:`Box`, :class:`Plane`, :class:`Mesh`). The
robot base can be placed anywhere in the world with axes parallel to the world's:
the checker builds the robot with a 3-DOF translation root joint, so a batch of
configurations ``[p_world_base, q]`` is checked in one call of Pinocchio's
``computeCollisionsInParallel`` with a dynamic-AABB-tree broad phase (coal narrow
phase), about 2-3 µs per configuration for a UR3 against a table.

Pair selection (documented choices):
    * the *mount link* (the URDF root link, e.g. ``base_link``) is bolted to the cell: it
      does not move with q, so it is checked against the obstacles once per base position
      (:meth:`CollisionChecker.mount_collision`), resting on its support: face contact
      with the surface under it is allowed;
    * self-collision pairs are all link pairs except those whose joints are adjacent in
      the kinematic tree, those that already touch at the zero configuration (the usual
      "always in contact" rule of MoveIt's setup assistant), and pairs an SRDF disables.

Example:
    >>> from airis.core.robot import example_robot_urdf
    >>> checker = CollisionChecker.from_urdf(example_robot_urdf("ur3"), [table_box()])
    >>> bool(checker.in_collision(np.zeros((1, 6)), base_position=[0, 0, 0.3])[0])
    False
"""

from __future__ import annotations

import logging
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from airis.core.robot import RobotModelError, mesh_package_dirs
from airis.errors import InputError

logger = logging.getLogger(__name__)


def _vec(value, n: int, what: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (n,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{what} must be {n} finite numbers, got {value!r}")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class Box:
    """An axis-aligned (or rotated) box obstacle in the world frame.

    Attributes:
        name: identifier used in messages.
        center: box centre in the world [m].
        size: full edge lengths (sx, sy, sz) [m], all > 0.
        quaternion: orientation xyzw (default identity).
    """

    name: str
    center: np.ndarray
    size: np.ndarray
    quaternion: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 0.0, 1.0]))

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _vec(self.center, 3, f"box {self.name!r} center"))
        object.__setattr__(self, "size", _vec(self.size, 3, f"box {self.name!r} size"))
        q = _vec(self.quaternion, 4, f"box {self.name!r} quaternion")
        norm = float(np.linalg.norm(q))
        if abs(norm - 1.0) > 1e-3:  # the TUM tolerance; hand-typed values are normalised
            raise ValueError(f"box {self.name!r} quaternion must be unit (xyzw), norm {norm:.4g}")
        q = q / norm
        q.setflags(write=False)
        object.__setattr__(self, "quaternion", q)
        if np.any(self.size <= 0):
            raise ValueError(f"box {self.name!r} size must be positive, got {self.size.tolist()}")

    def contains(self, points: np.ndarray) -> np.ndarray:
        """Whether points (N, 3) lie strictly inside the box."""
        R = pin.Quaternion(self.quaternion[3], *self.quaternion[:3]).matrix()
        local = (np.atleast_2d(points) - self.center) @ R
        return np.all(np.abs(local) < self.size / 2, axis=1)

    def _geometry(self):
        import coal

        return coal.Box(*self.size), pin.SE3(
            pin.Quaternion(self.quaternion[3], *self.quaternion[:3]).matrix(), self.center.copy()
        )


@dataclass(frozen=True)
class Plane:
    """A half-space obstacle {x : n·x ≤ offset} (the solid side is below the plane).

    Attributes:
        name: identifier.
        normal: outward unit normal (world) [-].
        offset: plane offset along ``normal`` [m].
    """

    name: str
    normal: np.ndarray
    offset: float = 0.0

    def __post_init__(self) -> None:
        n = _vec(self.normal, 3, f"plane {self.name!r} normal")
        if abs(np.linalg.norm(n) - 1.0) > 1e-6:
            raise ValueError(f"plane {self.name!r} normal must be unit")
        object.__setattr__(self, "normal", n)

    def contains(self, points: np.ndarray) -> np.ndarray:
        return np.atleast_2d(points) @ self.normal < self.offset

    def _geometry(self):
        import coal

        return coal.Halfspace(self.normal.copy(), float(self.offset)), pin.SE3.Identity()


@dataclass(frozen=True)
class Mesh:
    """A triangle-mesh obstacle loaded from STL/OBJ/DAE (coal's loader).

    Attributes:
        name: identifier.
        file: mesh file.
        position: mesh origin in the world [m].
        scale: uniform scale applied to the vertices [-].
    """

    name: str
    file: Path
    position: np.ndarray = field(default_factory=lambda: np.zeros(3))
    scale: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", _vec(self.position, 3, f"mesh {self.name!r} position"))
        object.__setattr__(self, "file", Path(self.file))

    def contains(self, points: np.ndarray) -> np.ndarray:
        """Always False: a base inside a mesh obstacle is not detected by this test (the
        robot's links are still checked against the mesh)."""
        return np.zeros(len(np.atleast_2d(points)), dtype=bool)

    def load(self):
        """The mesh as a coal BVH model, checked: a missing, empty, unreadable or
        malformed file, or one with non-finite vertices or no triangles, raises
        InputError naming the file (called when a cell file is read, before any work)."""
        import coal

        from airis.core.io import read_bytes

        data = read_bytes(self.file)
        if self.file.suffix.lower() == ".stl":
            _check_vertices(self, _stl_vertices(data, self.file))
        try:
            bvh = coal.MeshLoader().load(str(self.file), np.full(3, float(self.scale)))
        except (ValueError, RuntimeError) as exc:
            msg = next((ln for ln in str(exc).splitlines() if ln.startswith("message:")), "")
            raise InputError(
                f"mesh {self.name!r}: not a readable mesh (STL, OBJ or DAE)"
                + (f": {msg.removeprefix('message:').strip()}" if msg else ""),
                path=self.file,
            ) from None
        _check_vertices(self, np.asarray(bvh.vertices()) if bvh.num_tris else None)
        return bvh

    def _geometry(self):
        return self.load(), pin.SE3(np.eye(3), self.position.copy())


def _stl_vertices(data: bytes, path: Path) -> np.ndarray | None:
    """The vertices (M, 3) of an STL file (binary or ASCII), None when it has no facets."""
    if len(data) >= 84:
        n = int.from_bytes(data[80:84], "little")
        if len(data) == 84 + 50 * n:
            rec = np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
            v = np.frombuffer(data, dtype=rec, offset=84)["v"].reshape(-1, 3)
            return v if len(v) else None
    text = data.decode("latin-1")
    rows = re.findall(r"^\s*vertex\s+(\S+)\s+(\S+)\s+(\S+)", text, flags=re.MULTILINE)
    if not rows:
        raise InputError("not an STL mesh: no facets found", path=path)
    try:
        return np.array(rows, dtype=float)
    except ValueError:
        raise InputError("malformed STL: a vertex coordinate is not a number", path=path) from None


def _check_vertices(mesh: Mesh, v: np.ndarray | None) -> None:
    if v is None or len(v) == 0:
        raise InputError(f"mesh {mesh.name!r}: no triangles", path=mesh.file)
    if not np.all(np.isfinite(v)):
        raise InputError(f"mesh {mesh.name!r}: non-finite vertex coordinates", path=mesh.file)


Obstacle = Box | Plane | Mesh


def table_box(top_z: float = 0.0, size: Sequence[float] = (3.0, 3.0, 0.75)) -> Box:
    """A table slab whose top face is the plane z = ``top_z`` [m]."""
    size = np.asarray(size, dtype=float)
    return Box("table", center=[0.0, 0.0, top_z - size[2] / 2], size=size)


class CollisionHit(NamedTuple):
    """The first colliding pair found in a batch.

    Attributes:
        sample: index of the configuration in the batch.
        first: name of the first geometry (a robot link).
        second: name of the second geometry (a link or an obstacle).
    """

    sample: int
    first: str
    second: str


class CollisionChecker:
    """Batch collision checks of a robot (base placeable by translation) against obstacles.

    Build with :meth:`from_urdf`. Configurations are rows of joint values ``q`` (N, nq);
    ``base_position`` places the URDF root link in the world [m].
    """

    def __init__(
        self,
        model: pin.Model,
        geom: pin.GeometryModel,
        obstacles: Sequence[Obstacle],
        mount_link: str,
    ) -> None:
        self.model = model
        self.geom = geom
        self.obstacles = tuple(obstacles)
        self.mount_link = mount_link
        self.nq = model.nq - 3
        self._pool = pin.TreeBroadPhaseManagerPool_DynamicAABBTreeCollisionManager(model, geom, 1)
        self._data = model.createData()
        self._gdata = pin.GeometryData(geom)

    @classmethod
    def from_urdf(
        cls,
        urdf: str | Path,
        obstacles: Sequence[Obstacle] = (),
        *,
        self_collision: bool = True,
        environment: bool = True,
        srdf: str | Path | None = None,
    ) -> CollisionChecker:
        """Build the checker for the robot in ``urdf`` and the world ``obstacles``.

        Args:
            urdf: robot URDF (collision meshes resolved like :func:`airis.core.robot.load_urdf`).
            obstacles: environment primitives in the world frame.
            self_collision: check link-link pairs (see module doc for the pair rule).
            environment: check links against obstacles.
            srdf: optional SRDF whose ``disable_collisions`` entries are honoured.
        """
        urdf = Path(urdf)
        if not urdf.is_file():
            raise RobotModelError(f"URDF not found: {urdf}")
        try:
            model = pin.buildModelFromUrdf(str(urdf), pin.JointModelTranslation())
        except Exception as exc:  # pinocchio raises plain RuntimeError/ValueError
            raise RobotModelError(f"{urdf}: cannot parse URDF: {exc}") from exc
        geom = pin.buildGeomFromUrdf(
            model, str(urdf), pin.GeometryType.COLLISION, package_dirs=mesh_package_dirs(urdf)
        )
        n_robot = len(geom.geometryObjects)
        if n_robot == 0:
            raise RobotModelError(f"{urdf}: no collision geometry")
        # The mount link: geometry attached to the root (translation) joint.
        root_joint = 1
        mount = [i for i, g in enumerate(geom.geometryObjects) if g.parentJoint == root_joint]
        mount_name = model.frames[geom.geometryObjects[mount[0]].parentFrame].name if mount else ""
        if self_collision:
            cls._add_self_pairs(model, geom, n_robot, srdf)
        mount_pairs: list[tuple[int, int]] = []
        if environment:
            for k, obs in enumerate(obstacles):
                shape, placement = obs._geometry()
                gid = geom.addGeometryObject(
                    pin.GeometryObject(f"obstacle:{obs.name}", 0, 0, placement, shape)
                )
                for i in range(n_robot):
                    if i in mount:
                        mount_pairs.append((i, gid))
                    else:
                        geom.addCollisionPair(pin.CollisionPair(i, gid))
                logger.debug("obstacle %d %s added", k, obs.name)
        checker = cls(model, geom, obstacles, mount_name)
        # The mount link is checked once per base position, in its own geometry model.
        mount_geom = geom.copy()
        mount_geom.removeAllCollisionPairs()
        for i, j in mount_pairs:
            mount_geom.addCollisionPair(pin.CollisionPair(i, j))
        checker._mount_geom = mount_geom
        checker._mount_gdata = pin.GeometryData(mount_geom)
        return checker

    @staticmethod
    def _add_self_pairs(model, geom, n_robot: int, srdf) -> None:
        objs = geom.geometryObjects
        # parent of each joint, to detect adjacency in the tree
        parents = list(model.parents)
        for i in range(n_robot):
            for j in range(i + 1, n_robot):
                ji, jj = objs[i].parentJoint, objs[j].parentJoint
                if ji == jj or parents[ji] == jj or parents[jj] == ji:
                    continue
                geom.addCollisionPair(pin.CollisionPair(i, j))
        if srdf is not None:
            pin.removeCollisionPairs(model, geom, str(srdf))
        # drop pairs that already touch at the zero configuration
        data = model.createData()
        gdata = pin.GeometryData(geom)
        pin.computeCollisions(model, data, geom, gdata, pin.neutral(model), False)
        touching = [k for k, res in enumerate(gdata.collisionResults) if res.isCollision()]
        for k in sorted(touching, reverse=True):
            pair = geom.collisionPairs[k]
            logger.info(
                "self-collision pair %s/%s disabled: in contact at q = 0",
                objs[pair.first].name,
                objs[pair.second].name,
            )
            geom.removeCollisionPair(pair)

    @property
    def pair_names(self) -> list[tuple[str, str]]:
        objs = self.geom.geometryObjects
        return [(objs[p.first].name, objs[p.second].name) for p in self.geom.collisionPairs]

    def _batch(self, q: np.ndarray, base_position) -> np.ndarray:
        q = np.atleast_2d(np.asarray(q, dtype=float))
        if q.shape[1] != self.nq:
            raise ValueError(f"expected {self.nq} joint values per row, got {q.shape}")
        p = np.zeros(3) if base_position is None else np.asarray(base_position, dtype=float)
        full = np.empty((self.model.nq, len(q)), order="F")
        full[:3] = p.reshape(3, 1)
        full[3:] = q.T
        return full

    def mount_collision(self, base_position, *, support_clearance: float = 1e-3) -> str | None:
        """Name of an obstacle the mount link (e.g. ``base_link``) intersects, or None.

        The mount link may rest on its supporting surface: it is tested lifted by
        ``support_clearance`` [m] along +z, so face contact with a table top (and any
        penetration shallower than that) is allowed.
        """
        geom = getattr(self, "_mount_geom", None)
        if geom is None or not len(geom.collisionPairs):
            return None
        q = np.zeros(self.model.nq)
        q[:3] = np.asarray(base_position, dtype=float) + np.array([0.0, 0.0, support_clearance])
        pin.computeCollisions(self.model, self._data, geom, self._mount_gdata, q, True)
        objs = geom.geometryObjects
        for pair, res in zip(geom.collisionPairs, self._mount_gdata.collisionResults, strict=True):
            if res.isCollision():
                return objs[pair.second].name.removeprefix("obstacle:")
        return None

    def base_inside(self, base_position) -> str | None:
        """Name of the obstacle containing the base origin, or None."""
        p = np.asarray(base_position, dtype=float).reshape(1, 3)
        for obs in self.obstacles:
            if obs.contains(p)[0]:
                return obs.name
        return None

    def in_collision(
        self, q: np.ndarray, base_position=None, *, stop_at_first: bool = False
    ) -> np.ndarray:
        """Per-configuration collision flags (N,) for joint rows ``q`` (N, nq).

        Args:
            q: joint configurations [rad].
            base_position: world position of the mount link [m] (default origin).
            stop_at_first: stop at the first colliding configuration (later flags False).
        """
        full = self._batch(q, base_position)
        res = pin.computeCollisionsInParallel(1, self._pool, full, True, stop_at_first)
        return np.asarray(res, dtype=bool)

    def first_collision(self, q: np.ndarray, base_position=None) -> CollisionHit | None:
        """The first colliding configuration and pair, or None if the batch is free."""
        flags = self.in_collision(q, base_position, stop_at_first=True)
        idx = np.flatnonzero(flags)
        if len(idx) == 0:
            return None
        k = int(idx[0])
        full = self._batch(np.atleast_2d(q)[k : k + 1], base_position)[:, 0]
        pin.computeCollisions(self.model, self._data, self.geom, self._gdata, full, True)
        objs = self.geom.geometryObjects
        for pair, res in zip(self.geom.collisionPairs, self._gdata.collisionResults, strict=True):
            if res.isCollision():
                return CollisionHit(k, objs[pair.first].name, objs[pair.second].name)
        return CollisionHit(k, "?", "?")

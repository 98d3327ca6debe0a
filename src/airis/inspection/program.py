"""The robot program of the inspection, paper 02 (Engemann et al., Sec. 2.3.3-2.4, Fig. 19):
per stop the platform pose and, per sensor waypoint, the UR5's joint values.

Kinematic chain (mesh frame, floor z = 0):

    T_mesh_sensor = T_mesh_platform(x, y, θ) · Trans(mount_xyz) · T_base_tool0(q)
                    · Trans(0, 0, tool_offset_m)

The UR5 is example-robot-data's (``base_link`` → ``tool0``); its base sits at
``mount_xyz`` in the platform frame and the sensor ``tool_offset_m`` along tool0's z
axis, both without rotation. Each waypoint's joint values come from the analytic IK
(:class:`airis.core.ur_ik.URKinematics`, 8 branches); of the solutions inside the joint
limits (each joint also tried ±2π) the one nearest (Euclidean joint distance) to the
previous configuration is taken; a stop's first waypoint is compared with ``q_home``
(the arm is parked while the platform drives; our choice, the paper does not say). A
waypoint without a solution raises :class:`~airis.errors.InfeasibleError` naming it.

Program CSV (one row per waypoint, execution order, written atomically), header::

    segment,platform_x,platform_y,platform_theta,q1,q2,q3,q4,q5,q6,x,y,z,qx,qy,qz,qw

platform pose [m, m, rad] and sensor pose (position [m], quaternion xyzw) in the mesh
frame, joint values [rad]. :func:`read_program` reads it back.

Example:
    >>> arm = Arm()
    >>> t = arm.sensor_pose((0.0, 0.0, 0.0), np.array(HOME_Q))
    >>> [round(float(v), 3) for v in t[:3, 3]]
    [0.487, 0.109, 1.092]
"""

from __future__ import annotations

import csv
import functools
import io
import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np

from airis.core.checks import require_finite, require_finite_vector
from airis.core.geometry import pose_matrices, rotation_angle_between
from airis.core.io import parse_errors, read_text
from airis.core.results import atomic_write
from airis.core.robot import RobotModel, load_example_robot
from airis.errors import InfeasibleError, InputError
from airis.inspection.workspace import ur_kinematics, within_limits

__all__ = [
    "HEADER",
    "HOME_Q",
    "Arm",
    "Program",
    "ProgramSegment",
    "build_program",
    "fk_errors",
    "platform_matrix",
    "reachable",
    "read_program",
    "solve_ik",
    "write_program",
]

logger = logging.getLogger(__name__)

#: the program CSV's columns
HEADER: tuple[str, ...] = (
    "segment", "platform_x", "platform_y", "platform_theta",
    "q1", "q2", "q3", "q4", "q5", "q6", "x", "y", "z", "qx", "qy", "qz", "qw",
)  # fmt: skip
#: the parked arm: tool0 pointing straight down, 0.49 m ahead of the base [rad]
HOME_Q: tuple[float, ...] = (0.0, -math.pi / 2, math.pi / 2, -math.pi / 2, -math.pi / 2, 0.0)
_TWO_PI = 2.0 * math.pi


def platform_matrix(pose: Sequence[float]) -> np.ndarray:
    """T_mesh_platform (4, 4) of a 2-D pose (x [m], y [m], θ [rad]) on the floor."""
    x, y, th = (float(v) for v in pose)
    c, s = math.cos(th), math.sin(th)
    t = np.eye(4)
    t[:2, :2] = [[c, -s], [s, c]]
    t[:2, 3] = x, y
    return t


@dataclass(frozen=True)
class Arm:
    """The UR5 on the platform.

    Attributes:
        mount_xyz: robot base (``base_link``) in the platform frame [m], no rotation.
        tool_offset_m: sensor along tool0's z axis [m], no rotation.
        q_home: parked configuration [rad], the reference of a stop's first waypoint.
        robot: example-robot-data UR arm.
    """

    mount_xyz: tuple[float, float, float] = (0.0, 0.0, 0.76)
    tool_offset_m: float = 0.1
    q_home: tuple[float, ...] = HOME_Q
    robot: str = "ur5"

    def __post_init__(self) -> None:
        mount = require_finite_vector("mount_xyz", self.mount_xyz, size=3)
        offset = require_finite("tool_offset_m", self.tool_offset_m, lo=0.0, hi=2.0)
        object.__setattr__(self, "mount_xyz", mount)
        object.__setattr__(self, "tool_offset_m", offset)
        object.__setattr__(self, "q_home", require_finite_vector("q_home", self.q_home, size=6))

    @property
    def T_platform_base(self) -> np.ndarray:
        """Pose of the robot base in the platform frame (4, 4)."""
        t = np.eye(4)
        t[:3, 3] = self.mount_xyz
        return t

    @property
    def T_tool0_sensor(self) -> np.ndarray:
        """Pose of the sensor in tool0's frame (4, 4)."""
        t = np.eye(4)
        t[2, 3] = self.tool_offset_m
        return t

    def T_mesh_base(self, pose: Sequence[float]) -> np.ndarray:
        """Pose of the robot base in the mesh frame at a platform pose (4, 4)."""
        return platform_matrix(pose) @ self.T_platform_base

    def sensor_pose(self, pose: Sequence[float], q: np.ndarray) -> np.ndarray:
        """T_mesh_sensor (4, 4) at a platform pose and joint values, by the analytic FK."""
        t_bt = ur_kinematics(self.robot).fk(np.asarray(q, dtype=float))
        return self.T_mesh_base(pose) @ t_bt @ self.T_tool0_sensor


class ProgramSegment(NamedTuple):
    """One stop's input to :func:`build_program`.

    Attributes:
        segment: subsegment id.
        pose: platform pose (x, y, θ) in the mesh frame [m, m, rad].
        positions: (N, 3) sensor positions in execution order [m].
        quaternions: (N, 4) sensor orientations, xyzw.
    """

    segment: int
    pose: tuple[float, float, float]
    positions: np.ndarray
    quaternions: np.ndarray


@dataclass(frozen=True, eq=False)
class Program:
    """The robot program, one entry per waypoint in execution order.

    Attributes:
        segment: (N,) subsegment ids.
        platform: (N, 3) platform poses (x, y, θ) [m, m, rad].
        q: (N, 6) joint values [rad].
        positions: (N, 3) sensor positions, mesh frame [m].
        quaternions: (N, 4) sensor orientations, xyzw.
    """

    segment: np.ndarray
    platform: np.ndarray
    q: np.ndarray
    positions: np.ndarray
    quaternions: np.ndarray

    def __len__(self) -> int:
        return len(self.segment)

    def rows(self) -> list[list[float | int]]:
        """The CSV rows (without the header)."""
        return [[int(s), *map(float, p), *map(float, q), *map(float, x), *map(float, o)]
                for s, p, q, x, o in zip(self.segment, self.platform, self.q, self.positions,
                                         self.quaternions, strict=True)]  # fmt: skip


@functools.lru_cache(maxsize=4)
def _robot(name: str) -> RobotModel:
    return load_example_robot(name, with_collision=False)


def _nearest(solutions: np.ndarray, prev: np.ndarray, lo: np.ndarray,
             hi: np.ndarray) -> np.ndarray | None:  # fmt: skip
    """The solution (6,) nearest to ``prev`` over the branches (8, 6) and ±2π per joint,
    inside [lo, hi]; None if no branch has one."""
    best, best_d = None, math.inf
    for q in solutions:
        if not np.all(np.isfinite(q)):
            continue
        cand = q[None, :] + _TWO_PI * np.array([[-1.0], [0.0], [1.0]])  # (3, 6)
        gap = np.where((cand >= lo) & (cand <= hi), np.abs(cand - prev), np.inf)
        k = np.argmin(gap, axis=0)
        if not np.all(np.isfinite(gap[k, np.arange(6)])):
            continue
        qa = cand[k, np.arange(6)]
        d = float(np.linalg.norm(qa - prev))
        if d < best_d:
            best, best_d = qa, d
    return best


def reachable(arm: Arm, pose: Sequence[float], T_mesh_sensor: np.ndarray, *,
              margin: float = 0.0) -> np.ndarray:  # fmt: skip
    """Which sensor poses (N, 4, 4) have an IK solution within the joint limits from the
    platform pose (N,) bool; with ``margin`` [m] also the pose moved that far away from the
    robot base's z axis (a reserve for the measured surface's small deviations)."""
    t = np.asarray(T_mesh_sensor, dtype=float).reshape(-1, 4, 4)
    t_bt = np.linalg.inv(arm.T_mesh_base(pose)) @ t @ np.linalg.inv(arm.T_tool0_sensor)
    kin = ur_kinematics(arm.robot)
    lim = _robot(arm.robot).limits
    tries = [t_bt]
    if margin > 0.0:
        out = t_bt.copy()
        radial = out[:, :2, 3] / np.maximum(np.linalg.norm(out[:, :2, 3], axis=1), 1e-9)[:, None]
        out[:, :2, 3] += margin * radial
        tries.append(out)
    ok = np.ones(len(t), dtype=bool)
    for tt in tries:
        ok &= within_limits(kin.ik(tt), lim.lower, lim.upper).any(axis=-1)
    return ok


def solve_ik(arm: Arm, pose: Sequence[float], T_mesh_sensor: np.ndarray, *,
             q_start: np.ndarray | None = None, segment: int = 0) -> np.ndarray:  # fmt: skip
    """Joint values (N, 6) [rad] for sensor poses (N, 4, 4) at one platform stop, each the
    IK branch nearest to the previous configuration (``q_start``, default ``q_home``).

    Raises:
        InfeasibleError: a waypoint has no solution inside the joint limits (reason
            ``"ik"``; the message names the segment, the waypoint and its position).
    """
    t = np.asarray(T_mesh_sensor, dtype=float).reshape(-1, 4, 4)
    t_bs = np.linalg.inv(arm.T_mesh_base(pose)) @ t
    t_bt = t_bs @ np.linalg.inv(arm.T_tool0_sensor)
    sols = ur_kinematics(arm.robot).ik(t_bt)
    lim = _robot(arm.robot).limits
    prev = np.asarray(arm.q_home if q_start is None else q_start, dtype=float)
    out = np.empty((len(t), 6))
    for i in range(len(t)):
        q = _nearest(sols[i], prev, lim.lower, lim.upper)
        if q is None:
            p = t[i, :3, 3]
            raise InfeasibleError(
                f"segment {segment} waypoint {i} at ({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}) m is "
                f"out of the {arm.robot}'s reach from the platform at ({pose[0]:.3f}, "
                f"{pose[1]:.3f}) m (no IK solution within the joint limits)",
                reason="ik",
            )
        out[i] = prev = q
    return out


def build_program(segments: Sequence[ProgramSegment], arm: Arm = Arm()) -> Program:
    """The program of all stops, in the given order (Sec. 2.4's executor input).

    Raises:
        InfeasibleError: as :func:`solve_ik`.
    """
    seg, plat, qs, pos, quat = [], [], [], [], []
    for s in segments:
        p = np.asarray(s.positions, dtype=float).reshape(-1, 3)
        o = np.asarray(s.quaternions, dtype=float).reshape(-1, 4)
        q = solve_ik(arm, s.pose, pose_matrices(p, o), segment=int(s.segment))
        seg.append(np.full(len(p), int(s.segment)))
        plat.append(np.tile(np.asarray(s.pose, dtype=float), (len(p), 1)))
        qs.append(q)
        pos.append(p)
        quat.append(o / np.linalg.norm(o, axis=1, keepdims=True))
    if not seg:
        return Program(np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros((0, 6)),
                       np.zeros((0, 3)), np.zeros((0, 4)))  # fmt: skip
    return Program(np.concatenate(seg), np.vstack(plat), np.vstack(qs), np.vstack(pos),
                   np.vstack(quat))  # fmt: skip


def fk_errors(program: Program, arm: Arm = Arm()) -> tuple[np.ndarray, np.ndarray]:
    """Each row's sensor pose by Pinocchio's FK of the platform + mount + UR5 + tool chain
    against the row's pose: position errors (N,) [m] and angle errors (N,) [rad]."""
    robot = _robot(arm.robot)
    t_row = pose_matrices(program.positions, program.quaternions)
    pos_err = np.empty(len(program))
    rot_fk = np.empty((len(program), 3, 3))
    for i in range(len(program)):
        t_base = robot.fk(program.q[i], "base_link")
        t_tool = robot.fk(program.q[i], "tool0")
        t = arm.T_mesh_base(program.platform[i]) @ np.linalg.solve(t_base, t_tool)
        t = t @ arm.T_tool0_sensor
        pos_err[i] = np.linalg.norm(t[:3, 3] - t_row[i, :3, 3])
        rot_fk[i] = t[:3, :3]
    ang = rotation_angle_between(rot_fk, t_row[:, :3, :3]) if len(program) else np.zeros(0)
    return pos_err, np.asarray(ang)


def write_program(path: str | Path, program: Program) -> Path:
    """Write the program CSV atomically (header :data:`HEADER`); returns the path."""
    with atomic_write(path, "w") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(HEADER)
        for row in program.rows():
            w.writerow([row[0], *(repr(float(v)) for v in row[1:])])
    return Path(path)


def read_program(path: str | Path) -> Program:
    """Read a program CSV written by :func:`write_program`.

    Raises:
        InputError: missing/empty file, a wrong header, or a malformed row (naming the
            file and line).
    """
    text = read_text(path)
    with parse_errors(path, "program CSV"):
        rows = list(csv.reader(io.StringIO(text)))
    if tuple(c.strip() for c in rows[0]) != HEADER:
        raise InputError(f"not a program CSV: the header must be {','.join(HEADER)}", path, 1)
    data = []
    for line, row in enumerate(rows[1:], start=2):
        if not row:
            continue
        if len(row) != len(HEADER):
            raise InputError(f"expected {len(HEADER)} columns, got {len(row)}", path, line)
        try:
            seg = int(row[0])
            vals = [float(v) for v in row[1:]]
        except ValueError:
            raise InputError("not a number in the row", path, line) from None
        if not all(map(math.isfinite, vals)):
            raise InputError("non-finite value in the row", path, line)
        data.append([seg, *vals])
    a = np.asarray(data, dtype=float).reshape(-1, len(HEADER))
    return Program(a[:, 0].astype(np.int64), a[:, 1:4], a[:, 4:10], a[:, 10:13], a[:, 13:17])

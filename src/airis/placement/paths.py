"""Cartesian tool paths made of lines, arcs and dwells, sampled into pose trajectories.

A :class:`CartesianPath` starts at a pose and chains segments: :class:`Line` (straight
move to a point), :class:`Arc` (rotation of the current point about an axis line) and
:class:`Dwell` (hold the pose). Lines and arcs may also turn the tool: the orientation
is slerped to ``orientation_to`` proportionally to arc length within the segment.

Timing (:meth:`CartesianPath.sample`): consecutive lines and arcs whose tangents meet
within ``TANGENT_TOL`` form a *run*. Each run is traversed rest to rest with a
:class:`RestToRestProfile` (cosine speed ramps, cruise at the requested speed), so the
tool stops at every corner and at every dwell. A zero-length line that only turns the
tool is timed with the same profile on the rotation angle.

Spec files (:func:`load_path_spec`) are YAML::

    name: A
    description: free text
    start: {position: [0.0, 0.3, 0.1], orientation: [1, 0, 0, 0]}  # xyzw
    segments:
      - line: {to: [0.1, 0.3, 0.1]}
      - arc: {center: [0.1, 0.25, 0.1], angle_deg: -180, axis: [0, 0, 1]}
      - line: {to: [0.0, 0.2, 0.1], orientation_to: [1, 0, 0, 0]}
      - dwell: {duration: 0.5}

``arc`` takes ``angle_deg`` [deg] or ``angle_rad`` [rad] (signed, right-hand rule about
``axis``, default ``[0, 0, 1]``).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from airis.core.checks import require_size
from airis.core.geometry import quat_angle_between, quat_slerp
from airis.core.io import read_text
from airis.core.trajectory import QUAT_NORM_TOL, PoseTrajectory
from airis.errors import InputError

__all__ = [
    "AXIS_NORM_TOL",
    "MIN_RADIUS",
    "TANGENT_TOL",
    "ZERO_LENGTH",
    "Arc",
    "CartesianPath",
    "Dwell",
    "Line",
    "RestToRestProfile",
    "Segment",
    "load_path_spec",
]

logger = logging.getLogger(__name__)

MAX_SAMPLES = 2_000_000  #: most samples a path may be sampled into (--dt bound)

#: Largest angle between tangents that still counts as a smooth joint [rad].
TANGENT_TOL = 1e-6
#: Lines shorter than this are pure orientation changes [m].
ZERO_LENGTH = 1e-12
#: Smallest accepted arc radius [m].
MIN_RADIUS = 1e-9
#: Largest accepted | |axis| - 1 | before an arc axis counts as non-unit [-].
AXIS_NORM_TOL = 1e-3
# smallest orientation change a zero-length line must make [rad]
_MIN_TURN = 1e-12


# --------------------------------------------------------------------------- profile


@dataclass(frozen=True)
class RestToRestProfile:
    """Smooth rest-to-rest motion over a distance: cosine ramps around a cruise.

    Ramp up ``v(t) = v_c/2 (1 - cos(pi t / T_r))`` for ``T_r``, cruise at ``v_c`` for
    ``T_c``, then the mirrored ramp down. Acceleration is continuous and zero at both
    ends; its peak is ``pi v_c / (2 T_r)``. Works for any unit (metres or radians).

    Attributes:
        distance: distance covered [m].
        peak_speed: cruise speed ``v_c`` [m/s].
        ramp_time: duration ``T_r`` of each ramp [s].
        cruise_time: duration ``T_c`` of the cruise [s].
    """

    distance: float
    peak_speed: float
    ramp_time: float
    cruise_time: float

    def __post_init__(self) -> None:
        for name in ("distance", "peak_speed", "ramp_time", "cruise_time"):
            value = float(getattr(self, name))
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"{name} must be finite and >= 0, got {value}")
            object.__setattr__(self, name, value)

    @classmethod
    def plan(cls, distance: float, speed: float, accel: float) -> RestToRestProfile:
        """The fastest profile with cruise speed <= ``speed`` and peak acceleration ``accel``.

        The ramp time is ``T_r = pi v_c / (2 accel)``. When the distance is too short to
        reach ``speed``, ``v_c`` is lowered so the two ramps exactly cover it.

        Args:
            distance: distance to cover [m], >= 0.
            speed: maximal speed [m/s], > 0.
            accel: peak acceleration [m/s^2], > 0.
        """
        if not (speed > 0.0 and accel > 0.0):
            raise ValueError(f"speed and accel must be > 0, got {speed}, {accel}")
        v = float(speed)
        ramp = math.pi * v / (2.0 * accel)
        if v * ramp <= distance:
            return cls(distance, v, ramp, (distance - v * ramp) / v)
        v = math.sqrt(2.0 * accel * distance / math.pi)
        return cls(distance, v, math.pi * v / (2.0 * accel), 0.0)

    @property
    def duration(self) -> float:
        """Total time ``2 T_r + T_c`` [s]."""
        return 2.0 * self.ramp_time + self.cruise_time

    def _phases(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        t = np.clip(np.asarray(t, dtype=float), 0.0, self.duration)
        return t, t <= self.ramp_time, t <= self.ramp_time + self.cruise_time

    def position(self, t: np.ndarray) -> np.ndarray:
        """Distance covered at times ``t`` [s] (clipped to the profile) [m]."""
        t, up, cruise = self._phases(t)
        v, tr = self.peak_speed, self.ramp_time
        if tr == 0.0:
            return np.zeros_like(t)

        def ramp(tau: np.ndarray) -> np.ndarray:
            return 0.5 * v * (tau - tr / math.pi * np.sin(math.pi * tau / tr))

        s = np.where(
            up,
            ramp(t),
            np.where(cruise, 0.5 * v * tr + v * (t - tr), self.distance - ramp(self.duration - t)),
        )
        return np.clip(s, 0.0, self.distance)

    def velocity(self, t: np.ndarray) -> np.ndarray:
        """Speed at times ``t`` [s] [m/s]."""
        t, up, cruise = self._phases(t)
        v, tr = self.peak_speed, self.ramp_time
        if tr == 0.0:
            return np.zeros_like(t)
        tau = np.where(up, t, self.duration - t)
        return np.where(up | ~cruise, 0.5 * v * (1.0 - np.cos(math.pi * tau / tr)), v)

    def acceleration(self, t: np.ndarray) -> np.ndarray:
        """Tangential acceleration at times ``t`` [s] [m/s^2]."""
        t, up, cruise = self._phases(t)
        v, tr = self.peak_speed, self.ramp_time
        if tr == 0.0:
            return np.zeros_like(t)
        peak = 0.5 * math.pi * v / tr
        a_up = peak * np.sin(math.pi * t / tr)
        a_down = -peak * np.sin(math.pi * (self.duration - t) / tr)
        return np.where(up, a_up, np.where(cruise, 0.0, a_down))


# --------------------------------------------------------------------------- segments


def _vec3(value: Any, name: str) -> np.ndarray:
    a = np.array(value, dtype=float)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be 3 finite numbers, got {value!r}")
    a.setflags(write=False)
    return a


def _unit(value: Any, name: str, size: int, tol: float) -> np.ndarray:
    a = np.array(value, dtype=float)
    if a.shape != (size,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be {size} finite numbers, got {value!r}")
    norm = float(np.linalg.norm(a))
    if abs(norm - 1.0) > tol:
        raise ValueError(f"{name} must have unit norm, got norm {norm:.6g}")
    a = a / norm
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Line:
    """Straight move from the current point to ``to``.

    Attributes:
        to: end point (3,) [m].
        orientation_to: end orientation (4,), xyzw; ``None`` holds the orientation.
    """

    to: np.ndarray
    orientation_to: np.ndarray | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "to", _vec3(self.to, "to"))
        if self.orientation_to is not None:
            q = _unit(self.orientation_to, "orientation_to", 4, QUAT_NORM_TOL)
            object.__setattr__(self, "orientation_to", q)


@dataclass(frozen=True, eq=False)
class Arc:
    """Circular arc: the current point rotated about the line through ``center`` along ``axis``.

    Attributes:
        center: a point on the rotation axis (3,) [m]; usually the circle centre.
        angle: signed swept angle [rad], right-hand rule about ``axis``; non-zero.
        axis: unit rotation axis (3,); normalised if within ``AXIS_NORM_TOL``.
        orientation_to: end orientation (4,), xyzw; ``None`` holds the orientation.
    """

    center: np.ndarray
    angle: float
    axis: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    orientation_to: np.ndarray | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _vec3(self.center, "center"))
        angle = float(self.angle)
        if not math.isfinite(angle) or angle == 0.0:
            raise ValueError(f"angle must be finite and non-zero, got {self.angle!r}")
        object.__setattr__(self, "angle", angle)
        object.__setattr__(self, "axis", _unit(self.axis, "axis", 3, AXIS_NORM_TOL))
        if self.orientation_to is not None:
            q = _unit(self.orientation_to, "orientation_to", 4, QUAT_NORM_TOL)
            object.__setattr__(self, "orientation_to", q)


@dataclass(frozen=True)
class Dwell:
    """Hold the current pose.

    Attributes:
        duration: hold time [s], >= 0 (zero still forces a stop).
    """

    duration: float

    def __post_init__(self) -> None:
        d = float(self.duration)
        if not (math.isfinite(d) and d >= 0.0):
            raise ValueError(f"duration must be finite and >= 0, got {self.duration!r}")
        object.__setattr__(self, "duration", d)


Segment = Line | Arc | Dwell

_KIND = {Line: "line", Arc: "arc", Dwell: "dwell"}


class _SegmentError(ValueError):
    """A segment that does not fit the path geometry (e.g. zero radius)."""

    def __init__(self, index: int, kind: str, message: str):
        self.index = index
        self.kind = kind
        self.message = message
        super().__init__(f"segments[{index}] ({kind}): {message}")


# --------------------------------------------------------------------------- geometry


def _tangent_angle(a: np.ndarray, b: np.ndarray) -> float:
    return math.atan2(float(np.linalg.norm(np.cross(a, b))), float(a @ b))


@dataclass(frozen=True, eq=False)
class _Primitive:
    """One line or arc of a run, with its orientation change."""

    index: int
    length: float
    q0: np.ndarray
    q1: np.ndarray
    turns: bool

    def orientations(self, u: np.ndarray) -> np.ndarray:
        if not self.turns:
            return np.broadcast_to(self.q0, (u.shape[0], 4)).copy()
        return quat_slerp(self.q0, self.q1, u)

    def points(self, u: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    @property
    def end(self) -> np.ndarray:
        return self.points(np.ones(1))[0]


@dataclass(frozen=True, eq=False)
class _LinePrim(_Primitive):
    p0: np.ndarray
    p1: np.ndarray

    def points(self, u: np.ndarray) -> np.ndarray:
        u = u[:, None]
        return (1.0 - u) * self.p0 + u * self.p1

    @property
    def tangent_start(self) -> np.ndarray:
        return (self.p1 - self.p0) / self.length

    @property
    def tangent_end(self) -> np.ndarray:
        return self.tangent_start


@dataclass(frozen=True, eq=False)
class _ArcPrim(_Primitive):
    circle_center: np.ndarray
    axis: np.ndarray
    radial: np.ndarray  # start point minus circle centre, perpendicular to axis [m]
    angle: float

    def points(self, u: np.ndarray) -> np.ndarray:
        th = (self.angle * u)[:, None]
        side = np.cross(self.axis, self.radial)
        return self.circle_center + np.cos(th) * self.radial + np.sin(th) * side

    def _tangent(self, th: float) -> np.ndarray:
        side = np.cross(self.axis, self.radial)
        d = -math.sin(th) * self.radial + math.cos(th) * side
        return math.copysign(1.0, self.angle) * d / np.linalg.norm(d)

    @property
    def tangent_start(self) -> np.ndarray:
        return self._tangent(0.0)

    @property
    def tangent_end(self) -> np.ndarray:
        return self._tangent(self.angle)


@dataclass(frozen=True, eq=False)
class _Run:
    prims: tuple[_LinePrim | _ArcPrim, ...]

    @property
    def length(self) -> float:
        return float(sum(p.length for p in self.prims))


@dataclass(frozen=True, eq=False)
class _Turn:
    index: int
    position: np.ndarray
    q0: np.ndarray
    q1: np.ndarray
    angle: float


@dataclass(frozen=True, eq=False)
class _Hold:
    position: np.ndarray
    q: np.ndarray
    duration: float


_Piece = _Run | _Turn | _Hold


def _aligned(q_to: np.ndarray | None, q: np.ndarray) -> np.ndarray:
    if q_to is None:
        return q
    return -q_to if float(q_to @ q) < 0.0 else q_to


def _build(
    position: np.ndarray, orientation: np.ndarray, segments: tuple[Segment, ...]
) -> tuple[list[_Piece], np.ndarray, np.ndarray]:
    """Split segments into runs, turns and holds; return them with the end pose."""
    pieces: list[_Piece] = []
    run: list[_LinePrim | _ArcPrim] = []
    pos, q = position, orientation

    def flush() -> None:
        if run:
            pieces.append(_Run(tuple(run)))
            run.clear()

    for i, seg in enumerate(segments):
        kind = _KIND[type(seg)]
        if isinstance(seg, Dwell):
            flush()
            pieces.append(_Hold(pos, q, seg.duration))
            continue
        q_to = _aligned(seg.orientation_to, q)
        turn = float(quat_angle_between(q, q_to))
        turns = turn > _MIN_TURN
        prim: _LinePrim | _ArcPrim
        if isinstance(seg, Line):
            length = float(np.linalg.norm(seg.to - pos))
            if length <= ZERO_LENGTH:
                if not turns:
                    raise _SegmentError(i, kind, "zero length and no orientation change")
                flush()
                pieces.append(_Turn(i, pos, q, q_to, turn))
                q = q_to
                continue
            prim = _LinePrim(i, length, q, q_to, turns, pos, seg.to)
        else:
            offset = pos - seg.center
            axial = float(offset @ seg.axis)
            radial = offset - axial * seg.axis
            radius = float(np.linalg.norm(radial))
            if radius < MIN_RADIUS:
                raise _SegmentError(
                    i, kind, f"zero radius: the start point {pos.tolist()} lies on the axis"
                )
            radial.setflags(write=False)
            prim = _ArcPrim(
                i,
                radius * abs(seg.angle),
                q,
                q_to,
                turns,
                seg.center + axial * seg.axis,
                seg.axis,
                radial,
                seg.angle,
            )
        if run and _tangent_angle(run[-1].tangent_end, prim.tangent_start) >= TANGENT_TOL:
            flush()
        run.append(prim)
        pos = seg.to if isinstance(prim, _LinePrim) else prim.end
        q = q_to
    flush()
    return pieces, pos, q


# --------------------------------------------------------------------------- path


def _positive(value: float, name: str, unit: str) -> float:
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise InputError(f"{name} must be a positive number [{unit}], got {value!r}")
    return v


@dataclass(frozen=True, eq=False)
class CartesianPath:
    """A tool path: a start pose followed by lines, arcs and dwells.

    Geometry is checked on construction (``ValueError`` for a zero-length line that
    does not turn the tool, or an arc whose start point lies on its axis).

    Attributes:
        start_position: start point (3,) [m].
        start_orientation: start orientation (4,), xyzw unit quaternion.
        segments: the segments, at least one.
        name: free label.
        description: free text.
    """

    start_position: np.ndarray
    start_orientation: np.ndarray
    segments: tuple[Segment, ...]
    name: str = ""
    description: str = ""
    _pieces: tuple[_Piece, ...] = field(init=False, repr=False)
    _end: tuple[np.ndarray, np.ndarray] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "start_position", _vec3(self.start_position, "start_position"))
        q = _unit(self.start_orientation, "start_orientation", 4, QUAT_NORM_TOL)
        object.__setattr__(self, "start_orientation", q)
        segments = tuple(self.segments)
        if not segments:
            raise ValueError("a path needs at least one segment")
        for seg in segments:
            if not isinstance(seg, Line | Arc | Dwell):
                raise TypeError(f"segments must be Line, Arc or Dwell, got {type(seg).__name__}")
        object.__setattr__(self, "segments", segments)
        pieces, end_pos, end_q = _build(self.start_position, q, segments)
        object.__setattr__(self, "_pieces", tuple(pieces))
        object.__setattr__(self, "_end", (end_pos, end_q))

    @property
    def length(self) -> float:
        """Total length of the lines and arcs [m]."""
        return float(sum(p.length for p in self._pieces if isinstance(p, _Run)))

    @property
    def end_position(self) -> np.ndarray:
        """Position after the last segment (3,) [m]."""
        return self._end[0]

    @property
    def end_orientation(self) -> np.ndarray:
        """Orientation after the last segment (4,), xyzw (sign may be flipped)."""
        return self._end[1]

    def sample(
        self,
        speed: float,
        dt: float = 0.01,
        accel: float = 1.0,
        angular_speed: float = 1.0,
        angular_accel: float = 1.0,
    ) -> PoseTrajectory:
        """Time the path and sample it on a uniform grid.

        Samples are at ``t = k dt`` from 0 up to the total duration ``T``, plus a final
        sample at exactly ``T`` (so the last step may be shorter). Positions lie on
        the lines and arcs; orientations are slerped along each segment. The angular
        rate during a move follows from the arc length and is not limited.

        Args:
            speed: cruise tool speed [m/s].
            dt: sample period [s].
            accel: peak tangential acceleration [m/s^2].
            angular_speed: peak angular speed for pure orientation changes [rad/s].
            angular_accel: peak angular acceleration for pure orientation changes
                [rad/s^2].

        Returns:
            The sampled trajectory, named like the path.

        Raises:
            InputError: a parameter is not a positive number, or the path takes no time.
        """
        speed = _positive(speed, "speed", "m/s")
        dt = _positive(dt, "dt", "s")
        accel = _positive(accel, "accel", "m/s^2")
        angular_speed = _positive(angular_speed, "angular_speed", "rad/s")
        angular_accel = _positive(angular_accel, "angular_accel", "rad/s^2")

        timed: list[tuple[_Piece, RestToRestProfile | None, float]] = []
        for piece in self._pieces:
            profile: RestToRestProfile | None = None
            if isinstance(piece, _Run):
                profile = RestToRestProfile.plan(piece.length, speed, accel)
                duration = profile.duration
            elif isinstance(piece, _Turn):
                profile = RestToRestProfile.plan(piece.angle, angular_speed, angular_accel)
                duration = profile.duration
            else:
                duration = piece.duration
            if duration > 0.0:
                timed.append((piece, profile, duration))
        if not timed:
            raise InputError(f"path {self.name!r} takes no time (only zero-length dwells)")

        durations = np.array([d for _, _, d in timed])
        ends = np.cumsum(durations)
        starts = np.concatenate([[0.0], ends[:-1]])
        total = float(ends[-1])
        require_size("dt", total / dt + 2, limit=MAX_SAMPLES, what="trajectory samples")
        t = np.arange(math.floor(total / dt) + 1) * dt
        t = np.append(t[t < total - 1e-9 * dt], total)

        which = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(timed) - 1)
        local = t - starts[which]
        local[-1] = durations[-1]
        positions = np.empty((t.size, 3))
        quats = np.empty((t.size, 4))
        for k, (piece, profile, _) in enumerate(timed):
            mask = which == k
            if not np.any(mask):
                continue
            positions[mask], quats[mask] = _evaluate(piece, profile, local[mask])
        logger.debug(
            "sampled path %r: %d samples over %.6g s, length %.6g m",
            self.name,
            t.size,
            total,
            self.length,
        )
        return PoseTrajectory(t, positions, quats, name=self.name)


def _evaluate(
    piece: _Piece, profile: RestToRestProfile | None, tl: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Poses of one piece at local times ``tl`` [s]."""
    m = tl.shape[0]
    if isinstance(piece, _Hold):
        return np.tile(piece.position, (m, 1)), np.tile(piece.q, (m, 1))
    assert profile is not None
    s = profile.position(tl)
    if isinstance(piece, _Turn):
        u = np.where(s >= piece.angle, 1.0, s / piece.angle)
        return np.tile(piece.position, (m, 1)), quat_slerp(piece.q0, piece.q1, u)
    lengths = np.array([p.length for p in piece.prims])
    begins = np.concatenate([[0.0], np.cumsum(lengths)[:-1]])
    j = np.clip(np.searchsorted(begins, s, side="right") - 1, 0, len(piece.prims) - 1)
    positions = np.empty((m, 3))
    quats = np.empty((m, 4))
    last = len(piece.prims) - 1
    for k, prim in enumerate(piece.prims):
        mask = j == k
        if not np.any(mask):
            continue
        u = np.clip((s[mask] - begins[k]) / prim.length, 0.0, 1.0)
        if k == last:
            u[s[mask] >= profile.distance] = 1.0
        positions[mask] = prim.points(u)
        quats[mask] = prim.orientations(u)
    return positions, quats


# --------------------------------------------------------------------------- spec files

_TOP_KEYS = ("name", "description", "start", "segments")
_START_KEYS = ("position", "orientation")
_SEGMENT_KEYS: dict[str, tuple[str, ...]] = {
    "line": ("to", "orientation_to"),
    "arc": ("center", "angle_deg", "angle_rad", "axis", "orientation_to"),
    "dwell": ("duration",),
}


def _is_number(x: Any) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool)


class _SpecReader:
    """Field parsing with errors that name the file, line and location."""

    def __init__(self, path: Path, text: str):
        self.path = path
        self.lines: dict[str, int] = {}
        self.segment_lines: list[int] = []
        try:
            root = yaml.compose(text, Loader=yaml.SafeLoader)
        except yaml.YAMLError:
            root = None
        if isinstance(root, yaml.MappingNode):
            for key, node in root.value:
                if isinstance(key, yaml.ScalarNode):
                    self.lines[str(key.value)] = key.start_mark.line + 1
                    if key.value == "segments" and isinstance(node, yaml.SequenceNode):
                        self.segment_lines = [n.start_mark.line + 1 for n in node.value]

    def fail(self, where: str, message: str, line: int | None = None) -> InputError:
        return InputError(f"{where}: {message}", self.path, line)

    def mapping(
        self, value: Any, where: str, allowed: tuple[str, ...], line: int | None
    ) -> dict[Any, Any]:
        if not isinstance(value, dict):
            raise self.fail(where, f"expected a mapping, got {value!r}", line)
        unknown = [str(k) for k in value if k not in allowed]
        if unknown:
            raise self.fail(
                where,
                f"unknown key {unknown[0]!r}; valid keys: {', '.join(allowed)}",
                line,
            )
        return value

    def number(self, value: Any, where: str, line: int | None) -> float:
        if not _is_number(value) or not math.isfinite(float(value)):
            raise self.fail(where, f"expected a finite number, got {value!r}", line)
        return float(value)

    def vector(self, value: Any, n: int, where: str, line: int | None) -> np.ndarray:
        if not isinstance(value, list):
            raise self.fail(where, f"expected a list of {n} numbers, got {value!r}", line)
        if len(value) != n:
            raise self.fail(where, f"expected {n} numbers, got {len(value)}", line)
        for x in value:
            if not _is_number(x) or not math.isfinite(float(x)):
                raise self.fail(where, f"expected finite numbers, got {x!r}", line)
        return np.array(value, dtype=float)

    def unit(self, value: Any, n: int, tol: float, where: str, line: int | None) -> np.ndarray:
        v = self.vector(value, n, where, line)
        norm = float(np.linalg.norm(v))
        if abs(norm - 1.0) > tol:
            raise self.fail(where, f"expected a unit vector, got norm {norm:.6g}", line)
        return v / norm


def load_path_spec(path: str | Path) -> CartesianPath:
    """Load a Cartesian path from a YAML spec file (format in the module docstring).

    Args:
        path: the spec file.

    Returns:
        The path; its name defaults to the file stem.

    Raises:
        InputError: the file is missing or malformed (naming the file, the line where
            known, and the segment index).
    """
    path = Path(path)
    text = read_text(path)
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        problem = getattr(exc, "problem", None) or "syntax error"
        raise InputError(
            f"invalid YAML: {problem}", path, None if mark is None else mark.line + 1
        ) from None
    spec = _SpecReader(path, text)
    top = spec.mapping(data, "spec", _TOP_KEYS, None)
    name = top.get("name", path.stem)
    if not isinstance(name, str):
        raise spec.fail("name", f"expected text, got {name!r}", spec.lines.get("name"))
    description = top.get("description", "")
    if not isinstance(description, str):
        raise spec.fail(
            "description", f"expected text, got {description!r}", spec.lines.get("description")
        )

    line = spec.lines.get("start")
    if "start" not in top:
        raise spec.fail("start", "missing (needs position and orientation)")
    start = spec.mapping(top["start"], "start", _START_KEYS, line)
    for key in _START_KEYS:
        if key not in start:
            raise spec.fail(f"start.{key}", "missing", line)
    position = spec.vector(start["position"], 3, "start.position", line)
    orientation = spec.unit(start["orientation"], 4, QUAT_NORM_TOL, "start.orientation", line)

    raw = top.get("segments")
    if not isinstance(raw, list) or not raw:
        raise spec.fail(
            "segments", f"expected a non-empty list, got {raw!r}", spec.lines.get("segments")
        )
    segments = [_parse_segment(spec, i, entry) for i, entry in enumerate(raw)]
    try:
        result = CartesianPath(position, orientation, tuple(segments), name, description)
    except _SegmentError as exc:
        line = spec.segment_lines[exc.index] if exc.index < len(spec.segment_lines) else None
        raise InputError(str(exc), path, line) from None
    logger.debug("loaded path %r from %s: %d segments", name, path, len(segments))
    return result


def _parse_segment(spec: _SpecReader, i: int, entry: Any) -> Segment:
    line = spec.segment_lines[i] if i < len(spec.segment_lines) else None
    valid = ", ".join(_SEGMENT_KEYS)
    if not isinstance(entry, dict) or len(entry) != 1:
        raise spec.fail(
            f"segments[{i}]", f"expected a mapping with one key ({valid}), got {entry!r}", line
        )
    ((kind, body),) = entry.items()
    if kind not in _SEGMENT_KEYS:
        raise spec.fail(f"segments[{i}]", f"unknown segment type {kind!r}; valid: {valid}", line)
    where = f"segments[{i}] ({kind})"
    body = spec.mapping(body, where, _SEGMENT_KEYS[kind], line)

    def required(key: str) -> Any:
        if key not in body:
            raise spec.fail(where, f"missing {key!r}", line)
        return body[key]

    def orientation_to() -> np.ndarray | None:
        if "orientation_to" not in body:
            return None
        return spec.unit(body["orientation_to"], 4, QUAT_NORM_TOL, f"{where} orientation_to", line)

    if kind == "dwell":
        duration = spec.number(required("duration"), f"{where} duration", line)
        if duration < 0.0:
            raise spec.fail(where, f"duration must be >= 0 [s], got {duration:g}", line)
        return Dwell(duration)
    if kind == "line":
        to = spec.vector(required("to"), 3, f"{where} to", line)
        return Line(to, orientation_to())
    center = spec.vector(required("center"), 3, f"{where} center", line)
    given = [k for k in ("angle_deg", "angle_rad") if k in body]
    if len(given) != 1:
        raise spec.fail(where, "needs exactly one of 'angle_deg' [deg] or 'angle_rad' [rad]", line)
    angle = spec.number(body[given[0]], f"{where} {given[0]}", line)
    if given[0] == "angle_deg":
        angle = math.radians(angle)
    if angle == 0.0:
        raise spec.fail(where, "angle must be non-zero", line)
    axis = spec.unit(body.get("axis", [0, 0, 1]), 3, AXIS_NORM_TOL, f"{where} axis", line)
    return Arc(center, angle, axis, orientation_to())

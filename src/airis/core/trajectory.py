"""Timed tool pose trajectories and the TUM trajectory file format.

A TUM file holds one pose per line, ``t tx ty tz qx qy qz qw``, whitespace
separated: time [s], position [m] and orientation as an xyzw unit quaternion.
Lines starting with ``#`` and blank lines are skipped.
"""

from __future__ import annotations

import contextlib
import logging
import math
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from airis.core.differentiation import derivative
from airis.core.geometry import pose_matrices
from airis.core.io import read_text
from airis.errors import InputError

__all__ = [
    "KITTI_COLUMNS",
    "QUAT_NORM_TOL",
    "TUM_COLUMNS",
    "PoseTrajectory",
    "read_kitti",
    "read_tum",
    "write_kitti",
    "write_times",
    "write_tum",
]

logger = logging.getLogger(__name__)

#: Column names of a TUM pose line.
TUM_COLUMNS: tuple[str, ...] = ("t", "tx", "ty", "tz", "qx", "qy", "qz", "qw")

#: Largest accepted | |q| - 1 | before a quaternion counts as non-unit [-].
QUAT_NORM_TOL = 1e-3

# quaternions closer than this to unit norm are kept bit-for-bit (so that
# normalisation is idempotent and TUM round trips are exact)
_NORM_KEEP = 8.0 * np.finfo(float).eps


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float, copy=True)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class PoseTrajectory:
    """A timed sequence of tool poses ``T_world_tool``.

    Arrays are copied and made read-only. Quaternions within ``QUAT_NORM_TOL`` of
    unit norm are normalised; others raise ``ValueError``.

    Attributes:
        t: sample times (N,) [s], strictly increasing, N >= 1.
        positions: tool positions in the world frame (N, 3) [m].
        quaternions: tool orientations (N, 4), xyzw unit quaternions.
        name: free label, e.g. the source file name.
    """

    t: np.ndarray
    positions: np.ndarray
    quaternions: np.ndarray
    name: str = ""

    def __post_init__(self) -> None:
        t = np.asarray(self.t, dtype=float)
        p = np.asarray(self.positions, dtype=float)
        q = np.asarray(self.quaternions, dtype=float)
        if t.ndim != 1 or t.size < 1:
            raise ValueError(f"t must have shape (N,) with N >= 1, got {t.shape}")
        n = t.shape[0]
        if p.shape != (n, 3):
            raise ValueError(f"positions must have shape ({n}, 3), got {p.shape}")
        if q.shape != (n, 4):
            raise ValueError(f"quaternions must have shape ({n}, 4), got {q.shape}")
        for label, a in (("t", t), ("positions", p), ("quaternions", q)):
            if not np.all(np.isfinite(a)):
                raise ValueError(f"{label} must be finite")
        if not np.all(np.diff(t) > 0.0):
            raise ValueError("t must be strictly increasing")
        norm = np.linalg.norm(q, axis=1)
        if np.any(np.abs(norm - 1.0) > QUAT_NORM_TOL):
            worst = norm[np.argmax(np.abs(norm - 1.0))]
            raise ValueError(f"quaternions must have unit norm, found norm {worst:.6g}")
        rescale = np.abs(norm - 1.0) > _NORM_KEEP
        if np.any(rescale):
            q = q.copy()
            q[rescale] /= norm[rescale, None]
        object.__setattr__(self, "t", _readonly(t))
        object.__setattr__(self, "positions", _readonly(p))
        object.__setattr__(self, "quaternions", _readonly(q))
        object.__setattr__(self, "name", str(self.name))

    @property
    def n(self) -> int:
        """Number of samples."""
        return int(self.t.shape[0])

    @property
    def duration(self) -> float:
        """Time from first to last sample [s]."""
        return float(self.t[-1] - self.t[0])

    @property
    def path_length(self) -> float:
        """Length of the polyline through the sampled positions [m]."""
        return float(np.sum(np.linalg.norm(np.diff(self.positions, axis=0), axis=1)))

    def matrices(self) -> np.ndarray:
        """Poses as homogeneous transforms ``T_world_tool`` (N, 4, 4)."""
        return pose_matrices(self.positions, self.quaternions)

    def translated(self, offset: np.ndarray) -> PoseTrajectory:
        """The same trajectory shifted by ``offset`` (3,) [m] in the world frame."""
        offset = np.asarray(offset, dtype=float)
        if offset.shape != (3,):
            raise ValueError(f"offset must have shape (3,), got {offset.shape}")
        return PoseTrajectory(self.t, self.positions + offset, self.quaternions, self.name)

    def tool_speed(self) -> np.ndarray:
        """Linear tool speed per sample (N,) [m/s].

        The norm of the position derivative by :func:`airis.core.differentiation.derivative`.
        """
        return np.linalg.norm(derivative(self.t, self.positions), axis=1)


def read_tum(path: str | Path, name: str | None = None) -> PoseTrajectory:
    """Read a TUM trajectory file.

    Args:
        path: the file.
        name: trajectory name; defaults to the file name.

    Returns:
        The trajectory (at least 2 poses).

    Raises:
        InputError: the file is missing or malformed (naming the file and 1-based line).
    """
    path = Path(path)
    text = read_text(path, allow_empty=True)
    rows: list[list[float]] = []
    prev_t = -math.inf
    for lineno, raw in enumerate(text.split("\n"), start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        fields = line.split()
        if len(fields) != len(TUM_COLUMNS):
            raise InputError(
                f"expected {len(TUM_COLUMNS)} columns ({' '.join(TUM_COLUMNS)}), got {len(fields)}",
                path,
                lineno,
            )
        values: list[float] = []
        for column, field in zip(TUM_COLUMNS, fields, strict=True):
            try:
                value = float(field)
            except ValueError:
                raise InputError(
                    f"non-numeric value {field!r} in column {column}", path, lineno
                ) from None
            if not math.isfinite(value):
                raise InputError(f"non-finite value {field!r} in column {column}", path, lineno)
            values.append(value)
        if not values[0] > prev_t:
            raise InputError(
                f"time {values[0]!r} is not greater than the previous time {prev_t!r}",
                path,
                lineno,
            )
        norm = math.sqrt(sum(v * v for v in values[4:]))
        if abs(norm - 1.0) > QUAT_NORM_TOL:
            raise InputError(
                f"quaternion is not unit: norm {norm:.6g} (tolerance {QUAT_NORM_TOL:g})",
                path,
                lineno,
            )
        prev_t = values[0]
        rows.append(values)
    if len(rows) < 2:
        raise InputError(f"expected at least 2 poses, got {len(rows)}", path)
    data = np.array(rows, dtype=float)
    logger.debug("read %d poses from %s", len(rows), path)
    return PoseTrajectory(
        data[:, 0], data[:, 1:4], data[:, 4:8], name=path.name if name is None else name
    )


def write_tum(traj: PoseTrajectory, path: str | Path) -> None:
    """Write a trajectory as a TUM file, atomically and with round-trip precision.

    The text goes to a temporary file in the target folder that then replaces
    ``path``, so a failure never leaves a partial file. Floats are written as their
    shortest round-trip representation, so :func:`read_tum` gives back the same values.

    Args:
        traj: the trajectory.
        path: the output file; its folder must exist.

    Raises:
        InputError: the folder of ``path`` does not exist.
    """
    path = Path(path)
    folder = path.parent
    if not folder.is_dir():
        raise InputError("folder does not exist", folder)
    label = " ".join(traj.name.split())
    lines = [f"# {label}\n" if label else "", f"# {' '.join(TUM_COLUMNS)}\n"]
    data = np.column_stack([traj.t, traj.positions, traj.quaternions])
    lines.extend(" ".join(repr(v) for v in row) + "\n" for row in data.tolist())
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as fh:
            fh.writelines(lines)
            fh.flush()
            os.fsync(fh.fileno())
        mode = path.stat().st_mode & 0o777 if path.exists() else 0o644
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    logger.debug("wrote %d poses to %s", traj.n, path)


# --- KITTI odometry format (appended for issue 11) -------------------------------------

#: Numbers per KITTI pose line: the row-major 3x4 matrix ``[R | t]`` of ``T_world_L1``.
KITTI_COLUMNS = 12


def write_kitti(traj: PoseTrajectory, path: str | Path) -> Path:
    """Write a trajectory as a KITTI odometry pose file, atomically.

    One line per pose: the 12 numbers of the row-major 3x4 matrix ``[R | t]`` of
    ``T_world_tool`` (round-trip precision). The stamps go to a separate
    ``times.txt`` (:func:`write_times`).

    Returns:
        ``path``.
    """
    from airis.core.results import atomic_write

    rows = traj.matrices()[:, :3, :].reshape(traj.n, KITTI_COLUMNS)
    with atomic_write(path) as fh:
        fh.writelines(" ".join(repr(v) for v in row) + "\n" for row in rows.tolist())
    return Path(path)


def write_times(traj: PoseTrajectory, path: str | Path) -> Path:
    """Write the stamps of a trajectory as a KITTI ``times.txt`` (one per line), atomically."""
    from airis.core.results import atomic_write

    with atomic_write(path) as fh:
        fh.writelines(f"{t!r}\n" for t in traj.t.tolist())
    return Path(path)


def read_kitti(
    path: str | Path, times: str | Path | None = None, name: str | None = None
) -> PoseTrajectory:
    """Read a KITTI odometry pose file (and optionally its ``times.txt``).

    Args:
        path: the pose file, 12 numbers per line.
        times: the stamps file; without it pose ``k`` gets stamp ``k`` [s].
        name: trajectory name; defaults to the file name.

    Raises:
        InputError: malformed lines (naming the file and line), a rotation that is not
            orthonormal, or a stamp count that differs from the pose count.
    """
    from airis.core.geometry import matrix_to_quat

    path = Path(path)
    text = read_text(path)
    rows: list[list[float]] = []
    for lineno, raw in enumerate(text.split("\n"), start=1):
        fields = raw.split()
        if not fields:
            continue
        if len(fields) != KITTI_COLUMNS:
            raise InputError(
                f"expected {KITTI_COLUMNS} numbers per line, got {len(fields)}", path, lineno
            )
        try:
            values = [float(f) for f in fields]
        except ValueError:
            raise InputError("non-numeric value", path, lineno) from None
        if not all(math.isfinite(v) for v in values):
            raise InputError("non-finite value", path, lineno)
        R = np.array(values).reshape(3, 4)[:, :3]
        if np.abs(R @ R.T - np.eye(3)).max() > 1e-4 or np.linalg.det(R) < 0.0:
            raise InputError("rotation part is not orthonormal", path, lineno)
        rows.append(values)
    mats = np.array(rows).reshape(-1, 3, 4)
    if times is None:
        t = np.arange(mats.shape[0], dtype=float)
    else:
        times = Path(times)
        try:
            t = np.array(read_text(times).split(), dtype=float)
        except ValueError:
            raise InputError("non-numeric stamp", times) from None
        if t.size != mats.shape[0]:
            raise InputError(f"{t.size} stamps for {mats.shape[0]} poses in {path.name}", times)
        if not np.all(np.diff(t) > 0.0):
            raise InputError("stamps are not strictly increasing", times)
    return PoseTrajectory(
        t, mats[:, :, 3], matrix_to_quat(mats[:, :, :3]), name=path.name if name is None else name
    )

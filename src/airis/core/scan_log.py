"""The planar scan log of issue 14 (item 5) for paper 03 (Ribeiro et al., CHARMIE, Sec. 2.4:
the robot localises itself with AMCL from its Hokuyo URG-04LX and wheel odometry): one CSV
row per scan with the odometry pose at the scan's time.

Format (paper 03 prints none; ERRATA 03 has no entry; the layout is issue 14's):

* the header is exactly ``t,odom_x,odom_y,odom_yaw,r_0,r_1,…,r_{N-1}`` (N >= 2 beams, no
  spaces);
* ``t`` [s] strictly increasing; ``odom_x``, ``odom_y`` [m], ``odom_yaw`` [rad]: the
  odometry pose in the odom frame, all finite;
* ``r_k`` [m]: the range of beam k, the N beams evenly from −fov/2 to +fov/2
  counter-clockwise (``np.linspace``, both ends included; ``fov`` 240° by default, the
  URG-04LX's; :class:`airis.core.lidar2d.LidarModel` lays its beams the same way);
* a range that is non-finite (``inf``, ``nan``) or outside [``range_min``, ``range_max``]
  (0.02, 5.6 m) is no return and reads back as ``np.inf``.

Blank lines are skipped. Any other deviation is one :class:`~airis.errors.InputError`
naming the file and the line: a missing or unknown header, a ragged row, a non-numeric
value, a non-finite time or pose, a time that does not increase.

Example:
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "scans.csv"
    >>> _ = write_scan_log(p, [0.0, 0.1], [[0, 0, 0], [0.04, 0, 0]], [[1.0, 9.0], [1.5, 0.5]])
    >>> log = read_scan_log(p)
    >>> log.ranges.tolist(), [round(math.degrees(a)) for a in log.angles]
    ([[1.0, inf], [1.5, 0.5]], [-120, 120])
"""

from __future__ import annotations

import logging
import math
from pathlib import Path
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from airis.core.checks import require_finite
from airis.core.io import read_text
from airis.core.results import atomic_write
from airis.errors import InputError

__all__ = [
    "DEFAULT_FOV",
    "HEADER_PREFIX",
    "RANGE_MAX",
    "RANGE_MIN",
    "ScanLog",
    "beam_angles",
    "clean_ranges",
    "read_scan_log",
    "write_scan_log",
]

logger = logging.getLogger(__name__)

#: the first four header columns
HEADER_PREFIX: tuple[str, ...] = ("t", "odom_x", "odom_y", "odom_yaw")
#: the URG-04LX's field of view, the default ``fov`` [rad]
DEFAULT_FOV: float = math.radians(240.0)
#: the URG-04LX's range limits [m]
RANGE_MIN: float = 0.02
RANGE_MAX: float = 5.6


class ScanLog(NamedTuple):
    """Scans with their odometry poses.

    Attributes:
        t: (T,) scan times [s], strictly increasing.
        odom: (T, 3) odometry poses (x, y, yaw) in the odom frame [m, m, rad].
        ranges: (T, N) ranges [m]; ``np.inf`` where there is no return.
        angles: (N,) beam bearings in the laser frame [rad], increasing.
    """

    t: np.ndarray
    odom: np.ndarray
    ranges: np.ndarray
    angles: np.ndarray


def beam_angles(n: int, fov: float = DEFAULT_FOV) -> np.ndarray:
    """The N bearings evenly from −fov/2 to +fov/2 counter-clockwise [rad]."""
    fov = require_finite("lidar_fov", fov, lo=0.0, hi=2.0 * math.pi, lo_open=True)
    return np.linspace(-0.5 * fov, 0.5 * fov, int(n))


def clean_ranges(
    ranges: ArrayLike, range_min: float = RANGE_MIN, range_max: float = RANGE_MAX
) -> np.ndarray:
    """``ranges`` [m] as float64 with every no return (non-finite or outside
    [range_min, range_max]) set to ``np.inf``."""
    r = np.array(ranges, dtype=float, copy=True)
    with np.errstate(invalid="ignore"):
        bad = ~np.isfinite(r) | (r < range_min) | (r > range_max)
    r[bad] = np.inf
    return r


def _header(n: int) -> str:
    return ",".join(HEADER_PREFIX + tuple(f"r_{k}" for k in range(n)))


def read_scan_log(
    path: str | Path,
    *,
    fov: float = DEFAULT_FOV,
    range_min: float = RANGE_MIN,
    range_max: float = RANGE_MAX,
) -> ScanLog:
    """Read a scan-log CSV (module docstring).

    Args:
        path: the CSV file.
        fov: the field of view the N beams span [rad] (``--lidar-fov``; default 240°).
        range_min: shorter ranges are no returns [m].
        range_max: longer ranges are no returns [m].

    Returns:
        The :class:`ScanLog`.

    Raises:
        InputError: one line naming the file (and line): unreadable or empty file, missing
            or unknown header, no rows, a ragged row, a non-numeric value, a non-finite
            time or odometry value, a time that does not increase.
    """
    path = Path(path)
    require_finite("range_max", range_max, lo=0.0, lo_open=True)
    require_finite("range_min", range_min, lo=0.0, hi=range_max, hi_open=True)
    angles = None
    text = read_text(path)
    lines = text.splitlines()
    head_no = next((i for i, s in enumerate(lines) if s.strip()), None)
    head = lines[head_no].strip() if head_no is not None else ""
    cols = head.split(",")
    n = len(cols) - len(HEADER_PREFIX)
    if n < 2 or head != _header(n):
        shown = head if len(head) <= 60 else head[:57] + "..."
        raise InputError(
            f"expected the header t,odom_x,odom_y,odom_yaw,r_0,...,r_{{N-1}} (N >= 2), "
            f"got {shown!r}",
            path,
            1 if head_no is None else head_no + 1,
        )
    angles = beam_angles(n, fov)
    width = len(cols)
    rows: list[list[float]] = []
    line_nos: list[int] = []
    for i in range(head_no + 1, len(lines)):
        s = lines[i].strip()
        if not s:
            continue
        parts = s.split(",")
        if len(parts) != width:
            raise InputError(
                f"ragged row: {len(parts)} values, the header has {width}", path, i + 1
            )
        try:
            vals = [float(v) for v in parts]
        except ValueError:
            bad = next(k for k, v in enumerate(parts) if not _is_float(v))
            raise InputError(
                f"non-numeric value {parts[bad].strip()[:20]!r} in column {cols[bad]}", path, i + 1
            ) from None
        for k in range(4):
            if not math.isfinite(vals[k]):
                raise InputError(f"{cols[k]} must be finite, got {parts[k].strip()}", path, i + 1)
        if rows and not vals[0] > rows[-1][0]:
            raise InputError(
                f"time {vals[0]:g} s does not increase (previous row {rows[-1][0]:g} s)",
                path,
                i + 1,
            )
        rows.append(vals)
        line_nos.append(i + 1)
    if not rows:
        raise InputError("no scan rows after the header", path, head_no + 1)
    a = np.array(rows, dtype=float)
    log = ScanLog(
        np.ascontiguousarray(a[:, 0]),
        np.ascontiguousarray(a[:, 1:4]),
        np.ascontiguousarray(clean_ranges(a[:, 4:], range_min, range_max)),
        angles,
    )
    logger.debug("read %d scans of %d beams from %s", len(rows), n, path)
    return log


def _is_float(v: str) -> bool:
    try:
        float(v)
    except ValueError:
        return False
    return True


def write_scan_log(path: str | Path, t: ArrayLike, odom: ArrayLike, ranges: ArrayLike) -> Path:
    """Write a scan-log CSV atomically (``np.inf`` ranges are written as ``inf``).

    Args:
        path: the CSV file (replaced on success only).
        t: (T,) strictly increasing times [s].
        odom: (T, 3) odometry poses [m, m, rad].
        ranges: (T, N) ranges [m], N >= 2.

    Returns:
        ``path``. Values are written with 17 significant digits (exact round trip).
    """
    t = np.asarray(t, float).reshape(-1)
    odom = np.asarray(odom, float)
    ranges = np.asarray(ranges, float)
    if odom.shape != (t.size, 3) or ranges.ndim != 2 or ranges.shape[0] != t.size:
        raise ValueError(f"shapes differ: t {t.shape}, odom {odom.shape}, ranges {ranges.shape}")
    if ranges.shape[1] < 2:
        raise ValueError("a scan log needs at least 2 beams")
    if not (np.isfinite(t).all() and np.isfinite(odom).all()) or np.any(np.diff(t) <= 0):
        raise ValueError("t must be finite and strictly increasing and odom finite")
    path = Path(path)
    with atomic_write(path) as fh:
        fh.write(_header(ranges.shape[1]) + "\n")
        for k in range(t.size):
            vals = np.concatenate(([t[k]], odom[k], ranges[k]))
            fh.write(",".join(repr(float(v)) for v in vals) + "\n")
    return path

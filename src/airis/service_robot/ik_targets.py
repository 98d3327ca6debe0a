"""IK targets for ``airis service-robot ik``: the target CSV and its solutions.

Paper 03 (Ribeiro et al., CHARMIE), Sec. 2.1.3, Table 1's arm
(:class:`~airis.service_robot.arm.Arm`); issue 14's CLI: ``--targets FILE.csv`` with a
header ``x,y,z`` or ``x,y,z,ax,ay,az`` (the columns in any order, no others), one target a
row: the DH frame-5 origin in DH frame 0 [m] and optionally the forearm axis direction
``z_5`` (any non-zero length; normalised here). Blank lines are skipped. Every error is one
line naming the file and the 1-based line: a bad header, a ragged row, a non-numeric or
non-finite value, a zero-length axis.

Each target is solved by :meth:`Arm.ik` (with its axis when given); target ``i`` (0-based)
uses IK seed ``seed + i``, so the answers do not depend on how the targets are split among
workers (:func:`solve_job` is top-level and picklable for ``airis.core.executor``).

Example:
    >>> import numpy as np
    >>> from airis.service_robot.arm import Arm
    >>> arm = Arm()
    >>> t = IKTarget(tuple(arm.position(np.zeros(5))))
    >>> s = solve_targets(arm, [t])[0]
    >>> s.reachable, s.position_error_m < 1e-9, len(s.q)
    (True, True, 5)
"""

from __future__ import annotations

import csv
import io
import logging
import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

from airis.core.checks import require_finite_vector, require_seed
from airis.core.io import read_text
from airis.errors import InputError
from airis.service_robot.arm import Arm

logger = logging.getLogger(__name__)

__all__ = [
    "AXIS_COLUMNS",
    "POSITION_COLUMNS",
    "IKTarget",
    "Solution",
    "SolveJob",
    "read_targets",
    "solve_job",
    "solve_targets",
]

#: position columns [m]
POSITION_COLUMNS = ("x", "y", "z")
#: optional forearm-axis columns (direction of z_5, unit-free)
AXIS_COLUMNS = ("ax", "ay", "az")


@dataclass(frozen=True)
class IKTarget:
    """One IK target in DH frame 0.

    Attributes:
        position: DH frame-5 origin (x, y, z) [m].
        axis: unit direction of ``z_5`` (normalised here), or None (position only).

    Raises:
        InputError: a non-finite value or a zero-length axis.
    """

    position: tuple[float, float, float]
    axis: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", require_finite_vector("target", self.position, size=3))
        if self.axis is not None:
            a = require_finite_vector("axis", self.axis, size=3)
            norm = math.sqrt(sum(v * v for v in a))
            if norm < 1e-12:
                raise InputError("must be a non-zero vector", param="axis")
            object.__setattr__(self, "axis", tuple(v / norm for v in a))


class Solution(NamedTuple):
    """One target's answer (JSON-ready: floats and lists).

    Attributes:
        target: the target position (x, y, z) in DH frame 0 [m].
        reachable: the target (and its axis, if given) was met within the arm's tolerances.
        q: joint variables (5,) [rad] (the best found if unreachable).
        position_error_m: distance from the DH frame-5 origin to the target [m].
    """

    target: tuple[float, float, float]
    reachable: bool
    q: tuple[float, ...]
    position_error_m: float


def read_targets(path: str | Path) -> list[IKTarget]:
    """The targets of a CSV file (module docstring).

    Args:
        path: the CSV file.

    Returns:
        The targets, in file order.

    Raises:
        InputError: the file is unreadable or malformed (names the file and line).
    """
    path = Path(path)
    rows = list(csv.reader(io.StringIO(read_text(path))))
    rows = [(i + 1, r) for i, r in enumerate(rows) if any(c.strip() for c in r)]
    if not rows:
        raise InputError("no header row; expected x,y,z or x,y,z,ax,ay,az", path)
    head_line, head = rows[0]
    names = [h.strip().lower() for h in head]
    with_axis = set(names) == set(POSITION_COLUMNS + AXIS_COLUMNS)
    if len(set(names)) != len(names) or not (with_axis or set(names) == set(POSITION_COLUMNS)):
        raise InputError(
            f"bad header '{','.join(names)}'; expected x,y,z or x,y,z,ax,ay,az", path, head_line
        )
    col = {c: names.index(c) for c in names}
    out: list[IKTarget] = []
    for line, r in rows[1:]:
        if len(r) != len(names):
            raise InputError(f"{len(r)} values, expected {len(names)}", path, line)
        try:
            v = {c: float(r[col[c]]) for c in names}
        except ValueError:
            raise InputError("every value must be a number", path, line) from None
        if not all(math.isfinite(x) for x in v.values()):
            raise InputError("every value must be finite", path, line)
        axis = tuple(v[c] for c in AXIS_COLUMNS) if with_axis else None
        if axis is not None and math.sqrt(sum(a * a for a in axis)) < 1e-12:
            raise InputError("the axis ax,ay,az is the zero vector", path, line)
        out.append(IKTarget(tuple(v[c] for c in POSITION_COLUMNS), axis))
    if not out:
        raise InputError("no target rows", path)
    logger.debug("%s: %d targets%s", path, len(out), " with axes" if with_axis else "")
    return out


@dataclass(frozen=True)
class SolveJob:
    """One target to solve (picklable, for an executor's ``map``).

    Attributes:
        arm: the :class:`~airis.service_robot.arm.Arm`.
        target: the :class:`IKTarget`.
        seed: the IK's seed.
    """

    arm: Arm
    target: IKTarget
    seed: int = 0


def solve_job(job: SolveJob) -> Solution:
    """Solve one :class:`SolveJob` with :meth:`Arm.ik`."""
    res = job.arm.ik(job.target.position, job.target.axis, seed=job.seed)
    return Solution(
        tuple(float(v) for v in job.target.position),
        bool(res.reachable),
        tuple(float(v) for v in res.q),
        float(res.position_error),
    )


def solve_targets(
    arm: Arm,
    targets: Iterable[IKTarget],
    *,
    seed: int = 0,
    map_fn: Callable[[Callable[[SolveJob], Solution], Sequence[SolveJob]], Iterable[Solution]]
    | None = None,
) -> list[Solution]:
    """Solve every target (module docstring); target ``i`` uses IK seed ``seed + i``.

    Args:
        arm: the arm.
        targets: the targets.
        seed: base seed.
        map_fn: a ``map(fn, items)`` (e.g. an executor's); the builtin ``map`` when None.

    Returns:
        One :class:`Solution` per target, in order.
    """
    require_seed(seed)
    jobs = [SolveJob(arm, t, seed + i) for i, t in enumerate(targets)]
    out = list((map_fn or map)(solve_job, jobs))
    logger.info("ik: %d of %d targets reachable", sum(s.reachable for s in out), len(out))
    return out

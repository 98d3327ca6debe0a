"""Every parameter of a placement run (paper 12), checked before any work.

The paper fixes the UR3, its Table 1 ratings, the 3-D grid with s = 0.03 m and the
ten runs A1 ... E2; everything it leaves unstated is a named field here (see the
package docstring for the choices and ERRATA 12).

Example:
    >>> Options(trajectory="B2", step=0.09).search
    'grid'
    >>> Options(seed=-1)
    Traceback (most recent call last):
    ...
    airis.errors.InputError: seed: must be >= 0, got -1
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from airis.core.checks import (
    require_choice,
    require_finite,
    require_finite_vector,
    require_int,
    require_seed,
    require_size,
)
from airis.errors import InputError

ROBOTS = ("ur3", "ur5", "ur10")
SEARCHES = ("grid", "cmaes")
VELOCITY_LIMITS = ("ratings", "urdf")
RUN_PATTERN = re.compile(r"[A-E][12]")

MAX_GRID_POINTS = 5_000_000  #: lattice points a grid (or a --region) may hold
MAX_STEP = 1.0  #: largest grid spacing [m] (a UR3 reaches about 0.5 m)
MAX_SPEED = 10.0  #: largest tool speed of a path YAML [m/s]
MAX_DT = 1.0  #: largest sampling step [s]
MAX_ACCEL = 100.0  #: largest peak tool acceleration [m/s²]
MAX_BUDGET = 1_000_000  #: largest CMA-ES evaluation budget
CMAES_POPSIZE = 8  #: CMA-ES population per generation


def trajectory_kind(spec: str) -> Literal["run", "tum", "yaml"]:
    """What ``--trajectory`` names: a shipped run, a TUM file or a path YAML."""
    p = Path(spec)
    if p.suffix.lower() in (".yaml", ".yml"):
        return "yaml"
    if p.suffix or p.exists():
        return "tum"
    return "run"


def grid_size(lo: tuple[float, ...], hi: tuple[float, ...], step: float) -> float:
    """The number of lattice points k·step inside the box [lo, hi] (a float: may be huge)."""
    n = 1.0
    for a, b in zip(lo, hi, strict=True):
        if b - a < 1e-12:
            continue
        n *= max(0.0, math.floor(b / step + 1e-9) - math.ceil(a / step - 1e-9) + 1)
    return n


@dataclass(frozen=True)
class Options:
    """One placement run.

    Attributes:
        robot: ``ur3`` (the paper), ``ur5`` or ``ur10`` (example-robot-data URDFs).
        trajectory: a run ``A1`` ... ``E2``, a TUM file (t tx ty tz qx qy qz qw) or a
            path YAML (lines, arcs, dwells).
        cell: cell YAML with the obstacles (None: the paper's table, top at z = 0).
        step: grid spacing s [m] (the paper: 0.03).
        search: ``grid`` (the paper's exhaustive grid) or ``cmaes`` (the Discussion's
            suggestion of a global optimizer).
        region: base positions searched, (xmin, xmax, ymin, ymax, zmin, zmax) [m]; None:
            every lattice point within reach of the whole path.
        budget: CMA-ES evaluation budget (seeding included).
        seed: CMA-ES seed.
        velocity_limits: ``ratings`` checks |q̇| against Table 1's ω_m, ``urdf`` against
            the URDF's limits.
        speed: tool speed of a path YAML [m/s] (None: 0.1); runs and TUM files fix it.
        dt: sampling step of runs and path YAMLs [s] (None: 0.01).
        accel: peak tangential tool acceleration of runs and path YAMLs [m/s²]
            (None: 1.0).
        continuity_factor: a branch step larger than this × ω_lim × Δt is a
            discontinuity (it passes a singularity).
        self_collision: also check link-link collisions.
        gravity: magnitude of gravity along −z of the base [m/s²].
        collision_resolution: largest joint motion between two collision checks [rad].
    """

    robot: str = "ur3"
    trajectory: str = "A1"
    cell: Path | None = None
    step: float = 0.03
    search: str = "grid"
    region: tuple[float, ...] | None = None
    budget: int = 300
    seed: int = 0
    velocity_limits: str = "ratings"
    speed: float | None = None
    dt: float | None = None
    accel: float | None = None
    continuity_factor: float = 2.0
    self_collision: bool = True
    gravity: float = 9.81
    collision_resolution: float = 0.01

    def __post_init__(self) -> None:
        require_choice("robot", self.robot, ROBOTS)
        require_choice("search", self.search, SEARCHES)
        require_choice("velocity_limits", self.velocity_limits, VELOCITY_LIMITS)
        require_finite("step", self.step, lo=0.0, lo_open=True, hi=MAX_STEP)
        # the grid ignores the budget; CMA-ES needs at least two generations
        lo = 2 * CMAES_POPSIZE if self.search == "cmaes" else 1
        require_int("budget", self.budget, lo=lo, hi=MAX_BUDGET)
        require_seed(self.seed)
        for name, hi in (("speed", MAX_SPEED), ("dt", MAX_DT), ("accel", MAX_ACCEL)):
            value = getattr(self, name)
            if value is not None:
                require_finite(name, value, lo=0.0, lo_open=True, hi=hi)
        require_finite("continuity_factor", self.continuity_factor, lo=1.0, lo_open=True)
        require_finite("gravity", self.gravity, lo=0.0)
        require_finite("collision_resolution", self.collision_resolution, lo=0.0)
        if self.cell is not None:
            object.__setattr__(self, "cell", Path(self.cell))
        if self.region is not None:
            self._check_region()
        self._check_trajectory()

    def _check_region(self) -> None:
        r = require_finite_vector("region", self.region, size=6)  # type: ignore[arg-type]
        object.__setattr__(self, "region", r)
        lo, hi = r[0::2], r[1::2]
        if any(b < a for a, b in zip(lo, hi, strict=True)):
            raise InputError(
                "needs xmin,xmax,ymin,ymax,zmin,zmax with min <= max, got "
                + ",".join(f"{v:g}" for v in r),
                param="region",
            )
        require_size("region", grid_size(lo, hi, self.step), limit=MAX_GRID_POINTS,
                     what="grid points (use a larger --step or a smaller --region)")  # fmt: skip

    def _check_trajectory(self) -> None:
        kind = self.kind
        if kind == "run" and not RUN_PATTERN.fullmatch(self.trajectory.upper()):
            raise InputError(
                f"unknown run {self.trajectory!r}; choose one of A1, A2, ..., E2 "
                "(A-E, 1: 0.1 m/s, 2: 0.2 m/s) or a .tum or .yaml file",
                param="trajectory",
            )
        if self.speed is not None and kind != "yaml":
            raise InputError(
                "applies to path YAML files only (a run's speed is its suffix, a TUM "
                "file's speed is in its time stamps)",
                param="speed",
            )
        if kind == "tum":
            for name in ("dt", "accel"):
                if getattr(self, name) is not None:
                    raise InputError("applies to runs and path YAML files, not TUM files",
                                     param=name)  # fmt: skip

    @property
    def kind(self) -> Literal["run", "tum", "yaml"]:
        """What :attr:`trajectory` names (see :func:`trajectory_kind`)."""
        return trajectory_kind(self.trajectory)

"""The options of a painting run (paper 04, Wang et al.): every flag of ``airis paint`` and
every choice of the paper, validated at construction (before any work or allocation).

Example:
    >>> Options(radius=50.0).spacing_mm()
    49.18618327637104
    >>> Options(seed=-1)
    Traceback (most recent call last):
    ...
    airis.errors.InputError: seed: must be >= 0, got -1
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

from airis.core.checks import require_choice, require_finite, require_int, require_seed
from airis.errors import InputError
from airis.painting.coverage import lattice_pitch, spacing
from airis.painting.mesh import DEFAULT_ROOF, RegionSpec
from airis.painting.sqp import SqpOptions
from airis.painting.tours import SOLVERS, GAOptions, SolverName

#: largest spray circle radius accepted [mm] (the paper's gun: 50)
MAX_RADIUS_MM = 1000.0
#: largest per-solver time budget accepted [s]
MAX_TIME_S = 3600.0


@dataclass(frozen=True)
class Options:
    """Options of :func:`airis.painting.pipeline.run` (paper values where it gives them).

    Attributes:
        mesh: ``"car"`` (the shipped synthetic car body) or an STL file (``--mesh``).
        region: the facets to paint (``--region``; Sec. 6.1: z > 1000 mm).
        radius: spray circle radius r [mm] (Sec. 6: 50).
        coverage: required overlap p (Sec. 6: 0.4).
        formula: Eq. 6 as ``"exact"`` (ERRATA 04, default) or ``"printed"``.
        fill: ``"linear"`` (default: the DFS centroid subdivision leaves unfilled lines up
            to ~66 mm wide on the car roof, see :mod:`airis.painting.pipeline`) or ``"dfs"``.
        h_min: minimum altitude of the subdivision [mm] (None: ``default_h_min(d)``).
        solver: the tour that drives the program: ``"ga"`` (the paper's), ``"ortools"`` or
            ``"2opt"``.
        compare_solvers: also run the other two solvers on the same zones (``--compare``).
        seed: seed of the GA; zone z uses ``seed + z``.
        ga_seconds_per_1000: the GA's time budget per zone, per 1000 targets [s], at least
            1 s per zone (``--ga-time``; 2 s puts the car roof's zones within 1.6 % of
            LKH-3).
        ga_generations: run exactly this many GA generations per zone instead of the time
            budget (``--ga-generations``): reproducible tours whatever the machine's load.
        ga: the GA's operators and sizes (its ``time_limit_s``, ``generations`` and
            ``seed`` are set per zone from the fields above).
        ortools_time_s: OR-Tools time limit per zone [s] (``--ortools-time``).
        metric: distance of the platform-stop order (ERRATA 04: the paper's "Halton
            distance" is undefined).
        partition_step: grid step of the partition search [mm].
        reach: UR5 reach for the workspace cylinder [mm] (Eq. 13: 850).
        platform_margin: SQP platform bounds around a zone's stop [mm] per axis.
        sqp: tolerances and settings of the SQP (Eqs. 20-22: 5 mm, 5°).
        deposition: footprint model of the thickness map (beyond the paper).
    """

    mesh: str = "car"
    region: RegionSpec = DEFAULT_ROOF
    radius: float = 50.0
    coverage: float = 0.4
    formula: Literal["exact", "printed"] = "exact"
    fill: Literal["linear", "dfs"] = "linear"
    h_min: float | None = None
    solver: SolverName = "ga"
    compare_solvers: bool = True
    seed: int = 0
    ga_seconds_per_1000: float = 2.0
    ga_generations: int | None = None
    ga: GAOptions = field(default_factory=GAOptions)
    ortools_time_s: float = 2.0
    metric: Literal["euclidean", "manhattan", "chebyshev"] = "euclidean"
    partition_step: float = 40.0
    reach: float = 850.0
    platform_margin: float = 400.0
    sqp: SqpOptions = field(default_factory=SqpOptions)
    deposition: Literal["gaussian", "beta"] = "gaussian"

    def __post_init__(self) -> None:
        if not isinstance(self.mesh, str) or not self.mesh.strip():
            raise InputError(f"must be 'car' or an STL file, got {self.mesh!r}", param="mesh")
        if not isinstance(self.region, RegionSpec):
            raise InputError("must be a RegionSpec (see parse_region)", param="region")
        require_finite("radius", self.radius, lo=0.0, lo_open=True, hi=MAX_RADIUS_MM)
        require_finite("coverage", self.coverage, lo=0.0, lo_open=True, hi=1.0, hi_open=True)
        require_choice("formula", self.formula, ("exact", "printed"))
        require_choice("fill", self.fill, ("linear", "dfs"))
        if self.h_min is not None:
            require_finite("h_min", self.h_min, lo=0.0, lo_open=True, hi=MAX_RADIUS_MM)
        require_choice("solver", self.solver, SOLVERS)
        if not isinstance(self.compare_solvers, bool):
            raise InputError("must be True or False", param="compare_solvers")
        require_seed(self.seed)
        require_finite(
            "ga_seconds_per_1000", self.ga_seconds_per_1000, lo=0.0, lo_open=True, hi=MAX_TIME_S
        )
        if self.ga_generations is not None:
            require_int("ga_generations", self.ga_generations, lo=1, hi=10_000_000)
        if not isinstance(self.ga, GAOptions):
            raise InputError("must be GAOptions", param="ga")
        require_finite("ortools_time_s", self.ortools_time_s, lo=0.0, lo_open=True, hi=MAX_TIME_S)
        require_choice("metric", self.metric, ("euclidean", "manhattan", "chebyshev"))
        require_finite("partition_step", self.partition_step, lo=1.0, hi=10_000.0)
        require_finite("reach", self.reach, lo=0.0, lo_open=True, hi=10_000.0)
        require_finite("platform_margin", self.platform_margin, lo=0.0, hi=10_000.0)
        if not isinstance(self.sqp, SqpOptions):
            raise InputError("must be SqpOptions", param="sqp")
        require_choice("deposition", self.deposition, ("gaussian", "beta"))
        # Eq. 7 needs a lattice pitch k = floor(d/√3) >= 1 mm: refuse before any work
        d = self.spacing_mm()
        try:
            lattice_pitch(d)
        except InputError:
            raise InputError(
                f"radius {self.radius:g} mm with coverage {self.coverage:g} gives the spacing "
                f"d = {d:.3g} mm, below the √3 mm Eq. 7 needs; use a larger radius or a "
                "smaller coverage",
                param="radius",
            ) from None

    def spacing_mm(self) -> float:
        """The target spacing d of Eq. 6 [mm]."""
        return spacing(self.radius, self.coverage, self.formula)

    def ga_budget_s(self, targets: int) -> float | None:
        """The GA's time budget for a zone of ``targets`` points [s] (None: generations)."""
        if self.ga_generations is not None:
            return None
        return max(1.0, self.ga_seconds_per_1000 * targets / 1000)

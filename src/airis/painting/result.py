"""The outcome of a painting run (paper 04): the robot program and what was measured on it,
with its one JSON form (:meth:`Result.to_json`, what ``airis paint --json`` prints) and its
run folder (:meth:`Result.write`: ``config.json``, ``result.json``, ``program.csv`` and the
plots)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from airis.core.results import atomic_write
from airis.core.system import write_run_dir
from airis.painting.options import Options

#: Program CSV columns (issue 5), one row per spray pose in execution order [mm, rad].
PROGRAM_COLUMNS = ("zone", "platform_x", "platform_y", "platform_z", "q1", "q2", "q3", "q4",
                   "q5", "q6", "target_x", "target_y", "target_z", "normal_x", "normal_y",
                   "normal_z")  # fmt: skip


@dataclass
class Result:
    """Outcome of :func:`airis.painting.pipeline.run` (arrays in program order; mm, rad).

    Attributes:
        program: (M, 16) rows of :data:`PROGRAM_COLUMNS`.
        surface_points: number of filled surface points; compressed_points: targets M.
        spacing: d from Eq. 6 [mm].
        stops: platform stops (K, 3) [mm] in their original numbering; platform_order: the
            visiting order (indices into stops).
        tour_length_mm: total spray-path length per solver [mm].
        max_position_error_mm, max_axis_error_deg: Eq. 8 check of the program.
        sqp_targets: rows solved by the SQP (platform moved off its stop).
        coverage_gap_mm: largest distance of a region sample to its nearest target.
        thickness: mean, min, max, cv of the film-thickness map.
        stage_s: time per stage [s]; runtime_s: total [s].
        options: the options of the run (``config.json``).
        program_path, plot_paths: files the caller wrote (``--program``, ``--plot``); they
            appear in :meth:`to_json` as ``program`` and ``plots``.
    """

    program: np.ndarray
    surface_points: int
    compressed_points: int
    spacing: float
    stops: np.ndarray
    platform_order: list[int]
    tour_length_mm: dict[str, float]
    max_position_error_mm: float
    max_axis_error_deg: float
    sqp_targets: int
    coverage_gap_mm: float
    thickness: dict[str, float]
    stage_s: dict[str, float]
    runtime_s: float
    options: Options = field(default_factory=Options)
    samples: np.ndarray = field(repr=False, default_factory=lambda: np.empty((0, 3)))
    thickness_values: np.ndarray = field(repr=False, default_factory=lambda: np.empty(0))
    zone_tours: dict[int, np.ndarray] = field(repr=False, default_factory=dict)
    region_faces: int = 0
    partition: object = field(repr=False, default=None)
    cylinder_radius: float | None = None
    program_path: Path | None = None
    plot_paths: list[Path] = field(default_factory=list)

    def to_json(self) -> dict[str, Any]:
        """The ``--json`` document (issue 5's keys, plus more; never renamed)."""
        out: dict[str, Any] = {
            "surface_points": self.surface_points,
            "compressed_points": self.compressed_points,
            "spacing_mm": self.spacing,
            "region_faces": self.region_faces,
            "zones": self.stops.tolist(),
            "platform_order": [int(i) for i in self.platform_order],
            "max_position_error_mm": self.max_position_error_mm,
            "max_axis_error_deg": self.max_axis_error_deg,
            "sqp_targets": self.sqp_targets,
            "tour_length_mm": self.tour_length_mm,
            "coverage_gap_mm": self.coverage_gap_mm,
            "thickness": self.thickness,
            "stage_s": self.stage_s,
            "runtime_s": self.runtime_s,
            "mesh": self.options.mesh,
            "region": str(self.options.region),
            "solver": self.options.solver,
        }
        if self.plot_paths:
            out["plots"] = [str(p) for p in self.plot_paths]
        if self.program_path is not None:
            out["program"] = str(self.program_path)
        return out

    def write_program(self, path: str | Path) -> Path:
        """The program CSV (header :data:`PROGRAM_COLUMNS`), written atomically."""
        path = Path(path)
        with atomic_write(path) as fh:
            fh.write(",".join(PROGRAM_COLUMNS) + "\n")
            for row in self.program:
                fh.write(f"{int(row[0])}," + ",".join(f"{v:.10g}" for v in row[1:]) + "\n")
        return path

    def write_plots(self, path: str | Path) -> list[Path]:
        """The PNGs in folder ``path``, or only the main figure when it ends in ``.png``."""
        from airis.painting.plot import write_figures

        return write_figures(self, Path(path))

    def write(self, run_dir: str | Path) -> list[Path]:
        """The run folder: ``config.json`` (the options), ``result.json`` (:meth:`to_json`),
        ``program.csv`` and the plots, all or nothing."""

        def artifacts(folder: Path) -> list[Path]:
            return [self.write_program(folder / "program.csv"), *self.write_plots(folder)]

        return write_run_dir(run_dir, config=self.options, result=self.to_json(),
                             artifacts=artifacts)  # fmt: skip

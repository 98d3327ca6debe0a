"""The outcome of one placement run: what ``airis placement --json`` prints and what
``--out DIR`` writes (``config.json``, ``result.json``, ``heatmap.png``)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from airis.core.system import options_json, write_run_dir
from airis.core.trajectory import PoseTrajectory
from airis.placement.cell import Cell
from airis.placement.options import Options
from airis.placement.search import PlacementResult


@dataclass(frozen=True)
class Result:
    """A finished placement run.

    Attributes:
        options: the run's options.
        search: the grid or CMA-ES outcome (every candidate evaluated).
        trajectory: the tool trajectory the robot follows.
        cell: the obstacles.
    """

    options: Options
    search: PlacementResult
    trajectory: PoseTrajectory
    cell: Cell

    def to_json(self) -> dict[str, Any]:
        """The ``--json`` document: the search's summary (candidates, valid, best, worst,
        average_f_f, imp_W_B, imp_A_B, invalid_reasons, elapsed_s, ...) plus the
        trajectory's and the robot's names."""
        out = self.search.to_dict()
        out["trajectory"] = self.trajectory.name
        out["robot"] = self.options.robot
        return out

    def config(self) -> dict[str, Any]:
        """``config.json``: the options plus what they resolved to (samples, cell)."""
        out = options_json(self.options)
        out["samples"] = self.trajectory.n
        out["duration_s"] = self.trajectory.duration
        out["cell"] = self.cell.to_dict()
        return out

    def plot(self, path: str | Path, title: str | None = None) -> Path:
        """The f_f heatmap over the valid base locations (paper Fig. 6) as a PNG."""
        from airis.placement.plot import plot_heatmap

        name = self.trajectory.name
        return plot_heatmap(
            self.search,
            path,
            self.trajectory.positions,
            title=f"{name}: f_f over valid bases" if title is None else title,
        )

    def write(self, run_dir: str | Path) -> list[Path]:
        """Write ``config.json``, ``result.json`` and ``heatmap.png`` into ``run_dir``."""
        return write_run_dir(
            run_dir,
            config=self.config(),
            result=self.to_json(),
            artifacts=lambda d: [self.plot(d / "heatmap.png", title=self.trajectory.name)],
        )

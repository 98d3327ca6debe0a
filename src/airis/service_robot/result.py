"""Results of ``airis service-robot``: navigation trials (:class:`Result`), localisation
(:class:`LocalizeResult`), arm IK (:class:`IKResult`), chores (:class:`TaskResult`) and
speech (:class:`SayResult`), each with ``to_json()`` (exactly what ``--json`` prints) and
``write(run_dir)`` (config.json, result.json and artifacts, atomically)."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from airis.core.system import write_run_dir

__all__ = ["IKResult", "LocalizeResult", "Result", "SayResult", "TaskResult"]


@dataclass
class _Base:
    """A result whose JSON is computed once by the pipeline (``data``)."""

    options: Any
    data: dict[str, Any]
    plots: list[Path] = field(default_factory=list)

    def to_json(self) -> dict[str, Any]:
        return self.data

    def write(self, run_dir: str | Path) -> list[Path]:
        return write_run_dir(run_dir, config=self.options, result=self.to_json())


@dataclass
class Result(_Base):
    """``airis service-robot navigate``: ``success_rate``, ``collisions``, ``mean_time_s``,
    ``mean_path_length_m``, ``mean_optimal_length_m``, ``min_clearance_m`` and ``trials``
    (each ``start``, ``goal``, ``success``, ``collided``, ``time_s``, ``path_length_m``,
    ...); with one trial also ``trajectory`` [[t, x, y, yaw], ...].

    Attributes:
        grid: the map the trials ran on (for the figure).
        trials: the full trial records (with trajectories).
    """

    grid: Any = None
    trials: list[dict[str, Any]] = field(default_factory=list)

    def with_plots(self, path: str | Path) -> Result:
        """The trials' trajectories over the map, ``path`` a folder or a ``.png``."""
        from airis.service_robot.plot import draw_trajectories

        p = Path(path)
        target = p if p.suffix == ".png" else p / "trajectories.png"
        title = f"{self.data['map']}: {self.data['planner']}, {len(self.trials)} trials"
        return replace(self, plots=[draw_trajectories(self.grid, self.trials, target, title)])


@dataclass
class LocalizeResult(_Base):
    """``airis service-robot localize``: ``converged``, ``converged_at_s``,
    ``estimates`` [[t, x, y, yaw], one per scan]; simulated also ``position_rmse_m`` and
    ``yaw_rmse_deg``."""


@dataclass
class IKResult(_Base):
    """``airis service-robot ik``: ``solutions`` [{``target``, ``reachable``, ``q``,
    ``position_error_m``}], one per target, DH frame 0, m and rad."""


@dataclass
class TaskResult(_Base):
    """``airis service-robot task``: per chore ``success_rate``, ``collisions``,
    ``mean_time_s``, ``states`` (and the Mermaid diagram in the run folder)."""

    mermaid: dict[str, str] = field(default_factory=dict)

    def write(self, run_dir: str | Path) -> list[Path]:
        def artifacts(stage: Path) -> list[Path]:
            out = []
            for name, text in self.mermaid.items():
                p = stage / f"{name}.mmd"
                p.write_text(text)
                out.append(p)
            return out

        return write_run_dir(run_dir, config=self.options, result=self.to_json(),
                             artifacts=artifacts)  # fmt: skip


@dataclass
class SayResult(_Base):
    """``airis service-robot say``: ``intent``, ``slots``, ``confirm`` (and
    ``confidence``, ``names``: each slot's world name)."""

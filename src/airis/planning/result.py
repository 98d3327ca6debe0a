"""The result of one run of paper 06's experiment: what ``airis rrt --json`` prints, the run
folder (``--out``) and the figure (``--plot``).

JSON (:meth:`Result.to_json`): one key per method (``rrt``, ``post_triangular``,
``midpoint_eps<ε>``, ``ompl_...``) with its :class:`~airis.planning.trials.MethodStats`
and ``optimal_length`` (``path`` only with one trial), then ``map``, ``trials``, ``seed``,
``epsilons``, ``optimal_length``, ``rrt_samples_mean``, ``options`` (the RRT options) and,
once the figure is drawn (:meth:`Result.with_plot`), ``plot``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from airis.core.results import to_jsonable
from airis.core.system import write_run_dir
from airis.errors import InfeasibleError
from airis.planning.options import Options
from airis.planning.polygon_map import PolygonMap
from airis.planning.rrt import Tree
from airis.planning.trials import MethodStats

#: the figure's file name in a run folder or a ``--plot`` folder
FIGURE = "paths.png"
#: figure labels of the RRT-based rows (the others keep their key)
_LABELS = {"rrt": "RRT", "post_triangular": "post triangular"}


@dataclass(frozen=True)
class TrialFigure:
    """Trial 0's tree and paths (method key → ``(k, 2)``), drawn by :meth:`Result.plot`."""

    tree: Tree
    paths: dict[str, np.ndarray]


@dataclass(frozen=True)
class Result:
    """One run of the experiment.

    Attributes:
        map: the map.
        options: the options of the run.
        optimal_length: visibility-graph optimum [map units].
        optimum: ``(k, 2)`` the optimal path.
        methods: method key → statistics over the trials.
        rrt_samples_mean: mean samples of the successful RRT runs.
        figure: trial 0's tree and paths (``None`` when RRT failed in trial 0).
        plot_path: where the figure was drawn (:meth:`with_plot`), ``None`` if not.
    """

    map: PolygonMap
    options: Options
    optimal_length: float
    optimum: np.ndarray = field(repr=False)
    methods: dict[str, MethodStats] = field(default_factory=dict)
    rrt_samples_mean: float = float("nan")
    figure: TrialFigure | None = field(default=None, repr=False)
    plot_path: Path | None = None

    @property
    def map_name(self) -> str:
        return self.map.name

    @property
    def trials(self) -> int:
        return int(self.options.trials)

    @property
    def seed(self) -> int:
        return int(self.options.seed)

    @property
    def epsilons(self) -> tuple[float, ...]:
        return tuple(self.options.epsilons)

    def summary(self) -> dict[str, Any]:
        """The per-map entry of ``airis reproduce``'s ``results.json`` (statistics nested
        under ``methods``)."""
        return to_jsonable({
            "map_name": self.map_name,
            "trials": self.trials,
            "seed": self.seed,
            "epsilons": self.epsilons,
            "options": self.options.rrt,
            "optimal_length": self.optimal_length,
            "methods": self.methods,
            "rrt_samples_mean": self.rrt_samples_mean,
        })  # fmt: skip

    def to_json(self) -> dict[str, Any]:
        """Exactly what ``airis rrt --json`` prints (see the module docstring)."""
        out: dict[str, Any] = {}
        for key, stats in self.methods.items():
            d = to_jsonable(stats)
            d["optimal_length"] = to_jsonable(self.optimal_length)
            if d.get("path") is None:
                d.pop("path", None)  # paths only with one trial
            out[key] = d
        out.update(
            map=self.map_name,
            trials=self.trials,
            seed=self.seed,
            epsilons=list(self.epsilons),
            optimal_length=to_jsonable(self.optimal_length),
            rrt_samples_mean=to_jsonable(self.rrt_samples_mean),
            options=to_jsonable(self.options.rrt),
        )
        if self.plot_path is not None:
            out["plot"] = str(self.plot_path)
        return out

    def _draw(self, out_png: Path) -> Path:
        from airis.planning.plot import plot_paths

        if self.figure is None:
            raise InfeasibleError(
                f"no path within the sample budget ({self.options.max_samples} samples) "
                "in trial 0 to plot",
                reason="budget",
            )
        paths = {_LABELS.get(k, k): p for k, p in self.figure.paths.items()
                 if not k.startswith("ompl_")}  # fmt: skip
        title = f"{self.map_name}, seed {self.seed}"
        return plot_paths(
            self.map, paths, out_png, tree=self.figure.tree, optimum=self.optimum, title=title
        )

    def with_plot(self, out_png: str | Path) -> Result:
        """Draw the map, trial 0's tree, its raw, post-triangular and ε paths and the
        optimum (Figs. 9-12) into ``out_png``; the returned result names it under ``plot``.

        Raises:
            InfeasibleError: RRT found no path in trial 0.
        """
        return replace(self, plot_path=self._draw(Path(out_png)))

    def write(self, run_dir: str | Path) -> list[Path]:
        """The run folder: ``config.json`` (the options), ``result.json`` (:meth:`to_json`)
        and ``paths.png`` (the figure, when trial 0 found a path)."""

        def artifacts(folder: Path) -> list[Path]:
            return [self._draw(folder / FIGURE)] if self.figure is not None else []

        return write_run_dir(run_dir, config=self.options, result=self.to_json(),
                             artifacts=artifacts)  # fmt: skip

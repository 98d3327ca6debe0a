"""The result of one ``airis slam run``: what ``--json`` prints and the run folder.

JSON (:meth:`Result.to_json`): ``scene``, ``duration_s``, ``distance_m``, ``scans`` (L1
sweeps = poses per method), ``lidar_time_offset_s`` (the synchronisation's estimate,
Sec. 3.3.2), ``seed``, ``methods.<name>`` (:func:`airis.slam.metrics.evaluate`: ``rte``,
``x_o``, ``y_o``, ``z_o``, ``ate_rmse``, ``ate_z_rmse``, ``rpe_trans_m``, ``rpe_rot_deg``,
``map_completeness``, ``map_error_p95``, ``processing_s``, ``realtime_factor``,
``ms_per_scan`` {``median``, ``p95``}, ``failed``, ``fail_reason``, ...), and ``plots`` once
drawn.

Run folder (:meth:`Result.write`): ``<method>.tum`` (one L1 pose per synchronised pair at
its L1 stamp), ``<method>.kitti`` (3×4 row-major per line) with ``times.txt``,
``<method>_map.pcd``, plus ``config.json`` and ``result.json``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from airis.core.pointcloud import write_pcd
from airis.core.results import atomic_write
from airis.core.system import write_run_dir
from airis.core.trajectory import write_kitti, write_tum
from airis.slam.estimate import Estimate
from airis.slam.options import Options
from airis.slam.sensor_log import SensorLog

__all__ = ["Result"]


@dataclass(frozen=True)
class Result:
    """One run: the log's summary, each method's estimate and figures.

    Attributes:
        options: the run's options.
        log: the input (sweeps, IMU, GPS, ground truth).
        lidar_time_offset_s: L2's stamps after L1's, as the synchronisation found it.
        estimates: method → its trajectory, map and timings.
        figures: method → its JSON figures.
        pairs: synchronised pairs (= L1 sweeps).
        plots: the figures drawn (:meth:`with_plots`).
    """

    options: Options
    log: SensorLog
    lidar_time_offset_s: float
    estimates: dict[str, Estimate]
    figures: dict[str, dict[str, Any]]
    pairs: int = 0
    plots: list[Path] = field(default_factory=list)

    @property
    def scans(self) -> int:
        return len(self.log.sweeps1)

    def to_json(self) -> dict[str, Any]:
        off = self.lidar_time_offset_s
        doc: dict[str, Any] = {
            "scene": self.log.name,
            "duration_s": self.log.duration + 0.1,
            "distance_m": self.log.distance,
            "scans": self.scans,
            "lidar_time_offset_s": None if not math.isfinite(off) else off,
            "seed": self.options.seed if self.options.bag is None else None,
            "source": "bag" if self.options.bag is not None else "simulation",
            "gps": self.options.gps if self.log.gnss is not None else "none",
            "methods": self.figures,
        }
        if self.plots:
            doc["plots"] = [str(p) for p in self.plots]
        return doc

    def with_plots(self, path: str | Path) -> Result:
        """Draw Figs. 9-14's counterparts into the folder ``path``, or only the main one
        (the trajectories) when ``path`` ends in ``.png``."""
        from airis.core.plotting import single_figure
        from airis.slam.plot import draw

        path = Path(path)
        if single_figure(path):
            return replace(self, plots=draw(self, path.parent, only=path))
        return replace(self, plots=draw(self, path))

    def write(self, run_dir: str | Path) -> list[Path]:
        def artifacts(stage: Path) -> list[Path]:
            out = []
            first = next(iter(self.estimates.values()), None)
            if first is not None:
                with atomic_write(stage / "times.txt") as f:
                    f.write("".join(f"{t:.9f}\n" for t in first.stamps))
                out.append(stage / "times.txt")
            for name, est in self.estimates.items():
                traj = est.trajectory()
                write_tum(traj, stage / f"{name}.tum")
                write_kitti(traj, stage / f"{name}.kitti")
                pts = np.zeros(len(est.map_xyz), dtype=[("x", "<f4"), ("y", "<f4"),
                                                         ("z", "<f4")])  # fmt: skip
                for i, c in enumerate("xyz"):
                    pts[c] = est.map_xyz[:, i]
                write_pcd(stage / f"{name}_map.pcd", pts)
                out += [stage / f"{name}.tum", stage / f"{name}.kitti",
                        stage / f"{name}_map.pcd"]  # fmt: skip
            if self.plots:
                from airis.slam.plot import draw

                out += draw(self, stage)  # the run folder has every figure
            return out

        return write_run_dir(run_dir, config=self.options, result=self.to_json(),
                             artifacts=artifacts)  # fmt: skip

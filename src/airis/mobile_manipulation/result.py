"""The result of one paper-01 run: the JSON summary (``--json``), the run folder and the
joint CSV."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from airis.core.plotting import single_figure
from airis.core.results import atomic_write
from airis.core.system import write_run_dir
from airis.mobile_manipulation.loop import PlanResult
from airis.mobile_manipulation.options import Options
from airis.mobile_manipulation.scenario import Scenario


def summary(sc: Scenario, res: PlanResult) -> dict[str, Any]:
    """The JSON summary of a run of ``sc`` (the keys named by issue 3)."""
    robot = sc.robot
    viol = np.any((res.q < robot.lower - 1e-9) | (res.q > robot.upper + 1e-9), axis=1)
    viol |= np.any(np.abs(res.u) > robot.u_max + 1e-9, axis=1)

    def measures(i: int | None) -> dict:
        if i is None:
            return {
                "omega_a": float(np.min(res.omega_a)) / sc.omega_a_max,
                "omega_pa": float(np.min(res.omega_pa)) / sc.omega_pa_max,
                "omega_mm": float(np.min(res.omega_mm)),
            }
        return {
            "omega_a": float(res.omega_a[i]) / sc.omega_a_max,
            "omega_pa": float(res.omega_pa[i]) / sc.omega_pa_max,
            "omega_mm": float(res.omega_mm[i]),
        }

    D = res.distances if res.distances is not None else np.empty((len(res.t), 0))
    d = D[np.isfinite(D)]
    finite_lo, finite_hi = np.isfinite(robot.lower), np.isfinite(robot.upper)
    margin = np.minimum(
        np.where(finite_lo, res.q - robot.lower, np.inf),
        np.where(finite_hi, robot.upper - res.q, np.inf),
    )
    u_ratio = np.abs(res.u) / np.where(np.isfinite(robot.u_max), robot.u_max, np.inf)
    qp_ms = res.extra.get("qp_ms")
    return {
        "trajectory": sc.name,
        "steps": len(res.t),
        "feasible": bool(res.feasible),
        "failure": res.failure,
        "max_position_error": float(np.max(res.position_error)),
        "max_orientation_error": float(np.max(res.orientation_error)),
        "limit_violations": int(viol.sum()),
        "initial": measures(0),
        "final": measures(len(res.t) - 1),
        "min": measures(None),
        "min_self_collision_distance": float(d.min()) if len(d) else None,
        "us_per_step": float(res.us_per_step),
        "min_limit_margin": float(np.min(margin)),
        "min_limit_margin_joint": str(robot.joint_names[int(np.argmin(np.min(margin, axis=0)))]),
        "max_input_ratio": float(np.max(u_ratio)),
        "input_norm_start": float(np.max(np.abs(res.u[0]))),
        "input_norm_end": float(np.max(np.abs(res.u[-2]))) if len(res.u) > 1 else 0.0,
        "self_collision_pairs": list(res.distance_names),
        "qp_median_ms": float(np.nanmedian(qp_ms)) if qp_ms is not None else None,
        "robot": {"arm": sc.spec.arm, "base": sc.spec.base, "nq": robot.nq, "nu": robot.nu},
        "normalizers": {"omega_a_max": sc.omega_a_max, "omega_pa_max": sc.omega_pa_max},
        "start": sc.q0.tolist(),
    }


def write_joints_csv(res: PlanResult, path: str | Path) -> Path:
    """``t, q0.., u0..`` per step as CSV (one header line), written atomically."""
    header = "t," + ",".join(f"q{i}" for i in range(res.q.shape[1]))
    header += "," + ",".join(f"u{i}" for i in range(res.u.shape[1]))
    with atomic_write(path) as fh:
        np.savetxt(fh, np.column_stack([res.t, res.q, res.u]), delimiter=",",
                   header=header, comments="", fmt="%.10g")  # fmt: skip
    return Path(path)


@dataclass
class Result:
    """One run: its options, the resolved scenario and the loop's records.

    Attributes:
        options: the :class:`~airis.mobile_manipulation.options.Options` of the run.
        scenario: robot, task, start and normalizers.
        plan: the per-step records (:class:`~airis.mobile_manipulation.loop.PlanResult`).
        plots: the figures written by :meth:`write_plots` (listed in the JSON).
    """

    options: Options
    scenario: Scenario
    plan: PlanResult
    plots: list[Path] = field(default_factory=list)

    @property
    def feasible(self) -> bool:
        return bool(self.plan.feasible)

    @property
    def label(self) -> str:
        o = self.options
        return f"{self.scenario.name}: {o.controller} controller, F = {o.objective}"

    def to_json(self) -> dict[str, Any]:
        """The ``--json`` document: :func:`summary`, the objective and controller, and the
        plot paths when plots were written."""
        out = summary(self.scenario, self.plan)
        out["objective"] = self.options.objective
        out["controller"] = self.options.controller
        if self.plots:
            out["plots"] = [str(p) for p in self.plots]
        return out

    def write_csv(self, path: str | Path) -> Path:
        """The joint CSV (``--out FILE.csv``)."""
        return write_joints_csv(self.plan, path)

    def write_plots(self, path: str | Path) -> list[Path]:
        """``run.png`` (Figs. 7-11-like panels) and ``replay.html`` (3-D replay) in the folder
        ``path``, or only the panels when ``path`` ends in ``.png``."""
        from airis.mobile_manipulation.plot import plot_run, write_replay_html

        path = Path(path)
        sc, res = self.scenario, self.plan
        if single_figure(path):
            written = [plot_run(sc, res, path, self.label)]
        else:
            path.mkdir(parents=True, exist_ok=True)
            written = [
                plot_run(sc, res, path / "run.png", self.label),
                write_replay_html(sc, res, path / "replay.html", self.label),
            ]
        self.plots = written
        return written

    def write(self, run_dir: str | Path, *, plots: bool = False) -> list[Path]:
        """The run folder: ``config.json`` (the options), ``result.json`` (:meth:`to_json`),
        ``joints.csv`` and, with ``plots``, ``run.png`` and ``replay.html``."""

        def artifacts(folder: Path) -> list[Path]:
            files = [self.write_csv(folder / "joints.csv")]
            if plots:
                from airis.mobile_manipulation.plot import plot_run, write_replay_html

                files += [
                    plot_run(self.scenario, self.plan, folder / "run.png", self.label),
                    write_replay_html(self.scenario, self.plan, folder / "replay.html",
                                      self.label),
                ]  # fmt: skip
            return files

        return write_run_dir(run_dir, config=self.options, result=self.to_json(),
                             artifacts=artifacts)  # fmt: skip

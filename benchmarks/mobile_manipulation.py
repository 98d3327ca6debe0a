"""Mobile-manipulation benchmark (paper 01): µs per control step of the paper's law and of
the QP resolved-rate peer baseline on the Lissajous and ellipse tasks, as a ratio measured
in the same run, and against the goal of 200 µs (≥ 100× real time at 50 Hz).

Both controllers share the sensing part of a step (FK, Ω_a, Ω_{p+a} and their gradients);
the QP solve time is reported on its own. Run: ``python benchmarks/mobile_manipulation.py
[--repeats 3] [--json OUT]``.
"""

from __future__ import annotations

import argparse
import json
import statistics

import numpy as np

from airis.mobile_manipulation.options import Options
from airis.mobile_manipulation.pipeline import run

GOAL_US = 200.0


def measure(task: str, controller: str, repeats: int) -> dict:
    options = Options(task, controller=controller)  # type: ignore[arg-type]
    run(options)  # warm-up (caches, allocator)
    per_step, s = [], {}
    for _ in range(repeats):
        s = run(options).to_json()
        per_step.append(s["us_per_step"])
    return {
        "us_per_step_median": statistics.median(per_step),
        "us_per_step_spread": max(per_step) - min(per_step),
        "max_position_error": s["max_position_error"],
        "min_omega_mm": s["min"]["omega_mm"],
        "final_omega_mm": s["final"]["omega_mm"],
        "min_limit_margin": s["min_limit_margin"],
        "limit_violations": s["limit_violations"],
        "qp_median_ms": s["qp_median_ms"],
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", default=None, help="write the figures to this file")
    args = ap.parse_args()
    out = {}
    for name in ("lissajous", "ellipse"):
        paper = measure(name, "paper", args.repeats)
        qp = measure(name, "qp", args.repeats)
        out[name] = {"paper": paper, "qp": qp}
        us = paper["us_per_step_median"]
        print(
            f"{name:10s} paper {us:5.0f} us/step (spread {paper['us_per_step_spread']:.0f}), "
            f"QP {qp['us_per_step_median']:5.0f} us/step (solve {qp['qp_median_ms'] * 1e3:.0f} "
            f"us): paper/QP time {us / qp['us_per_step_median']:.2f}; "
            f"{0.02 / (us * 1e-6):.0f}x real time at 50 Hz, {us / GOAL_US:.2f}x the 200 us goal"
        )
        for k in ("max_position_error", "min_omega_mm", "final_omega_mm", "min_limit_margin"):
            print(f"{'':10s} {k:20s} paper {paper[k]:.4g}  QP {qp[k]:.4g}")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(out, fh, indent=2, default=lambda x: None if np.isnan(x) else x)


if __name__ == "__main__":
    main()

"""Mobile-manipulation benchmark (paper 01): µs per control step of the paper's law on the
Lissajous and ellipse tasks, against the issue's goal of 200 µs (≥ 100× real time at 50 Hz).

The QP resolved-rate baseline of issue 3 is not implemented yet, so the ratio is to the
goal only. Run: ``python benchmarks/mobile_manipulation.py``.
"""

from __future__ import annotations

import statistics
import time

from airis.mobile_manipulation.run import run, scenario

GOAL_US = 200.0


def main() -> None:
    for name in ("lissajous", "ellipse"):
        sc = scenario(name)
        run(sc)  # warm-up (caches, allocator)
        per_step, walls = [], []
        for _ in range(3):
            t0 = time.perf_counter()
            res = run(sc)
            walls.append(time.perf_counter() - t0)
            per_step.append(res.us_per_step)
        us = statistics.median(per_step)
        real_time = 0.02 / (us * 1e-6)
        print(
            f"{name:10s} {len(res.t)} steps: {us:6.0f} us/step (median of 3, spread "
            f"{max(per_step) - min(per_step):.0f}), {real_time:.0f}x real time at 50 Hz, "
            f"{us / GOAL_US:.2f}x the 200 us goal; wall {statistics.median(walls):.2f} s"
        )


if __name__ == "__main__":
    main()

"""``airis rrt`` for the contract tests (:mod:`tests.cli.contract`)."""

from __future__ import annotations

from pathlib import Path

from tests.cli.contract import READ_ONLY, Case, FileInput

COMMAND = ["rrt"]
#: two trials of map 1: well under a second
QUICK_ARGS = ["--trials", "2"]
SEEDED = True
TIMING_KEYS = ["mean_time_ms", "mean_postprocess_ms", "median_postprocess_ms"]

#: a valid small map (the truncated case cuts it inside the obstacle list)
MAP_YAML = (
    b"bounds: [0, 0, 100, 100]\nstart: [5, 5]\ngoal: [95, 95]\n"
    b"obstacles:\n  - [[20, 0], [30, 0], [30, 80], [20, 80]]\n"
)

FILE_FLAGS = {
    "--map": FileInput(".yaml", truncated=MAP_YAML[:-14]),
}
NUMBER_FLAGS = {
    "--step": None,
    "--max-samples": [*("nan", "inf", "-1", "1e300"), "0", "2.5"],
    "--trials": [*("nan", "inf", "-1", "1e300"), "0", "2.5"],
    "--ompl-time": [*("nan", "inf", "-1", "1e300"), "0"],
    "--epsilon": [*("nan", "inf", "-1", "1e300"), "0", "a,b", ","],
}
OUTPUT_DIRS = ["--out", "--plot"]


def _map(obstacle: bytes) -> dict[str, bytes]:
    head = b"bounds: [0, 0, 100, 100]\nstart: [5, 5]\ngoal: [95, 95]\nobstacles:\n"
    return {"m.yaml": head + obstacle}


def _folder(name: str):
    def make(tmp: Path) -> None:
        (tmp / name).mkdir()

    return make


EXTRA_CASES = [
    # a bowtie: reported as self-intersecting (it used to say "zero area"), with its line
    Case("map-bowtie", args=["--map", "{tmp}/m.yaml"],
         files=_map(b"  - [[40, 40], [60, 60], [60, 40], [40, 60]]\n"),
         needles=["m.yaml:5", "obstacles[0]", "self-intersects at (50, 50)"]),
    Case("map-zero-area", args=["--map", "{tmp}/m.yaml"],
         files=_map(b"  - [[40, 40], [50, 40], [60, 40]]\n"),
         needles=["m.yaml:5", "zero area"]),
    Case("map-not-a-mapping", args=["--map", "{tmp}/m.yaml"], files={"m.yaml": b"- 1\n- 2\n"},
         needles=["m.yaml", "mapping"]),
    Case("map-bad-json", args=["--map", "{tmp}/m.json"], files={"m.json": b'{"bounds": [0, 0'},
         needles=["m.json", "invalid YAML"]),
    Case("map-start-in-obstacle", args=["--map", "{tmp}/m.yaml"],
         files={"m.yaml": b"bounds: [0, 0, 10, 10]\nstart: [5, 5]\ngoal: [9, 9]\n"
                          b"obstacles: [[[4, 4], [6, 4], [6, 6], [4, 6]]]\n"},
         needles=["m.yaml", "start"]),
    Case("map-unknown-name", args=["--map", "map9"], needles=["--map", "map9"]),
    Case("baseline-unknown", args=["--baseline", "foo"], needles=["--baseline"]),
    Case("seed-huge", args=["--seed", str(2**63)], needles=["--seed"]),
    # --plot: a .png that is a folder, and a .png in a read-only folder
    Case("plot-png-is-a-folder", setup=_folder("fig.png"), args=["--plot", "{tmp}/fig.png"],
         needles=["--plot", "fig.png"]),
    Case("plot-png-read-only", args=["--plot", str(READ_ONLY / "fig.png")], needles=["--plot"]),
    # an exhausted sample budget is an infeasible task: exit 1, naming the budget
    Case("budget-exhausted", args=["--max-samples", "20"], exit_code=1,
         needles=["20 samples"]),
    Case("address-without-ray", args=["--address", "auto"], needles=["--address"]),
    Case("workers-zero", args=["--executor", "local", "--workers", "0"], needles=["--workers"]),
]  # fmt: skip

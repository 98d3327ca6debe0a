"""``airis placement`` for the contract tests (:mod:`tests.cli.contract`)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tests.cli.contract import READ_ONLY, Case, FileInput

COMMAND = ["placement"]
SMALL_REGION = "-0.1,0.35,-0.35,0.1,0.0,0.15"
#: B2 on a coarse grid over a small region: about 50 candidates, a second or two
QUICK_ARGS = ["--trajectory", "B2", "--region", SMALL_REGION, "--step", "0.09",
              "--executor", "inprocess"]  # fmt: skip
SEEDED = True
TIMING_KEYS: list[str] = []

FILE_FLAGS = {
    "--trajectory": FileInput(".tum", truncated=b"0 0.1 0 0.15 1 0 0 0\n0.01 0.1 0.001"),
    "--cell": FileInput(".yaml", truncated=b"boxes:\n  - {name: b, center: [0.5, 0"),
}
NUMBER_FLAGS = {
    "--step": None,
    "--speed": None,
    "--dt": [*("nan", "inf", "-1", "1e300"), "1e-9"],
    "--accel": None,
    "--budget": ["nan", "inf", "1e300", "-1", "0", "99999999999"],
}

PATH_YAML = (
    b"name: loop\nstart: {position: [0.1, 0.0, 0.15], orientation: [1, 0, 0, 0]}\n"
    b"segments:\n  - arc: {center: [0.0, 0.0, 0.15], angle_deg: 360}\n"
)
BINARY = bytes(range(256)) * 4


def _stl(vertices: str) -> bytes:
    return (
        "solid t\nfacet normal 0 0 1\nouter loop\n"
        + "".join(f"vertex {v}\n" for v in vertices.split(";"))
        + "endloop\nendfacet\nendsolid t\n"
    ).encode()


def _mesh_cell(stl: str) -> bytes:
    return f"meshes:\n  - {{name: m, file: {stl}, position: [1, 1, 0]}}\n".encode()


def _far_tum(tmp: Path) -> None:
    """A horizontal circle of radius 1 m: no UR3 base can follow it."""
    from airis.core.trajectory import write_tum
    from airis.placement.paths import Arc, CartesianPath

    path = CartesianPath([1.0, 0.0, 0.15], [1, 0, 0, 0], [Arc([0.0, 0.0, 0.15], 2 * np.pi)])
    write_tum(path.sample(0.2), tmp / "far.tum")


EXTRA_CASES = [
    # path YAML trajectories: empty, binary, truncated, malformed
    Case("path-yaml-empty", files={"p.yaml": b""}, args=["--trajectory", "{tmp}/p.yaml"],
         needles=["p.yaml"]),
    Case("path-yaml-binary", files={"p.yaml": BINARY}, args=["--trajectory", "{tmp}/p.yaml"],
         needles=["p.yaml"]),
    Case("path-yaml-truncated", files={"p.yaml": PATH_YAML[:70]},
         args=["--trajectory", "{tmp}/p.yaml"], needles=["p.yaml"]),
    Case("path-yaml-no-segments", files={"p.yaml": PATH_YAML.split(b"segments")[0]},
         args=["--trajectory", "{tmp}/p.yaml"], needles=["p.yaml"]),
    Case("path-yaml-missing", args=["--trajectory", "{tmp}/nope.yaml"], needles=["nope.yaml"]),
    Case("tum-bad-columns", files={"bad.tum": b"0 0 0 0 0 0 0 1\n1 0 0 0 0 0 1\n"},
         args=["--trajectory", "{tmp}/bad.tum"], needles=["bad.tum"]),
    Case("tum-nan", files={"bad.tum": b"0 0 0 0 0 0 0 1\n1 0 nan 0 0 0 0 1\n"},
         args=["--trajectory", "{tmp}/bad.tum"], needles=["bad.tum"]),
    Case("unknown-run", args=["--trajectory", "Z9"], needles=["--trajectory", "A1"]),
    # cell YAML: not a mapping, unknown keys, bad meshes
    Case("cell-not-mapping", files={"c.yaml": b"- 1\n- 2\n"}, args=["--cell", "{tmp}/c.yaml"],
         needles=["c.yaml"]),
    Case("cell-bad-box", files={"c.yaml": b"boxes:\n  - {name: b, center: [0, nan, 0], "
                                          b"size: [1, 1, 1]}\n"},
         args=["--cell", "{tmp}/c.yaml"], needles=["c.yaml"]),
    Case("mesh-nan",
         files={"nan.stl": _stl("0 0 0;nan 0 0;0 1 0"), "c.yaml": _mesh_cell("nan.stl")},
         args=["--cell", "{tmp}/c.yaml"], needles=["nan.stl"]),
    Case("mesh-inf",
         files={"inf.stl": _stl("0 0 0;1 inf 0;0 1 0"), "c.yaml": _mesh_cell("inf.stl")},
         args=["--cell", "{tmp}/c.yaml"], needles=["inf.stl"]),
    Case("mesh-unreadable", files={"bin.stl": BINARY, "c.yaml": _mesh_cell("bin.stl")},
         args=["--cell", "{tmp}/c.yaml"], needles=["bin.stl"]),
    Case("mesh-empty", files={"e.stl": b"", "c.yaml": _mesh_cell("e.stl")},
         args=["--cell", "{tmp}/c.yaml"], needles=["e.stl"]),
    Case("mesh-missing", files={"c.yaml": _mesh_cell("gone.stl")},
         args=["--cell", "{tmp}/c.yaml"], needles=["gone.stl"]),
    Case("mesh-garbage-obj",
         files={"m.obj": b"v 0 0\nf 1 2 3 4 5\n", "c.yaml": _mesh_cell("m.obj")},
         args=["--cell", "{tmp}/c.yaml"], needles=["m.obj"]),
    # sizes bounded before allocation
    Case("region-huge", args=["--region=-1e300,1e300,-1e300,1e300,0,1"], needles=["--region"]),
    Case("region-fine", args=["--region=-1,1,-1,1,0,1", "--step", "0.001"], needles=["--region"]),
    Case("region-short", args=["--region", "1,2,3"], needles=["--region"]),
    Case("region-nan", args=["--region", "nan,1,0,1,0,1"], needles=["--region"]),
    Case("region-inverted", args=["--region", "1,0,0,1,0,1"], needles=["--region"]),
    Case("dt-too-coarse", args=["--dt", "0.5"], needles=["--dt", "10 mm"]),
    # seeds, choices, flag combinations
    Case("seed-cmaes", args=["--search", "cmaes", "--budget", "20", "--seed=-1"],
         needles=["--seed"]),
    Case("budget-below-two-generations", args=["--search", "cmaes", "--budget", "10"],
         needles=["--budget"]),
    Case("robot", args=["--robot", "ur7"], needles=["--robot"]),
    Case("velocity-limits", args=["--velocity-limits", "fast"], needles=["--velocity-limits"]),
    Case("speed-for-a-run", args=["--speed", "0.1"], needles=["--speed"]),
    Case("workers-0", args=["--workers", "0"], needles=["--workers"]),
    # output paths
    Case("plot-png-read-only", args=["--plot", str(READ_ONLY / "h.png")], needles=["--plot"]),
    Case("plot-png-is-a-folder", setup=lambda t: (t / "h.png").mkdir(),
         args=["--plot", "{tmp}/h.png"], needles=["--plot"]),
    # an infeasible task: exit 1 naming the tightest reason
    Case("unreachable", setup=_far_tum, args=["--trajectory", "{tmp}/far.tum"], exit_code=1,
         needles=["no valid base location", "reach"]),
]  # fmt: skip

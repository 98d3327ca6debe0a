"""``airis paint`` for the contract tests (:mod:`tests.cli.contract`)."""

from __future__ import annotations

import struct

from airis.painting.mesh import car_stl_path
from tests.cli.contract import READ_ONLY, Case, FileInput

COMMAND = ["paint"]
#: a 1 m square of the car roof (one zone, ~1200 targets) and a GA of a fixed number of
#: generations (reproducible whatever the load), in this process: about 2 s
QUICK_ARGS = ["--region", "box:-500,-500,1400,500,500,2000", "--ga-generations", "5",
              "--no-compare", "--executor", "inprocess"]  # fmt: skip
SEEDED = True
TIMING_KEYS: list[str] = []

FILE_FLAGS = {"--mesh": FileInput(".stl", sample=car_stl_path())}
NUMBER_FLAGS = {
    "--radius": [*("nan", "inf", "-1", "1e300"), "0", "0.5"],
    "--coverage": ["nan", "inf", "-1", "1", "1e300"],
    "--ga-time": None,
    "--ga-generations": ["-1", "0", "99999999999"],
    "--ortools-time": None,
}
OUTPUT_DIRS = ["--out", "--plot"]
OUTPUT_FILES = {"--program": ".csv"}


def _ascii_stl(*vertices: str) -> bytes:
    return (
        "solid t\nfacet normal 0 0 1\nouter loop\n"
        + "".join(f"vertex {v}\n" for v in vertices)
        + "endloop\nendfacet\nendsolid t\n"
    ).encode()


def _binary_stl(*tri: tuple[float, ...]) -> bytes:
    head = b"binary test".ljust(80, b" ") + struct.pack("<I", len(tri))
    return head + b"".join(struct.pack("<12fH", 0, 0, 1, *t, 0) for t in tri)


def _mesh(name: str, data: bytes, needle: str | None = None) -> dict:
    return {"files": {name: data}, "args": ["--mesh", "{tmp}/" + name],
            "needles": [name] + ([needle] if needle else [])}  # fmt: skip


TRI = (0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0)
NAN_TRI = (0.0, 0.0, 0.0, 1.0, 0.0, float("nan"), 0.0, 1.0, 0.0)
WALL_ARGS = ["--mesh", "{tmp}/wall.stl", "--region", "z>0", "--no-compare", "--solver", "2opt",
             "--program", "{tmp}/p.csv"]  # fmt: skip

# fmt: off
EXTRA_CASES = [
    # STL content: non-finite vertices (not "no facets"), garbage, a cut binary file
    Case("mesh-nan", **_mesh("nan.stl", _ascii_stl("0 0 0", "1 0 nan", "0 1 0"), "non-finite")),
    Case("mesh-inf", **_mesh("inf.stl", _ascii_stl("0 0 0", "1 0 inf", "0 1 0"), "non-finite")),
    Case("mesh-binary-nan", **_mesh("bnan.stl", _binary_stl(NAN_TRI), "non-finite")),
    Case("mesh-binary-truncated", **_mesh("bcut.stl", _binary_stl(TRI, TRI)[:-20])),
    Case("mesh-text", **_mesh("junk.stl", b"not an stl at all\n" * 3)),
    Case("mesh-degenerate", **_mesh("flat.stl", _ascii_stl("0 0 0", "1 0 0", "2 0 0"))),
    Case("mesh-no-facets", **_mesh("none.stl", b"solid e\nendsolid e\n")),
    # --region: malformed, empty, out of range
    Case("region-bogus", args=["--region", "bogus"], needles=["--region", "bogus"]),
    Case("region-short-box", args=["--region", "box:1,2,3"], needles=["--region"]),
    Case("region-reversed-box", args=["--region", "box:1,1,1,0,0,0"], needles=["--region"]),
    Case("region-nan", args=["--region", "z>nan"], needles=["--region"]),
    Case("region-normal-200", args=["--region", "normal:200"], needles=["--region"]),
    Case("region-empty-string", args=["--region", ""], needles=["--region"]),
    Case("region-selects-nothing", args=["--region", "z>99999"], needles=["selects no faces"]),
    # choices
    Case("formula-bad", args=["--formula", "bogus"], needles=["--formula", "exact"]),
    Case("fill-bad", args=["--fill", "bogus"], needles=["--fill", "linear"]),
    Case("metric-bad", args=["--metric", "halton"], needles=["--metric", "euclidean"]),
    Case("deposition-bad", args=["--deposition", "x"], needles=["--deposition", "gaussian"]),
    Case("solver-bad", args=["--solver", "lkh"], needles=["--solver"]),
    # outputs checked before the work
    Case("program-in-read-only-subfolder", args=["--program", str(READ_ONLY / "a/p.csv")],
         needles=["--program"]),
    Case("plot-png-read-only", args=["--plot", str(READ_ONLY / "main.png")], needles=["--plot"]),
    Case("plot-png-is-a-folder", setup=lambda t: (t / "fig.png").mkdir(),
         args=["--plot", "{tmp}/fig.png"], needles=["--plot"]),
    # an infeasible task: exit 1, nothing written
    Case("unreachable-wall", exit_code=1, quick=False, setup=lambda t: _wall(t),
         args=WALL_ARGS, needles=["no platform position can reach"]),
    Case("workers-0", args=["--workers", "0"], needles=["--workers"]),
]
# fmt: on


def _wall(tmp) -> None:
    """A 4 m tall wall: no platform height reaches all of it."""
    import trimesh

    wall = trimesh.creation.box(extents=(200, 1000, 4000))
    wall.apply_translation((0, 0, 2000))
    wall.export(tmp / "wall.stl")

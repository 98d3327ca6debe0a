"""``airis inspection mission`` for the contract tests (:mod:`tests.cli.contract`);
``airis inspection plan`` and ``table`` have their own cases in EXTRA_CASES (``command=``)."""

from __future__ import annotations

from airis.inspection.mould import blade_tip_path
from tests.cli.contract import Case, FileInput

COMMAND = ["inspection", "mission"]
#: a 0.1 m waypoint grid: the whole mission in about a second
QUICK_ARGS = ["--spacing", "0.1"]
SEEDED = True
TIMING_KEYS: list[str] = []

PLAN = ["inspection", "plan"]
TABLE = ["inspection", "table"]

FILE_FLAGS = {
    "--mesh": FileInput(".stl", sample=blade_tip_path()),
}
_NUM = ["nan", "inf", "-1", "1e300"]
NUMBER_FLAGS = {
    "--standoff": [*_NUM, "0"],
    "--spacing": [*_NUM, "0"],
    "--noise": _NUM,
    "--d-rpf": _NUM,
    "--d-pfw": _NUM,
    "--tool-offset": _NUM,
    "--workspace": ["nan,1,1", "1,2", "a,b,c", "-1,0.7,0.1", "0.45,0.7,inf"],
    "--mount": ["nan,0,0.7", "0,0", "0,0,1e300"],
}
OUTPUT_DIRS = ["--out", "--plot"]
OUTPUT_FILES = {"--program": ".csv", "--log": ".jsonl"}

# --------------------------------------------------------------------------- a user map

#: a 4 x 2 m map at 0.1 m (40 x 20 cells), free, with a wall column at x = 2.0-2.1 m open at
#: the top (a P2 PGM: 254 free, 0 occupied; the top row is the highest y)
_ROWS = []
for row in range(20):
    cells = ["254"] * 40
    if row >= 4:  # the wall leaves the top four rows (y >= 1.6 m) open
        cells[20] = "0"
    _ROWS.append(" ".join(cells))
PGM = ("P2\n40 20\n255\n" + "\n".join(_ROWS) + "\n").encode()
PGM_CLOSED = PGM.replace(b"P2\n40 20\n255\n", b"P2\n40 20\n255\n").replace(
    b"\n" + b" ".join([b"254"] * 40), b"\n" + b" ".join([b"254"] * 20 + [b"0"] + [b"254"] * 19)
)
MAP = (b"image: map.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
       b"occupied_thresh: 0.65\nfree_thresh: 0.196\n")  # fmt: skip
ZONES = (b"corridor:\n  - [[0.0, 0.6], [4.0, 0.6], [4.0, 1.4], [0.0, 1.4]]\n"
         b"restricted:\n  - [[0.0, 0.0], [4.0, 0.0], [4.0, 0.6], [0.0, 0.6]]\n"
         b"  - [[0.0, 1.4], [4.0, 1.4], [4.0, 2.0], [0.0, 2.0]]\n")  # fmt: skip
_USER = {"map.yaml": MAP, "map.pgm": PGM, "zones.yaml": ZONES}
_QUERY = ["--map", "{tmp}/map.yaml", "--zones", "{tmp}/zones.yaml", "--guard-rail", "0.1"]


def _files(**swap: bytes) -> dict[str, bytes]:
    out = dict(_USER)
    for name, data in swap.items():
        out[name.replace("_", ".")] = data
    return out


EXTRA_CASES = [
    # plan: the map YAML and its image
    Case("plan-map-missing", command=PLAN, quick=False, files=_files(),
         args=["--map", "{tmp}/nomap.yaml", "--zones", "{tmp}/zones.yaml", "--start", "0.5,1",
               "--goal", "3.5,1"], needles=["nomap.yaml"]),
    Case("plan-image-missing", command=PLAN, quick=False,
         files=_files(map_yaml=MAP.replace(b"map.pgm", b"gone.pgm")),
         args=[*_QUERY, "--start", "0.5,1", "--goal", "3.5,1"], needles=["gone.pgm"]),
    Case("plan-image-not-pgm", command=PLAN, quick=False,
         files=_files(map_pgm=b"\x89PNG\r\n\x1a\n" + bytes(64)),
         args=[*_QUERY, "--start", "0.5,1", "--goal", "3.5,1"], needles=["map.pgm"]),
    Case("plan-image-truncated", command=PLAN, quick=False, files=_files(map_pgm=PGM[:300]),
         args=[*_QUERY, "--start", "0.5,1", "--goal", "3.5,1"], needles=["map.pgm"]),
    Case("plan-map-no-resolution", command=PLAN, quick=False,
         files=_files(map_yaml=MAP.replace(b"resolution: 0.1\n", b"")),
         args=[*_QUERY, "--start", "0.5,1", "--goal", "3.5,1"], needles=["map.yaml"]),
    # plan: the zones
    Case("plan-zones-bad-polygon", command=PLAN, quick=False,
         files=_files(zones_yaml=b"corridor:\n  - [[0, 0], [1, 1], [1, 0], [0, 1]]\n"),
         args=[*_QUERY, "--start", "0.5,1", "--goal", "3.5,1"], needles=["zones.yaml"]),
    Case("plan-zones-two-points", command=PLAN, quick=False,
         files=_files(zones_yaml=b"station:\n  - [[0, 0], [1, 1]]\n"),
         args=[*_QUERY, "--start", "0.5,1", "--goal", "3.5,1"], needles=["zones.yaml"]),
    Case("plan-zones-unknown-key", command=PLAN, quick=False,
         files=_files(zones_yaml=b"corridors:\n  - [[0, 0], [1, 0], [1, 1]]\n"),
         args=[*_QUERY, "--start", "0.5,1", "--goal", "3.5,1"], needles=["zones.yaml"]),
    Case("plan-map-without-zones", command=PLAN, quick=False, files=_files(),
         args=["--map", "{tmp}/map.yaml", "--start", "0.5,1", "--goal", "3.5,1"],
         needles=["--zones"]),
    # plan: the query
    Case("plan-start-outside", command=PLAN, quick=False, files=_files(),
         args=[*_QUERY, "--start", "-1,1", "--goal", "3.5,1"], needles=["--start", "outside"]),
    Case("plan-goal-in-wall", command=PLAN, quick=False, files=_files(),
         args=[*_QUERY, "--start", "0.5,1", "--goal", "2.05,1"], needles=["--goal", "lethal"]),
    Case("plan-no-path", command=PLAN, quick=False, exit_code=1,
         files=_files(map_pgm=PGM_CLOSED),
         args=[*_QUERY, "--start", "0.5,1", "--goal", "3.5,1", "--planner", "astar"],
         needles=["no path", "expanded cells"]),
    Case("plan-start-not-a-point", command=PLAN, quick=False,
         args=["--start", "1,2,3", "--goal", "3,4"], needles=["--start"]),
    Case("plan-start-without-goal", command=PLAN, quick=False, args=["--start", "10,20"],
         needles=["--goal"]),
    Case("plan-unknown-planner", command=PLAN, quick=False, args=["--planner", "rrt"],
         needles=["--planner", "astar_zone"]),
    Case("plan-bad-traffic", command=PLAN, quick=False, args=["--traffic", "middle"],
         needles=["--traffic"]),
    Case("plan-bad-connectivity", command=PLAN, quick=False, args=["--connectivity", "6"],
         needles=["--connectivity"]),
    Case("plan-unknown-hall", command=PLAN, quick=False, args=["--hall", "hall99"],
         needles=["hall99"]),
    Case("plan-tuples-not-all", command=PLAN, quick=False, args=["--tuples", "some"],
         needles=["--tuples"]),
    Case("plan-costmap-out-suffix", command=PLAN, quick=False,
         args=["--costmap-out", "{tmp}/c.png"], needles=["--costmap-out"]),
    Case("plan-move-cost-nan", command=PLAN, quick=False, args=["--move-cost", "nan"],
         needles=["--move-cost"]),
    Case("plan-guard-rail-negative", command=PLAN, quick=False, args=["--guard-rail", "-1"],
         needles=["--guard-rail"]),
    # table
    Case("table-unknown-hall", command=TABLE, quick=False, args=["--hall", "hall42"],
         needles=["hall42"]),
    # mission: the mesh and the cloud
    Case("mesh-empty-stl", files={"e.stl": b"solid empty\nendsolid empty\n"},
         args=["--mesh", "{tmp}/e.stl"], needles=["e.stl"]),
    Case("mesh-unknown-suffix", files={"m.step": b"ISO-10303-21;\n"},
         args=["--mesh", "{tmp}/m.step"], needles=["m.step"]),
    Case("cloud-missing", args=["--cloud", "{tmp}/none.pcd"], needles=["none.pcd"]),
    Case("bad-tour", args=["--tour", "greedy"], needles=["--tour"]),
    Case("program-suffix", args=["--program", "{tmp}/p.txt"], needles=["--program"]),
]  # fmt: skip

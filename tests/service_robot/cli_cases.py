"""``airis service-robot navigate`` for the contract tests (:mod:`tests.cli.contract`);
``localize``, ``ik``, ``task`` and ``say`` have their own cases in EXTRA_CASES
(``command=``)."""

from __future__ import annotations

from airis.service_robot.world import world_path
from tests.cli.contract import Case, FileInput

COMMAND = ["service-robot", "navigate"]
#: one trial without people: a few seconds
QUICK_ARGS = ["--trials", "1", "--people", "0"]
SEEDED = True
TIMING_KEYS: list[str] = []

LOCALIZE = ["service-robot", "localize"]
IK = ["service-robot", "ik"]
TASK = ["service-robot", "task"]
SAY = ["service-robot", "say"]

FILE_FLAGS = {
    "--map": FileInput(".yaml", sample=world_path("apartment")),
}
_NUM = ["nan", "inf", "-1", "1e300"]
NUMBER_FLAGS = {
    "--trials": ["0", "-1", "a"],
    "--people": ["-1", "a"],
    "--beta1": _NUM,
    "--beta2": [*_NUM, "0"],
    "--lambda-tar": [*_NUM, "0"],
    "--delta-theta": [*_NUM, "0", "200"],
    "--c-v": [*_NUM, "0"],
    "--v-max": [*_NUM, "0"],
    "--time-limit": [*_NUM, "0"],
    "--start": ["nan,1", "1", "a,b", "1,2,3"],
}
OUTPUT_DIRS = ["--out", "--plot"]
OUTPUT_FILES: dict[str, str] = {}

#: a 4 x 2 m map at 0.1 m (40 x 20 cells): free, a wall column at x = 2.0-2.1 m
_ROWS = []
for _row in range(20):
    cells = ["254"] * 40
    cells[20] = "0"
    _ROWS.append(" ".join(cells))
PGM_CLOSED = ("P2\n40 20\n255\n" + "\n".join(_ROWS) + "\n").encode()
MAP = (b"image: map.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
       b"occupied_thresh: 0.65\nfree_thresh: 0.196\n")  # fmt: skip
_CLOSED = {"map.yaml": MAP, "map.pgm": PGM_CLOSED}
_LOG_HEAD = b"t,odom_x,odom_y,odom_yaw,r_0,r_1,r_2\n"

EXTRA_CASES = [
    # navigate
    Case("start-in-wall", args=["--start", "2.05,1", "--goal", "3.5,1", "--map",
                                "{tmp}/map.yaml"], files=_CLOSED, needles=["--start"]),
    Case("no-route", exit_code=1, args=["--start", "0.5,1", "--goal", "3.5,1", "--map",
                                        "{tmp}/map.yaml"], files=_CLOSED, needles=["no path"]),
    Case("goal-without-start", args=["--goal", "3,3"], needles=["--start"]),
    Case("unknown-place", args=["--start", "1,1", "--goal", "attic"], needles=["attic"]),
    Case("unknown-planner", args=["--planner", "rrt"], needles=["--planner", "ds+global"]),
    Case("unknown-sigma", args=["--sigma", "wide"], needles=["--sigma"]),
    Case("unknown-map", args=["--map", "castle"], needles=["castle"]),
    Case("map-size-mismatch", args=["--map", "{tmp}/map.yaml"],
         files={"map.yaml": MAP, "map.pgm": PGM_CLOSED[:-200]}, needles=["map.pgm"]),
    # localize
    Case("log-missing", command=LOCALIZE, quick=False, args=["--log", "{tmp}/none.csv"],
         needles=["none.csv"]),
    Case("log-ragged", command=LOCALIZE, quick=False,
         files={"log.csv": _LOG_HEAD + b"0,0,0,0,1,1,1\n0.1,0,0,0,1,1\n"},
         args=["--log", "{tmp}/log.csv"], needles=["log.csv:3"]),
    Case("log-bad-header", command=LOCALIZE, quick=False,
         files={"log.csv": b"time,x,y\n0,0,0\n"}, args=["--log", "{tmp}/log.csv"],
         needles=["log.csv"]),
    Case("log-time-backwards", command=LOCALIZE, quick=False,
         files={"log.csv": _LOG_HEAD + b"1,0,0,0,1,1,1\n0.5,0,0,0,1,1,1\n"},
         args=["--log", "{tmp}/log.csv"], needles=["log.csv"]),
    Case("particles-zero", command=LOCALIZE, quick=False, args=["--particles", "0"],
         needles=["--particles"]),
    Case("fov-nan", command=LOCALIZE, quick=False, args=["--lidar-fov", "nan"],
         needles=["--lidar-fov"]),
    # ik
    Case("ik-target-nan", command=IK, quick=False, args=["--target", "nan,0,0"],
         needles=["--target"]),
    Case("ik-target-2d", command=IK, quick=False, args=["--target", "1,2"], needles=["--target"]),
    Case("ik-both", command=IK, quick=False, files={"t.csv": b"x,y,z\n0.3,0,0\n"},
         args=["--target", "0.3,0,0", "--targets", "{tmp}/t.csv"], needles=["--target"]),
    Case("ik-csv-header", command=IK, quick=False, files={"t.csv": b"a,b,c\n1,2,3\n"},
         args=["--targets", "{tmp}/t.csv"], needles=["t.csv"]),
    Case("ik-csv-ragged", command=IK, quick=False, files={"t.csv": b"x,y,z\n0.3,0,0\n0.1,0\n"},
         args=["--targets", "{tmp}/t.csv"], needles=["t.csv:3"]),
    Case("ik-csv-missing", command=IK, quick=False, args=["--targets", "{tmp}/none.csv"],
         needles=["none.csv"]),
    Case("ik-zero-axis", command=IK, quick=False,
         files={"t.csv": b"x,y,z,ax,ay,az\n0.3,0,0,0,0,0\n"}, args=["--targets", "{tmp}/t.csv"],
         needles=["t.csv"]),
    Case("ik-limit", command=IK, quick=False, args=["--joint-limit", "0"],
         needles=["--joint-limit"]),
    # task
    Case("task-unknown", command=TASK, quick=False, positional=["dance"], needles=["dance"]),
    Case("task-episodes", command=TASK, quick=False, args=["--episodes", "0"],
         needles=["--episodes"]),
    Case("task-recall", command=TASK, quick=False, args=["--recall", "1.5"],
         needles=["--recall"]),
    Case("task-world-missing", command=TASK, quick=False,
         args=["--world", "{tmp}/none.yaml"], needles=["none.yaml"]),
    # say
    Case("say-world-missing", command=SAY, quick=False, args=["--world", "{tmp}/none.yaml"],
         needles=["none.yaml"]),
]  # fmt: skip

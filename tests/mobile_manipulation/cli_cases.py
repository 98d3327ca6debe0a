"""``airis mobile-manipulator`` for the contract tests (:mod:`tests.cli.contract`)."""

from pathlib import Path

from airis.core.robot import example_robot_urdf
from tests.cli.contract import READ_ONLY, Case, FileInput

DATA = Path(__file__).parent / "data"
#: the first 2 s of the paper's ellipse (Sec. 5.5) as a TUM file, and its start
ARC = DATA / "arc.tum"
ELLIPSE_START = "-1.3,0.56,0.0,0.24,0.0,-1.3962634015954636,1.9198621771937625,"
ELLIPSE_START += "-2.0943951023931953,-1.5707963267948966,0.0"


def _cut_mid_line(data: bytes) -> bytes:
    cut = data[: len(data) // 2]
    return cut[:-1] if cut.endswith(b"\n") else cut


COMMAND = ["mobile-manipulator"]
#: the ellipse (Sec. 5.5): 1001 control steps, about a second
QUICK_ARGS = ["--trajectory", "ellipse"]
SEEDED = False  # no randomness: the manipulability maxima use a fixed seed
TIMING_KEYS = ("us_per_step", "qp_median_ms")
FILE_FLAGS = {
    "--trajectory": FileInput(".tum", ARC, truncated=_cut_mid_line(ARC.read_bytes())),
    "--arm": FileInput(".urdf", example_robot_urdf("ur5")),
}
NUMBER_FLAGS = {"--a-zpj": None, "--start": None}
START = ELLIPSE_START.split(",")


def _start(i: int, value: str) -> str:
    v = list(START)
    v[i] = value
    return "--start=" + ",".join(v)


# fmt: off
EXTRA_CASES = [
    Case("start-nan-of-10", args=[_start(0, "nan")], needles=["--start", "finite"]),
    Case("start-inf-of-10", args=[_start(5, "inf")], needles=["--start", "finite"]),
    Case("start-huge", args=[_start(0, "1e300")], needles=["--start", "out of range"]),
    Case("start-outside-limits", args=[_start(3, "0.5")], needles=["--start", "outside"]),
    Case("start-count", args=["--start", "1,2,3"], needles=["--start", "10 values"]),
    Case("start-not-numbers", args=["--start", "a,b"], needles=["--start", "not numbers"]),
    Case("start-urdf-count", args=["--arm", "ur5", _start(0, "0")],
         needles=["--start", "9 values"]),
    Case("urdf-garbage", files={"garbage.urdf": b"<robot name='x'><link name='a'/><joint"},
         args=["--arm", "{tmp}/garbage.urdf"], needles=["garbage.urdf"]),
    Case("urdf-not-xml", files={"text.urdf": b"hello, robot\n"},
         args=["--arm", "{tmp}/text.urdf"], needles=["text.urdf"]),
    Case("urdf-no-ee-frame", args=["--arm", "ur5", "--ee-frame", "flange"],
         needles=["--ee-frame", "flange"]),
    Case("urdf-paper-pairs", args=["--arm", "ur5", "--self-collision", "paper"],
         needles=["--self-collision", "ITRI robot only"]),
    Case("tum-malformed", files={"bad.tum": b"0 0 0 0 0 0 0 1\n0.02 0 0 0 0 0 1\n"},
         args=["--trajectory", "{tmp}/bad.tum", "--start=" + ELLIPSE_START],
         needles=["bad.tum:2"]),
    Case("tum-without-start", args=["--trajectory", str(ARC)], needles=["--start"]),
    Case("tum-far-from-start", args=["--trajectory", str(ARC), _start(0, "-1.0")],
         needles=["arc.tum", "--start"]),
    Case("trajectory-empty-name", args=["--trajectory", ""], needles=["--trajectory"]),
    # Fig. 9: F = Omega_a alone fails on the Lissajous task; nothing is written
    Case("infeasible-fig9-arm", exit_code=1,
         args=["--trajectory", "lissajous", "--objective", "arm", "--out", "{tmp}/run",
               "--plot", "{tmp}/figs"],
         needles=["infeasible", "alpha"]),
    Case("infeasible-csv", exit_code=1,
         args=["--trajectory", "lissajous", "--objective", "arm", "--out", "{tmp}/j.csv"],
         needles=["infeasible"]),
    Case("out-csv-read-only", args=["--out", str(READ_ONLY / "joints.csv")], needles=["--out"]),
    Case("out-csv-is-a-folder", setup=lambda t: (t / "adir.csv").mkdir(),
         args=["--out", "{tmp}/adir.csv"], needles=["--out"]),
    Case("plot-png-read-only", args=["--plot", str(READ_ONLY / "run.png")], needles=["--plot"]),
    Case("plot-png-is-a-folder", setup=lambda t: (t / "adir.png").mkdir(),
         args=["--plot", "{tmp}/adir.png"], needles=["--plot"]),
]
# fmt: on

"""``airis slam run`` for the contract tests (:mod:`tests.cli.contract`); ``airis slam
simulate``'s own cases are EXTRA_CASES with their command."""

from __future__ import annotations

from pathlib import Path

from tests.cli.contract import READ_ONLY, Case, FileInput

COMMAND = ["slam", "run"]
#: three seconds of the corridor, the two IMU-free and IMU methods: a few seconds
QUICK_ARGS = ["--duration", "3", "--methods", "hsdlio,lidar_only"]
SEEDED = True
TIMING_KEYS = ["processing_s", "realtime_factor", "ms_per_scan", "stage_ms", "rays_per_s",
               "simulate_s"]  # fmt: skip

SIMULATE = ["slam", "simulate"]

#: a valid small scene: a box room and a straight walk (the truncated case cuts it)
SCENE = (
    b"boxes:\n"
    b"  - {center: [0, 0, -0.05], size: [20, 20, 0.1]}\n"
    b"  - {center: [0, 0, 3.05], size: [20, 20, 0.1]}\n"
    b"  - {center: [10.1, 0, 1.5], size: [0.2, 20, 3]}\n"
    b"  - {center: [-10.1, 0, 1.5], size: [0.2, 20, 3]}\n"
    b"  - {center: [0, 10.1, 1.5], size: [20, 0.2, 3]}\n"
    b"  - {center: [0, -10.1, 1.5], size: [20, 0.2, 3]}\n"
    b"  - {center: [3, 2, 1.0], size: [1, 1, 2], rpy_deg: [0, 0, 30]}\n"
    b"cylinders:\n"
    b"  - {base: [-3, -2, 0], radius: 0.3, height: 3}\n"
    b"trajectory:\n"
    b"  waypoints: [[-5, 0], [5, 0]]\n"
    b"  speed: 1.0\n"
)

EXTRINSICS = (
    b"lidar1: {xyz: [0, 0, 0], rpy_deg: [0, 0, 0]}\n"
    b"lidar2: {xyz: [-0.177, 0, -0.213], rpy_deg: [0, -77.94, 0]}\n"
    b"imu: {xyz: [-0.063, 0, -0.125], rpy_deg: [0, 0, 0]}\n"
)

FILE_FLAGS = {
    "--scene": FileInput(".yaml", truncated=SCENE[: SCENE.index(b"cylinders")] + b"  - {cen"),
    "--extrinsics": FileInput(".yaml", truncated=EXTRINSICS[:70]),
    "--groundtruth": FileInput(".tum", truncated=b"0.0 0 0 0 0 0 0 1\n0.1 0 0"),
}
NUMBER_FLAGS = {
    "--duration": ["nan", "inf", "-1", "1e300", "0"],
    "--x-imu": ["nan", "inf", "1e300"],
}
OUTPUT_DIRS = ["--out", "--plot"]


def _scene(body: bytes) -> dict[str, bytes]:
    return {"s.yaml": body}


def _bag(*, imu_stamps_bad: bool = False):
    """A small bag (one lidar, the IMU) written into the test folder as ``{tmp}/bag`` (a
    PointCloud2 without x/y/z: tests/core/test_bag.py, written below the writer)."""

    def make(tmp: Path) -> None:
        import numpy as np

        from airis.core.bag import write_bag
        from airis.core.pointcloud import POINT_DTYPE

        pts = np.zeros(50, POINT_DTYPE)
        pts["x"] = np.linspace(1, 5, 50)
        t = np.arange(40) * 0.005
        if imu_stamps_bad:
            t[7] = t[6]
        clouds = {"/lidar_201/points": [(0.1 * k, 0.1 * k + 0.11, pts, "l1") for k in range(2)]}
        imu = {"/imu/data": (t, np.tile([0, 0, 9.8], (40, 1)), np.zeros((40, 3)), "imu")}
        write_bag(tmp / "bag", clouds=clouds, imu=imu, gnss={})

    return make


EXTRA_CASES = [
    Case("scene-unknown", args=["--scene", "nosuchscene"], needles=["nosuchscene"]),
    Case("scene-box-without-size", args=["--scene", "{tmp}/s.yaml"],
         files=_scene(b"boxes:\n  - {center: [0, 0, 0]}\ntrajectory:\n"
                      b"  waypoints: [[0, 0], [1, 0]]\n  speed: 1\n"),
         needles=["s.yaml", "size"]),
    Case("scene-through-a-solid", args=["--scene", "{tmp}/s.yaml"],
         files=_scene(b"boxes:\n  - {center: [0, 0, 1.5], size: [1, 4, 3]}\ntrajectory:\n"
                      b"  waypoints: [[-5, 0], [5, 0]]\n  speed: 1\n"),
         needles=["s.yaml", "solid"]),
    Case("methods-unknown", args=["--methods", "hsdlio,loam"], needles=["--methods", "loam"]),
    Case("methods-empty", args=["--methods", " , "], needles=["--methods"]),
    Case("gps-unknown", args=["--gps", "maybe"], needles=["--gps"]),
    Case("topics-malformed", args=["--topics", "a,b"], needles=["--topics"]),
    Case("bag-missing", args=["--bag", "{tmp}/nobag"], needles=["nobag"]),
    Case("bag-not-a-bag", args=["--bag", "{tmp}/notabag"],
         setup=lambda t: (t / "notabag").mkdir(), needles=["notabag"]),
    Case("bag-topic-not-in-bag", args=["--bag", "{tmp}/bag", "--topics", "/x,/y,/imu/data"],
         setup=_bag(), needles=["/x", "/lidar_201/points"]),
    Case("bag-imu-stamps", args=["--bag", "{tmp}/bag"], setup=_bag(imu_stamps_bad=True),
         needles=["/imu/data", "not increasing"]),
    Case("groundtruth-with-a-scene", args=["--groundtruth", "{tmp}/g.tum"],
         files={"g.tum": b"0.0 0 0 0 0 0 0 1\n0.1 0 0 0 0 0 0 1\n"},
         needles=["--groundtruth", "--bag"]),
    # every method fails (a scene with nothing to see): exit 1
    Case("every-method-failed", args=["--scene", "{tmp}/s.yaml", "--methods", "lidar_only"],
         files=_scene(b"boxes:\n  - {center: [0, 0, -0.05], size: [4, 4, 0.1]}\n"
                      b"trajectory:\n  waypoints: [[0, 0], [1000, 0]]\n  speed: 20\n"),
         exit_code=1, needles=["every method failed"]),
    # simulate's own flags
    Case("simulate-read-only", command=SIMULATE, quick=False,
         args=["--duration", "1", "--out", str(READ_ONLY / "sim")], needles=["--out"]),
    Case("simulate-out-is-a-file", command=SIMULATE, quick=False, files={"afile": b"x"},
         args=["--duration", "1", "--out", "{tmp}/afile"], needles=["--out"]),
    Case("simulate-pcd-every", command=SIMULATE, quick=False, args=["--pcd-every", "-1"],
         needles=["--pcd-every"]),
    Case("simulate-scene-missing", command=SIMULATE, quick=False,
         args=["--scene", "{tmp}/missing.yaml"], needles=["missing.yaml"]),
    Case("simulate-duration", command=SIMULATE, quick=False, args=["--duration", "nan"],
         needles=["--duration"]),
]  # fmt: skip


def sample_scene(tmp: Path) -> Path:
    """The valid scene written into ``tmp`` (other tests use it)."""
    p = tmp / "scene.yaml"
    p.write_bytes(SCENE)
    return p

"""Dual-lidar inertial SLAM (HSDLIO, Xiao et al., paper 05): simulate the backpack's two
VLP-16s, IMU and GPS through a scene into a rosbag2, and run HSDLIO, its single-lidar and
lidar-only ablations and KISS-ICP on a simulated scene or on your own bag (rosbag2 MCAP or
sqlite3, ROS 1)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Annotated

import typer

from airis.cli.common import (
    AddressOpt,
    ExecutorKind,
    ExecutorOpt,
    JsonOpt,
    OutOpt,
    PlotOpt,
    SeedOpt,
    WorkersOpt,
)

#: Options fields whose flag is not ``--`` + the name with dashes
FLAGS = {"pcd_every": "--pcd-every", "x_imu": "--x-imu"}

app = typer.Typer(
    name="slam",
    help=__doc__,
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)


def _handled(fn: Callable) -> Callable:
    """:func:`airis.cli.common.handle_errors` for the commands of this group."""
    from airis.cli.common import handle_errors

    return handle_errors(fn, flags=FLAGS)


SceneOpt = Annotated[
    str, typer.Option(help="corridor, stairs, street (shipped) or a scene YAML file")
]
DurationOpt = Annotated[
    float | None, typer.Option(help="only the first S seconds of the trajectory")
]
XImuOpt = Annotated[
    float, typer.Option("--x-imu", help="x of the IMU in L1 in m (Eq. 7, garbled in print)")
]


def _fmt(v, spec: str = ".3f") -> str:
    return "-" if v is None else format(v, spec)


@app.command("simulate")
@_handled
def simulate_cmd(
    scene: SceneOpt = "corridor",
    seed: SeedOpt = 0,
    duration: DurationOpt = None,
    x_imu: XImuOpt = -0.063,
    pcd_every: Annotated[
        int, typer.Option("--pcd-every", help="also write every N-th raw sweep as PCD (0: none)")
    ] = 0,
    extrinsics: Annotated[
        Path | None,
        typer.Option(help="simulate this rig (extrinsics YAML) instead of the paper's"),
    ] = None,
    out: OutOpt = None,
    executor: ExecutorOpt = ExecutorKind.local,
    workers: WorkersOpt = None,
    address: AddressOpt = None,
    json_: JsonOpt = False,
) -> None:
    """Simulate the rig through a scene: DIR/bag (rosbag2 MCAP), DIR/groundtruth.tum,
    DIR/extrinsics.yaml and, with --pcd-every N, DIR/pcd/ (index.csv)."""
    from rich.console import Console
    from rich.table import Table

    from airis.cli.common import check_out_dir, emit_json, executor_for
    from airis.cli.progress import StageProgress
    from airis.slam.options import SimOptions
    from airis.slam.simulate import simulate

    options = SimOptions(scene=scene, seed=seed, duration=duration, x_imu=x_imu,
                         pcd_every=pcd_every,
                         extrinsics=None if extrinsics is None else str(extrinsics))  # fmt: skip
    check_out_dir(out)
    with (
        executor_for(executor, workers, address) as ex,
        StageProgress("slam simulate", quiet=json_) as prog,
    ):
        res = simulate(options, progress=prog, executor=ex)
    if out is not None:
        res.write(out)
    d = res.to_json()
    if json_:
        emit_json(d)
        return
    t = Table(title=f"simulated {d['scene']}: seed {d['seed']}")
    for col in ("duration (s)", "distance (m)", "L1 sweeps", "IMU samples", "GPS fixes",
                "rays/s", "× real time"):  # fmt: skip
        t.add_column(col, justify="right")
    t.add_row(f"{d['duration_s']:.1f}", f"{d['distance_m']:.1f}", str(d["scans"]),
              str(d["imu_samples"]), str(d["gps_fixes"]), f"{d['rays_per_s']:.3g}",
              f"{d['realtime_factor']:.1f}")  # fmt: skip
    Console().print(t)
    if out is not None:
        typer.echo(f"wrote {out}/bag, groundtruth.tum, extrinsics.yaml")


@app.command("run")
@_handled
def run_cmd(
    scene: SceneOpt = "corridor",
    bag: Annotated[
        Path | None,
        typer.Option(help="a rosbag2 folder (MCAP/sqlite3) or a ROS 1 .bag instead of a scene"),
    ] = None,
    groundtruth: Annotated[
        Path | None, typer.Option(help="the bag's reference trajectory of L1 (TUM)")
    ] = None,
    methods: Annotated[
        str,
        typer.Option(help="comma separated: hsdlio, single, lidar_only, kiss_icp, kiss_icp_dual"),
    ] = "hsdlio,single,lidar_only,kiss_icp,kiss_icp_dual",
    extrinsics: Annotated[
        Path | None,
        typer.Option(
            help="extrinsics YAML (without it: extrinsics.yaml beside the bag, else the "
            "paper's rig); with a scene, the simulated rig"
        ),
    ] = None,
    topics: Annotated[str | None, typer.Option(help="L1,L2,IMU[,GPS] topic names")] = None,
    gps: Annotated[
        str, typer.Option(metavar="<factor|ukf|off>", help="GPS fusion: factor, ukf or off")
    ] = "factor",
    seed: SeedOpt = 0,
    duration: DurationOpt = None,
    x_imu: XImuOpt = -0.063,
    plot: PlotOpt = None,
    out: OutOpt = None,
    executor: ExecutorOpt = ExecutorKind.local,
    workers: WorkersOpt = None,
    address: AddressOpt = None,
    json_: JsonOpt = False,
) -> None:
    """Run the methods on a simulated scene (the corridor unless --scene) or a bag and measure
    them: Eq. 10's closure, ATE, RPE, map completeness, time per scan."""
    from rich.console import Console
    from rich.table import Table

    from airis.cli.common import check_out_dir, check_plot, emit_json, executor_for
    from airis.cli.progress import StageProgress
    from airis.slam.options import PAPER_ROLE, Options
    from airis.slam.pipeline import run

    options = Options(scene=scene, bag=None if bag is None else str(bag),
                      groundtruth=None if groundtruth is None else str(groundtruth),
                      methods=methods, extrinsics=None if extrinsics is None else str(extrinsics),
                      topics=topics, gps=gps, seed=seed, duration=duration,
                      x_imu=x_imu)  # fmt: skip
    target = check_plot(plot)
    check_out_dir(out)
    with (
        executor_for(executor, workers, address) as ex,
        StageProgress("slam run", quiet=json_) as prog,
    ):
        res = run(options, progress=prog, executor=ex)
    if target is not None:
        res = res.with_plots(target.path)
    if out is not None:
        res.write(out)
    d = res.to_json()
    if json_:
        emit_json(d)
        return
    t = Table(title=f"{d['scene']}: {d['scans']} scans, {d['duration_s']:.1f} s, "
              f"{d['distance_m']:.1f} m")  # fmt: skip
    for col in ("method", "RTE (m)", "z_o (m)", "ATE (m)", "RPE (m)", "complete", "× real time",
                "ms/scan", "status"):  # fmt: skip
        t.add_column(col, justify="left" if col in ("method", "status") else "right")
    notes = []
    for name, f in d["methods"].items():
        role = PAPER_ROLE.get(name)
        label = name if role is None else f"{name} ({role})"
        t.add_row(label, _fmt(f["rte"]), _fmt(f["z_o"]), _fmt(f["ate_rmse"]),
                  _fmt(f["rpe_trans_m"]), _fmt(f["map_completeness"], ".2f"),
                  _fmt(f["realtime_factor"], ".2f"), _fmt(f["ms_per_scan"]["median"], ".1f"),
                  "FAIL" if f["failed"] else "ok")  # fmt: skip
        if f["failed"]:
            notes.append(f"{name} failed: {f['fail_reason']}")
    Console().print(t)
    for line in notes:
        typer.echo(line)

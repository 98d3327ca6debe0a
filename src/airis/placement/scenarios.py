"""Shipped scenarios: the five closed tool paths A-E at 0.1 and 0.2 m/s (runs A1 ... E2).

The paper's trajectories exist only as a picture (Fig. 3; ERRATA 12), so these are our
own paths in its spirit: lines, arcs, corners with stops, dwells, tangent-continuous
loops and a re-orienting tool, all within the UR3's reach above the table. Each path
is a small YAML file in ``airis/data/placement/paths`` (format:
:func:`airis.core.paths.load_path_spec`); a run samples it with the cosine speed profile
of :meth:`airis.core.paths.CartesianPath.sample`.
"""

from __future__ import annotations

import re
from importlib import resources
from pathlib import Path

import numpy as np

from airis.core.paths import load_path_spec
from airis.core.trajectory import PoseTrajectory, read_tum
from airis.errors import InputError

PATHS = ("A", "B", "C", "D", "E")
SPEEDS = {"1": 0.1, "2": 0.2}  #: run suffix -> tool speed [m/s] (paper Sec. 2.3)
RUNS = tuple(f"{p}{s}" for p in PATHS for s in SPEEDS)

DEFAULT_DT = 0.01  #: sampling step [s] (the paper's simulation step is not given)
DEFAULT_ACCEL = 1.0  #: peak tangential tool acceleration [m/s²] (not given)


def data_dir() -> Path:
    """Folder of the shipped placement data (paths/, cells/)."""
    return Path(str(resources.files("airis") / "data" / "placement"))


def path_file(name: str) -> Path:
    return data_dir() / "paths" / f"{name}.yaml"


def run_trajectory(
    run: str, *, dt: float = DEFAULT_DT, accel: float = DEFAULT_ACCEL
) -> PoseTrajectory:
    """The sampled trajectory of run ``A1`` ... ``E2``."""
    m = re.fullmatch(r"([A-E])([12])", run.upper())
    if m is None:
        raise InputError(f"unknown run {run!r}; choose one of {', '.join(RUNS)} or a .tum file")
    path = load_path_spec(path_file(m.group(1)))
    traj = path.sample(SPEEDS[m.group(2)], dt=dt, accel=accel)
    return PoseTrajectory(traj.t, traj.positions, traj.quaternions, name=run.upper())


MAX_POSE_STEP = 0.01  #: largest tool motion between two samples [m]
MAX_ROTATION_STEP = 0.05  #: largest tool rotation between two samples [rad]


def check_trajectory(
    traj: PoseTrajectory,
    source: str | Path,
    *,
    max_step: float = MAX_POSE_STEP,
    max_rotation: float = MAX_ROTATION_STEP,
) -> PoseTrajectory:
    """Reject trajectories the evaluation cannot treat faithfully (InputError naming the file).

    The joint velocities come from finite differences and collisions are checked at the
    samples, so consecutive poses must be close: at most ``max_step`` [m] and
    ``max_rotation`` [rad] apart. A trajectory that does not move at all has no wear to
    compare (every f_f is 0).
    """
    from airis.core.geometry import quat_angle_between

    dp = np.linalg.norm(np.diff(traj.positions, axis=0), axis=1)
    dr = quat_angle_between(traj.quaternions[:-1], traj.quaternions[1:])
    if dp.max(initial=0.0) < 1e-9 and dr.max(initial=0.0) < 1e-9:
        raise InputError("the trajectory does not move: nothing to compare", path=source)
    k = int(np.argmax(dp))
    if dp[k] > max_step:
        raise InputError(
            f"poses {k + 1} and {k + 2} (t = {traj.t[k]:.4g} s) are {dp[k] * 1e3:.1f} mm apart; "
            f"at most {max_step * 1e3:.0f} mm between samples: resample the trajectory",
            path=source,
        )
    k = int(np.argmax(dr))
    if dr[k] > max_rotation:
        raise InputError(
            f"poses {k + 1} and {k + 2} (t = {traj.t[k]:.4g} s) turn by {dr[k]:.3f} rad; "
            f"at most {max_rotation} rad between samples: resample the trajectory",
            path=source,
        )
    return traj


def resolve_trajectory(
    spec: str,
    *,
    speed: float | None = None,
    dt: float | None = None,
    accel: float | None = None,
) -> PoseTrajectory:
    """A run name (``A1``), a TUM file (``*.tum``/``*.txt``) or a path spec (``*.yaml``).

    Args:
        spec: what the user passed to ``--trajectory``.
        speed: tool speed for a YAML path spec [m/s] (default 0.1); not allowed for runs
            (their speed is in the name) or TUM files (their time stamps fix it).
        dt: sampling step for runs and path specs [s] (default 0.01).
        accel: peak tangential acceleration for runs and path specs [m/s²] (default 1).
    """
    p = Path(spec)
    is_yaml = p.suffix.lower() in (".yaml", ".yml")
    is_tum = not is_yaml and (bool(p.suffix) or p.exists())
    if speed is not None and not is_yaml:
        raise InputError(
            "--speed applies to path YAML files only (a run's speed is its "
            "suffix, a TUM file's speed is in its time stamps)"
        )
    if is_tum and (dt is not None or accel is not None):
        raise InputError("--dt and --accel apply to runs and path YAML files, not TUM files")
    for name, value in (("--speed", speed), ("--dt", dt), ("--accel", accel)):
        if value is not None and not (np.isfinite(value) and value > 0):
            raise InputError(f"{name} must be a positive number, got {value}")
    dt = DEFAULT_DT if dt is None else dt
    accel = DEFAULT_ACCEL if accel is None else accel
    if is_yaml:
        path = load_path_spec(p)
        traj = path.sample(0.1 if speed is None else speed, dt=dt, accel=accel)
        traj = PoseTrajectory(traj.t, traj.positions, traj.quaternions, name=p.stem)
        return check_trajectory(traj, p)
    if is_tum:
        traj = read_tum(p)
        traj = PoseTrajectory(traj.t, traj.positions, traj.quaternions, name=p.stem)
        return check_trajectory(traj, p)
    return run_trajectory(spec, dt=dt, accel=accel)

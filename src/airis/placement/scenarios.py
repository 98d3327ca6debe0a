"""Shipped scenarios: the five closed tool paths A-E at 0.1 and 0.2 m/s (runs A1 ... E2).

The paper's trajectories exist only as a picture (Fig. 3; ERRATA 12), so these are our
own paths in its spirit: lines, arcs, corners with stops, dwells, tangent-continuous
loops and a re-orienting tool, all within the UR3's reach above the table. Each path
is a small YAML file in ``airis/data/placement/paths`` (format:
:func:`airis.placement.paths.load_path_spec`); a run samples it with the cosine speed profile
of :meth:`airis.placement.paths.CartesianPath.sample`.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from airis.core.io import data_path
from airis.core.trajectory import PoseTrajectory, read_tum
from airis.errors import InputError
from airis.placement.options import trajectory_kind
from airis.placement.paths import load_path_spec

PATHS = ("A", "B", "C", "D", "E")
SPEEDS = {"1": 0.1, "2": 0.2}  #: run suffix -> tool speed [m/s] (paper Sec. 2.3)
RUNS = tuple(f"{p}{s}" for p in PATHS for s in SPEEDS)

DEFAULT_DT = 0.01  #: sampling step [s] (the paper's simulation step is not given)
DEFAULT_ACCEL = 1.0  #: peak tangential tool acceleration [m/s²] (not given)


def path_file(name: str) -> Path:
    """The shipped path spec of path ``A`` ... ``E``."""
    return data_path("placement", "paths", f"{name}.yaml")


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
    sampled: bool = False,
) -> PoseTrajectory:
    """Reject trajectories the evaluation cannot treat faithfully (InputError naming the file).

    The joint velocities come from finite differences and collisions are checked at the
    samples, so consecutive poses must be close: at most ``max_step`` [m] and
    ``max_rotation`` [rad] apart. A trajectory that does not move at all has no wear to
    compare (every f_f is 0). ``sampled``: the trajectory was sampled from a path with
    step ``dt`` (a run or a path YAML), so a too-large step names ``dt``.
    """
    from airis.core.geometry import quat_angle_between

    dp = np.linalg.norm(np.diff(traj.positions, axis=0), axis=1)
    dr = quat_angle_between(traj.quaternions[:-1], traj.quaternions[1:])
    if dp.max(initial=0.0) < 1e-9 and dr.max(initial=0.0) < 1e-9:
        raise InputError("the trajectory does not move: nothing to compare", path=source)
    fix = "use a smaller dt" if sampled else "resample the trajectory"
    param = "dt" if sampled else None
    k = int(np.argmax(dp))
    if dp[k] > max_step:
        raise InputError(
            f"poses {k + 1} and {k + 2} (t = {traj.t[k]:.4g} s) are {dp[k] * 1e3:.1f} mm apart; "
            f"at most {max_step * 1e3:.0f} mm between samples: {fix}",
            path=source,
            param=param,
        )
    k = int(np.argmax(dr))
    if dr[k] > max_rotation:
        raise InputError(
            f"poses {k + 1} and {k + 2} (t = {traj.t[k]:.4g} s) turn by {dr[k]:.3f} rad; "
            f"at most {max_rotation} rad between samples: {fix}",
            path=source,
            param=param,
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

    The values are those of :class:`airis.placement.options.Options` (checked there:
    ``speed`` only for a path YAML, ``dt``/``accel`` not for a TUM file).

    Args:
        spec: what the user passed to ``--trajectory``.
        speed: tool speed for a YAML path spec [m/s] (default 0.1).
        dt: sampling step for runs and path specs [s] (default 0.01).
        accel: peak tangential acceleration for runs and path specs [m/s²] (default 1).
    """
    p = Path(spec)
    kind = trajectory_kind(spec)
    dt = DEFAULT_DT if dt is None else dt
    accel = DEFAULT_ACCEL if accel is None else accel
    if kind == "yaml":
        path = load_path_spec(p)
        traj = path.sample(0.1 if speed is None else speed, dt=dt, accel=accel)
        traj = PoseTrajectory(traj.t, traj.positions, traj.quaternions, name=p.stem)
        return check_trajectory(traj, p, sampled=True)
    if kind == "tum":
        traj = read_tum(p)
        traj = PoseTrajectory(traj.t, traj.positions, traj.quaternions, name=p.stem)
        return check_trajectory(traj, p)
    traj = run_trajectory(spec, dt=dt, accel=accel)
    return check_trajectory(traj, traj.name, sampled=True)

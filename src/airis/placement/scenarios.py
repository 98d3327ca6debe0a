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


def resolve_trajectory(
    spec: str,
    *,
    speed: float | None = None,
    dt: float = DEFAULT_DT,
    accel: float = DEFAULT_ACCEL,
) -> PoseTrajectory:
    """A run name (``A1``), a TUM file (``*.tum``/``*.txt``) or a path spec (``*.yaml``).

    Args:
        spec: what the user passed to ``--trajectory``.
        speed: tool speed for a YAML path spec [m/s] (default 0.1).
        dt: sampling step for path specs [s].
        accel: peak tangential acceleration for path specs [m/s²].
    """
    p = Path(spec)
    if p.suffix.lower() in (".yaml", ".yml"):
        path = load_path_spec(p)
        traj = path.sample(speed or 0.1, dt=dt, accel=accel)
        return PoseTrajectory(traj.t, traj.positions, traj.quaternions, name=p.stem)
    if p.suffix or p.exists():
        traj = read_tum(p)
        return PoseTrajectory(traj.t, traj.positions, traj.quaternions, name=p.stem)
    return run_trajectory(spec, dt=dt, accel=accel)

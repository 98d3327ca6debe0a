"""The figures of one SLAM run, counterparts of paper 05's Figs. 7-14: the trajectories
from above (Figs. 10, 12, 14), the height over time (Fig. 13) and the maps seen from above
and from the side (Figs. 7-9, 11: the vertical lidar's floor and ceiling). Each method is
moved onto the ground truth by its ATE alignment."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from airis.core.plotting import pyplot, save_png
from airis.core.trajectory_metrics import ate
from airis.errors import InputError

__all__ = ["FIGURES", "draw"]

#: the figures a folder gets; the first is the main one (a single ``--plot x.png``)
FIGURES = ("trajectories.png", "height.png", "maps.png")
_COLORS = {"hsdlio": "tab:red", "single": "tab:blue", "lidar_only": "black",
           "kiss_icp": "tab:green", "kiss_icp_dual": "tab:olive"}  # fmt: skip
#: most map points drawn per method
_MAX_POINTS = 60_000


def _aligned(res) -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """method → (stamps, aligned positions, aligned map)."""
    gt = res.log.groundtruth
    out = {}
    for name, est in res.estimates.items():
        traj = est.trajectory()
        A = np.eye(4)
        if gt is not None:
            try:
                A = ate(traj, gt, align="se3").alignment
            except InputError:  # too short to align: as estimated
                A = np.eye(4)
        p = traj.positions @ A[:3, :3].T + A[:3, 3]
        m = est.map_xyz @ A[:3, :3].T + A[:3, 3] if len(est.map_xyz) else est.map_xyz
        out[name] = (traj.t, p, m)
    return out


def _trajectories(res, data, path: Path) -> Path:
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8, 6))
    gt = res.log.groundtruth
    if gt is not None:
        ax.plot(gt.positions[:, 0], gt.positions[:, 1], color="0.6", lw=3, label="ground truth")
    for name, (_, p, _) in data.items():
        f = res.figures[name]
        tag = " (fail)" if f["failed"] else ""
        ax.plot(p[:, 0], p[:, 1], color=_COLORS.get(name), lw=1.2, label=f"{name}{tag}")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"{res.log.name}: trajectories, SE(3)-aligned (Figs. 10, 12, 14)")
    ax.legend(fontsize=8)
    return save_png(fig, path)


def _height(res, data, path: Path) -> Path:
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8, 4))
    gt = res.log.groundtruth
    if gt is not None:
        ax.plot(gt.t - gt.t[0], gt.positions[:, 2], color="0.6", lw=3, label="ground truth")
    t0 = gt.t[0] if gt is not None else None
    for name, (t, p, _) in data.items():
        ax.plot(t - (t0 if t0 is not None else t[0]), p[:, 2], color=_COLORS.get(name), lw=1.2,
                label=name)  # fmt: skip
    ax.set_xlabel("time (s)")
    ax.set_ylabel("z (m)")
    ax.set_title(f"{res.log.name}: height (Fig. 13)")
    ax.legend(fontsize=8)
    return save_png(fig, path)


def _maps(res, data, path: Path) -> Path:
    plt = pyplot()
    names = [n for n in ("hsdlio", "single", "lidar_only") if n in data] or list(data)[:2]
    fig, axes = plt.subplots(2, len(names), figsize=(5 * len(names), 7), squeeze=False)
    rng = np.random.default_rng(0)
    for k, name in enumerate(names):
        m = data[name][2]
        if len(m) > _MAX_POINTS:
            m = m[rng.choice(len(m), _MAX_POINTS, replace=False)]
        top, side = axes[0, k], axes[1, k]
        top.scatter(m[:, 0], m[:, 1], s=0.2, c=m[:, 2], cmap="viridis")
        top.set_aspect("equal", adjustable="datalim")
        top.set_title(f"{name}: map from above")
        side.scatter(m[:, 0], m[:, 2], s=0.2, c="k")
        side.set_aspect("equal", adjustable="datalim")
        side.set_title(f"{name}: side view (x-z)")
        side.set_xlabel("x (m)")
    fig.suptitle(f"{res.log.name}: maps (Figs. 7-9, 11)")
    return save_png(fig, path)


def draw(res, folder: Path, only: Path | None = None) -> list[Path]:
    """Draw the figures into ``folder`` (or only the trajectories, at ``only``)."""
    data = _aligned(res)
    if only is not None:
        return [_trajectories(res, data, only)]
    folder.mkdir(parents=True, exist_ok=True)
    return [_trajectories(res, data, folder / FIGURES[0]), _height(res, data, folder / FIGURES[1]),
            _maps(res, data, folder / FIGURES[2])]  # fmt: skip

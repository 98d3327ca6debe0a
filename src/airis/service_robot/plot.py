"""The figures of ``airis service-robot``, counterparts of paper 03's Fig. 11 (the heading
field and speed attractor of two obstacle scenes) and Fig. 12 (Q-learning on three
mazes), and the navigation trials' paths over the map."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from airis.core.plotting import pyplot, save_png

__all__ = ["draw_fig11", "draw_fig12", "draw_trajectories"]


def _extent(grid) -> list[float]:
    x0, y0 = grid.origin[0], grid.origin[1]
    return [x0, x0 + grid.width * grid.resolution, y0, y0 + grid.height * grid.resolution]


def draw_fig11(fields: Sequence, path: str | Path) -> Path:
    """Fig. 11: one column per :class:`~airis.service_robot.fig11.SceneField`: the scan
    with the repellers, the repellers over φ, attractor + Σ repellers = dφ/dt, and the
    speed attractor."""
    plt = pyplot()
    fig, axes = plt.subplots(4, len(fields), figsize=(4.2 * len(fields), 11), squeeze=False)
    for j, f in enumerate(fields):
        deg = np.degrees(f.phi)
        ax = axes[0, j]
        ax.scatter(f.scan_xy[:, 0], f.scan_xy[:, 1], s=2, c="tab:blue", label="lidar")
        for x, y, r in f.obstacles:
            if r > 0:
                ax.add_patch(plt.Circle((x, y), r, color="tab:red", alpha=0.4))
        ax.add_patch(plt.Circle((0, 0), 1.5, fill=False, ls="--", color="grey"))
        ax.arrow(0, 0, 0.6 * np.cos(f.chosen_heading), 0.6 * np.sin(f.chosen_heading),
                 width=0.02, color="k")  # fmt: skip
        ax.plot([0, 0.6 * np.cos(f.psi_target)], [0, 0.6 * np.sin(f.psi_target)], "m:")
        ax.set_aspect("equal")
        ax.set_xlim(-2, 2)
        ax.set_ylim(-2, 2)
        ax.set_title(f"scene {f.scene}, sigma {f.sigma}")
        ax = axes[1, j]
        for row in f.each:
            ax.plot(deg, row, lw=0.8)
        ax.set_ylabel("f_obs,i (rad/s)")
        ax = axes[2, j]
        ax.plot(deg, f.attractor, color="m", label="attractor")
        ax.plot(deg, f.repulsion, color="g", label="sum of repellers")
        ax.plot(deg, f.field, color="k", label="dphi/dt")
        ax.axhline(0, color="grey", lw=0.5)
        for s in f.stable:
            ax.axvline(np.degrees(s), color="k", ls=":", lw=0.8)
        ax.set_xlabel("phi (deg)")
        ax.legend(fontsize=7)
        ax = axes[3, j]
        ax.plot(f.speed, f.speed_rate, color="tab:orange")
        ax.axhline(0, color="grey", lw=0.5)
        ax.axvline(f.v_des, color="k", ls=":")
        ax.set_xlabel("v (m/s)")
        ax.set_ylabel("dv/dt (m/s2)")
    return save_png(fig, path)


def draw_fig12(curves: dict[str, dict[str, Sequence[float]]], path: str | Path) -> Path:
    """Fig. 12 as curves: per maze the (smoothed) success rate over episodes, learnt from
    scratch and with transfer. ``curves[maze][mode]`` is the per-episode series."""
    plt = pyplot()
    fig, axes = plt.subplots(1, len(curves), figsize=(4 * len(curves), 3.2), squeeze=False)
    for ax, (maze, modes) in zip(axes[0], curves.items(), strict=True):
        for mode, ys in modes.items():
            ax.plot(np.arange(1, len(ys) + 1), ys, label=mode)
        ax.set_title(maze)
        ax.set_xlabel("episode")
        ax.set_ylim(-0.05, 1.05)
        ax.legend(fontsize=7)
    axes[0, 0].set_ylabel("success rate")
    return save_png(fig, path)


def draw_trajectories(grid, trials: Sequence[dict], path: str | Path, title: str = "") -> Path:
    """The trials' trajectories over the map (green: success, red: failure or collision)."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 7 * grid.height / max(grid.width, 1)))
    occ = np.where(grid.occupancy < 0, 0.5, grid.occupancy / 100.0)
    ax.imshow(1.0 - occ, cmap="gray", origin="lower", extent=_extent(grid), vmin=0, vmax=1)
    for t in trials:
        traj = np.asarray(t.get("trajectory") or [], float)
        ok = t.get("success") and not t.get("collided")
        if traj.size:
            ax.plot(traj[:, 1], traj[:, 2], lw=0.8, color="tab:green" if ok else "tab:red")
        ax.plot(*t["start"][:2], "b.", ms=4)
        ax.plot(*t["goal"][:2], "kx", ms=4)
    ax.set_aspect("equal")
    ax.set_title(title)
    return save_png(fig, path)

"""Plots of a placement search (PNG, matplotlib Agg): the f_f heatmap over valid
locations (paper Fig. 6), the per-joint wear of best vs worst (Fig. 7), joint-3
velocity/torque/power along the path (Fig. 8) and the f_f box plot (Fig. 5)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from airis.core.plotting import pyplot as _plt
from airis.core.plotting import save_png
from airis.placement.evaluate import JointTrace
from airis.placement.search import PlacementResult


def _save(fig, path: str | Path) -> Path:
    return save_png(fig, path, dpi=110)


def plot_heatmap(
    result: PlacementResult,
    path: str | Path,
    tool_positions: np.ndarray | None = None,
    title: str = "",
) -> Path:
    """3-D scatter of valid base locations coloured by f_f (green best → red worst),
    with B and W marked, plus a top view (x-y) of the per-column minimum f_f."""
    plt = _plt()
    valid = result.valid
    P = np.array([r.base for r in valid])
    f = np.array([r.f_f for r in valid])
    best, worst = result.best, result.worst
    fig = plt.figure(figsize=(12, 5.2))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    sc = ax.scatter(P[:, 0], P[:, 1], P[:, 2], c=f, cmap="RdYlGn_r", s=8, alpha=0.6)
    if tool_positions is not None:
        ax.plot(*tool_positions.T, color="k", lw=1.5, label="tool path")
    ax.scatter(*best.base, color="green", s=120, marker="*", edgecolor="k", label="B (best)")
    ax.scatter(*worst.base, color="red", s=120, marker="X", edgecolor="k", label="W (worst)")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.legend(loc="upper left", fontsize=8)
    fig.colorbar(sc, ax=ax, shrink=0.6, label="f_f")
    ax2 = fig.add_subplot(1, 2, 2)
    step = result.step
    key = np.round(P[:, :2] / step).astype(int)
    cols: dict[tuple[int, int], float] = {}
    for k, v in zip(map(tuple, key), f, strict=True):
        cols[k] = min(cols.get(k, np.inf), v)
    xy = np.array(list(cols)) * step
    im = ax2.scatter(xy[:, 0], xy[:, 1], c=list(cols.values()), cmap="RdYlGn_r", s=25, marker="s")
    if tool_positions is not None:
        ax2.plot(tool_positions[:, 0], tool_positions[:, 1], color="k", lw=1.5)
    ax2.plot(*best.base[:2], "g*", ms=16, mec="k")
    ax2.plot(*worst.base[:2], "rX", ms=12, mec="k")
    ax2.set_aspect("equal")
    ax2.set_xlabel("x [m]")
    ax2.set_ylabel("y [m]")
    ax2.set_title("top view: min f_f over z")
    fig.colorbar(im, ax=ax2, shrink=0.8, label="f_f")
    fig.suptitle(title or f"{result.method}: {len(valid)} valid locations")
    return _save(fig, path)


def plot_wear_bars(result: PlacementResult, path: str | Path, title: str = "") -> Path:
    """Relative wear w_j of the best and worst location and their f_f (paper Fig. 7)."""
    plt = _plt()
    b, w = result.best, result.worst
    fig, ax = plt.subplots(figsize=(7, 3.6))
    x = np.arange(7)
    labels = [f"w{j + 1}" for j in range(6)] + ["f_f"]
    ax.bar(x - 0.2, [*b.wear, b.f_f], 0.4, color="tab:green", label="best (B)")
    ax.bar(x + 0.2, [*w.wear, w.f_f], 0.4, color="tab:red", label="worst (W)")
    ax.set_xticks(x, labels)
    ax.set_ylabel("relative wear w_j, f_f [s]")
    ax.legend()
    ax.set_title(title)
    return _save(fig, path)


def plot_joint_trace(
    best: JointTrace, worst: JointTrace, path: str | Path, joint: int = 2, title: str = ""
) -> Path:
    """ω_j, τ_j and power ω_j τ_j along the path for best and worst (paper Fig. 8)."""
    plt = _plt()
    fig, axs = plt.subplots(3, 1, figsize=(8, 6.5), sharex=True)
    for tr, color, name in ((best, "tab:green", "B"), (worst, "tab:red", "W")):
        axs[0].plot(tr.t, tr.qd[:, joint], color=color, label=name)
        axs[1].plot(tr.t, tr.tau[:, joint], color=color, label=name)
        axs[2].plot(tr.t, tr.qd[:, joint] * tr.tau[:, joint], color=color, label=name)
    axs[0].set_ylabel(f"ω{joint + 1} [rad/s]")
    axs[1].set_ylabel(f"τ{joint + 1} [N·m]")
    axs[2].set_ylabel(f"ω{joint + 1}τ{joint + 1} [W]")
    axs[2].set_xlabel("t [s]")
    axs[0].legend()
    axs[0].set_title(title)
    return _save(fig, path)


def plot_boxplot(results: dict[str, PlacementResult], path: str | Path) -> Path:
    """Distribution of f_f over valid locations per run (paper Fig. 5)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(9, 4))
    names = list(results)
    data = [[r.f_f for r in results[n].valid] for n in names]
    ax.boxplot(data, showmeans=True)
    ax.set_xticks(range(1, len(names) + 1), names)
    ax.set_ylabel("f_f")
    ax.set_title("f_f over all valid base locations")
    return _save(fig, path)

"""Plots of a painting program (PNG, matplotlib Agg): the targets and normals, the partition
with the platform stops and their workspace circles (the main figure), each zone's spray
tour, and the film-thickness map (paper 04's Figs. 21-27 analogues)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from airis.core.plotting import pyplot as _plt
from airis.core.plotting import save_png, single_figure

#: the figure a ``--plot FILE.png`` writes
MAIN_FIGURE = "partition.png"


def _save(fig, path: Path) -> Path:
    return save_png(fig, path, dpi=100)


def plot_points(res, path: Path) -> Path:
    """The spray targets and (a sample of) their normals in 3-D."""
    plt = _plt()
    tgt, nrm = res.program[:, 10:13], res.program[:, 13:16]
    fig = plt.figure(figsize=(9, 6))
    ax = fig.add_subplot(projection="3d")
    ax.scatter(*tgt.T, s=1, c=tgt[:, 2], cmap="viridis")
    k = slice(None, None, max(1, len(tgt) // 400))
    ax.quiver(*tgt[k].T, *(80 * nrm[k]).T, color="tab:red", linewidth=0.5)
    ax.set_title(f"{len(tgt)} spray targets and normals [mm]")
    return _save(fig, path)


def plot_partition(res, path: Path) -> Path:
    """The zones, the platform stops (their order as the line) and the workspace circles."""
    from airis.painting.workspace import workspace_cylinder

    plt = _plt()
    zone, tgt = res.program[:, 0].astype(int), res.program[:, 10:13]
    r_cyl = res.cylinder_radius or workspace_cylinder().radius
    fig, ax = plt.subplots(figsize=(9, 7))
    for z in np.unique(zone):
        sel = zone == z
        ax.scatter(tgt[sel, 0], tgt[sel, 1], s=2, label=f"C{z + 1}")
    for i, s in enumerate(res.stops):
        ax.add_patch(plt.Circle(s[:2], r_cyl, fill=False, ls="--", lw=0.8))
        ax.plot(*s[:2], "k^")
        ax.annotate(f"C{i + 1}", s[:2], textcoords="offset points", xytext=(4, 4))
    order = res.stops[res.platform_order, :2]
    ax.plot(order[:, 0], order[:, 1], "k-", lw=1, alpha=0.6)
    ax.set_aspect("equal")
    ax.set_title("partition: zones, platform stops (order as the line), workspace circles")
    ax.legend(fontsize=7, markerscale=4)
    return _save(fig, path)


def plot_tours(res, path: Path) -> Path:
    """Each zone's spray tour in execution order."""
    plt = _plt()
    zone, tgt = res.program[:, 0].astype(int), res.program[:, 10:13]
    fig, ax = plt.subplots(figsize=(9, 7))
    for z in res.platform_order:
        sel = zone == z
        ax.plot(tgt[sel, 0], tgt[sel, 1], lw=0.5)
    ax.set_aspect("equal")
    ax.set_title("spray tour per zone (execution order)")
    return _save(fig, path)


def plot_thickness(res, path: Path) -> Path:
    """The film-thickness map on the region's sample points."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(9, 7))
    sc = ax.scatter(res.samples[:, 0], res.samples[:, 1], c=res.thickness_values, s=1,
                    cmap="magma")  # fmt: skip
    fig.colorbar(sc, ax=ax, label="film thickness (model units)")
    ax.set_aspect("equal")
    th = res.thickness
    ax.set_title(f"thickness: mean {th['mean']:.2f}, min {th['min']:.2f}, max {th['max']:.2f}, "
                 f"CV {th['cv']:.3f}")  # fmt: skip
    return _save(fig, path)


#: every figure by file name, in the order they are written
FIGURES: dict[str, Callable[[object, Path], Path]] = {
    "points.png": plot_points,
    "partition.png": plot_partition,
    "tours.png": plot_tours,
    "thickness.png": plot_thickness,
}


def plot_all(res, folder: str | Path) -> list[Path]:
    """Write ``points.png``, ``partition.png``, ``tours.png`` and ``thickness.png``."""
    folder = Path(folder)
    return [fn(res, folder / name) for name, fn in FIGURES.items()]


def write_figures(res, path: Path) -> list[Path]:
    """All figures into folder ``path``, or the main one (:data:`MAIN_FIGURE`) when
    ``path`` ends in ``.png``."""
    if single_figure(path):
        return [FIGURES[MAIN_FIGURE](res, path)]
    return plot_all(res, path)

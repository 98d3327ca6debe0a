"""Plots of a painting program (PNG, matplotlib Agg): the targets and normals, the partition
with the platform stops and their workspace circles, each zone's spray tour, and the
film-thickness map (paper 04's Figs. 21-27 analogues)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from airis.core.plotting import pyplot as _plt
from airis.core.plotting import save_png


def _save(fig, path: Path) -> Path:
    return save_png(fig, path, dpi=100)


def plot_all(res, folder: str | Path, *, cylinder_radius: float | None = None) -> list[Path]:
    """Write ``points.png``, ``partition.png``, ``tours.png`` and ``thickness.png``."""
    from airis.painting.workspace import workspace_cylinder

    plt = _plt()
    folder = Path(folder)
    P = res.program
    zone, tgt, nrm = P[:, 0].astype(int), P[:, 10:13], P[:, 13:16]
    r_cyl = cylinder_radius or workspace_cylinder().radius
    out = []
    fig = plt.figure(figsize=(9, 6))
    ax = fig.add_subplot(projection="3d")
    ax.scatter(*tgt.T, s=1, c=tgt[:, 2], cmap="viridis")
    k = slice(None, None, max(1, len(tgt) // 400))
    ax.quiver(*tgt[k].T, *(80 * nrm[k]).T, color="tab:red", linewidth=0.5)
    ax.set_title(f"{len(tgt)} spray targets and normals [mm]")
    out.append(_save(fig, folder / "points.png"))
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
    out.append(_save(fig, folder / "partition.png"))
    fig, ax = plt.subplots(figsize=(9, 7))
    for z in res.platform_order:
        sel = zone == z
        ax.plot(tgt[sel, 0], tgt[sel, 1], lw=0.5)
    ax.set_aspect("equal")
    ax.set_title("spray tour per zone (execution order)")
    out.append(_save(fig, folder / "tours.png"))
    fig, ax = plt.subplots(figsize=(9, 7))
    sc = ax.scatter(res.samples[:, 0], res.samples[:, 1], c=res.thickness_values, s=1,
                    cmap="magma")  # fmt: skip
    fig.colorbar(sc, ax=ax, label="film thickness (model units)")
    ax.set_aspect("equal")
    th = res.thickness
    ax.set_title(f"thickness: mean {th['mean']:.2f}, min {th['min']:.2f}, max {th['max']:.2f}, "
                 f"CV {th['cv']:.3f}")  # fmt: skip
    out.append(_save(fig, folder / "thickness.png"))
    return out

"""Figures of paper 06 (Kang, Choi & Jung 2021, Figs. 9-12): a map, its RRT tree and paths.

Matplotlib (Agg backend, imported lazily) draws the obstacles in black with a yellow
outline as in the paper, the start in green, the goal in purple, the tree in light grey,
each path in its own colour and the visibility-graph optimum dashed.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from airis.core.plotting import pyplot, save_png

if TYPE_CHECKING:
    from airis.planning.polygon_map import PolygonMap
    from airis.planning.rrt import Tree

_COLOURS = ("tab:red", "tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown")


def plot_paths(
    m: PolygonMap,
    paths: dict[str, np.ndarray],
    out_png: str | Path,
    *,
    tree: Tree | None = None,
    optimum: np.ndarray | None = None,
    title: str = "",
) -> Path:
    """Draw ``m`` with ``paths`` (label → ``(k, 2)``) and write a PNG atomically.

    Args:
        m: the map.
        paths: labelled paths, drawn in order.
        out_png: output file.
        tree: the RRT tree (drawn underneath), optional.
        optimum: the visibility-graph optimum path, optional.
        title: figure title.

    Returns:
        The written path.
    """
    from matplotlib.collections import LineCollection
    from matplotlib.patches import Polygon as MplPolygon

    from airis.planning.postprocess import path_length

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 6.4), dpi=100)
    x0, y0, x1, y1 = m.bounds
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    for poly in m.obstacles:
        ax.add_patch(MplPolygon(poly, closed=True, facecolor="black", edgecolor="gold", lw=1.0))
    if tree is not None and len(tree.nodes) > 1:
        segs = tree.edges()[:, :, :2]
        ax.add_collection(LineCollection(segs, colors="0.75", linewidths=0.5, zorder=1))
    if optimum is not None and len(optimum):
        ax.plot(
            *np.asarray(optimum).T,
            "k--",
            lw=1.2,
            zorder=3,
            label=f"optimum ({path_length(optimum):.0f})",
        )
    for (label, p), c in zip(paths.items(), _COLOURS * 4, strict=False):
        p = np.asarray(p)
        if len(p):
            ax.plot(*p.T, "-", color=c, lw=1.5, zorder=4, label=f"{label} ({path_length(p):.0f})")
    ax.plot(*m.start, "o", color="limegreen", ms=9, zorder=5)
    ax.plot(*m.goal, "o", color="purple", ms=9, zorder=5)
    ax.set_title(title or m.name)
    ax.legend(loc="best", fontsize=7)
    return save_png(fig, out_png)

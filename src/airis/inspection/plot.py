"""The figures of ``airis inspection``, counterparts of paper 02's Fig. 3a (the zone
costmap), Fig. 6 (default vs right-hand paths), Fig. 12 (the planners' potentials) and
Fig. 15a (the workpiece segmentation)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from airis.core.plotting import pyplot, save_png, single_figure

__all__ = [
    "MISSION_FIGURES",
    "PLAN_FIGURES",
    "draw_costmap",
    "draw_mission",
    "draw_plan",
    "draw_segmentation",
]

#: the figures of a plan; the first is the main one (a single ``--plot x.png``)
PLAN_FIGURES = ("paths.png", "potentials.png")
_COLORS = {"astar": "tab:blue", "dijkstra": "tab:cyan", "astar_zone": "tab:red",
           "dijkstra_zone": "tab:orange"}  # fmt: skip


def _extent(grid) -> list[float]:
    x0, y0 = grid.origin[0], grid.origin[1]
    return [x0, x0 + grid.width * grid.resolution, y0, y0 + grid.height * grid.resolution]


def draw_costmap(ax, costmap) -> None:
    """The master costmap, green (low) to red (high), walls black, unknown grey (Fig. 3a)."""
    from matplotlib.colors import ListedColormap

    c = costmap.costs.astype(float)
    cmap = pyplot().get_cmap("RdYlGn_r", 256)
    colors = cmap(np.linspace(0, 1, 256))
    colors[254] = (0, 0, 0, 1)
    colors[255] = (0.6, 0.6, 0.6, 1)
    ax.imshow(c, origin="lower", extent=_extent(costmap.grid), cmap=ListedColormap(colors),
              vmin=0, vmax=255, interpolation="nearest")  # fmt: skip
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal")


def _paths(res, path: Path) -> Path:
    plt = pyplot()
    row = res.rows[0]
    fig, ax = plt.subplots(figsize=(8, 8))
    draw_costmap(ax, res.costmap)
    if "reference" in row:
        ref = row["reference"]
        ax.plot(ref[:, 0], ref[:, 1], "k--", lw=1.0, label="reference")
    for name, v in row["planners"].items():
        p = np.asarray(v["path"])
        ax.plot(p[:, 0], p[:, 1], color=_COLORS.get(name, "m"), lw=1.2, label=name)
    ax.plot(*row["start"], "o", color="red", ms=7)
    ax.plot(*row["goal"], "o", color="lime", ms=7, mec="k")
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(f"{res.hall or 'map'}: paths (red start, green goal)")
    return save_png(fig, path)


def _potentials(res, path: Path) -> Path | None:
    if not res.potentials:
        return None
    plt = pyplot()
    names = list(res.potentials)
    cols = min(2, len(names))
    rows = (len(names) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(6 * cols, 6 * rows), squeeze=False)
    row = res.rows[0]
    for ax, name in zip(axes.ravel(), names, strict=False):
        phi = np.where(np.isfinite(res.potentials[name]), res.potentials[name], np.nan)
        ax.imshow(phi, origin="lower", extent=_extent(res.costmap.grid), cmap="viridis",
                  interpolation="nearest")  # fmt: skip
        p = np.asarray(row["planners"][name]["path"])
        ax.plot(p[:, 0], p[:, 1], "w-", lw=1.0)
        ax.plot(*row["start"], "o", color="red", ms=6)
        ax.plot(*row["goal"], "o", color="lime", ms=6, mec="k")
        n = row["planners"][name]["expanded_cells"]
        ax.set_title(f"{name}: potential, {n} expanded cells")
        ax.set_aspect("equal")
    for ax in axes.ravel()[len(names) :]:
        ax.axis("off")
    return save_png(fig, path)


def draw_plan(res, path: Path) -> list[Path]:
    """Fig. 6 (paths over the costmap) and Fig. 12 (potentials) into the folder ``path``,
    or only the paths figure when ``path`` ends in ``.png``."""
    if single_figure(path):
        return [_paths(res, path)]
    out = [_paths(res, path / PLAN_FIGURES[0])]
    pot = _potentials(res, path / PLAN_FIGURES[1])
    if pot is not None:
        out.append(pot)
    return out


def draw_segmentation(segments, mesh_bounds, platform_poses, path: Path,
                      uncovered=None) -> Path:  # fmt: skip
    """Fig. 15a/b: the subsegments' reflected points by colour, the platform poses as
    arrows, the workpiece's footprint (top view, mesh frame)."""
    from matplotlib.patches import Rectangle

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 7))
    lo, hi = np.asarray(mesh_bounds[0]), np.asarray(mesh_bounds[1])
    ax.add_patch(Rectangle(lo[:2], *(hi - lo)[:2], fc="0.92", ec="0.4"))
    cmap = plt.get_cmap("tab20")
    for k, pts in enumerate(segments):
        p = np.asarray(pts)
        ax.plot(p[:, 0], p[:, 1], ".", ms=3, color=cmap(k % 20), label=f"S{k + 1}")
    if uncovered is not None and len(uncovered):
        u = np.asarray(uncovered)
        ax.plot(u[:, 0], u[:, 1], "x", ms=3, color="0.5", label="uncovered")
    for x, y, th in np.asarray(platform_poses).reshape(-1, 3):
        ax.arrow(x, y, 0.2 * np.cos(th), 0.2 * np.sin(th), width=0.015, color="k")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("workpiece segmentation and platform poses")
    ax.legend(fontsize=7, loc="upper right", ncol=2)
    return save_png(fig, path)


#: the figures of a mission; the first is the main one
MISSION_FIGURES = ("segmentation.png", "waypoints.png", "route.png")


def _waypoints(res, path: Path) -> Path:
    """Fig. 19-20: the sensor positions coloured by subsegment with their z axes (side
    view x-z and top view x-y)."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(13, 6))
    cmap = plt.get_cmap("tab20")
    p = res.program.positions
    for k in np.unique(res.program.segment):
        sel = res.program.segment == k
        axes[0].plot(p[sel, 0], p[sel, 1], "-", lw=0.6, color=cmap(int(k) % 20))
        axes[0].plot(p[sel, 0], p[sel, 1], ".", ms=3, color=cmap(int(k) % 20))
        axes[1].plot(p[sel, 1], p[sel, 2], ".", ms=3, color=cmap(int(k) % 20))
    axes[0].set_title("sensor path per subsegment (top view)")
    axes[0].set_xlabel("x (m)")
    axes[0].set_ylabel("y (m)")
    axes[0].set_aspect("equal")
    axes[1].set_title("sensor positions (side view): they follow the surface")
    axes[1].set_xlabel("y (m)")
    axes[1].set_ylabel("z (m)")
    return save_png(fig, path)


def _route(res, path: Path) -> Path:
    """The platform's stops on the workshop's zone costmap (Fig. 15b)."""
    from airis.inspection.layers import build_costmap

    plt = pyplot()
    cm = build_costmap(res.workshop.grid, res.workshop.zones, res.options.plan.costmap)
    fig, ax = plt.subplots(figsize=(7, 7))
    draw_costmap(ax, cm)
    for s in res.stops:
        x, y, th = s["pose"]
        ax.arrow(x, y, 0.3 * np.cos(th), 0.3 * np.sin(th), width=0.04, color="k")
    ax.plot(*res.workshop.dock, "o", color="red", ms=7)
    ax.set_title("platform stops (arrows) and the dock (red)")
    return save_png(fig, path)


def draw_mission(res, path: Path) -> list[Path]:
    """The mission's figures into the folder ``path``, or the segmentation alone when
    ``path`` ends in ``.png``."""
    seg = res.segmentation
    parts = [seg.reflected[list(s.points)] for s in seg.subsegments]
    unc = seg.projected[(seg.label < 0) & seg.hit]
    poses = [tuple(s.pose) for s in seg.subsegments]
    bounds = res.mesh.bounds if res.mesh is not None else np.array([[0, 0, 0], [1, 1, 1]])
    if single_figure(path):
        return [draw_segmentation(parts, bounds, poses, path, unc)]
    return [
        draw_segmentation(parts, bounds, poses, path / MISSION_FIGURES[0], unc),
        _waypoints(res, path / MISSION_FIGURES[1]),
        _route(res, path / MISSION_FIGURES[2]),
    ]

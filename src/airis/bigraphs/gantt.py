"""Pictures of a behaviour policy (paper 13, Sec. 2.5 and 3.2-3.3): the Gantt-style schedule
of Figures 10, 12 and 13 (which agent does what when) and the scenario states at every time
``d`` that the verification phases build (Table 18), drawn as nested boxes of the place graph.

Figures 10, 12 and 13 show one row per active object ("Only elements that are active objects
are included"); passive objects can be added with ``include_passive``. A bar spans
``[start, end)`` of an activity in time units and is labelled with its rule and transition
function (ERRATA 13: the function names who took part). Rendering uses matplotlib's Agg
backend and never opens a window.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from airis.bigraphs.statespace import transition_functions
from airis.bigraphs.walks import Walk
from airis.core.plotting import pyplot, save_png

if TYPE_CHECKING:
    from airis.bigraphs.tts import TTS


def _pyplot():
    return pyplot()


def _agent_ids(tts: TTS, include_passive: bool) -> list[int]:
    objs = sorted(int(k) for k in tts.objects)
    if include_passive:
        return objs
    agents = getattr(tts, "agents", None)
    if not agents:
        return objs
    ids = {int(k) for k in (agents.keys() if isinstance(agents, dict) else agents)}
    return [o for o in objs if o in ids] or objs


def plot_gantt(
    walk: Walk,
    tts: TTS,
    out_png: str | Path,
    *,
    title: str | None = None,
    include_passive: bool = False,
) -> Path:
    """Draw the schedule of ``walk``: objects on the y axis, time on the x axis.

    Args:
        walk: the behaviour policy.
        tts: its transition system (for the transition functions and object kinds).
        out_png: the PNG to write.
        title: figure title (default: length and mission time).
        include_passive: also draw rows for passive objects.

    Returns:
        ``out_png`` as a path.
    """
    plt = _pyplot()
    fs = transition_functions(tts)
    acts = walk.schedule(fs)
    rows = _agent_ids(tts, include_passive)
    names = getattr(tts, "objects", {})
    fig_h = 1.2 + 0.55 * max(1, len(rows))
    fig, ax = plt.subplots(figsize=(max(6.0, 0.55 * max(walk.mission_time, 1) + 2.5), fig_h))
    colors = plt.get_cmap("tab10")
    rule_color: dict[str, Any] = {}
    for a in acts:
        col = rule_color.setdefault(a.rule, colors(len(rule_color) % 10))
        for o in a.objects:
            if o not in rows:
                continue
            y = rows.index(o)
            width = max(a.end - a.start, 0.15)
            ax.barh(y, width, left=a.start, height=0.6, color=col, edgecolor="black", lw=0.6)
            ax.text(a.start + width / 2, y, f"{a.rule}\n{a.label}", ha="center", va="center",
                    fontsize=7)  # fmt: skip
    ax.set_yticks(range(len(rows)))
    ax.set_yticklabels([f"O{o} ({names.get(o, '')})" if names.get(o) else f"O{o}"
                        for o in rows])  # fmt: skip
    ax.invert_yaxis()
    ax.set_xlim(0, max(walk.mission_time, 1))
    ax.set_xticks(range(max(walk.mission_time, 1) + 1))
    ax.set_xlabel("time")
    ax.grid(axis="x", lw=0.4, alpha=0.6)
    ax.set_title(title or f"walk of {walk.length} steps, mission time {walk.mission_time}")
    fig.tight_layout()
    return save_png(fig, out_png, dpi=110, tight=False)


def _layout(b: Any) -> tuple[dict[int, tuple[float, float, float, float]], float, float]:
    """Boxes ``node -> (x, y, w, h)`` of nested place-graph boxes; total width, height."""
    pad, leaf_w, leaf_h, gap = 0.15, 1.0, 0.6, 0.15
    size: dict[int, tuple[float, float]] = {}

    def measure(v: int) -> tuple[float, float]:
        kids = b.children[v]
        if not kids:
            size[v] = (leaf_w, leaf_h)
            return size[v]
        ws, hs = zip(*(measure(w) for w in kids), strict=True)
        size[v] = (sum(ws) + gap * (len(kids) - 1) + 2 * pad, max(hs) + 2 * pad + 0.35)
        return size[v]

    boxes: dict[int, tuple[float, float, float, float]] = {}

    def place(v: int, x: float, y: float) -> None:
        w, h = size[v]
        boxes[v] = (x, y, w, h)
        cx = x + pad
        for k in b.children[v]:
            kw, _ = size[k]
            place(k, cx, y + pad + 0.35)
            cx += kw + gap

    x = 0.0
    height = 0.0
    for r in range(b.n_roots):
        rx = x
        for v in b.root_children[r]:
            w, h = measure(v)
            place(v, x, 0.0)
            x += w + gap
            height = max(height, h)
        x = max(x, rx + leaf_w) + 2 * gap
    return boxes, x, height


def draw_state(ax: Any, state: Any, ui_map: dict[int, int] | None = None, title: str = "") -> None:
    """Draw one bigraph on ``ax``: nested boxes (place graph), dashed lines (links)."""
    from matplotlib.patches import FancyBboxPatch

    boxes, width, height = _layout(state)
    vertex_ui = {v: u for u, v in (ui_map or {}).items()}
    for v, (x, y, w, h) in boxes.items():
        c = state.controls[v]
        cat = getattr(c, "category", None)
        face = {"agent": "#cfe3ff", "passive": "#ffe3b3"}.get(cat or "", "#f2f2f2")
        ax.add_patch(FancyBboxPatch((x, y), w, h, boxstyle="round,pad=0.02", fc=face,
                                    ec="black", lw=0.8))  # fmt: skip
        ui = vertex_ui.get(v)
        label = c.name + (f" ({ui})" if ui is not None else "")
        ty = y + 0.2 if state.children[v] else y + h / 2
        ax.text(x + w / 2, ty, label, ha="center", va="center", fontsize=7)
    links: dict[str, list[int]] = {}
    for v, ports in enumerate(state.ports):
        for lk in ports:
            links.setdefault(lk, []).append(v)
    for vs in links.values():
        pts = [(boxes[v][0] + boxes[v][2] / 2, boxes[v][1] + 0.12) for v in vs]
        for a, b in itertools.pairwise(pts):
            ax.plot([a[0], b[0]], [a[1], b[1]], "--", color="tab:green", lw=0.8)
    ax.set_xlim(-0.2, max(width, 1.0))
    ax.set_ylim(max(height, 1.0) + 0.2, -0.2)
    ax.set_aspect("equal")
    ax.axis("off")
    if title:
        ax.set_title(title, fontsize=8)


def plot_states(states_at_time: Sequence[Any], out_png: str | Path, *, cols: int = 3) -> Path:
    """Draw the scenario state at every time ``d`` (the result of Phase 1, Table 18).

    Args:
        states_at_time: :class:`airis.bigraphs.verify.StateAtTime` items (``d``, ``state``,
            ``ui_map``, ``sat``).
        out_png: the PNG to write.
        cols: panels per row.

    Returns:
        ``out_png`` as a path.
    """
    plt = _pyplot()
    n = max(1, len(states_at_time))
    cols = max(1, min(cols, n))
    nrows = (n + cols - 1) // cols
    fig, axes = plt.subplots(nrows, cols, figsize=(4.2 * cols, 2.8 * nrows), squeeze=False)
    for k, ax in enumerate(axes.flat):
        if k >= len(states_at_time):
            ax.axis("off")
            continue
        s = states_at_time[k]
        sat = ", ".join(f"({o},{t})" for o, t in s.sat)
        draw_state(ax, s.state, s.ui_map, f"d = {s.d}   SAT {sat}")
    fig.tight_layout()
    return save_png(fig, out_png, dpi=110, tight=False)

"""Generated reference paths for paper 02's aMSE (Engemann et al., Sec. 3.1, Eq. 5).

The paper compares each planned path with a hand-annotated one that prefers the corridor
and "respects the desired right-hand driving behavior alongside the corner between the
corridor zone and the guard rail zone". The annotations are not published; we generate
them from the hall's corridor axes (issue 13, item 4):

1. the corridor graph: axis-aligned axes (centrelines with a width) split at every point
   where another axis ends on or crosses them; it must be a tree, so the route between two
   points is unique;
2. the perpendicular feet of start and goal on their nearest axes are inserted as nodes and
   the route between them is the graph's shortest path (networkx);
3. each directed segment of the route becomes its lane line, offset to the right of travel
   (``traffic="right"``; left for ``"left"``) by ``width/2 - guard_rail - resolution/2``:
   the centres of the corridor cells next to the guard-rail band (right of travel is
   (dy, -dx) in the y-up map frame, so an eastbound lane runs on the southern side);
4. consecutive lane lines are joined at their intersection (turns), and start and goal
   are joined perpendicularly to the first and last lane lines.

Example:
    >>> axes = [Axis((0.0, 0.0), (20.0, 0.0), 4.0)]
    >>> reference_path(axes, (2.0, 3.0), (18.0, 3.0)).round(3).tolist()
    [[2.0, 3.0], [2.0, -1.475], [18.0, -1.475], [18.0, 3.0]]
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal, NamedTuple

import networkx as nx
import numpy as np
from numpy.typing import ArrayLike

from airis.errors import InputError

__all__ = ["Axis", "Foot", "corridor_graph", "foot_point", "reference_path"]

#: coordinates closer than this are one node [m]
_TOL = 1e-6
Traffic = Literal["right", "left"]


@dataclass(frozen=True)
class Axis:
    """One corridor axis: an axis-aligned centreline ``start`` → ``end`` [m] of ``width`` [m]."""

    start: tuple[float, float]
    end: tuple[float, float]
    width: float

    def __post_init__(self) -> None:
        a = tuple(float(v) for v in self.start)
        b = tuple(float(v) for v in self.end)
        if len(a) != 2 or len(b) != 2 or not all(map(math.isfinite, a + b)):
            raise ValueError(f"axis ends must be finite [x, y], got {self.start}, {self.end}")
        if not (math.isfinite(self.width) and self.width > 0):
            raise ValueError(f"axis width must be > 0, got {self.width}")
        dx, dy = abs(b[0] - a[0]), abs(b[1] - a[1])
        if (dx > _TOL) == (dy > _TOL):
            raise ValueError(f"axis {list(a)} -> {list(b)} must be horizontal or vertical "
                             "with a non-zero length")  # fmt: skip
        object.__setattr__(self, "start", a)
        object.__setattr__(self, "end", b)
        object.__setattr__(self, "width", float(self.width))

    @property
    def horizontal(self) -> bool:
        return abs(self.end[1] - self.start[1]) <= _TOL

    @property
    def length(self) -> float:
        return math.dist(self.start, self.end)

    def contains(self, xy: Sequence[float]) -> bool:
        """Whether ``xy`` lies on the centreline (ends included)."""
        (x0, y0), (x1, y1) = self.start, self.end
        x, y = xy
        return (min(x0, x1) - _TOL <= x <= max(x0, x1) + _TOL
                and min(y0, y1) - _TOL <= y <= max(y0, y1) + _TOL)  # fmt: skip

    def rectangle(self, cap_start: float = 0.0, cap_end: float = 0.0) -> np.ndarray:
        """The corridor rectangle (4, 2) [m], counter-clockwise, its ends extended by the caps."""
        a, b = np.array(self.start), np.array(self.end)
        d = (b - a) / np.linalg.norm(b - a)
        n = np.array([-d[1], d[0]]) * self.width / 2
        a, b = a - d * cap_start, b + d * cap_end
        pts = np.array([a - n, b - n, b + n, a + n])
        lo = pts.min(axis=0)
        hi = pts.max(axis=0)
        return np.array([[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]])


def _key(xy: Sequence[float]) -> tuple[float, float]:
    return (round(float(xy[0]), 6) + 0.0, round(float(xy[1]), 6) + 0.0)


def corridor_graph(axes: Sequence[Axis]) -> nx.Graph:
    """The corridor graph: nodes (x, y) [m], edges ``width`` [m] and ``axis`` (index).

    Every axis is split where another axis ends on it or crosses it.

    Raises:
        ValueError: no axes, overlapping parallel axes, or a graph that is not a tree.
    """
    axes = tuple(axes)
    if not axes:
        raise ValueError("no corridor axes")
    g = nx.Graph()
    for i, ax in enumerate(axes):
        cuts = {_key(ax.start), _key(ax.end)}
        for j, other in enumerate(axes):
            if j == i:
                continue
            if other.horizontal == ax.horizontal:
                c = 1 if ax.horizontal else 0  # the constant coordinate
                if abs(ax.start[c] - other.start[c]) <= _TOL:
                    k = 0 if ax.horizontal else 1
                    a0, a1 = sorted((ax.start[k], ax.end[k]))
                    b0, b1 = sorted((other.start[k], other.end[k]))
                    if min(a1, b1) - max(a0, b0) > _TOL:
                        raise ValueError(f"corridor axes {i} and {j} overlap")
                for p in (other.start, other.end):
                    if ax.contains(p):
                        cuts.add(_key(p))
                continue
            # perpendicular: the crossing point, if it lies on both
            p = (other.start[0], ax.start[1]) if ax.horizontal else (ax.start[0], other.start[1])
            if ax.contains(p) and other.contains(p):
                cuts.add(_key(p))
        k = 0 if ax.horizontal else 1
        pts = sorted(cuts, key=lambda q: q[k])
        for u, v in itertools.pairwise(pts):
            if g.has_edge(u, v):
                raise ValueError(f"corridor axes overlap at {list(u)} -> {list(v)}")
            g.add_edge(u, v, width=ax.width, axis=i)
    if not nx.is_tree(g):
        what = "not connected" if not nx.is_connected(g) else "has a cycle"
        raise ValueError(f"the corridor graph must be a tree (one route between two points); "
                         f"it is {what}")  # fmt: skip
    return g


class Foot(NamedTuple):
    """The perpendicular foot of a point on the corridor graph."""

    xy: tuple[float, float]  # the foot [m]
    edge: tuple[tuple[float, float], tuple[float, float]]  # the graph edge it lies on
    distance: float  # from the point [m]


def foot_point(graph: nx.Graph, xy: ArrayLike) -> Foot:
    """The closest point of the corridor graph's centrelines to ``xy`` (the first on a tie)."""
    p = np.asarray(xy, dtype=float)
    best: Foot | None = None
    for u, v in graph.edges:
        a, b = np.array(u), np.array(v)
        d = b - a
        t = float(np.clip(np.dot(p - a, d) / np.dot(d, d), 0.0, 1.0))
        f = a + t * d
        dist = float(np.linalg.norm(p - f))
        if best is None or dist < best.distance - 1e-12:
            best = Foot((float(f[0]), float(f[1])), (u, v), dist)
    assert best is not None
    return best


def _insert(graph: nx.Graph, xy: ArrayLike) -> tuple[float, float]:
    """Insert the foot of ``xy`` as a node (splitting its edge); return the node."""
    foot = foot_point(graph, xy)
    node = _key(foot.xy)
    u, v = foot.edge
    for end in (u, v):
        if math.dist(end, node) <= _TOL:
            return end
    data = graph.edges[u, v]
    graph.remove_edge(u, v)
    graph.add_edge(u, node, **data)
    graph.add_edge(node, v, **data)
    return node


def _cross(a: np.ndarray, b: np.ndarray) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def reference_path(
    axes: Sequence[Axis] | nx.Graph,
    start: ArrayLike,
    goal: ArrayLike,
    *,
    traffic: Traffic = "right",
    guard_rail: float = 0.5,
    resolution: float = 0.05,
) -> np.ndarray:
    """The right-hand (or left-hand) lane reference from ``start`` to ``goal``.

    Args:
        axes: the corridor axes (or their :func:`corridor_graph`).
        start: (2,) start [m], map frame.
        goal: (2,) goal [m].
        traffic: ``"right"`` (lane on the right of travel) or ``"left"``.
        guard_rail: width of the guard-rail band inside the corridor border [m].
        resolution: grid cell size [m]; the lane runs through the centres of the cells
            next to the band.

    Returns:
        (M, 2) polyline [m] from ``start`` to ``goal``.

    Raises:
        ValueError: bad traffic, a corridor too narrow for its lane, or bad axes.
    """
    if traffic not in ("right", "left"):
        raise ValueError(f"traffic must be right or left, got {traffic!r}")
    s = np.asarray(start, dtype=float).reshape(2)
    e = np.asarray(goal, dtype=float).reshape(2)
    g = axes.copy() if isinstance(axes, nx.Graph) else corridor_graph(axes)
    n_s = _insert(g, s)
    n_g = _insert(g, e)
    nodes = nx.shortest_path(g, n_s, n_g, weight=lambda u, v, _d: math.dist(u, v))
    # directed segments, colinear neighbours of one width merged
    segs: list[tuple[np.ndarray, np.ndarray, float]] = []
    for u, v in itertools.pairwise(nodes):
        a, b, w = np.array(u), np.array(v), g.edges[u, v]["width"]
        if segs:
            pa, pb, pw = segs[-1]
            d0, d1 = pb - pa, b - a
            if abs(_cross(d0, d1)) <= 1e-12 and np.dot(d0, d1) > 0 and pw == w:
                segs[-1] = (pa, b, w)
                continue
        segs.append((a, b, w))
    if not segs:
        return np.array([s, e]) if np.linalg.norm(e - s) > 0 else s[None].copy()
    sign = 1.0 if traffic == "right" else -1.0
    lanes = []
    for a, b, w in segs:
        off = w / 2 - guard_rail - resolution / 2
        if off < 0:
            raise InputError(f"a corridor of width {w:g} m is too narrow for a guard rail of "
                             f"{guard_rail:g} m", param="guard_rail")  # fmt: skip
        d = (b - a) / np.linalg.norm(b - a)
        n = sign * np.array([d[1], -d[0]])  # right of travel in the y-up frame
        lanes.append((a + off * n, b + off * n, d))
    pts = [s, lanes[0][0]]
    for (a0, b0, d0), (a1, _b1, d1) in itertools.pairwise(lanes):
        if abs(_cross(d0, d1)) > 1e-12:  # a turn: the (axis-aligned) lane lines' intersection
            horizontal = abs(d0[1]) < abs(d0[0])
            pts.append(np.array([a1[0], a0[1]] if horizontal else [a0[0], a1[1]]))
        else:  # parallel (a width change): step across
            pts += [b0, a1]
    pts += [lanes[-1][1], e]
    out = [pts[0]]
    for p in pts[1:]:
        if np.linalg.norm(p - out[-1]) > 1e-9:
            out.append(p)
    return np.array(out)

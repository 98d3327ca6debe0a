"""The synthetic production halls of paper 02 (Engemann et al., Sec. 3.1): ten 60 × 60 m
halls at 0.05 m (1200 × 1200 cells), each with ten start-goal tuples, two per group T_RR,
T_SS, T_SC, T_CS, T_CC.

The paper's ten Gazebo halls and their hand-annotated reference paths are not published
(ERRATA 02); ours are made by :func:`generate_hall` (seeds 1..10, shipped as
``data/inspection/hall01.yaml`` .. ``hall10.yaml``) and their references by
:func:`airis.inspection.reference.reference_path`. A hall holds

* ``walls``: axis-aligned rectangles ``[x0, y0, x1, y1]`` [m], the 0.5 m outer wall
  included (the occupancy grid: occupied inside, free elsewhere);
* ``axes``: the corridor axes ``{from, to, width}`` (horizontal or vertical centrelines);
  their graph is a tree (a spine with branches, L-turns and side branches);
* the zone polygons under the zones-file keys (:mod:`airis.inspection.zones`):
  ``corridor`` (the axis rectangles), ``restricted`` (rectangles tiling all the remaining
  floor), ``station`` (rectangles on a corridor side), ``prohibition``;
* ``tuples``: ``[{group, start, goal}]``, start and goal in cells of their zones.

See ``data/inspection/README.md`` for the file format and the generator's rules.

Example:
    >>> HALLS[0], HALLS[-1], GROUPS
    ('hall01', 'hall10', ('RR', 'SS', 'SC', 'CS', 'CC'))
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import networkx as nx
import numpy as np

from airis.core.io import shipped_or_path
from airis.core.results import atomic_write
from airis.core.yaml_doc import YamlDoc, check_keys, number, vector
from airis.errors import InputError  # noqa: F401  (what d.error() raises, for the raise scan)
from airis.inspection.metrics import path_length
from airis.inspection.reference import Axis, Traffic, corridor_graph, foot_point, reference_path
from airis.inspection.zones import ZONE_KINDS, Zones, parse_zones

__all__ = ["GROUPS", "HALLS", "Hall", "StartGoal", "generate_hall", "hall_path", "hall_yaml",
           "load_hall", "write_hall"]  # fmt: skip

#: the shipped halls
HALLS: tuple[str, ...] = tuple(f"hall{i:02d}" for i in range(1, 11))
#: the tuple groups of Sec. 3.1 (R restricted, S station, C corridor; start then goal)
GROUPS: tuple[str, ...] = ("RR", "SS", "SC", "CS", "CC")
_ZONE_OF = {"R": "restricted", "S": "station", "C": "corridor"}
_TOP_KEYS = ("name", "seed", "size", "resolution", "walls", "axes", *ZONE_KINDS, "humans",
             "scan", "tuples")  # fmt: skip


@dataclass(frozen=True)
class StartGoal:
    """One start-goal tuple: ``group`` (``GROUPS``), ``start`` and ``goal`` (2,) [m]."""

    group: str
    start: tuple[float, float]
    goal: tuple[float, float]

    def __post_init__(self) -> None:
        if self.group not in GROUPS:
            raise ValueError(f"group must be one of {', '.join(GROUPS)}, got {self.group!r}")
        for name in ("start", "goal"):
            v = tuple(float(x) for x in getattr(self, name))
            if len(v) != 2 or not all(map(math.isfinite, v)):
                raise ValueError(f"{name} must be a finite [x, y]")
            object.__setattr__(self, name, v)


@dataclass(frozen=True)
class Hall:
    """One hall (see the module docstring).

    Attributes:
        name: ``hall01`` .. or the file's name.
        grid: the occupancy grid of the walls (an ``OccupancyGrid``, origin (0, 0, 0)).
        zones: the zone polygons.
        axes: the corridor axes.
        tuples: the start-goal tuples.
        walls: the wall rectangles ``(x0, y0, x1, y1)`` [m].
        seed: the generator's seed, if it made the hall.
        path: the file it was read from.
    """

    name: str
    grid: Any
    zones: Zones
    axes: tuple[Axis, ...]
    tuples: tuple[StartGoal, ...]
    walls: tuple[tuple[float, float, float, float], ...] = ()
    seed: int | None = None
    path: Path | None = None
    graph: nx.Graph = field(default=None, repr=False, compare=False)  # type: ignore[assignment]

    def __post_init__(self) -> None:
        if self.graph is None:
            object.__setattr__(self, "graph", corridor_graph(self.axes))

    def reference(
        self, tup: StartGoal | int, *, traffic: Traffic = "right", guard_rail: float = 0.5
    ) -> np.ndarray:
        """The generated reference path (M, 2) [m] of a tuple (or its index)."""
        t = self.tuples[tup] if isinstance(tup, int) else tup
        return reference_path(self.graph, t.start, t.goal, traffic=traffic,
                              guard_rail=guard_rail, resolution=self.grid.resolution)  # fmt: skip


# ---------------------------------------------------------------------------------------
# reading


def hall_path(name_or_path: str | Path) -> Path:
    """The YAML of a shipped hall (``hall01`` .. ``hall10``) or a user's hall file."""
    return shipped_or_path(name_or_path, HALLS, "inspection", "hall")


def _rect(v: Any, size: np.ndarray) -> tuple[float, float, float, float]:
    ok = isinstance(v, list) and len(v) == 4
    ok = ok and all(not isinstance(x, bool) and isinstance(x, int | float) for x in v)
    if not ok or not all(math.isfinite(x) for x in v):
        raise ValueError(f"a wall must be [x0, y0, x1, y1] finite numbers, got {v!r}")
    x0, y0, x1, y1 = (float(x) for x in v)
    if not (x0 < x1 and y0 < y1):
        raise ValueError(f"a wall needs x0 < x1 and y0 < y1, got {v!r}")
    if x0 < 0 or y0 < 0 or x1 > size[0] + 1e-9 or y1 > size[1] + 1e-9:
        raise ValueError(f"wall {v!r} leaves the hall [0, 0, {size[0]:g}, {size[1]:g}]")
    return (x0, y0, x1, y1)


def _axis(v: Any) -> Axis:
    e = check_keys(v, ("from", "to", "width"))
    w = number(e, "width")
    return Axis(tuple(vector(e, "from", (2,))), tuple(vector(e, "to", (2,))), w)  # type: ignore[arg-type]


def _tuple(v: Any) -> StartGoal:
    e = check_keys(v, ("group", "start", "goal"))
    if e.get("group") not in GROUPS:
        raise ValueError(f"'group' must be one of {', '.join(GROUPS)}, got {e.get('group')!r}")
    return StartGoal(e["group"], tuple(vector(e, "start", (2,))), tuple(vector(e, "goal", (2,))))  # type: ignore[arg-type]


def _list(d: YamlDoc, key: str, parse, *args) -> list:
    items = d.data.get(key)
    if items is None:
        raise d.error(f"missing '{key}'")
    if not isinstance(items, list):
        raise d.error(f"'{key}' must be a list", key)
    out = []
    for i, entry in enumerate(items):
        try:
            out.append(parse(entry, *args))
        except ValueError as exc:
            raise d.error(f"{key}[{i}]: {exc}", key, i) from None
    return out


def load_hall(name_or_path: str | Path) -> Hall:
    """Load a shipped hall by name or a hall YAML.

    Raises:
        InputError: unreadable or malformed file (one line naming the file, the entry and
            its line), a corridor graph that is not a tree, a tuple's start or goal outside
            the hall, in a wall or outside its group's zone.
    """
    from airis.core.occupancy_grid import grid_from_rectangles

    path = hall_path(name_or_path)
    d = YamlDoc(path, _TOP_KEYS, what="a hall")
    doc = d.data
    name = doc.get("name", path.stem)
    if not isinstance(name, str) or not name.strip():
        raise d.error(f"'name' must be text, got {name!r}", "name")
    seed = doc.get("seed")
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int) or seed < 0):
        raise d.error(f"'seed' must be an integer >= 0, got {seed!r}", "seed")
    try:
        size = vector(doc, "size", (2,))
        res = number(doc, "resolution")
    except ValueError as exc:
        raise d.error(str(exc), "size" if "size" in str(exc) else "resolution") from None
    if not res > 0:
        raise d.error(f"'resolution' must be > 0, got {res:g}", "resolution")
    cells = size / res
    if np.any(size <= 0) or np.any(np.abs(cells - np.round(cells)) > 1e-6) or cells.prod() > 4e8:
        raise d.error(f"'size' {size.tolist()} must be positive multiples of the resolution "
                      f"{res:g} (at most 4e8 cells)", "size")  # fmt: skip
    walls = _list(d, "walls", _rect, size)
    axes = _list(d, "axes", _axis)
    try:
        graph = corridor_graph(axes)
    except ValueError as exc:
        raise d.error(f"axes: {exc}", "axes") from None
    grid = grid_from_rectangles(tuple(size.tolist()), res, walls)
    zones = parse_zones(d, grid)
    tuples = _list(d, "tuples", _tuple)
    for i, t in enumerate(tuples):
        for which, kind in (("start", t.group[0]), ("goal", t.group[1])):
            xy = np.array(getattr(t, which))
            where = f"tuples[{i}]: '{which}' {[round(v, 4) for v in xy.tolist()]}"
            if np.any(xy < 0) or np.any(xy >= size):
                raise d.error(f"{where} lies outside the hall", "tuples", i)
            ij = np.floor(xy / res).astype(int)
            if grid.occupancy[ij[1], ij[0]] == 100:
                raise d.error(f"{where} lies in a wall", "tuples", i)
            got = zones.kind_at((ij + 0.5) * res)[0]
            if got != _ZONE_OF[kind]:
                raise d.error(f"{where} must lie in a {_ZONE_OF[kind]} cell (group {t.group}), "
                              f"its cell is {got or 'in no zone'}", "tuples", i)  # fmt: skip
    return Hall(name=name, grid=grid, zones=zones, axes=tuple(axes), tuples=tuple(tuples),
                walls=tuple(walls), seed=seed, path=path, graph=graph)  # fmt: skip


# ---------------------------------------------------------------------------------------
# the generator (integer ticks of 0.05 m, so every edge lies on a cell boundary)

_TICK = 0.05  # [m]
_N = 1200  # hall size [ticks] (60 m)
_WALL = 10  # outer wall thickness [ticks] (0.5 m)
_LO, _HI = _WALL, _N - _WALL  # the floor [ticks]
_GAP = 160  # between the rectangles of corridors that do not meet [ticks] (8 m)


@dataclass
class _Ax:
    a: tuple[int, int]
    b: tuple[int, int]
    w: int  # width [ticks], even

    @property
    def hor(self) -> bool:
        return self.a[1] == self.b[1]

    def on(self, p: Sequence[float]) -> bool:
        (x0, y0), (x1, y1) = self.a, self.b
        return min(x0, x1) <= p[0] <= max(x0, x1) and min(y0, y1) <= p[1] <= max(y0, y1)


def _box(ax: _Ax, cap_a: int, cap_b: int) -> tuple[int, int, int, int]:
    h = ax.w // 2
    if ax.hor:
        (xa, y), (xb, _) = ax.a, ax.b
        lo, hi = (xa - cap_a, xb + cap_b) if xa < xb else (xb - cap_b, xa + cap_a)
        return (lo, y - h, hi, y + h)
    (x, ya), (_, yb) = ax.a, ax.b
    lo, hi = (ya - cap_a, yb + cap_b) if ya < yb else (yb - cap_b, ya + cap_a)
    return (x - h, lo, x + h, hi)


def _gap(r, s) -> float:
    """Euclidean distance between two rectangles (0 when they touch or overlap)."""
    dx = max(r[0] - s[2], s[0] - r[2], 0)
    dy = max(r[1] - s[3], s[1] - r[3], 0)
    return math.hypot(dx, dy)


def _overlap(r, s) -> bool:
    return min(r[2], s[2]) > max(r[0], s[0]) and min(r[3], s[3]) > max(r[1], s[1])


def _inside(p, r) -> bool:
    return r[0] < p[0] < r[2] and r[1] < p[1] < r[3]


def _caps(axes: list[_Ax]) -> list[tuple[int, int]]:
    """End extensions: at an end on another axis, that axis's half width (0 at a free end)."""
    out = []
    for i, ax in enumerate(axes):
        caps = []
        for p in (ax.a, ax.b):
            c = [o.w // 2 for j, o in enumerate(axes) if j != i and o.hor != ax.hor and o.on(p)]
            caps.append(max(c, default=0))
        out.append((caps[0], caps[1]))
    return out


def _boxes(axes: list[_Ax]) -> list[tuple[int, int, int, int]]:
    return [_box(ax, *c) for ax, c in zip(axes, _caps(axes), strict=True)]


def _fits(axes: list[_Ax], new: _Ax, parent: int) -> bool:
    """Whether ``new`` (meeting ``axes[parent]`` at its start) keeps the layout rules."""
    trial = [*axes, new]
    boxes = _boxes(trial)
    r = boxes[-1]
    if r[0] < _LO or r[1] < _LO or r[2] > _HI or r[3] > _HI:
        return False
    # every face stays on the wall or leaves >= 6 m of floor to it
    for face, wall in ((r[0], _LO), (r[1], _LO), (r[2], _HI), (r[3], _HI)):
        if face != wall and abs(face - wall) < 120:
            return False
    for j, s in enumerate(boxes[:-1]):
        meets = j == parent or axes[j].on(new.a) or axes[j].on(new.b) or new.on(axes[j].a)
        meets = meets or new.on(axes[j].b)
        if not meets and _gap(r, s) < _GAP:
            return False
    return True


def _nodes_on(ax: _Ax, axes: list[_Ax]) -> list[tuple[int, int]]:
    """The graph nodes on an axis: its ends and every axis end on it, sorted along it."""
    pts = {ax.a, ax.b}
    for o in axes:
        for p in (o.a, o.b):
            if ax.on(p):
                pts.add(p)
    k = 0 if ax.hor else 1
    return sorted(pts, key=lambda p: p[k])


def _straight(axes: list[_Ax]) -> list[list[tuple[int, int]]]:
    """Per axis, the intervals (along it, [ticks]) of feet >= (width + 2 m) from every node."""
    out = []
    for ax in axes:
        k = 0 if ax.hor else 1
        nodes = _nodes_on(ax, axes)
        iv = []
        for p, q in itertools.pairwise(nodes):
            lo, hi = p[k] + ax.w + 40, q[k] - ax.w - 40
            if hi - lo >= 20:
                iv.append((lo, hi))
        out.append(iv)
    return out


def _layout(rng: np.random.Generator) -> list[_Ax]:
    """A spine with 3-4 branches (up, down or both), L-turns and side branches."""

    def width() -> int:
        return int(rng.integers(30, 51)) * 2  # 3.0 .. 5.0 m in 0.1 m steps

    while True:
        ys = int(rng.integers(22, 39)) * 20
        xa = _LO if rng.random() < 0.5 else int(rng.integers(3, 6)) * 40
        xb = _HI if rng.random() < 0.5 else _N - int(rng.integers(3, 6)) * 40
        axes = [_Ax((xa, ys), (xb, ys), width())]
        n_branch = int(rng.integers(3, 5))
        xs: list[int] = []
        for _ in range(100):
            x = int(rng.integers((xa + 160) // 20, (xb - 160) // 20 + 1)) * 20
            if all(abs(x - o) >= 260 for o in xs):
                xs.append(x)
            if len(xs) == n_branch:
                break
        for x in sorted(xs):
            sides = [(1,), (-1,), (1, -1)][int(rng.choice(3, p=[0.4, 0.4, 0.2]))]
            w_branch = width()  # one width for both halves of a crossing
            for side in sides:
                for _ in range(20):
                    if rng.random() < 0.4:
                        y_end = _HI if side > 0 else _LO
                    else:
                        y_end = ys + side * int(rng.integers(18, 29)) * 20
                    if not _LO <= y_end <= _HI or abs(y_end - ys) < 360:
                        continue
                    br = _Ax((x, ys), (x, y_end), w_branch)
                    if _fits(axes, br, 0):
                        axes.append(br)
                        break
                else:
                    continue
                ib = len(axes) - 1
                # an L-turn at a free end, or a side branch off a long branch's middle
                if y_end not in (_LO, _HI) and rng.random() < 0.6:
                    for _ in range(20):
                        dx = int(rng.choice([-1, 1])) * int(rng.integers(10, 21)) * 20
                        lt = _Ax((x, y_end), (x + dx, y_end), width())
                        if _fits(axes, lt, ib):
                            axes.append(lt)
                            break
                elif abs(y_end - ys) >= 480 and rng.random() < 0.4:
                    lo, hi = sorted((ys, y_end))
                    for _ in range(20):
                        ym = int(rng.integers((lo + 240) // 20, (hi - 240) // 20 + 1)) * 20
                        dx = int(rng.choice([-1, 1])) * int(rng.integers(10, 19)) * 20
                        sb = _Ax((x, ym), (x + dx, ym), width())
                        if _fits(axes, sb, ib):
                            axes.append(sb)
                            break
        if len(axes) >= 4:
            return axes


def _transform(axes: list[_Ax], k: int) -> list[_Ax]:
    """One of the square's 8 symmetries (bit 0 flip x, bit 1 flip y, bit 2 swap x and y)."""

    def f(p):
        x, y = p
        if k & 1:
            x = _N - x
        if k & 2:
            y = _N - y
        if k & 4:
            x, y = y, x
        return (x, y)

    return [_Ax(f(ax.a), f(ax.b), ax.w) for ax in axes]


def _tile(boxes: list[tuple[int, int, int, int]]) -> list[tuple[int, int, int, int]]:
    """Rectangles tiling the floor outside ``boxes``: bands along y, then merged runs."""
    xs = sorted({_LO, _HI, *(v for b in boxes for v in (b[0], b[2]))})
    ys = sorted({_LO, _HI, *(v for b in boxes for v in (b[1], b[3]))})
    free = np.ones((len(ys) - 1, len(xs) - 1), dtype=bool)
    for b in boxes:
        i0, i1 = ys.index(b[1]), ys.index(b[3])
        j0, j1 = xs.index(b[0]), xs.index(b[2])
        free[i0:i1, j0:j1] = False
    rects: list[list[int]] = []  # [x0, y0, x1, y1]
    open_: dict[tuple[int, int], list[int]] = {}
    for i in range(len(ys) - 1):
        runs = []
        j = 0
        while j < len(xs) - 1:
            if free[i, j]:
                j0 = j
                while j < len(xs) - 1 and free[i, j]:
                    j += 1
                runs.append((xs[j0], xs[j]))
            else:
                j += 1
        nxt = {}
        for run in runs:
            r = open_.pop(run, None)
            if r is not None:
                r[3] = ys[i + 1]
            else:
                r = [run[0], ys[i], run[1], ys[i + 1]]
                rects.append(r)
            nxt[run] = r
        open_ = nxt
    return [tuple(r) for r in rects]  # type: ignore[misc]


def _free_rect(r, blockers, gap) -> bool:
    return (
        r[0] >= _LO
        and r[1] >= _LO
        and r[2] <= _HI
        and r[3] <= _HI
        and all(_gap(r, b) >= gap for b in blockers)
    )


def _stations(rng, axes, boxes, straight) -> list[tuple[tuple[int, int, int, int], int, int]]:
    """Stations on corridor sides: (rectangle, axis index, side ±1)."""
    out: list = []
    weights = np.array([sum(hi - lo for lo, hi in iv) for iv in straight], dtype=float)
    target = int(rng.integers(6, 10))
    for _ in range(400):
        if len(out) == target:
            break
        i = int(rng.choice(len(axes), p=weights / weights.sum()))
        ax, iv = axes[i], straight[i]
        lo, hi = iv[int(rng.integers(len(iv)))]
        span, depth = int(rng.integers(10, 17)) * 10, int(rng.integers(6, 13)) * 10
        if hi - lo < span:
            continue
        s = lo + int(rng.integers(0, (hi - lo - span) // 10 + 1)) * 10
        side = int(rng.choice([-1, 1]))
        h = ax.w // 2
        if ax.hor:
            y = ax.a[1]
            r = (s, y + h, s + span, y + h + depth) if side > 0 else (s, y - h - depth, s + span,
                                                                       y - h)  # fmt: skip
        else:
            x = ax.a[0]
            r = (x + h, s, x + h + depth, s + span) if side > 0 else (x - h - depth, s, x - h,
                                                                       s + span)  # fmt: skip
        others = [b for j, b in enumerate(boxes) if j != i] + [o[0] for o in out]
        if _free_rect(r, others, 40) and not _overlap(r, boxes[i]):
            out.append((r, i, side))
    return out


def _blocks(rng, n, sizes, blockers_gap) -> list[tuple[int, int, int, int]]:
    """``n`` rectangles of ``sizes()`` placed at random, each ``gap`` from its blockers."""
    out: list = []
    for _ in range(400):
        if len(out) == n:
            break
        w, h = sizes()
        x = int(rng.integers(_LO // 10, (_HI - w) // 10 + 1)) * 10
        y = int(rng.integers(_LO // 10, (_HI - h) // 10 + 1)) * 10
        r = (x, y, x + w, y + h)
        if all(_free_rect(r, bl, g) for bl, g in blockers_gap) and _free_rect(r, out, 40):
            out.append(r)
    return out


class _Site:
    """What the tuple points are checked against, in ticks."""

    def __init__(self, axes, boxes, stations, prohibition, walls):
        self.axes, self.boxes = axes, boxes
        self.stations, self.prohibition, self.walls = stations, prohibition, walls

    def kind(self, p) -> str:
        k = ""
        if any(_inside(p, b) for b in self.boxes):
            k = "corridor"
        else:
            k = "restricted"  # the restricted tiles cover all the other floor
        if any(_inside(p, s) for s in self.stations):
            k = "station"
        if any(_inside(p, s) for s in self.prohibition):
            k = "prohibition"
        return k

    def axis_distances(self, p) -> np.ndarray:
        out = []
        for ax in self.axes:
            (x0, y0), (x1, y1) = ax.a, ax.b
            qx = min(max(p[0], min(x0, x1)), max(x0, x1))
            qy = min(max(p[1], min(y0, y1)), max(y0, y1))
            out.append(math.hypot(p[0] - qx, p[1] - qy))
        return np.array(out)


class _CoarseCosts:
    """The zone planners' cheapest route on a 0.5 m version of the hall, to reject tuples
    whose right-hand path would leave the corridors (a shortcut through restricted floor or
    stations). Corridor steps cost ``CORRIDOR`` (a right-hand driving cell costs Eq. 4's 15
    per 0.05 m, the joins and crossings Eq. 3's 60: 20 is a conservative mix), off-corridor
    steps Eq. 3's zone cost 100 / 120 plus Ω_mv = 50, made ``DISCOUNT`` cheaper so that an
    accepted reference stays optimal with that margin; walls and prohibition zones closed,
    4-connected. The default planners (corridor steps 60) may still cut across: Sec. 3.1's
    +14 % path length of the zone planners comes from there."""

    CELL = 10  # [ticks]
    MOVE = 50.0
    CORRIDOR = 20.0
    DISCOUNT = 0.65

    def __init__(self, site: _Site):
        from scipy.sparse import coo_matrix

        n = _N // self.CELL
        c = (np.arange(n) + 0.5) * self.CELL
        m = np.full((n, n), np.inf)  # step cost into each cell, [iy, ix]

        def fill(r, value, touch=False):
            h = self.CELL / 2 if touch else 0.0
            ix = (c + h > r[0]) & (c - h < r[2])
            iy = (c + h > r[1]) & (c - h < r[3])
            m[np.ix_(iy, ix)] = value

        fill((_LO, _LO, _HI, _HI), (100.0 + self.MOVE) * self.DISCOUNT)
        for b in site.boxes:
            fill(b, self.CORRIDOR)
        for r in site.stations:
            fill(r, (120.0 + self.MOVE) * self.DISCOUNT)
        for r in [*site.prohibition, *site.walls]:
            fill(r, np.inf, touch=True)  # every coarse cell the rectangle touches is closed
        self.n, self.m = n, m
        flat = m.reshape(-1)
        idx = np.arange(n * n).reshape(n, n)
        rows, cols, w = [], [], []
        for a, b in ((idx[:, :-1], idx[:, 1:]), (idx[:-1, :], idx[1:, :])):
            for u, v in ((a.reshape(-1), b.reshape(-1)), (b.reshape(-1), a.reshape(-1))):
                ok = np.isfinite(flat[u]) & np.isfinite(flat[v])
                rows.append(u[ok])
                cols.append(v[ok])
                w.append(flat[v][ok])
        self.graph = coo_matrix(
            (np.concatenate(w), (np.concatenate(rows), np.concatenate(cols))), shape=(n * n,) * 2
        ).tocsr()
        self._cache: dict[int, np.ndarray] = {}

    def _cell(self, xy_m) -> int:
        ix, iy = (int(v / (_TICK * self.CELL)) for v in xy_m)
        return iy * self.n + ix

    def follows(self, ref_m: np.ndarray, s_m, g_m) -> bool:
        """Whether the reference is the cheapest route (to half a coarse step)."""
        from scipy.sparse.csgraph import dijkstra

        s, g = self._cell(s_m), self._cell(g_m)
        if s not in self._cache:
            self._cache[s] = dijkstra(self.graph, indices=s)
        best = self._cache[s][g]
        if not np.isfinite(best):
            return False
        step = _TICK * self.CELL
        pts = [ref_m[:1]]
        for a, b in itertools.pairwise(ref_m):
            k = max(1, math.ceil(np.linalg.norm(b - a) / (step / 4)))
            pts.append(a + np.linspace(0, 1, k + 1)[1:, None] * (b - a))
        p = np.concatenate(pts)
        seg = np.linalg.norm(np.diff(p, axis=0), axis=1) / step
        ij = np.minimum((p[1:] / step).astype(int), self.n - 1)
        cost = self.m[ij[:, 1], ij[:, 0]]
        if not np.all(np.isfinite(cost)):
            return False
        return float(np.sum(seg * cost)) <= best + 0.5 * (100.0 + self.MOVE)


def _offside_point(ax: _Ax, t: int, side: int, d: int) -> tuple[float, float]:
    """The cell centre at ``t`` along ``ax``, ``d`` ticks beyond its ``side`` edge."""
    h = ax.w // 2
    if ax.hor:
        y = ax.a[1]
        return (t + 0.5, y + h + d + 0.5 if side > 0 else y - h - d - 0.5)
    x = ax.a[0]
    return (x + h + d + 0.5 if side > 0 else x - h - d - 0.5, t + 0.5)


def _strip(ax: _Ax, p, side: int) -> tuple[float, float, float, float]:
    """The 1 m wide strip from ``p`` to the side of ``ax``'s corridor."""
    h = ax.w // 2
    if ax.hor:
        edge = ax.a[1] + side * h
        lo, hi = sorted((edge, p[1]))
        return (p[0] - 10, lo, p[0] + 10, hi)
    edge = ax.a[0] + side * h
    lo, hi = sorted((edge, p[0]))
    return (lo, p[1] - 10, hi, p[1] + 10)


def _point(rng, kind: str, site: _Site, straight, stations) -> tuple[float, float] | None:
    axes = site.axes
    if kind == "S":
        r, i, side = stations[int(rng.integers(len(stations)))]
        ax = axes[i]
        lo, hi = (r[0], r[2]) if ax.hor else (r[1], r[3])
        depth = (r[3] - r[1]) if ax.hor else (r[2] - r[0])
        t = int(rng.integers(lo + 20, hi - 20))
        d = int(rng.integers(20, min(80, depth - 20) + 1))
        p = _offside_point(ax, t, side, d)
    else:
        weights = np.array([sum(hi - lo for lo, hi in iv) for iv in straight], dtype=float)
        i = int(rng.choice(len(axes), p=weights / weights.sum()))
        ax = axes[i]
        lo, hi = straight[i][int(rng.integers(len(straight[i])))]
        t = int(rng.integers(lo, hi + 1))
        if kind == "C":
            p = (t + 0.5, ax.a[1] + 0.5) if ax.hor else (ax.a[0] + 0.5, t + 0.5)
        else:
            side = int(rng.choice([-1, 1]))
            p = _offside_point(ax, t, side, int(rng.integers(20, 81)))
    want = _ZONE_OF[kind]
    if not (_LO + 10 < p[0] < _HI - 10 and _LO + 10 < p[1] < _HI - 10):
        return None
    if site.kind(p) != want:
        return None
    dist = site.axis_distances(p)
    if np.any(np.delete(dist, i) < dist[i] + 20):
        return None
    if kind != "C":
        strip = _strip(ax, p, side)
        inner = (strip[0] + 1, strip[1] + 1, strip[2] - 1, strip[3] - 1)
        if any(_gap(inner, w) < 10 for w in site.walls):
            return None
        other = [s for s in site.stations if not (kind == "S" and _inside(p, s))]
        if any(_overlap(strip, s) for s in other + site.prohibition):
            return None
        if any(_overlap(strip, b) for j, b in enumerate(site.boxes) if j != i):
            return None
    return p


def _m(v: float) -> float:
    """Ticks to metres, rounded to 0.1 mm."""
    return round(v * _TICK, 4) + 0.0


def generate_hall(seed: int) -> dict:
    """The hall document (the YAML's content) made from ``seed``.

    A spine with 3-4 branches (some to the wall, some with an L-turn or a side branch), one
    of the square's 8 symmetries; corridor widths 3-5 m; 6-9 stations on corridor sides;
    2-4 prohibition zones >= 5 m from the corridors; pillars and short walls; restricted
    rectangles tiling the rest of the floor; two tuples per group, start and goal 1-4 m off
    a straight corridor part (or on its axis) with reference lengths of 40-80 m, each
    reference the zone planners' cost-optimal route on a 0.5 m version of the hall even with
    the off-corridor cells 35 % cheaper (no right-hand shortcut through restricted floor or
    stations; see ``_CoarseCosts``). A
    layout without room for all ten tuples is drawn again (from the same generator).
    """
    rng = np.random.default_rng(seed)
    for _ in range(100):
        doc = _attempt(rng, seed)
        if doc is not None:
            return doc
    raise RuntimeError(f"seed {seed}: no hall with ten tuples in 100 layouts")


def _attempt(rng: np.random.Generator, seed: int) -> dict | None:
    axes = _transform(_layout(rng), int(rng.integers(8)))
    boxes = _boxes(axes)
    straight = _straight(axes)
    stations = _stations(rng, axes, boxes, straight)
    st_rects = [s[0] for s in stations]
    prohibition = _blocks(
        rng, int(rng.integers(2, 5)),
        lambda: (int(rng.integers(6, 17)) * 10, int(rng.integers(6, 17)) * 10),
        [(boxes, 100), (st_rects, 40)],
    )  # fmt: skip

    def wall_size():
        if rng.random() < 0.5:
            s = int(rng.integers(1, 3)) * 10
            return (s, s)
        n = int(rng.integers(6, 17)) * 10
        return (10, n) if rng.random() < 0.5 else (n, 10)

    inner_walls = _blocks(rng, int(rng.integers(3, 7)), wall_size,
                          [(boxes, 100), (st_rects, 20), (prohibition, 20)])  # fmt: skip
    outer = [(0, 0, _N, _WALL), (0, _N - _WALL, _N, _N), (0, _WALL, _WALL, _N - _WALL),
             (_N - _WALL, _WALL, _N, _N - _WALL)]  # fmt: skip
    walls = outer + inner_walls
    restricted = _tile(boxes)
    site = _Site(axes, boxes, st_rects, prohibition, walls)

    axes_m = [Axis((_m(ax.a[0]), _m(ax.a[1])), (_m(ax.b[0]), _m(ax.b[1])), _m(ax.w)) for ax in axes]
    try:
        graph = corridor_graph(axes_m)
    except ValueError:  # overlapping axes: draw again
        return None
    # candidate points per zone, with their feet on the corridor graph
    route = dict(nx.all_pairs_dijkstra_path_length(graph, weight=lambda u, v, _d: math.dist(u, v)))
    pools: dict[str, list] = {}
    for kind in "RSC":
        pool = []
        for _ in range(300):
            p = _point(rng, kind, site, straight, stations)
            if p is not None:
                p_m = (_m(p[0]), _m(p[1]))
                pool.append((p_m, foot_point(graph, p_m)))
        if len(pool) < 4:
            return None
        pools[kind] = pool

    def centreline(a, b) -> float:
        """Perpendicular joins plus the route between the feet along the axes [m]."""
        (fa, fb) = (a[1], b[1])
        joins = fa.distance + fb.distance
        if set(fa.edge) == set(fb.edge):
            return joins + math.dist(fa.xy, fb.xy)
        return joins + min(math.dist(fa.xy, u) + route[u][v] + math.dist(v, fb.xy)
                           for u in fa.edge for v in fb.edge)  # fmt: skip

    coarse = _CoarseCosts(site)
    tuples = []
    for group in GROUPS:
        chosen: list[tuple] = []
        starts, goals = pools[group[0]], pools[group[1]]
        for _ in range(2):
            target = float(rng.uniform(48.0, 80.0))
            best = None
            for _ in range(600):
                a = starts[int(rng.integers(len(starts)))]
                b = goals[int(rng.integers(len(goals)))]
                s_m, g_m = a[0], b[0]
                if math.dist(s_m, g_m) < 15 or any(math.dist(s_m, c[0]) < 5 for c in chosen):
                    continue
                if not 38.0 <= centreline(a, b) <= 82.0:
                    continue
                ref = reference_path(graph, s_m, g_m)
                length = path_length(ref)
                if not 40.0 <= length <= 80.0 or not coarse.follows(ref, s_m, g_m):
                    continue
                score = abs(length - target)
                if best is None or score < best[0]:
                    best = (score, s_m, g_m)
                if score < 2.0:
                    break
            if best is None:
                return None
            chosen.append((best[1], best[2]))
        tuples += [{"group": group, "start": list(s), "goal": list(g)} for s, g in chosen]

    def poly(r):
        x0, y0, x1, y1 = (_m(v) for v in r)
        return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]

    return {
        "name": f"hall{seed:02d}" if 1 <= seed <= 99 else f"hall_seed{seed}",
        "seed": int(seed),
        "size": [_m(_N), _m(_N)],
        "resolution": _TICK,
        "walls": [[_m(v) for v in w] for w in walls],
        "axes": [
            {"from": [_m(v) for v in ax.a], "to": [_m(v) for v in ax.b], "width": _m(ax.w)}
            for ax in axes
        ],
        "corridor": [poly(b) for b in boxes],
        "restricted": [poly(r) for r in restricted],
        "station": [poly(r) for r in st_rects],
        "prohibition": [poly(r) for r in prohibition],
        "tuples": tuples,
    }


def _num(v: float) -> str:
    return f"{v:g}" if isinstance(v, float) else str(v)


def _flow(v: Any) -> str:
    if isinstance(v, list):
        return "[" + ", ".join(_flow(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k}: {_flow(x)}" for k, x in v.items()) + "}"
    return _num(v) if isinstance(v, int | float) else str(v)


def hall_yaml(doc: dict) -> str:
    """The compact YAML text of a hall document (one flow-style entry per line)."""
    lines = [
        f"# {doc['name']}: a synthetic 60 x 60 m hall of paper 02 (Sec. 3.1), made by",
        f"# airis.inspection.hall.generate_hall({doc['seed']}). Do not edit: a test compares it",
        "# with the generator's output. Format: README.md.",
    ]
    for key, v in doc.items():
        if isinstance(v, list) and v and isinstance(v[0], list | dict):
            lines.append(f"{key}:")
            lines += [f"  - {_flow(x)}" for x in v]
        else:
            lines.append(f"{key}: {_flow(v)}")
    return "\n".join(lines) + "\n"


def write_hall(path: str | Path, doc: dict) -> Path:
    """Write a hall document as compact YAML (atomically)."""
    path = Path(path)
    text = hall_yaml(doc)
    with atomic_write(path) as f:
        f.write(text)
    return path

"""A*/Dijkstra on a uint8 costmap: the compiled grid-search kernel of paper 02 (Engemann et
al., Sec. 2.1-2.2, Eq. 3-4, Algorithm 1).

The potential of a cell is accumulated as in ROS ``global_planner`` (Eq. 3): moving from
``u`` into its neighbour ``v`` costs

    step(u → v) = (M(v) + Ω_mv) · (1 straight, √2 diagonal)                    (Eq. 3)

with ``M`` the master costmap and ``Ω_mv`` the ``move_cost`` (default 50, as in ROS). The
search is Dijkstra (``heuristic_weight = 0``) or A* with the heuristic
``heuristic_weight · move_cost · (Manhattan | octile)`` in cells, which is admissible and
consistent for ``heuristic_weight <= 1`` since every step costs at least ``move_cost``. A
cell is blocked when its cost is ``>= lethal_threshold`` (cost 255, unknown, is open when
``allow_unknown``). Diagonal moves (``connectivity=8``) may cut corners.

The lane rule (Algorithm 1 / Eq. 4) is a table ``lane_rule`` the system builds: for each
cell, up to four direction codes (indices into :data:`DIRS`) of its *upstream* neighbours,
in priority order, ``-1``-terminated. When the search relaxes ``v`` and the first listed
upstream neighbour ``w = v + DIRS[d]`` already has a potential (≠ φ, i.e. finite), the
candidate potential is ``Φ(w) + lane_step`` with parent ``w`` (Eq. 4), otherwise the Eq. 3
candidate from ``u``. The four cases of Algorithm 1 (which guard-rail side, which
neighbour) and the handedness (ERRATA 02: the printed pattern is left-hand in the y-up
map frame) are the system's to encode in the table; this kernel only applies it.

``cost`` of a result is always Eq. 3 summed along the returned path (:func:`path_cost`),
``potential`` is Φ(goal) as the search assigned it (they differ only with a lane rule).

The kernel (numba, ``cache=True``) keeps its potential/parent/closed buffers between
queries on maps of the same size (one set per thread) and resets only the cells a query
touched; the open list is a 4-ary heap (measured ~15 % faster than a binary one here) with
lazy deletion, its (key, cell) pairs interleaved in one float64 array that grows by doubling.

Example:
    >>> import numpy as np
    >>> costs = np.zeros((3, 4), np.uint8)
    >>> costs[1, 1:3] = 254
    >>> r = grid_search(costs, (0, 1), (3, 1), move_cost=1.0)
    >>> r.found, r.cost, len(r.path)
    (True, 5.0, 6)
"""

from __future__ import annotations

import math
import threading
from typing import NamedTuple

import numpy as np
from numba import njit

from airis.core.checks import require_finite
from airis.errors import InputError

__all__ = ["DIRS", "SearchResult", "grid_search", "path_cost"]

#: direction codes 0..3 of the lane rule as (dx, dy) = (d ix, d iy)
DIRS = ((-1, 0), (1, 0), (0, -1), (0, 1))

_SQRT2 = math.sqrt(2.0)
#: array subscripts cast to unsigned skip numba's negative-index wraparound test
_U = np.uint64


class SearchResult(NamedTuple):
    """What :func:`grid_search` found.

    Attributes:
        found: whether the goal was reached.
        path: (N, 2) int cells (ix, iy), start to goal; empty (0, 2) when not found.
        cost: Eq. 3 summed along ``path`` (``inf`` when not found).
        potential: Φ(goal) as the search assigned it (``inf`` when not found).
        expanded: cells popped (settled) from the open list.
        potential_map: (H, W) float64 Φ, ``inf`` where never reached (only with
            ``keep_potential``), else ``None``.
    """

    found: bool
    path: np.ndarray
    cost: float
    potential: float
    expanded: int
    potential_map: np.ndarray | None


@njit(cache=True, inline="always", boundscheck=False)
def _push(heap, n, key, v):
    """Sift ``(key, v)`` up from slot ``n`` of the interleaved 4-ary heap; returns the new size."""
    i = n
    while i > 0:
        p = (i - 1) >> 2
        pk = heap[_U(2 * p)]
        if pk > key:
            heap[_U(2 * i)] = pk
            heap[_U(2 * i + 1)] = heap[_U(2 * p + 1)]
            i = p
        else:
            break
    heap[_U(2 * i)] = key
    heap[_U(2 * i + 1)] = v
    return n + 1


@njit(cache=True, inline="always", boundscheck=False)
def _pop(heap, n):
    """Remove the root of the 4-ary heap of size ``n`` (n >= 1); returns (cell, new size)."""
    u = np.int64(heap[_U(1)])
    n -= 1
    if n > 0:
        key = heap[_U(2 * n)]
        val = heap[_U(2 * n + 1)]
        i = 0
        while True:
            c = 4 * i + 1
            if c >= n:
                break
            best = c
            kb = heap[_U(2 * c)]
            last = min(c + 4, n)
            for j in range(c + 1, last):
                kj = heap[_U(2 * j)]
                if kj < kb:
                    kb = kj
                    best = j
            if kb < key:
                heap[_U(2 * i)] = kb
                heap[_U(2 * i + 1)] = heap[_U(2 * best + 1)]
                i = best
            else:
                break
        heap[_U(2 * i)] = key
        heap[_U(2 * i + 1)] = val
    return u, n


@njit(cache=True)
def _search(
    costs,
    width,
    height,
    start,
    goal,
    move_cost,
    connectivity,
    h_scale,
    lethal_threshold,
    allow_unknown,
    lane,
    use_lane,
    lane_step,
    pot,
    parent,
    closed,
    touched,
    heap,
):
    """The search; ``pot``/``parent``/``closed`` arrive reset (inf / -1 / 0) and are left
    dirty at ``touched[:n_touched]``. ``heap`` holds (key, cell) pairs interleaved; a full
    heap returns expanded = -1 (the caller grows it and searches again: arrays are never
    reallocated inside the loop, which would keep LLVM from optimising it). Returns
    (found, expanded, n_touched)."""
    sqrt2 = math.sqrt(2.0)
    # per-cost lookup table: Eq. 3's step cost into a cell (inf: blocked)
    step = np.empty(256, np.float64)
    for c in range(256):
        if c >= lethal_threshold and not (allow_unknown and c == 255):
            step[_U(c)] = np.inf
        else:
            step[_U(c)] = c + move_cost
    nn = 4 if connectivity == 4 else 8
    dxs = np.array([-1, 1, 0, 0, -1, 1, -1, 1], np.int64)
    dys = np.array([0, 0, -1, 1, -1, -1, 1, 1], np.int64)
    lane_dx = np.array([-1, 1, 0, 0], np.int64)
    lane_dy = np.array([0, 0, -1, 1], np.int64)
    gx = goal % width
    gy = goal // width
    octile = connectivity == 8
    # 4-ary heap with lazy deletion, (key, cell) interleaved in one float64 array
    cap = heap.shape[0] // 2
    pot[_U(start)] = 0.0
    touched[_U(0)] = start
    n_touched = 1
    n = _push(heap, 0, 0.0, start)
    expanded = 0
    found = False
    while n > 0:
        u, n = _pop(heap, n)
        if closed[_U(u)]:
            continue
        closed[_U(u)] = 1
        expanded += 1
        if u == goal:
            found = True
            break
        if n + 8 > cap:
            return False, -1, n_touched
        uy = u // width
        ux = u - uy * width
        pu = pot[_U(u)]
        for k in range(nn):
            vx = ux + dxs[k]
            vy = uy + dys[k]
            if vx < 0 or vx >= width or vy < 0 or vy >= height:
                continue
            v = vy * width + vx
            if closed[_U(v)]:
                continue
            sv = step[costs[_U(v)]]
            if sv == np.inf:
                continue
            par = u
            if k < 4:
                cand = pu + sv
            else:
                cand = pu + sqrt2 * sv
            if use_lane:
                base = 4 * v
                for j in range(4):
                    d = lane[_U(base + j)]
                    if d < 0:
                        break
                    wx = vx + lane_dx[d]
                    wy = vy + lane_dy[d]
                    if wx < 0 or wx >= width or wy < 0 or wy >= height:
                        continue
                    w = wy * width + wx
                    if pot[_U(w)] < np.inf:
                        cand = pot[_U(w)] + lane_step  # Eq. 4
                        par = w
                        break
            pv = pot[_U(v)]
            if cand < pv:
                if pv == np.inf:
                    touched[_U(n_touched)] = v
                    n_touched += 1
                pot[_U(v)] = cand
                parent[_U(v)] = par
                key = cand
                if h_scale > 0.0:
                    ax = abs(vx - gx)
                    ay = abs(vy - gy)
                    if octile:
                        if ax > ay:
                            key += h_scale * (ax + (sqrt2 - 1.0) * ay)
                        else:
                            key += h_scale * (ay + (sqrt2 - 1.0) * ax)
                    else:
                        key += h_scale * (ax + ay)
                n = _push(heap, n, key, v)
    return found, expanded, n_touched


@njit(cache=True)
def _search_buckets(
    costs,
    width,
    height,
    start,
    goal,
    move_cost,
    h_scale,
    lethal_threshold,
    allow_unknown,
    lane,
    use_lane,
    lane_step,
    pot,
    parent,
    closed,
    touched,
    nxt,
    cell,
):
    """:func:`_search` for integer step costs on the 4-connected grid: the open list is a
    bucket queue (Dial's algorithm) over the integer keys instead of a heap. A key below
    the current bucket (a lane cell whose upstream neighbour settled earlier) goes into the
    current bucket, i.e. it is popped next, as a heap would pop it. ``nxt``/``cell`` are the
    entry pool (a linked list per bucket). Same returns; expanded = -1: the pool is full
    (the caller grows it), -2: a key fell beyond the ring (the caller runs the heap)."""
    step = np.empty(256, np.int64)
    max_step = 0
    for c in range(256):
        if c >= lethal_threshold and not (allow_unknown and c == 255):
            step[c] = -1
        else:
            step[c] = c + move_cost
            max_step = max(max_step, c + move_cost)
    span = 1
    while span < max_step + 2 * h_scale + lane_step + 2:
        span *= 2
    mask = span - 1
    head = np.full(span, -1, np.int64)
    cap = nxt.shape[0]
    free = -1
    gx = goal % width
    gy = goal // width
    pot[start] = 0.0
    touched[0] = start
    n_touched = 1
    sy = start // width
    cur = h_scale * (abs(start - sy * width - gx) + abs(sy - gy))  # the start's key: h(start)
    cell[0] = start
    nxt[0] = -1
    head[cur & mask] = 0
    n_ent = 1
    count = 1
    expanded = 0
    found = False
    while count > 0:
        while head[cur & mask] < 0:
            cur += 1
        b = cur & mask
        e = head[b]
        head[b] = nxt[e]
        u = cell[e]
        nxt[e] = free
        free = e
        count -= 1
        if closed[u]:
            continue
        closed[u] = 1
        expanded += 1
        if u == goal:
            found = True
            break
        uy = u // width
        ux = u - uy * width
        pu = np.int64(pot[u])
        for k in range(4):
            if k == 0:
                if ux == 0:
                    continue
                v = u - 1
            elif k == 1:
                if ux == width - 1:
                    continue
                v = u + 1
            elif k == 2:
                if uy == 0:
                    continue
                v = u - width
            else:
                if uy == height - 1:
                    continue
                v = u + width
            if closed[v]:
                continue
            sv = step[costs[v]]
            if sv < 0:
                continue
            par = u
            cand = pu + sv
            if use_lane:
                vy = v // width
                vx = v - vy * width
                for j in range(4):
                    d = lane[4 * v + j]
                    if d < 0:
                        break
                    if d == 0:
                        if vx == 0:
                            continue
                        w = v - 1
                    elif d == 1:
                        if vx == width - 1:
                            continue
                        w = v + 1
                    elif d == 2:
                        if vy == 0:
                            continue
                        w = v - width
                    else:
                        if vy == height - 1:
                            continue
                        w = v + width
                    if pot[w] < np.inf:
                        cand = np.int64(pot[w]) + lane_step  # Eq. 4
                        par = w
                        break
            pv = pot[v]
            if cand < pv:
                if pv == np.inf:
                    touched[n_touched] = v
                    n_touched += 1
                pot[v] = cand
                parent[v] = par
                key = cand
                if h_scale > 0:
                    vy = v // width
                    key += h_scale * (abs(v - vy * width - gx) + abs(vy - gy))
                if key < cur:
                    key = cur
                elif key - cur >= span:  # beyond the ring (an Eq. 4 chain): the heap's turn
                    return False, -2, n_touched
                if free >= 0:
                    e = free
                    free = nxt[e]
                else:
                    if n_ent == cap:
                        return False, -1, n_touched
                    e = n_ent
                    n_ent += 1
                kb = key & mask
                cell[e] = v
                nxt[e] = head[kb]
                head[kb] = e
                count += 1
    return found, expanded, n_touched


@njit(cache=True)
def _extract(parent, start, goal, width, limit):
    """The cells start → goal as (N, 2) (ix, iy) by following ``parent`` from the goal."""
    m = 1
    c = goal
    while c != start:
        c = parent[c]
        m += 1
        if c < 0 or m > limit:
            return np.empty((0, 2), np.int64)
    out = np.empty((m, 2), np.int64)
    c = goal
    for i in range(m - 1, -1, -1):
        out[i, 0] = c % width
        out[i, 1] = c // width
        if i > 0:
            c = parent[c]
    return out


@njit(cache=True)
def _reset(pot, parent, closed, touched, n_touched):
    for i in range(n_touched):
        c = touched[i]
        pot[c] = np.inf
        parent[c] = -1
        closed[c] = 0


@njit(cache=True)
def _path_cost(costs, path, move_cost):
    sqrt2 = math.sqrt(2.0)
    total = 0.0
    for i in range(1, path.shape[0]):
        c = costs[path[i, 1], path[i, 0]] + move_cost
        if path[i, 0] != path[i - 1, 0] and path[i, 1] != path[i - 1, 1]:
            total += sqrt2 * c
        else:
            total += c
    return total


class _Workspace:
    """Per-thread reusable search buffers for one map size (reset only where touched)."""

    def __init__(self, n: int):
        self.n = n
        self.pot = np.full(n, np.inf)
        self.parent = np.full(n, -1, np.int32)
        self.closed = np.zeros(n, np.uint8)
        self.touched = np.empty(n, np.int32)
        self.grow(n + 1024)

    def grow(self, cap: int) -> None:
        """Open-list storage for ``cap`` entries (the heap's pairs, the bucket pool)."""
        self.cap = cap
        self.heap = np.empty(2 * cap, np.float64)
        self.nxt = np.empty(cap, np.int32)
        self.cell = np.empty(cap, np.int32)


_LOCAL = threading.local()
#: the bucket queue is used while every integral step and heuristic scale stays below this
_MAX_BUCKET_STEP = 1 << 14
_NO_LANE = np.full(4, -1, np.int8)


def _workspace(n: int) -> _Workspace:
    ws = getattr(_LOCAL, "ws", None)
    if ws is None or ws.n != n:
        ws = _Workspace(n)
        _LOCAL.ws = ws
    return ws


def _cell(name: str, value, width: int, height: int) -> tuple[int, int]:
    try:
        ix, iy = (int(v) for v in np.asarray(value).reshape(-1))
    except (TypeError, ValueError):
        raise InputError(f"must be a cell (ix, iy), got {value!r}", param=name) from None
    if not (0 <= ix < width and 0 <= iy < height):
        raise InputError(
            f"cell ({ix}, {iy}) is outside the map ({width} x {height} cells)", param=name
        )
    return ix, iy


def path_cost(costs: np.ndarray, path: np.ndarray, move_cost: float) -> float:
    """Eq. 3 summed along ``path``: Σ (M(v) + move_cost) · (1 or √2) over its steps.

    Args:
        costs: (H, W) uint8 costmap, rows y-up.
        path: (N, 2) int cells (ix, iy); consecutive cells must be 8-neighbours.
        move_cost: Ω_mv, the cost of one move.

    Returns:
        The summed cost (0 for a path of one cell).
    """
    path = np.asarray(path, np.int64).reshape(-1, 2)
    if path.shape[0] < 2:
        return 0.0
    return float(_path_cost(np.asarray(costs), path, float(move_cost)))


def grid_search(
    costs: np.ndarray,
    start,
    goal,
    *,
    move_cost: float = 50.0,
    connectivity: int = 4,
    heuristic_weight: float = 0.0,
    lethal_threshold: int = 250,
    allow_unknown: bool = False,
    lane_rule: np.ndarray | None = None,
    lane_step: float = 0.0,
    keep_potential: bool = False,
) -> SearchResult:
    """Search a path from ``start`` to ``goal`` on a costmap (Eq. 3, optionally Eq. 4).

    Args:
        costs: (H, W) uint8 master costmap, rows y-up (``costs[iy, ix]``).
        start: start cell (ix, iy).
        goal: goal cell (ix, iy).
        move_cost: Ω_mv, added to the cell cost of every move (Eq. 3).
        connectivity: 4 or 8 (diagonal steps cost √2 ·, corner cutting allowed).
        heuristic_weight: A* heuristic ``heuristic_weight · move_cost · distance`` in cells
            (Manhattan for 4, octile for 8); 0 is Dijkstra, <= 1 is admissible.
        lethal_threshold: cells with cost >= this are blocked.
        allow_unknown: let the search enter cost-255 (unknown) cells.
        lane_rule: (H, W, 4) int8 upstream direction codes (into :data:`DIRS`) per cell in
            priority order, -1-terminated (Algorithm 1), or ``None``.
        lane_step: Eq. 4's increment: Φ(v) = Φ(upstream) + lane_step.
        keep_potential: return the (H, W) potential map too.

    Returns:
        A :class:`SearchResult`.

    Raises:
        InputError: start or goal outside the map or in a blocked cell, or a bad option.
    """
    costs = np.asarray(costs)
    if costs.ndim != 2 or costs.dtype != np.uint8:
        raise ValueError(f"costs must be a 2-D uint8 array, got {costs.dtype} {costs.shape}")
    height, width = costs.shape
    if connectivity not in (4, 8):
        raise InputError(f"must be 4 or 8, got {connectivity!r}", param="connectivity")
    move_cost = require_finite("move_cost", move_cost, lo=0.0)
    heuristic_weight = require_finite("heuristic_weight", heuristic_weight, lo=0.0)
    lane_step = require_finite("lane_step", lane_step, lo=0.0)
    if isinstance(lethal_threshold, bool) or not 1 <= int(lethal_threshold) <= 256:
        raise InputError(f"must be in 1..256, got {lethal_threshold!r}", param="lethal_threshold")
    lethal_threshold = int(lethal_threshold)
    s = _cell("start", start, width, height)
    g = _cell("goal", goal, width, height)
    for name, (ix, iy) in (("start", s), ("goal", g)):
        c = int(costs[iy, ix])
        if c >= lethal_threshold and not (allow_unknown and c == 255):
            raise InputError(
                f"cell ({ix}, {iy}) is blocked (cost {c} >= lethal threshold {lethal_threshold})",
                param=name,
            )
    if lane_rule is None:
        lane = _NO_LANE
    else:
        lane_rule = np.asarray(lane_rule)
        if lane_rule.shape != (height, width, 4) or lane_rule.dtype != np.int8:
            raise ValueError(
                f"lane_rule must be ({height}, {width}, 4) int8, got "
                f"{lane_rule.dtype} {lane_rule.shape}"
            )
        checked = getattr(_LOCAL, "lane_checked", None)
        if checked is not lane_rule:  # one check per table, not per query
            if lane_rule.size and (lane_rule.min() < -1 or lane_rule.max() > 3):
                raise ValueError("lane_rule codes must be -1 or 0..3")
            if not lane_rule.flags.writeable:
                _LOCAL.lane_checked = lane_rule
        lane = np.ascontiguousarray(lane_rule).reshape(-1)
    flat = np.ascontiguousarray(costs).reshape(-1)
    n = width * height
    ws = _workspace(n)
    si = s[1] * width + s[0]
    gi = g[1] * width + g[0]
    h_scale = heuristic_weight * move_cost
    # every key an integer: Dial's bucket queue, O(1) per push and pop; else the 4-ary heap
    buckets = connectivity == 4 and all(
        float(v).is_integer() and v <= _MAX_BUCKET_STEP for v in (move_cost, h_scale, lane_step)
    )
    use_lane = lane_rule is not None
    try:
        while True:
            if buckets:
                found, expanded, n_touched = _search_buckets(
                    flat, width, height, si, gi, int(move_cost), int(h_scale), lethal_threshold,
                    bool(allow_unknown), lane, use_lane, int(lane_step), ws.pot, ws.parent,
                    ws.closed, ws.touched, ws.nxt, ws.cell,
                )  # fmt: skip
            else:
                found, expanded, n_touched = _search(
                    flat, width, height, si, gi, move_cost, connectivity, h_scale,
                    lethal_threshold, bool(allow_unknown), lane, use_lane, lane_step, ws.pot,
                    ws.parent, ws.closed, ws.touched, ws.heap,
                )  # fmt: skip
            if expanded >= 0:
                break
            _reset(ws.pot, ws.parent, ws.closed, ws.touched, n_touched)
            if expanded == -2:  # a key beyond the bucket ring: the heap takes it
                buckets = False
            else:  # the open list is full: twice the room, search again
                ws.grow(2 * ws.cap)
    except BaseException:
        _LOCAL.ws = None  # buffers may be dirty
        raise
    try:
        potential_map = ws.pot.reshape(height, width).copy() if keep_potential else None
        if found:
            path = _extract(ws.parent, si, gi, width, n)
            if path.shape[0] == 0:
                raise RuntimeError("grid_search: broken parent chain")
            potential = float(ws.pot[gi])
            cost = path_cost(costs, path, move_cost)
        else:
            path = np.empty((0, 2), np.int64)
            potential = cost = math.inf
    finally:
        _reset(ws.pot, ws.parent, ws.closed, ws.touched, n_touched)
    return SearchResult(bool(found), path, cost, potential, int(expanded), potential_map)

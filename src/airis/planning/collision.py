"""Collision checks against a :class:`~airis.planning.polygon_map.PolygonMap` (paper 06).

Semantics (used by every planner and post-processor of paper 06): obstacles are closed
sets, so a point or segment that touches an obstacle's boundary is in collision; the map's
bounds are closed, so the border itself is free. :class:`MapCollision` implements this
with orientation tests on obstacle edges: a single segment (the planners' hot path) tests
in pure-Python float arithmetic only the edges recorded in the cells of a uniform grid
that it crosses (:class:`_EdgeGrid`, conservative rasterization, early exit on the first
hit), and large batches run vectorized numpy tests over all edges, with an obstacle
bounding-box prefilter. Both evaluate the same expressions and agree with shapely's
``LineString.intersects(Polygon)``.
"""

from __future__ import annotations

import itertools
import math
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from airis.planning.polygon_map import PolygonMap

#: pairs (segments × edges) below which the brute-force test is used
_BRUTE_PAIRS = 6000
#: pairs per chunk in the prefiltered test (bounds temporary memory)
_CHUNK_PAIRS = 400_000
#: batches up to this many segments are answered one by one by the scalar (grid) path
_SCALAR_BATCH = 48
#: number of grid cells along the longer side of the bounds (:class:`_EdgeGrid`)
_GRID_CELLS = 24
#: conservative margin of the grid rasterization [cells]
_GRID_MARGIN = 1e-6


def _segment_hits(ax, ay, bx, by, e0x, e0y, e1x, e1y) -> np.ndarray:
    """Closed segment–segment intersection, elementwise over broadcast arrays."""
    dx = bx - ax
    dy = by - ay
    ex = e1x - e0x
    ey = e1y - e0y
    o1 = dx * (e0y - ay) - dy * (e0x - ax)
    o2 = dx * (e1y - ay) - dy * (e1x - ax)
    o3 = ex * (ay - e0y) - ey * (ax - e0x)
    o4 = ex * (by - e0y) - ey * (bx - e0x)
    hit = (o1 * o2 <= 0.0) & (o3 * o4 <= 0.0)
    col = hit & (o1 == 0.0) & (o2 == 0.0)
    if col.any():
        # collinear: the segments meet iff their bounding boxes overlap
        ov = (
            (np.minimum(ax, bx) <= np.maximum(e0x, e1x))
            & (np.minimum(e0x, e1x) <= np.maximum(ax, bx))
            & (np.minimum(ay, by) <= np.maximum(e0y, e1y))
            & (np.minimum(e0y, e1y) <= np.maximum(ay, by))
        )
        hit = hit & (~col | ov)
    return hit


def _winding(px, py, e0x, e0y, e1x, e1y) -> np.ndarray:
    """Winding-number contribution of each edge (elementwise over broadcast arrays)."""
    isl = (e1x - e0x) * (py - e0y) - (e1y - e0y) * (px - e0x)
    up = (e0y <= py) & (e1y > py)
    down = (e1y <= py) & (e0y > py)
    return (up & (isl > 0.0)).astype(np.int64) - (down & (isl < 0.0))


def _on_edge(px, py, e0x, e0y, e1x, e1y) -> np.ndarray:
    """Whether the point lies on each (closed) edge."""
    isl = (e1x - e0x) * (py - e0y) - (e1y - e0y) * (px - e0x)
    return (
        (isl == 0.0)
        & (np.minimum(e0x, e1x) <= px)
        & (px <= np.maximum(e0x, e1x))
        & (np.minimum(e0y, e1y) <= py)
        & (py <= np.maximum(e0y, e1y))
    )


class _EdgeGrid:
    """Uniform grid over the bounds whose cells hold bit masks of the edges that meet them.

    Rasterization is conservative: an edge is recorded in every cell whose closed box,
    grown by :data:`_GRID_MARGIN` cells, it meets, and the border cells extend to infinity
    (so edges outside the bounds land in them). A query segment's cells are enumerated
    conservatively too (:meth:`mask`), so every edge it can meet is in the union of their
    masks. Cells met by no edge are uniformly inside or outside the obstacles; that status
    (``inside``) answers "does the segment lie in an obstacle" without a winding sum.
    A query walks the cells column by column (row by row when the segment is steeper than
    45°), so each column spans at most about two rows (:meth:`MapCollision._free`).
    """

    def __init__(self, bounds, e0: np.ndarray, e1: np.ndarray, inside_fn):
        x0, y0, x1, y1 = bounds
        h = max(x1 - x0, y1 - y0) / _GRID_CELLS
        nx = max(1, math.ceil((x1 - x0) / h - 1e-9))
        ny = max(1, math.ceil((y1 - y0) / h - 1e-9))
        self.x0, self.y0, self.inv, self.nx, self.ny = x0, y0, 1.0 / h, nx, ny
        mx = np.zeros((nx, ny), dtype=object)
        mx[:] = 0
        d = _GRID_MARGIN
        # cell boxes in grid units, grown by the margin; border cells are unbounded
        lo_x = np.arange(nx) - d
        hi_x = np.arange(1, nx + 1) + d
        lo_y = np.arange(ny) - d
        hi_y = np.arange(1, ny + 1) + d
        lo_x[0] = lo_y[0] = -np.inf
        hi_x[-1], hi_y[-1] = np.inf, np.inf
        U0 = (e0 - [x0, y0]) / h
        U1 = (e1 - [x0, y0]) / h
        for k in range(len(e0)):
            (u0, v0), (u1, v1) = U0[k], U1[k]
            i0, i1 = (
                int(np.clip(math.floor(min(u0, u1) - d), 0, nx - 1)),
                int(np.clip(math.floor(max(u0, u1) + d), 0, nx - 1)),
            )
            j0, j1 = (
                int(np.clip(math.floor(min(v0, v1) - d), 0, ny - 1)),
                int(np.clip(math.floor(max(v0, v1) + d), 0, ny - 1)),
            )
            I, J = np.meshgrid(np.arange(i0, i1 + 1), np.arange(j0, j1 + 1), indexing="ij")
            I, J = I.ravel(), J.ravel()
            hit = _clip_hits(u0, v0, u1, v1, lo_x[I], hi_x[I], lo_y[J], hi_y[J])
            bit = 1 << k
            for i, j in zip(I[hit].tolist(), J[hit].tolist(), strict=True):
                mx[i, j] |= bit
        #: masks by column, ``cols[i][j]``, and by row, ``rows[j][i]``, each padded with
        #: an empty row and column (index ``ny`` resp. ``nx``) for queries on the far border
        self.cols = [[*mx[i].tolist(), 0] for i in range(nx)] + [[0] * (ny + 1)]
        self.rows = [[*mx[:, j].tolist(), 0] for j in range(ny)] + [[0] * (nx + 1)]
        #: masks of two neighbouring cells, ``cols2[i][j] = cols[i][j] | cols[i][j + 1]``
        self.cols2 = [[c[j] | c[j + 1] for j in range(ny)] + [0] for c in self.cols]
        self.rows2 = [[r[i] | r[i + 1] for i in range(nx)] + [0] for r in self.rows]
        # masks of the cells right (suffix) and left (prefix) of a cell in its row
        self.right = []
        self.left = []
        for j in range(ny):
            r = self.rows[j][:nx]
            suf = [0] * nx
            acc = 0
            for i in range(nx - 1, -1, -1):
                acc |= r[i]
                suf[i] = acc
            pre = [0] * nx
            acc = 0
            for i in range(nx):
                acc |= r[i]
                pre[i] = acc
            self.right.append(suf)
            self.left.append(pre)
        # status of the cells no edge meets (their centres), as rows of bools
        cx = x0 + (np.arange(nx) + 0.5) * h
        cy = y0 + (np.arange(ny) + 0.5) * h
        C = np.stack(np.meshgrid(cx, cy, indexing="ij"), axis=-1).reshape(-1, 2)
        ins = np.asarray(inside_fn(C)).reshape(nx, ny)
        self.inside = [ins[i].tolist() for i in range(nx)]

    def cell(self, x: float, y: float) -> tuple[int, int]:
        """Column and row of a point in the bounds."""
        i = int((x - self.x0) * self.inv)
        j = int((y - self.y0) * self.inv)
        return (i if i < self.nx else self.nx - 1), (j if j < self.ny else self.ny - 1)


def _clip_hits(u0, v0, u1, v1, xl, xh, yl, yh) -> np.ndarray:
    """Whether the segment meets each closed box (Liang-Barsky, vectorized over boxes)."""
    t0 = np.zeros(len(xl))
    t1 = np.ones(len(xl))
    ok = np.ones(len(xl), dtype=bool)
    for p, dp, lo, hi in ((u0, u1 - u0, xl, xh), (v0, v1 - v0, yl, yh)):
        if dp == 0.0:
            ok &= (lo <= p) & (p <= hi)
            continue
        with np.errstate(invalid="ignore"):
            a = (lo - p) / dp
            b = (hi - p) / dp
        t0 = np.maximum(t0, np.minimum(a, b))
        t1 = np.minimum(t1, np.maximum(a, b))
    return ok & (t0 <= t1)


class MapCollision:
    """Vectorized point and segment collision checks against a :class:`PolygonMap`.

    A point is free when it lies in the closed bounds and strictly outside every obstacle;
    a segment is free when both end points are in the bounds and it does not meet any
    (closed) obstacle, i.e. it crosses or touches no edge and does not lie inside.

    Args:
        m: the map.
    """

    def __init__(self, m: PolygonMap):
        self.map = m
        polys = m.obstacles
        self._lo = np.array(m.bounds[:2])
        self._hi = np.array(m.bounds[2:])
        k = len(polys)
        self.n_obstacles = k
        if k == 0:
            e0 = e1 = np.zeros((0, 2))
            counts = np.zeros(0, dtype=np.int64)
        else:
            e0 = np.concatenate(polys)
            e1 = np.concatenate([np.roll(p, -1, axis=0) for p in polys])
            counts = np.array([len(p) for p in polys], dtype=np.int64)
        self._counts = counts
        self._starts = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.int64)
        self._edge_obs = np.repeat(np.arange(k), counts)
        self._e0x, self._e0y = e0[:, 0].copy(), e0[:, 1].copy()
        self._e1x, self._e1y = e1[:, 0].copy(), e1[:, 1].copy()
        if k:
            self._obb = np.array(
                [[p[:, 0].min(), p[:, 1].min(), p[:, 0].max(), p[:, 1].max()] for p in polys]
            )
        else:
            self._obb = np.zeros((0, 4))
        self.n_edges = len(e0)
        self._bounds = tuple(float(v) for v in m.bounds)
        # scalar path: edges as tuples (e0x, e0y, e1x, e1y, ex, ey) indexed by grid bits
        ex = self._e1x - self._e0x
        ey = self._e1y - self._e0y
        self._edges = list(
            zip(
                self._e0x.tolist(),
                self._e0y.tolist(),
                self._e1x.tolist(),
                self._e1y.tolist(),
                ex.tolist(),
                ey.tolist(),
                strict=True,
            )
        )
        self._grid = (
            _EdgeGrid(self._bounds, e0, e1, self._winding_nonzero) if self.n_edges else None
        )

    def _winding_nonzero(self, P: np.ndarray) -> np.ndarray:
        """``(N,)`` bool: the summed winding number of the CCW obstacles around each point."""
        px, py = P[:, 0:1], P[:, 1:2]
        return _winding(px, py, self._e0x, self._e0y, self._e1x, self._e1y).sum(axis=1) != 0

    # -- points
    def points_free(self, P: np.ndarray) -> np.ndarray:
        """``(N,)`` bool: in the closed bounds and strictly outside every obstacle."""
        P = np.asarray(P, dtype=float).reshape(-1, 2)
        ok = np.all((P >= self._lo) & (P <= self._hi), axis=1)
        if self.n_edges == 0 or len(P) == 0:
            return ok
        px = P[:, 0:1]
        py = P[:, 1:2]
        w = _winding(px, py, self._e0x, self._e0y, self._e1x, self._e1y)
        on = _on_edge(px, py, self._e0x, self._e0y, self._e1x, self._e1y)
        wsum = np.add.reduceat(w, self._starts, axis=1)
        return ok & ~np.any(wsum != 0, axis=1) & ~np.any(on, axis=1)

    def point_free(self, p: np.ndarray) -> bool:
        """Scalar form of :meth:`points_free` (grid path)."""
        px, py = float(p[0]), float(p[1])
        x0, y0, x1, y1 = self._bounds
        if not (x0 <= px <= x1 and y0 <= py <= y1):  # NaN fails too
            return False
        G = self._grid
        if G is None:
            return True
        i, j = G.cell(px, py)
        m = G.cols[i][j]
        if not m:
            return not G.inside[i][j]
        E = self._edges
        while m:  # on an edge of the cell
            low = m & -m
            e0x, e0y, e1x, e1y, ex, ey = E[low.bit_length() - 1]
            m ^= low
            if (
                ex * (py - e0y) - ey * (px - e0x) == 0.0
                and min(e0x, e1x) <= px <= max(e0x, e1x)
                and min(e0y, e1y) <= py <= max(e0y, e1y)
            ):
                return False
        return self._winding_at(px, py, i, j) == 0

    def _winding_at(self, px: float, py: float, i: int, j: int) -> int:
        """Summed winding number around a point of cell ``(i, j)`` that is on no edge.

        Only edges that cross the horizontal line through the point on the side of a ray
        contribute, and those lie in the cells of row ``j`` on that side; the side with
        fewer edges is used. To the right this is :func:`_winding`'s rule; to the left it
        is the same number by ``#up == #down`` over the crossings of a full line.
        """
        G = self._grid
        right = G.right[j][i]
        left = G.left[j][i]
        E = self._edges
        w = 0
        if right.bit_count() <= left.bit_count():
            m = right
            while m:
                low = m & -m
                e0x, e0y, _, e1y, ex, ey = E[low.bit_length() - 1]
                m ^= low
                if e0y <= py:
                    if e1y > py and ex * (py - e0y) - ey * (px - e0x) > 0.0:
                        w += 1
                elif e1y <= py and ex * (py - e0y) - ey * (px - e0x) < 0.0:
                    w -= 1
            return w
        m = left
        while m:
            low = m & -m
            e0x, e0y, _, e1y, ex, ey = E[low.bit_length() - 1]
            m ^= low
            if e0y <= py:
                if e1y > py and ex * (py - e0y) - ey * (px - e0x) < 0.0:
                    w -= 1
            elif e1y <= py and ex * (py - e0y) - ey * (px - e0x) > 0.0:
                w += 1
        return w

    # -- segments
    def segments_free(self, A: np.ndarray, B: np.ndarray) -> np.ndarray:
        """``(N,)`` bool: whether each segment ``A[i] → B[i]`` is collision-free."""
        A = np.asarray(A, dtype=float).reshape(-1, 2)
        B = np.asarray(B, dtype=float).reshape(-1, 2)
        if A.shape != B.shape:
            raise ValueError(f"A and B must have the same shape, got {A.shape} and {B.shape}")
        n = len(A)
        ok = np.all((A >= self._lo) & (A <= self._hi) & (B >= self._lo) & (B <= self._hi), axis=1)
        if self.n_edges == 0 or n == 0:
            return ok
        if n <= _SCALAR_BATCH:
            f = self._free
            return np.array(
                [f(*a, *b) for a, b in zip(A.tolist(), B.tolist(), strict=True)], dtype=bool
            )
        if n * self.n_edges <= _BRUTE_PAIRS:
            return ok & ~self._blocked_brute(A, B)
        return ok & ~self._blocked_prefiltered(A, B)

    def _blocked_brute(self, A: np.ndarray, B: np.ndarray) -> np.ndarray:
        ax, ay = A[:, 0:1], A[:, 1:2]
        bx, by = B[:, 0:1], B[:, 1:2]
        e0x, e0y, e1x, e1y = self._e0x, self._e0y, self._e1x, self._e1y
        hit = _segment_hits(ax, ay, bx, by, e0x, e0y, e1x, e1y).any(axis=1)
        # a segment that meets no edge is blocked iff it lies inside an obstacle
        # all polygons are CCW: the summed winding number counts the obstacles around a
        inside = _winding(ax, ay, e0x, e0y, e1x, e1y).sum(axis=1) != 0
        return hit | inside

    def _blocked_prefiltered(self, A: np.ndarray, B: np.ndarray) -> np.ndarray:
        lo = np.minimum(A, B)
        hi = np.maximum(A, B)
        ob = self._obb
        ov = (
            (lo[:, None, 0] <= ob[None, :, 2])
            & (ob[None, :, 0] <= hi[:, None, 0])
            & (lo[:, None, 1] <= ob[None, :, 3])
            & (ob[None, :, 1] <= hi[:, None, 1])
        )
        si, ok_ = np.nonzero(ov)  # candidate (segment, obstacle) pairs
        blocked = np.zeros(len(A), dtype=bool)
        if len(si) == 0:
            return blocked
        counts = self._counts[ok_]
        ends = np.cumsum(counts)
        # split candidate pairs into chunks of at most about _CHUNK_PAIRS edge pairs
        chunk = (ends - 1) // _CHUNK_PAIRS
        cuts = np.flatnonzero(np.diff(chunk)) + 1
        edges = np.concatenate([[0], cuts, [len(si)]])
        for c0, c1 in itertools.pairwise(edges.tolist()):
            s = si[c0:c1]
            o = ok_[c0:c1]
            cnt = counts[c0:c1]
            total = int(cnt.sum())
            pair_start = np.cumsum(cnt) - cnt
            pid = np.repeat(np.arange(len(s)), cnt)
            eid = np.repeat(self._starts[o] - pair_start, cnt) + np.arange(total)
            sid = s[pid]
            ax, ay = A[sid, 0], A[sid, 1]
            e0x, e0y = self._e0x[eid], self._e0y[eid]
            e1x, e1y = self._e1x[eid], self._e1y[eid]
            hit = _segment_hits(ax, ay, B[sid, 0], B[sid, 1], e0x, e0y, e1x, e1y)
            w = _winding(ax, ay, e0x, e0y, e1x, e1y)
            inside = np.add.reduceat(w, pair_start) != 0
            hit_pair = np.logical_or.reduceat(hit, pair_start) | inside
            blocked[s[hit_pair]] = True
        return blocked

    def segment_free(self, a: np.ndarray, b: np.ndarray) -> bool:
        """Whether the segment ``a → b`` is collision-free (scalar grid path)."""
        return self._free(float(a[0]), float(a[1]), float(b[0]), float(b[1]))

    def segment_free_xy(self, ax: float, ay: float, bx: float, by: float) -> bool:
        """:meth:`segment_free` on plain floats ``(ax, ay) → (bx, by)``."""
        return self._free(ax, ay, bx, by)

    def _free(self, ax: float, ay: float, bx: float, by: float) -> bool:
        """:meth:`segment_free` on plain floats.

        Only the edges recorded in the grid cells the segment may cross are tested, with
        the orientation tests of :func:`_segment_hits` in pure-Python float arithmetic
        (the same expressions, so the same answers). A segment that meets no edge lies in
        one region: it is blocked iff an end point lies inside an obstacle, which an
        edge-free cell of either end point answers at once, else :meth:`_winding_at`.
        """
        x0, y0, x1, y1 = self._bounds
        if not (
            x0 <= ax <= x1 and x0 <= bx <= x1 and y0 <= ay <= y1 and y0 <= by <= y1
        ):  # NaN fails too
            return False
        G = self._grid
        if G is None:
            return True
        g = G.inv
        u0 = (ax - G.x0) * g
        v0 = (ay - G.y0) * g
        u1 = (bx - G.x0) * g
        v1 = (by - G.y0) * g
        if abs(u1 - u0) >= abs(v1 - v0):  # walk the columns: at most ~2 rows per column
            M, M2 = G.cols, G.cols2
        else:  # walk the rows
            M, M2 = G.rows, G.rows2
            u0, v0, u1, v1 = v0, u0, v1, u1
        if u0 > u1:
            u0, v0, u1, v1 = u1, v1, u0, v0
        d = _GRID_MARGIN
        i0 = int(u0 - d)  # truncation is floor here (values > -1)
        i1 = int(u1 + d)
        s = (v1 - v0) / (u1 - u0) if u1 > u0 else 0.0
        E = self._edges
        dx = bx - ax
        dy = by - ay
        seen = 0
        prev = v0
        for i in range(i0, i1 + 1):
            # the segment's minor coordinate over column i, grown by the margin
            nxt = v1 if i == i1 else v0 + s * (i + 1 - u0)
            if prev <= nxt:
                j0 = int(prev - d)
                j1 = int(nxt + d)
            else:
                j0 = int(nxt - d)
                j1 = int(prev + d)
            prev = nxt
            if j1 == j0:
                m = M[i][j0]
            elif j1 == j0 + 1:
                m = M2[i][j0]
            else:
                col = M[i]
                m = 0
                for j in range(j0, j1 + 1):
                    m |= col[j]
            m &= ~seen  # edges not tested yet
            if not m:
                continue
            seen |= m
            while m:
                low = m & -m
                e0x, e0y, e1x, e1y, ex, ey = E[low.bit_length() - 1]
                m ^= low
                o1 = dx * (e0y - ay) - dy * (e0x - ax)
                o2 = dx * (e1y - ay) - dy * (e1x - ax)
                if o1 * o2 > 0.0:
                    continue
                o3 = ex * (ay - e0y) - ey * (ax - e0x)
                o4 = ex * (by - e0y) - ey * (bx - e0x)
                if o3 * o4 > 0.0:
                    continue
                if o1 != 0.0 or o2 != 0.0:
                    return False
                # collinear: the segments meet iff their bounding boxes overlap
                if (
                    min(ax, bx) <= max(e0x, e1x)
                    and min(e0x, e1x) <= max(ax, bx)
                    and min(ay, by) <= max(e0y, e1y)
                    and min(e0y, e1y) <= max(ay, by)
                ):
                    return False
        # no edge met: the segment lies in one region
        i, j = G.cell(ax, ay)
        if not G.cols[i][j]:
            return not G.inside[i][j]
        i2, j2 = G.cell(bx, by)
        if not G.cols[i2][j2]:
            return not G.inside[i2][j2]
        return self._winding_at(ax, ay, i, j) == 0

    def path_free(self, path: np.ndarray) -> bool:
        """Whether every segment of the polyline ``path (k, 2)`` is collision-free."""
        P = np.asarray(path, dtype=float).reshape(-1, 2)
        if len(P) == 0:
            return False
        if len(P) == 1:
            return bool(self.points_free(P)[0])
        return bool(np.all(self.segments_free(P[:-1], P[1:])))

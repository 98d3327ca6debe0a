"""The peers of paper 02's planners (Engemann et al., Sec. 3.1) on the same weights
M(cell) + Ω_mv (4-connected, Eq. 3): ``pyastar2d`` (C++ grid A*), scikit-image's
``graph.MCP`` (Cython Dijkstra) and ``scipy.sparse.csgraph.dijkstra``, the exact-cost
oracle.

pyastar2d and MCP charge a path the weights of the cells it enters; MCP also counts the
start cell, which :func:`mcp` subtracts, so all three costs are Eq. 3's.
"""

from __future__ import annotations

import time
from typing import NamedTuple

import numpy as np

from airis.errors import InputError


class PeerRun(NamedTuple):
    """A peer's answer: the path cells (ix, iy), its Eq. 3 cost and the search time."""

    path: np.ndarray
    cost: float
    time_ms: float


def weights(costs: np.ndarray, move_cost: float, lethal_threshold: int) -> np.ndarray:
    """(H, W) float32 entry weights M + Ω_mv, ``inf`` at blocked cells."""
    w = costs.astype(np.float32) + np.float32(move_cost)
    w[costs >= lethal_threshold] = np.inf
    return w


def _xy(path_rc: np.ndarray) -> np.ndarray:
    p = np.asarray(path_rc, dtype=np.int64).reshape(-1, 2)
    return p[:, ::-1].copy()


def pyastar2d(w: np.ndarray, start: tuple[int, int], goal: tuple[int, int]) -> PeerRun:
    """pyastar2d's A* (its admissible heuristic: L1 distance times the smallest weight)."""
    try:
        import pyastar2d as pa
    except ImportError as exc:  # pragma: no cover - the inspection extra is missing
        raise InputError("pyastar2d is not installed: pip install 'airis[inspection]'") from exc
    t0 = time.perf_counter()
    path = pa.astar_path(w, (start[1], start[0]), (goal[1], goal[0]), allow_diagonal=False)
    ms = 1e3 * (time.perf_counter() - t0)
    if path is None:
        return PeerRun(np.empty((0, 2), dtype=np.int64), float("inf"), ms)
    cells = _xy(path)
    return PeerRun(cells, float(w[cells[1:, 1], cells[1:, 0]].astype(np.float64).sum()), ms)


def mcp(w: np.ndarray, start: tuple[int, int], goal: tuple[int, int]) -> PeerRun:
    """scikit-image's minimum-cost-path Dijkstra, stopped when the goal is reached."""
    try:
        from skimage.graph import MCP
    except ImportError as exc:  # pragma: no cover - the inspection extra is missing
        raise InputError("scikit-image is not installed: pip install 'airis[inspection]'") from exc
    t0 = time.perf_counter()
    m = MCP(w, fully_connected=False)
    cum, _ = m.find_costs([(start[1], start[0])], [(goal[1], goal[0])])
    path = m.traceback((goal[1], goal[0]))
    ms = 1e3 * (time.perf_counter() - t0)
    total = float(cum[goal[1], goal[0]])
    if not np.isfinite(total):
        return PeerRun(np.empty((0, 2), dtype=np.int64), float("inf"), ms)
    return PeerRun(_xy(path), total - float(w[start[1], start[0]]), ms)


class GridGraph:
    """The 4-connected grid as a sparse graph (edge u → v weighs v's entry weight), for
    :func:`scipy.sparse.csgraph.dijkstra`; built once per map."""

    def __init__(self, w: np.ndarray):
        from scipy.sparse import csr_matrix

        h, wd = w.shape
        idx = np.arange(h * wd).reshape(h, wd)
        ok = np.isfinite(w)
        rows, cols = [], []
        for dy, dx in ((0, 1), (0, -1), (1, 0), (-1, 0)):
            ys = slice(max(0, -dy), h - max(0, dy))
            xs = slice(max(0, -dx), wd - max(0, dx))
            u = idx[ys, xs]
            v = idx[ys.start + dy : ys.stop + dy, xs.start + dx : xs.stop + dx]
            keep = ok[ys, xs] & ok[ys.start + dy : ys.stop + dy, xs.start + dx : xs.stop + dx]
            rows.append(u[keep])
            cols.append(v[keep])
        r = np.concatenate(rows)
        c = np.concatenate(cols)
        data = w.reshape(-1)[c].astype(np.float64)
        self.shape = (h, wd)
        self.matrix = csr_matrix((data, (r, c)), shape=(h * wd, h * wd))

    def cost(self, start: tuple[int, int], goal: tuple[int, int], limit: float = np.inf) -> float:
        """The exact Eq. 3 optimum from ``start`` to ``goal`` (cells (ix, iy)); ``limit``
        stops the search beyond that cost."""
        from scipy.sparse.csgraph import dijkstra

        wd = self.shape[1]
        s = start[1] * wd + start[0]
        g = goal[1] * wd + goal[0]
        dist = dijkstra(self.matrix, directed=True, indices=s, limit=limit)
        return float(dist[g])

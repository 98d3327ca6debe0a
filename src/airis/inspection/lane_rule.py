"""Algorithm 1 of paper 02 (Engemann et al., Sec. 2.2): the right-hand driving cells,
as the tables the grid-search kernel (:func:`airis.core.grid_search.grid_search`) applies
during expansion.

A corridor cell next to the guard rail is a *cell of interest*. When the search reaches it,
Algorithm 1 checks four cases in order: the guard rail is its neighbour at −y, +y, −x or +x,
and the upstream neighbour along the rail (the cell the robot comes from when the rail is
on its right) already has a potential. The first case that holds sets the potential by
Eq. 4, Φ(c) = Φ(upstream) + M_corridor / 4; otherwise Eq. 3 applies. Cells outside the
corridor always use Eq. 3 (ERRATA 02: the printed "not in corridor" branch lacks an else;
we read it as one).

Handedness (ERRATA 02): in the y-up map frame the printed indices are *left*-hand driving:
case 1 (rail at −y, i.e. south) takes its potential from (x+1, y), a robot driving west
with the rail on its left. ``algorithm1="map"`` (default) uses the handedness of
``traffic`` in the map frame: right-hand eastbound travel keeps the rail on the south.
``algorithm1="printed"`` keeps the printed indices, which give the opposite hand of
``traffic``.

Example:
    >>> upstream_dirs("right", "map")
    ((0, -1, -1, 0), (0, 1, 1, 0), (-1, 0, 0, 1), (1, 0, 0, -1))
"""

from __future__ import annotations

import numpy as np

from airis.core.grid_search import DIRS
from airis.inspection.layers import GUARD_RAIL_COST, ZONE_COSTS

#: Algorithm 1's four cases as printed: (rail dx, rail dy, upstream dx, upstream dy)
PRINTED: tuple[tuple[int, int, int, int], ...] = (
    (0, -1, 1, 0),  # line 5: M(x, y-1) rail, Φ(x+1, y)
    (0, 1, -1, 0),  # line 7: M(x, y+1) rail, Φ(x-1, y)
    (-1, 0, 0, -1),  # line 9: M(x-1, y) rail, Φ(x, y-1)
    (1, 0, 0, 1),  # line 11: M(x+1, y) rail, Φ(x, y+1)
)


def upstream_dirs(traffic: str, algorithm1: str) -> tuple[tuple[int, int, int, int], ...]:
    """The four cases (rail offset, upstream offset) for ``traffic`` and ``algorithm1``.

    The printed pattern is left-hand in the map frame; mirroring the upstream cell gives
    right-hand. ``printed`` flips the hand of ``traffic``.
    """
    left = (traffic == "left") != (algorithm1 == "printed")
    if left:
        return PRINTED
    return tuple((rx, ry, -ux, -uy) for rx, ry, ux, uy in PRINTED)


def lane_tables(
    costs: np.ndarray, traffic: str = "right", algorithm1: str = "map"
) -> tuple[np.ndarray, float]:
    """Per-cell upstream directions of Algorithm 1 and Eq. 4's step.

    Args:
        costs: (H, W) uint8 master costmap M, rows y-up.
        traffic: ``right`` or ``left``.
        algorithm1: ``map`` or ``printed``.

    Returns:
        ``(lane_rule, lane_step)``: (H, W, 4) int8 direction codes (indices into
        :data:`~airis.core.grid_search.DIRS`) in the order of Algorithm 1's cases, −1
        terminated, and M_corridor / 4.
    """
    m = np.asarray(costs)
    h, w = m.shape
    corridor = m == ZONE_COSTS["corridor"]
    rail = m == GUARD_RAIL_COST
    codes = {d: k for k, d in enumerate(DIRS)}
    rule = np.full((h, w, 4), -1, dtype=np.int8)
    fill = np.zeros((h, w), dtype=np.int8)
    for rx, ry, ux, uy in upstream_dirs(traffic, algorithm1):
        has = np.zeros((h, w), dtype=bool)
        # has[iy, ix] = rail[iy + ry, ix + rx] (False off the map)
        ys = slice(max(0, -ry), h - max(0, ry))
        xs = slice(max(0, -rx), w - max(0, rx))
        has[ys, xs] = rail[ys.start + ry : ys.stop + ry, xs.start + rx : xs.stop + rx]
        cells = corridor & has
        iy, ix = np.nonzero(cells)
        rule[iy, ix, fill[iy, ix]] = codes[(ux, uy)]
        fill[iy, ix] += 1
    rule.setflags(write=False)  # read-only: the kernel checks it once, not per query
    return rule, ZONE_COSTS["corridor"] / 4.0  # Eq. 4

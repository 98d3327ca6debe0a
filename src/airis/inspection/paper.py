"""The numbers paper 02 reports (Engemann et al., Sec. 3.1-3.2), for the reproduction's
side-by-side tables. ERRATA 02: aMSE is a squared distance printed in [m]; we read m².
"""

from __future__ import annotations

#: Table 1: averages over 100 tuples in 10 halls
TABLE_1: dict[str, dict[str, float]] = {
    "astar": {"amse_m2": 15.72, "time_ms": 56.2, "expanded_cells": 401_497, "length_m": 62.43},
    "dijkstra": {"amse_m2": 13.78, "time_ms": 53.3, "expanded_cells": 596_325, "length_m": 62.22},
    "astar_zone": {"amse_m2": 0.11, "time_ms": 49.8, "expanded_cells": 355_200, "length_m": 71.04},
    "dijkstra_zone": {"amse_m2": 0.06, "time_ms": 49.1, "expanded_cells": 545_255,
                      "length_m": 72.84},
}  # fmt: skip

#: Table 2: expanded cells per metre of path, per start-goal group
TABLE_2: dict[str, dict[str, float]] = {
    "astar": {"RR": 7643, "SS": 9801, "SC": 2836, "CS": 8852, "CC": 3298},
    "dijkstra": {"RR": 10_366, "SS": 11_294, "SC": 6261, "CS": 11_663, "CC": 6425},
    "astar_zone": {"RR": 6170, "SS": 7745, "SC": 1695, "CS": 7963, "CC": 1623},
    "dijkstra_zone": {"RR": 8219, "SS": 8818, "SC": 4401, "CS": 10_115, "CC": 4496},
}

#: the start-goal groups of Sec. 3.1, in Table 2's order
GROUPS: tuple[str, ...] = ("RR", "SS", "SC", "CS", "CC")

#: Sec. 3.2: the chosen UR5 workspace box [m] and the mould's size L x H x W [m]
WORKSPACE_BOX_M: tuple[float, float, float] = (0.45, 0.7, 0.1)
MOULD_SIZE_M: tuple[float, float, float] = (2.0, 0.8, 0.9)

#: Sec. 3.1's text: zone paths about 14 % longer than the default planners'
ZONE_LENGTH_INCREASE = 0.14

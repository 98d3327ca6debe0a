"""The published results of paper 06 (Kang, Choi & Jung 2021, Tables 2-5).

Path lengths [px] and planning times [ms], averages of 100 trials of the first complete
RRT path (λ = 30 px, 600×600 px maps) and of the proposed method at ε = 50, 30, 10 px;
percentages are relative to RRT as printed ("values less than 1 are counted as 1").

ERRATA 06: the text of Sec. 4 writes "1224/1994" for Map 1, the table's 1944 is right;
for Map 3 the text says "+16 %" time where the table prints 133 % (ε = 30 and 10). The
maps themselves exist only as figures; ``airis/data/planning`` holds reconstructions whose
path lengths were calibrated to these tables (see its README), so lengths are comparable
in scale as well as in ratio; times are not (other machines and implementations).
"""

from __future__ import annotations

#: method keys of :mod:`airis.planning.trials` that the paper reports
PAPER_METHODS = ("rrt", "midpoint_eps50", "midpoint_eps30", "midpoint_eps10")

#: per map: method -> {length_px, length_pct, time_ms, time_pct}
PAPER_TABLES: dict[str, dict[str, dict[str, float]]] = {
    "map1": {  # Table 2
        "rrt": {"length_px": 1944, "length_pct": 100, "time_ms": 697, "time_pct": 100},
        "midpoint_eps50": {"length_px": 1403, "length_pct": 72, "time_ms": 698, "time_pct": 100},
        "midpoint_eps30": {"length_px": 1325, "length_pct": 68, "time_ms": 698, "time_pct": 100},
        "midpoint_eps10": {"length_px": 1224, "length_pct": 62, "time_ms": 698, "time_pct": 100},
    },
    "map2": {  # Table 3
        "rrt": {"length_px": 986, "length_pct": 100, "time_ms": 10, "time_pct": 100},
        "midpoint_eps50": {"length_px": 780, "length_pct": 79, "time_ms": 10, "time_pct": 100},
        "midpoint_eps30": {"length_px": 752, "length_pct": 76, "time_ms": 11, "time_pct": 110},
        "midpoint_eps10": {"length_px": 730, "length_pct": 74, "time_ms": 11, "time_pct": 110},
    },
    "map3": {  # Table 4
        "rrt": {"length_px": 613, "length_pct": 100, "time_ms": 6, "time_pct": 100},
        "midpoint_eps50": {"length_px": 535, "length_pct": 87, "time_ms": 7, "time_pct": 116},
        "midpoint_eps30": {"length_px": 512, "length_pct": 83, "time_ms": 8, "time_pct": 133},
        "midpoint_eps10": {"length_px": 505, "length_pct": 82, "time_ms": 8, "time_pct": 133},
    },
    "map4": {  # Table 5
        "rrt": {"length_px": 1536, "length_pct": 100, "time_ms": 1752, "time_pct": 100},
        "midpoint_eps50": {"length_px": 1284, "length_pct": 83, "time_ms": 1753, "time_pct": 100},
        "midpoint_eps30": {"length_px": 1261, "length_pct": 82, "time_ms": 1753, "time_pct": 100},
        "midpoint_eps10": {"length_px": 1190, "length_pct": 77, "time_ms": 1753, "time_pct": 100},
    },
}

#: the paper's summary (Sec. 5): path length shortened by 18-38 % (average 26 %)
PAPER_SUMMARY = {"shortening_min_pct": 18, "shortening_max_pct": 38, "shortening_mean_pct": 26}

ERRATA_NOTE = (
    "ERRATA 06: Map 1 RRT length is 1944 (text: 1994); Map 3 time is 133 % in Table 4 "
    "(text: +16 %); maps are reconstructions of the figures."
)

"""The published results of paper 05 (Xiao et al. 2022, Tables 1-3): the closure error
when the backpack returns to its start (Eq. 10, m; ERRATA 05: "RTE" is this start-to-end
distance). LeGO-LOAM failed indoors; Table 3 prints only the RTE. The data are private
(ERRATA 05): our numbers come from the simulated reconstructions of the three scenes."""

from __future__ import annotations

#: scene → paper row (LeGO-LOAM, LIO-SAM, HSDLIO) → x_o, y_o, z_o, rte (None: "Fail")
PAPER_TABLES: dict[str, dict[str, dict[str, float | None] | None]] = {
    "corridor": {  # Table 1
        "LeGO-LOAM": None,
        "LIO-SAM": {"x_o": 0.079, "y_o": 0.092, "z_o": 0.121, "rte": 0.171},
        "HSDLIO": {"x_o": 0.077, "y_o": 0.090, "z_o": 0.001, "rte": 0.118},
    },
    "stairs": {  # Table 2
        "LeGO-LOAM": None,
        "LIO-SAM": {"x_o": 0.033, "y_o": 0.036, "z_o": 0.062, "rte": 0.078},
        "HSDLIO": {"x_o": 0.011, "y_o": 0.024, "z_o": 0.004, "rte": 0.026},
    },
    "street": {  # Table 3
        "LeGO-LOAM": {"x_o": None, "y_o": None, "z_o": None, "rte": 0.082},
        "LIO-SAM": {"x_o": None, "y_o": None, "z_o": None, "rte": 0.036},
        "HSDLIO": {"x_o": None, "y_o": None, "z_o": None, "rte": 0.031},
    },
}
#: the table of each scene
TABLE_OF = {"corridor": 1, "stairs": 2, "street": 3}

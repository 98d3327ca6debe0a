"""The published numbers of Kot et al. (paper 12) that airis reproduces or checks against."""

from __future__ import annotations

#: Paper Table 2: run -> (n, f_f^B, f_f^W, f_f^A, imp_W^B [%], imp_A^B [%]).
PAPER_TABLE2: dict[str, tuple[int, float, float, float, float, float]] = {
    "A1": (800, 0.0730, 0.2053, 0.1239, 64.4, 41.1),
    "A2": (564, 0.0773, 0.1577, 0.1046, 51.0, 26.1),
    "B1": (2265, 0.0217, 0.1090, 0.0461, 80.1, 52.9),
    "B2": (2236, 0.0210, 0.1067, 0.0448, 80.3, 53.1),
    "C1": (2365, 0.0769, 0.1998, 0.1239, 61.5, 37.9),
    "C2": (2214, 0.0757, 0.1828, 0.1170, 58.6, 35.2),
    "D1": (866, 0.0907, 0.1994, 0.1163, 54.5, 22.0),
    "D2": (828, 0.0841, 0.1829, 0.1097, 54.0, 23.3),
    "E1": (2224, 0.0279, 0.1028, 0.0532, 72.8, 47.4),
    "E2": (2151, 0.0247, 0.0984, 0.0502, 74.9, 50.7),
}
PAPER_IMP_A = (22.0, 53.1)  #: range of imp_A^B in Table 2 [%]
PAPER_IMP_W = (51.0, 80.3)  #: range of imp_W^B in Table 2 [%] (ERRATA 12: not 54-80.3)

"""``airis reproduce``'s inspection section, and Sec. 3.1's must-shows over all 100 tuples
(slow: the ten halls)."""

from __future__ import annotations

import pytest

from airis.core.executor import make_executor
from airis.inspection.options import TableOptions
from airis.inspection.paper import GROUPS
from airis.inspection.pipeline import table
from airis.inspection.reproduce import section


@pytest.mark.slow
def test_hundred_tuples_meet_the_papers_shape():
    with make_executor("local", workers=2) as ex:
        res = table(TableOptions(oracle=False, peers=False), executor=ex)
    assert len(res.rows) == 100
    t1, t2 = res.table1, res.table2
    for z, base in (("astar_zone", "astar"), ("dijkstra_zone", "dijkstra")):
        assert t1[z]["amse_m2"] <= 0.25  # paper 0.11 / 0.06
        assert t1[base]["amse_m2"] >= 10 * t1[z]["amse_m2"]
        assert 0.05 <= t1[z]["length_m"] / t1[base]["length_m"] - 1 <= 0.25  # paper +14 %
    # Table 1's ordering of expanded cells
    assert t1["astar_zone"]["expanded_cells"] < t1["astar"]["expanded_cells"]
    assert t1["astar"]["expanded_cells"] < t1["dijkstra"]["expanded_cells"]
    assert t1["dijkstra_zone"]["expanded_cells"] < t1["dijkstra"]["expanded_cells"]
    # Table 2: goals in the corridor (T_SC, T_CC) expand less per metre
    for name, row in t2.items():
        low = max(row["SC"], row["CC"])
        assert low < min(row[g] for g in GROUPS if g not in ("SC", "CC")), name


@pytest.mark.slow
def test_section_quick(tmp_path):
    with make_executor("local", workers=2) as ex:
        sec = section("quick", executor=ex, out=tmp_path)
    assert sec.error is None
    assert sec.summary["oracle"]["dijkstra_max_rel_error"] <= 1e-9
    assert sec.summary["mission"]["segments"] >= 2
    assert list(tmp_path.rglob("*.png"))

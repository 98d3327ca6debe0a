"""``airis reproduce``'s SLAM section: its parameters are checked before any work, and a
short scene renders Tables 1-3's layout (the full section is ``airis reproduce``)."""

from __future__ import annotations

import pytest

from airis.errors import InputError
from airis.slam import reproduce
from airis.slam.paper import PAPER_TABLES


def test_check_budgets_and_scenes():
    assert reproduce.check("quick") == reproduce.QUICK_SCENES
    assert reproduce.check("full") == ("corridor", "stairs", "street")
    assert reproduce.check("full", scenes=("stairs",)) == ("stairs",)
    with pytest.raises(InputError) as e:
        reproduce.check("quick", scenes=("moon",))
    assert e.value.param == "scenes"
    with pytest.raises(InputError):
        reproduce.check("medium")


def test_paper_tables_are_the_papers():
    assert PAPER_TABLES["corridor"]["HSDLIO"]["rte"] == 0.118  # Table 1
    assert PAPER_TABLES["corridor"]["LeGO-LOAM"] is None  # "Fail"
    assert PAPER_TABLES["stairs"]["LIO-SAM"]["z_o"] == 0.062  # Table 2
    assert PAPER_TABLES["street"]["LeGO-LOAM"]["rte"] == 0.082  # Table 3


@pytest.mark.slow
def test_section_runs_and_reports(tmp_path, monkeypatch):
    """The section on a 12 s stretch of the corridor (the real one runs whole laps)."""
    from airis.slam import pipeline
    from airis.slam.options import Options

    real = pipeline.run

    def short(options: Options, **kw):
        from dataclasses import replace

        return real(replace(options, duration=12.0), **kw)

    monkeypatch.setattr(reproduce, "run", short)
    sec = reproduce.section("quick", out=tmp_path)
    assert sec.error is None and "corridor" in sec.summary
    assert set(sec.summary["corridor"]["methods"]) == set(reproduce.QUICK_METHODS)
    assert len(sec.summary["corridor"]["plots"]) == 3
    assert "Table 1" in sec.body.html()

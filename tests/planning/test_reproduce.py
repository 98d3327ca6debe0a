"""The planning section of ``airis reproduce``: Tables 2-5 beside the paper, figures, summary."""

from __future__ import annotations

import pytest

from airis.errors import InputError
from airis.planning.paper import PAPER_TABLES
from airis.planning.reproduce import section


def test_section_with_few_trials(tmp_path):
    stages = set()
    sec = section("quick", out=tmp_path, trials=2, progress=lambda s, d, t: stages.add(s))
    assert sec.system == "planning" and sec.error is None
    assert sec.reduced and "2 trials per map" in sec.reduced[0]
    assert set(sec.summary) == set(PAPER_TABLES)
    for name in PAPER_TABLES:
        got = sec.summary[name]["methods"]
        assert got["midpoint_eps10"]["mean_length"] <= got["rrt"]["mean_length"]
        assert (tmp_path / f"rrt_{name}.png").is_file()
        assert name in stages
    html = "".join(sec.body.blocks)
    assert str(PAPER_TABLES["map1"]["rrt"]["length_px"]) in html and "OMPL" in html


def test_section_rejects_bad_parameters(tmp_path):
    with pytest.raises(InputError):
        section("medium", out=tmp_path)
    with pytest.raises(InputError, match="trials"):
        section("quick", out=tmp_path, trials=0)
    assert not any(tmp_path.iterdir())

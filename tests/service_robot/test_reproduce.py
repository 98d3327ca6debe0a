"""``airis reproduce``'s service-robot section at tiny sizes: every part runs and reports
(slow: about 30 s; the quick budget is ``airis reproduce --systems service_robot``)."""

from __future__ import annotations

import pytest

from airis.service_robot import reproduce
from airis.service_robot.reproduce import section


@pytest.mark.slow
def test_section_at_tiny_sizes(tmp_path, monkeypatch):
    tiny = {"trials": 2, "drives": 1, "ik": 20, "episodes": 2, "sim_episodes": 0,
            "fig12": (1,), "utterances": 60}  # fmt: skip
    monkeypatch.setitem(reproduce.SIZES, "quick", tiny)
    monkeypatch.setattr(reproduce, "_fig12", lambda body, seeds, ex, out: {"skipped": True})
    sec = section("quick", out=tmp_path)
    assert sec.error is None
    s = sec.summary
    assert set(s["navigation"]) == {f"{m}/{p}" for m in ("apartment", "nursing_home")
                                    for p in ("ds+global", "ds", "astar")}  # fmt: skip
    assert s["local_minimum"]["ds"]["success"] is False
    assert s["local_minimum"]["ds+global"]["success"] is True
    assert s["arm"]["max_round_trip_m"] <= 1e-9 and s["arm"]["unreachable_flagged"]
    assert s["speech"]["ours"]["n"] == 60
    assert {"ros/apartment/global", "ours/nursing_home/kidnap"} <= set(s["localisation"])
    assert "2 navigation trials per map" in " ".join(sec.reduced)
    assert list(tmp_path.glob("*.png"))

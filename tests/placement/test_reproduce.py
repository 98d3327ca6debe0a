"""The placement section of ``airis reproduce``: paper values beside ours, what the
budget reduced, candidates through the executor given."""

from airis.core.executor import InProcessExecutor
from airis.placement.paper import PAPER_TABLE2
from airis.placement.reproduce import section


class CountingExecutor(InProcessExecutor):
    calls = 0

    def map(self, *args, **kwargs):
        CountingExecutor.calls += 1
        return super().map(*args, **kwargs)


def test_section_one_run_coarse(tmp_path):
    ex = CountingExecutor()
    sec = section("quick", executor=ex, out=tmp_path, runs=("B2",), step=0.12)
    assert sec.system == "placement" and sec.error is None
    b2 = sec.summary["B2"]
    assert b2["paper"]["imp_A_B"] == PAPER_TABLE2["B2"][5]
    assert b2["ours"]["valid"] > 0 and b2["cmaes"]["candidates"] <= max(
        40, b2["ours"]["candidates"]
    )
    assert any("0.12 m" in r for r in sec.reduced) and any("B2" in r for r in sec.reduced)
    assert CountingExecutor.calls > 0
    assert (tmp_path / "placement_heatmap_B2.png").is_file()
    assert sec.body.blocks

"""Gantt chart and states-at-time pictures (paper 13, Figs. 10, 12, 13 and Table 18)."""

from __future__ import annotations

from airis.bigraphs.gantt import plot_gantt, plot_states
from airis.bigraphs.parser import load_brs, model_path
from airis.bigraphs.statespace import transition_functions
from airis.bigraphs.tts import explore
from airis.bigraphs.verify import verify_walk
from airis.bigraphs.walks import parse_walk


def test_gantt_and_states_pngs(tmp_path):
    brs = load_brs(model_path("example2"))
    tts = explore(brs)
    w = parse_walk(tts, "r1,r1,r2,r2")
    g = plot_gantt(w, tts, tmp_path / "gantt.png")
    assert g.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and g.stat().st_size > 5_000
    res = verify_walk(brs, tts, w)
    s = plot_states(res.states_at_time, tmp_path / "sub" / "states.png")
    assert s.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and s.stat().st_size > 5_000


def test_schedule_runs_in_parallel():
    """Both robots act in parallel (Fig. 10): each does r1 in [0, 1) and r2 in [1, 2)."""
    tts = explore(load_brs(model_path("example2")))
    w = parse_walk(tts, "r1,r1,r2,r2")
    acts = w.schedule(transition_functions(tts))
    spans = sorted((a.objects, a.rule, a.start, a.end) for a in acts)
    assert spans == [((1,), "r1", 0, 1), ((1,), "r2", 1, 2), ((2,), "r1", 0, 1),
                     ((2,), "r2", 1, 2)]  # fmt: skip

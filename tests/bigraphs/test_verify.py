"""The four verification phases of paper 13 (Sec. 2.5) on the paper's examples: Example 1
(Sec. 3.1, Table 16) fails in Phase 4 with c1 = false for mov2 and its fix passes; Example 2
(Sec. 3.2, Table 18) gives three states at d = 0, 1, 2 with Table 18's SAT configurations and
UI maps (compared as "which task element is where": vertex supports are implementation
choices), including the state with both robots in AT2 that the walk never visits."""

from __future__ import annotations

import pytest

from airis.bigraphs.bigraph import isomorphic
from airis.bigraphs.goals import goal_states
from airis.bigraphs.parser import load_brs, model_path
from airis.bigraphs.search import find_walks
from airis.bigraphs.tts import explore
from airis.bigraphs.verify import ModelError, extend_walk, verify_walk
from airis.bigraphs.walks import parse_walk
from airis.errors import AirisError


def model(name):
    brs = load_brs(model_path(name))
    return brs, explore(brs)


def layout(state, ui_map):
    """UI -> (control, UI of the parent or 'root'): where each task element is."""
    ui_of = {v: u for u, v in ui_map.items()}
    out = {}
    for u, v in ui_map.items():
        p = state.parents[v]
        out[u] = (state.controls[v].name, ui_of[p] if p >= 0 else "root")
    return out


def paper_layout(vertices, ui_map):
    """The same from the paper's printed UI map and its state's vertices (control, parent)."""
    ui_of = {v: u for u, v in ui_map.items()}
    return {
        u: (vertices[v][0], ui_of[vertices[v][1]] if vertices[v][1] >= 0 else "root")
        for u, v in ui_map.items()
    }


# ----------------------------------------------------------------------------------------
# Example 1 (Sec. 3.1)


def test_example1_fails_in_phase4_with_c1_false_for_mov2():
    brs, tts = model("example1")
    w = parse_walk(tts, "mov1,mov2")
    assert w.length == 2 and w.rules == ("mov1", "mov2")
    ext = extend_walk(tts, w)
    # Phase 2 (Sec. 3.1.2): e1 = (0, f1, {(0,0),(1,1),(2,2),(3,3)}, ..., 6, ({1}, 1))
    assert ext[0].m_r == {0: 0, 1: 1, 2: 2, 3: 3}
    assert (ext[0].n_x, ext[0].objects, ext[0].duration) == (6, {1}, 1)
    # e2 = (1, f2, m_r on UIs {2, 3, 4, 5}, ..., 6, ({2}, 1))
    assert set(ext[1].m_r) == {2, 3, 4, 5} and set(ext[1].m_r.values()) == {0, 1, 2, 3}
    assert (ext[1].n_x, ext[1].objects, ext[1].duration) == (6, {2}, 1)
    res = verify_walk(brs, tts, w)
    assert not res.ok
    err = res.error
    assert isinstance(err, ModelError) and isinstance(err, AirisError) and err.exit_code == 1
    assert (err.rule, err.c1, err.c2, err.d, err.element) == ("mov2", False, None, 1, 1)
    assert isomorphic(err.state, tts.states[0])  # the state at the previous moment, d - 1 = 0
    msg = str(err)
    assert "\n" not in msg and "mov2" in msg and "c1 = false" in msg and "time 0" in msg
    # S_r holds the state at d = 0 only (Table 16)
    assert [(s.d, s.sat) for s in res.states_at_time] == [(0, ((1, 0), (2, 0)))]


def test_example1_fixed_passes():
    brs, tts = model("example1_fixed")
    goal = goal_states(tts, "AT3.(B | O | id)", brs)
    walks = find_walks(tts, goal, "first", brs=brs)
    assert walks and all(w.length == 3 and "wait" in w.rules for w in walks)
    for w in walks:
        res = verify_walk(brs, tts, w)
        assert res.ok and res.error is None
        assert [s.d for s in res.states_at_time] == [0, 1, 2]
        assert res.states_at_time[-1].sat == ((1, 1), (2, 2), (3, 2))
    # without waiting, mov2 cannot start: its objects are at different times
    assert not [w for w in find_walks(tts, goal, "up-to-l", l=4) if "wait" not in w.rules]


def test_example1_every_walk_to_the_goal_fails():
    brs, tts = model("example1")
    goal = goal_states(tts, "goal", brs)
    walks = find_walks(tts, goal, "up-to-l", l=4)
    assert walks
    assert all(verify_walk(brs, tts, w).error is not None for w in walks)


# ----------------------------------------------------------------------------------------
# Example 2 (Sec. 3.2, Table 18)

#: Table 18's UI maps (UI -> vertex) and, per d, the paper's state vertices (control, parent)
PAPER_UI = {
    0: {0: 0, 1: 1, 2: 2, 3: 3, 4: 4},
    1: {0: 0, 3: 1, 2: 2, 1: 3, 4: 4},
    2: {0: 3, 3: 0, 4: 1, 1: 4, 2: 2},
}
PAPER_VERTICES = {
    0: [("AT1", -1), ("B", 0), ("B", 0), ("AT2", -1), ("AT3", -1)],
    1: [("AT1", -1), ("AT2", -1), ("B", 1), ("B", 1), ("AT3", -1)],
    2: [("AT2", -1), ("AT3", -1), ("B", 1), ("AT1", -1), ("B", 1)],
}
PAPER_SAT = {0: ((1, 0), (2, 0)), 1: ((1, 1), (2, 1)), 2: ((1, 2), (2, 2))}


def example2_walk(brs, tts):
    """The paper's walk S0 -f1-> S1 -f3-> S2 -f5-> S4 -f8-> S5: rules r1, r2, r1, r2, the first
    two by robot 2 (A_d = {2}), the last two by robot 1 (our TTS numbers them differently)."""
    goal = goal_states(tts, "AT3.(B | B)", brs)
    for w in find_walks(tts, goal, "up-to-l", l=4):
        ext = extend_walk(tts, w)
        if w.rules == ("r1", "r2", "r1", "r2") and [e.objects for e in ext] == [{2}, {2}, {1}, {1}]:
            return w, ext
    raise AssertionError("no walk like the paper's")


def test_example2_tts_size():
    _, tts = model("example2")
    assert (len(tts.states), len(tts.transitions)) == (6, 8)  # Table 17


def test_example2_phase2_and_table18():
    brs, tts = model("example2")
    w, ext = example2_walk(brs, tts)
    assert [(e.n_x, e.duration) for e in ext] == [(5, 1)] * 4
    # e1's m_r = {(0,0),(2,1),(3,2)}: AT1, the robot with UI 2, AT2
    assert ext[0].m_r == {0: 0, 2: 1, 3: 2}
    res = verify_walk(brs, tts, w)
    assert res.ok and res.error is None
    s_r = res.states_at_time
    assert [s.d for s in s_r] == [0, 1, 2]
    for s in s_r:
        assert s.sat == PAPER_SAT[s.d]
        assert layout(s.state, s.ui_map) == paper_layout(PAPER_VERTICES[s.d], PAPER_UI[s.d])
    assert s_r[0].ui_map == PAPER_UI[0]
    # at d = 1 both robots are in AT2: a state the walk does not pass through
    both_in_at2 = [k for k, s in enumerate(tts.states) if isomorphic(s, s_r[1].state)]
    assert len(both_in_at2) == 1 and both_in_at2[0] not in w.states
    assert isomorphic(s_r[2].state, tts.states[w.states[-1]])


def test_example2_forbidden_pattern_and_max_time():
    brs, tts = model("example2")
    w, _ = example2_walk(brs, tts)
    two_in_at2 = brs.bigraphs.get("two_in_at2")
    from airis.bigraphs.goals import named_pattern

    pattern = two_in_at2 or named_pattern(brs, "AT2.(B | B)")
    res = verify_walk(brs, tts, w, forbidden=[pattern])
    assert not res.ok and res.error is None
    assert [v.d for v in res.violations] == [1]
    res = verify_walk(brs, tts, w, max_time=1)
    assert not res.ok and [v.requirement for v in res.violations] == ["max-time"]
    # planning with the forbidden pattern: every 4-step walk meets it at d = 1
    goal = goal_states(tts, "AT3.(B | B)", brs)
    assert find_walks(tts, goal, "first", forbidden=[pattern], brs=brs, l=4) == []
    with pytest.raises(ModelError):
        brs1, tts1 = model("example1")
        find_walks(tts1, goal_states(tts1, "goal", brs1), "first", forbidden=[pattern],
                   brs=brs1)  # fmt: skip

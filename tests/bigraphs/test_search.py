"""The walk search of paper 13: the strategies of Table 22 and their caps, the
non-functional requirements, and invariants of the capped array search against the symbolic
matrix product."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from airis.bigraphs import search, statespace
from airis.errors import InputError

from .standins import from_functions, intro


def test_intro_strategies():
    t = intro()
    first = search.find_walks(t, {2}, "first")
    assert [w.labels for w in first] == [("f3",)]
    assert first[0].mission_time == 1 and first[0].rules == ("r2",)
    allw = search.find_walks(t, {2}, "up-to-l", l=2)
    assert [w.labels for w in allw] == [("f3",), ("f1", "f4"), ("f2", "f4")]
    assert [w.mission_time for w in allw] == [1, 2, 2]
    assert [w.states for w in allw] == [(0, 2), (0, 1, 2), (0, 1, 2)]
    capped = search.find_walks(t, {2}, "first-n-up-to-l", n=1, l=2)
    assert [w.labels for w in capped] == [("f3",), ("f1", "f4")]
    assert len(search.find_walks(t, {2}, "best-n-up-to-l", n=1, l=5)) == 2  # N x L at most


def test_max_time_filter():
    t = intro()
    assert search.find_walks(t, {1}, "up-to-l", l=3, max_time=1) == []
    ws = search.find_walks(t, {2}, "up-to-l", l=3, max_time=1)
    assert [w.labels for w in ws] == [("f3",)]


def test_goal_at_start_and_unreachable():
    t = intro()
    assert [w.length for w in search.find_walks(t, {0}, "first")] == [0]
    t.transitions = t.transitions[:2]
    t.__dict__.pop("_airis_transition_functions", None)
    assert search.find_walks(t, {2}, "first", l=10) == []


def test_bad_inputs():
    t = intro()
    with pytest.raises(InputError, match="valid: first, first-n"):
        search.find_walks(t, {2}, "fastest")
    with pytest.raises(InputError, match="outside"):
        search.find_walks(t, {7}, "first")
    with pytest.raises(InputError, match="n must be"):
        search.find_walks(t, {2}, "first-n", n=0)


# invariants on random systems


@st.composite
def systems(draw):
    n_states = draw(st.integers(2, 5))
    n_obj = draw(st.integers(1, 3))
    specs = []
    for _ in range(draw(st.integers(1, 9))):
        src = draw(st.integers(0, n_states - 1))
        dst = draw(st.integers(0, n_states - 1))
        perm = draw(st.permutations(list(range(n_obj))))
        inv = sorted(draw(st.sets(st.integers(0, n_obj - 1), min_size=1)))
        dur = draw(st.integers(0, 3))
        agents = draw(st.sets(st.sampled_from(inv), min_size=1))
        specs.append((src, dst, perm, inv, dur, sorted(agents)))
    goal = draw(st.sets(st.integers(1, n_states - 1), min_size=1))
    return from_functions(n_states, n_obj, specs), goal


def symbolic_walks(t, goals, l, n=None, best=False, sync="agents"):
    """All walks of 1..l steps by the symbolic M_K^{t+1} = M_K^t . M_F (goal columns emptied
    after harvesting, optional per-column first/best N)."""
    mf = statespace.transition_matrix(t)
    mk = statespace.initial_matrix(t)
    out = []
    for k in range(l):
        mk = statespace.step(mk, mf, k, sync)
        if n is not None:
            mk = [
                (sorted(col, key=lambda c: -statespace.evaluate(c)) if best else col)[:n]
                for col in mk
            ]
        for s in sorted(goals):
            out.extend((tuple(f.label for f, _ in c.steps), c.sat) for c in mk[s])
            mk[s] = []
    return out


@settings(max_examples=60, deadline=None)
@given(systems(), st.sampled_from(["agents", "equal", "wait"]))
def test_array_search_equals_symbolic_product(sys_goal, sync):
    t, goals = sys_goal
    ours = search.find_walks(t, goals, "up-to-l", l=4, sync=sync)
    ref = symbolic_walks(t, goals, 4, sync=sync)
    assert sorted((w.labels, w.sat[-1]) for w in ours) == sorted(ref)


@settings(max_examples=60, deadline=None)
@given(systems(), st.integers(1, 3), st.booleans())
def test_capped_search_equals_capped_product(sys_goal, n, best):
    t, goals = sys_goal
    strat = "best-n-up-to-l" if best else "first-n-up-to-l"
    ours = search.find_walks(t, goals, strat, n=n, l=4)
    ref = symbolic_walks(t, goals, 4, n=n, best=best)
    # same courses per length; at most N per goal column and per length (Table 22: N x L)
    by_len: dict[int, list] = {}
    for lab, sat in ref:
        by_len.setdefault(len(lab), []).append((lab, sat))
    for length, items in by_len.items():
        got = [(w.labels, w.sat[-1]) for w in ours if w.length == length]
        assert len(got) <= n
        if best:
            assert sorted(statespace.evaluate(s) for _, s in got) == sorted(
                sorted((statespace.evaluate(s) for _, s in items), reverse=True)[: len(got)]
            )
        else:
            assert got == items[:n]


@settings(max_examples=60, deadline=None)
@given(systems())
def test_walk_invariants(sys_goal):
    t, goals = sys_goal
    for w in search.find_walks(t, goals, "up-to-l", l=4):
        assert w.length == len(w.labels) == len(w.states) - 1 == len(w.sat) - 1
        assert w.mission_time == max(tm for _, tm in w.sat[-1])
        times = [statespace.sat_time(s) for s in w.sat]
        assert times == sorted(times)  # mission time is monotone in the walk's length
        assert sorted(o for o, _ in w.sat[-1]) == list(range(1, len(t.objects) + 1))
        assert w.score == pytest.approx(statespace.evaluate(w.sat[-1]))
        assert w.states[-1] in goals and not set(w.states[1:-1]) & goals


@settings(max_examples=40, deadline=None)
@given(systems(), st.integers(0, 6))
def test_max_time_prunes_exactly(sys_goal, T):
    t, goals = sys_goal
    allw = search.find_walks(t, goals, "up-to-l", l=4)
    ours = search.find_walks(t, goals, "up-to-l", l=4, max_time=T)
    assert sorted(w.labels for w in ours) == sorted(w.labels for w in allw if w.mission_time <= T)


@settings(max_examples=30, deadline=None)
@given(systems(), st.integers(1, 3), st.booleans())
def test_chunking_does_not_change_the_columns(sys_goal, n, best):
    t, goals = sys_goal
    fs = statespace.transition_functions(t)
    runs = []
    for chunk in (1, 3, 1 << 17):
        s = search._Search(fs, len(t.states), len(t.objects), n=n, best=best, sync="agents",
                      max_time=None, goals=goals, chunk=chunk)  # fmt: skip
        rows = []
        for _ in range(3):
            g = s.expand()
            rows.append((g.state.tolist(), g.times.tolist(), s.layers[-1].times.tolist()))
        runs.append(rows)
    assert runs[0] == runs[1] == runs[2]


def test_first_strategy_is_shortest_only():
    t = from_functions(3, 1, [(0, 1, [0], [0], 1), (1, 2, [0], [0], 1), (0, 2, [0], [0], 5)])
    assert [w.labels for w in search.find_walks(t, {2}, "first")] == [("f3",)]
    ws = search.find_walks(t, {2}, "up-to-l", l=2)
    assert [w.labels for w in ws] == [("f3",), ("f1", "f2")]
    assert [w.labels for w in search.find_walks(t, {2}, "first", max_time=3)] == [("f1", "f2")]


def test_scores_vectorized_match():
    times = np.array([[2, 4, 0], [0, 0, 0], [1, 1, 1]])
    assert search._scores(times.T).tolist() == [1.5, 0.0, 3.0]  # (n_o, K) layout

"""Planning layer of paper 13: the introductory example's M_F, M_K^1 and M_K^2 (Sec. 2.4),
Table 21's E(i), the strategies of Table 22 and their caps, the non-functional requirements,
and invariants of the capped array search against the symbolic matrix product."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from airis.bigraphs import planning as p
from airis.errors import InputError

from .standins import from_functions, intro


def test_intro_transition_matrix():
    mf = p.transition_matrix(intro())
    assert mf.symbolic() == [
        ["f_null", "f1 + f2", "f3"],
        ["f_null", "f_null", "f4"],
        ["f_null", "f_null", "f_null"],
    ]


def test_intro_mk0():
    mk0 = p.initial_matrix(intro())
    assert [[c.sat for c in col] for col in mk0] == [[((1, 0), (2, 0))], [], []]
    assert mk0[0][0].history() == frozenset()


def test_intro_mk1_mk2_exactly():
    t = intro()
    mf = p.transition_matrix(t)
    mk1 = p.step(p.initial_matrix(t), mf, 0)
    # M_K^1 = [0  [<(2,0),(1,2)>,{r1_1}] + [<(1,0),(2,2)>,{r1_1}]  [<(1,1),(2,1)>,{r2_1}]]
    assert [[c.sat for c in col] for col in mk1] == [
        [],
        [((2, 0), (1, 2)), ((1, 0), (2, 2))],
        [((1, 1), (2, 1))],
    ]
    assert [[c.rule_history() for c in col] for col in mk1] == [
        [],
        [{"r1_1"}, {"r1_1"}],
        [{"r2_1"}],
    ]
    # ERRATA 13: labels name transition functions
    assert [[c.history() for c in col] for col in mk1] == [[], [{"f1_1"}, {"f2_1"}], [{"f3_1"}]]
    mk2 = p.step(mk1, mf, 1)
    # M_K^2 = [0  0  [<(1,2),(2,2)>,{r1_1,r1_2}] + [<(2,2),(1,2)>,{r1_1,r1_2}]]
    assert [[c.sat for c in col] for col in mk2] == [[], [], [((1, 2), (2, 2)), ((2, 2), (1, 2))]]
    assert [c.rule_history() for c in mk2[2]] == [{"r1_1", "r1_2"}, {"r1_1", "r1_2"}]
    assert [c.history() for c in mk2[2]] == [{"f1_1", "f4_2"}, {"f2_1", "f4_2"}]
    assert p.format_matrix(mk2)[:2] == ["0", "0"]


def test_f3_needs_both_agents_at_one_time():
    f3 = p.transition_functions(intro())[2]
    assert f3.apply_sat(((1, 2), (2, 2))) == ((1, 3), (2, 3))
    assert f3.apply_sat(((1, 2), (2, 0))) is None  # Table 4: 0 unless c = [<(a,z),(b,z)>, H']
    assert f3(None, 0) is None  # f(0, t) = 0
    assert f3.apply_sat(((1, 2), (2, 0)), sync="wait") == ((1, 3), (2, 3))
    assert f3.apply_sat(((1, 2), (2, 0)), sync="equal") is None


def test_passive_objects_wait_for_agents():
    """sync="agents": a passive object (position 1) waits for the agent; an agent never
    waits implicitly; sync="equal" needs both at one time."""
    get = p.TransitionFunction(0, "f1", "get", 0, 1, (0, 1), (0, 1), 2, agents=(0,))
    assert get.apply_sat(((1, 3), (2, 0))) == ((1, 5), (2, 5))
    assert get.apply_sat(((1, 0), (2, 3))) is None
    assert get.apply_sat(((1, 3), (2, 0)), sync="equal") is None
    assert get.apply_sat(((1, 0), (2, 3)), sync="wait") == ((1, 5), (2, 5))


@pytest.mark.parametrize(
    ("sat", "t_max", "e"),
    [
        (((1, 2), (2, 2), (3, 2)), 2, 3.0),
        (((1, 6), (2, 0), (3, 0)), 6, 1.0),
        (((1, 2), (2, 4), (3, 0)), 4, 1.5),
        (((1, 1), (2, 1), (3, 4)), 4, 1.5),
        (((1, 3), (2, 2), (3, 1)), 3, 2.0),
        (((1, 1), (2, 1), (3, 0)), 1, 2.0),
    ],
)
def test_table21(sat, t_max, e):
    assert p.sat_time(sat) == t_max
    assert p.evaluate(sat) == pytest.approx(e)


def test_e_with_t_max_zero_is_zero():  # ERRATA 13 choice
    assert p.evaluate(((1, 0), (2, 0))) == 0.0


def test_intro_strategies():
    t = intro()
    first = p.find_walks(t, {2}, "first")
    assert [w.labels for w in first] == [("f3",)]
    assert first[0].mission_time == 1 and first[0].rules == ("r2",)
    allw = p.find_walks(t, {2}, "up-to-l", l=2)
    assert [w.labels for w in allw] == [("f3",), ("f1", "f4"), ("f2", "f4")]
    assert [w.mission_time for w in allw] == [1, 2, 2]
    assert [w.states for w in allw] == [(0, 2), (0, 1, 2), (0, 1, 2)]
    capped = p.find_walks(t, {2}, "first-n-up-to-l", n=1, l=2)
    assert [w.labels for w in capped] == [("f3",), ("f1", "f4")]
    assert len(p.find_walks(t, {2}, "best-n-up-to-l", n=1, l=5)) == 2  # N x L at most


def test_max_time_filter():
    t = intro()
    assert p.find_walks(t, {1}, "up-to-l", l=3, max_time=1) == []
    ws = p.find_walks(t, {2}, "up-to-l", l=3, max_time=1)
    assert [w.labels for w in ws] == [("f3",)]


def test_goal_at_start_and_unreachable():
    t = intro()
    assert [w.length for w in p.find_walks(t, {0}, "first")] == [0]
    t.transitions = t.transitions[:2]
    t.__dict__.pop("_airis_transition_functions", None)
    assert p.find_walks(t, {2}, "first", l=10) == []


def test_bad_inputs():
    t = intro()
    with pytest.raises(InputError, match="valid: first, first-n"):
        p.find_walks(t, {2}, "fastest")
    with pytest.raises(InputError, match="outside"):
        p.find_walks(t, {7}, "first")
    with pytest.raises(InputError, match="n must be"):
        p.find_walks(t, {2}, "first-n", n=0)


def test_parse_walk_labels_and_rules():
    t = intro()
    w = p.parse_walk(t, "f1,f4")
    assert w.states == (0, 1, 2) and w.mission_time == 2
    w = p.parse_walk(t, "r1,r1")
    assert w.labels == ("f1", "f4")
    with pytest.raises(InputError, match="walk is in s1"):
        p.parse_walk(t, "f1,f3")
    with pytest.raises(InputError, match="neither"):
        p.parse_walk(t, "f9")


def test_schedule():
    w = p.parse_walk(intro(), "f1,f4")
    acts = w.schedule(p.transition_functions(intro()))
    assert [(a.label, a.objects, a.start, a.end) for a in acts] == [
        ("f1", (1,), 0, 2),
        ("f4", (2,), 0, 2),
    ]


# ----------------------------------------------------------------------------------------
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
    mf = p.transition_matrix(t)
    mk = p.initial_matrix(t)
    out = []
    for k in range(l):
        mk = p.step(mk, mf, k, sync)
        if n is not None:
            mk = [(sorted(col, key=lambda c: -p.evaluate(c)) if best else col)[:n] for col in mk]
        for s in sorted(goals):
            out.extend((tuple(f.label for f, _ in c.steps), c.sat) for c in mk[s])
            mk[s] = []
    return out


@settings(max_examples=60, deadline=None)
@given(systems(), st.sampled_from(["agents", "equal", "wait"]))
def test_array_search_equals_symbolic_product(sys_goal, sync):
    t, goals = sys_goal
    ours = p.find_walks(t, goals, "up-to-l", l=4, sync=sync)
    ref = symbolic_walks(t, goals, 4, sync=sync)
    assert sorted((w.labels, w.sat[-1]) for w in ours) == sorted(ref)


@settings(max_examples=60, deadline=None)
@given(systems(), st.integers(1, 3), st.booleans())
def test_capped_search_equals_capped_product(sys_goal, n, best):
    t, goals = sys_goal
    strat = "best-n-up-to-l" if best else "first-n-up-to-l"
    ours = p.find_walks(t, goals, strat, n=n, l=4)
    ref = symbolic_walks(t, goals, 4, n=n, best=best)
    # same courses per length; at most N per goal column and per length (Table 22: N x L)
    by_len: dict[int, list] = {}
    for lab, sat in ref:
        by_len.setdefault(len(lab), []).append((lab, sat))
    for length, items in by_len.items():
        got = [(w.labels, w.sat[-1]) for w in ours if w.length == length]
        assert len(got) <= n
        if best:
            assert sorted(p.evaluate(s) for _, s in got) == sorted(
                sorted((p.evaluate(s) for _, s in items), reverse=True)[: len(got)]
            )
        else:
            assert got == items[:n]


@settings(max_examples=60, deadline=None)
@given(systems())
def test_walk_invariants(sys_goal):
    t, goals = sys_goal
    for w in p.find_walks(t, goals, "up-to-l", l=4):
        assert w.length == len(w.labels) == len(w.states) - 1 == len(w.sat) - 1
        assert w.mission_time == max(tm for _, tm in w.sat[-1])
        times = [p.sat_time(s) for s in w.sat]
        assert times == sorted(times)  # mission time is monotone in the walk's length
        assert sorted(o for o, _ in w.sat[-1]) == list(range(1, len(t.objects) + 1))
        assert w.score == pytest.approx(p.evaluate(w.sat[-1]))
        assert w.states[-1] in goals and not set(w.states[1:-1]) & goals


@settings(max_examples=40, deadline=None)
@given(systems(), st.integers(0, 6))
def test_max_time_prunes_exactly(sys_goal, T):
    t, goals = sys_goal
    allw = p.find_walks(t, goals, "up-to-l", l=4)
    ours = p.find_walks(t, goals, "up-to-l", l=4, max_time=T)
    assert sorted(w.labels for w in ours) == sorted(w.labels for w in allw if w.mission_time <= T)


@settings(max_examples=30, deadline=None)
@given(systems(), st.integers(1, 3), st.booleans())
def test_chunking_does_not_change_the_columns(sys_goal, n, best):
    t, goals = sys_goal
    fs = p.transition_functions(t)
    runs = []
    for chunk in (1, 3, 1 << 17):
        s = p._Search(fs, len(t.states), len(t.objects), n=n, best=best, sync="agents",
                      max_time=None, goals=goals, chunk=chunk)  # fmt: skip
        rows = []
        for _ in range(3):
            g = s.expand()
            rows.append((g.state.tolist(), g.times.tolist(), s.layers[-1].times.tolist()))
        runs.append(rows)
    assert runs[0] == runs[1] == runs[2]


def test_first_strategy_is_shortest_only():
    t = from_functions(3, 1, [(0, 1, [0], [0], 1), (1, 2, [0], [0], 1), (0, 2, [0], [0], 5)])
    assert [w.labels for w in p.find_walks(t, {2}, "first")] == [("f3",)]
    ws = p.find_walks(t, {2}, "up-to-l", l=2)
    assert [w.labels for w in ws] == [("f3",), ("f1", "f2")]
    assert [w.labels for w in p.find_walks(t, {2}, "first", max_time=3)] == [("f1", "f2")]


def test_scores_vectorized_match():
    times = np.array([[2, 4, 0], [0, 0, 0], [1, 1, 1]])
    assert p._scores(times.T).tolist() == [1.5, 0.0, 3.0]  # (n_o, K) layout


def test_table4_as_printed_and_intro_model():
    """Table 4's functions give the printed M_K^1, M_K^2 exactly; intro.big through the engine
    gives the same courses, the pairs inside a SAT ordered by the engine's vertex order."""
    from airis.bigraphs.reproduce import PAPER, intro_oracles

    r = intro_oracles()
    assert r["M_F"] == PAPER["M_F"]
    assert r["table4"]["M_K^1"] == PAPER["M_K^1"] and r["table4"]["M_K^2"] == PAPER["M_K^2"]
    assert r["ours_match_up_to_order"]


def test_goal_patterns_of_a_model():
    from airis.bigraphs.parser import data_path, load_brs
    from airis.bigraphs.tts import explore

    brs = load_brs(data_path("intro.big"))
    tts = explore(brs)
    assert p.goal_states(tts, "s2", brs) == {2}  # a big definition (also a state)
    assert p.goal_states(tts, "B.(U | U)", brs) == {2}  # an expression
    assert p.goal_states(tts, "B.U", brs) == {1}  # a node without sites: exactly these children
    assert p.goal_states(tts, "B.(U | id)", brs) == {1, 2}
    assert p.goal_states(tts, "B.(U | U) | id", brs) == {2}  # root sites add nothing
    assert p.goal_states(tts, lambda b: b.n_nodes == 4) == {0, 1, 2}
    with pytest.raises(InputError, match="neither a bigraph of the model"):
        p.goal_states(tts, "B.(", brs)
    with pytest.raises(InputError, match="unknown pattern"):
        p.goal_states(tts, "nothing")

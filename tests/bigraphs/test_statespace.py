"""The state space of paper 13: the introductory example's M_F, M_K^1 and M_K^2 (Sec. 2.4),
Table 4's functions (f3 needs both agents at one time) and Table 21's E(i)."""

from __future__ import annotations

import pytest

from airis.bigraphs import statespace

from .standins import intro


def test_intro_transition_matrix():
    mf = statespace.transition_matrix(intro())
    assert mf.symbolic() == [
        ["f_null", "f1 + f2", "f3"],
        ["f_null", "f_null", "f4"],
        ["f_null", "f_null", "f_null"],
    ]


def test_intro_mk0():
    mk0 = statespace.initial_matrix(intro())
    assert [[c.sat for c in col] for col in mk0] == [[((1, 0), (2, 0))], [], []]
    assert mk0[0][0].history() == frozenset()


def test_intro_mk1_mk2_exactly():
    t = intro()
    mf = statespace.transition_matrix(t)
    mk1 = statespace.step(statespace.initial_matrix(t), mf, 0)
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
    mk2 = statespace.step(mk1, mf, 1)
    # M_K^2 = [0  0  [<(1,2),(2,2)>,{r1_1,r1_2}] + [<(2,2),(1,2)>,{r1_1,r1_2}]]
    assert [[c.sat for c in col] for col in mk2] == [[], [], [((1, 2), (2, 2)), ((2, 2), (1, 2))]]
    assert [c.rule_history() for c in mk2[2]] == [{"r1_1", "r1_2"}, {"r1_1", "r1_2"}]
    assert [c.history() for c in mk2[2]] == [{"f1_1", "f4_2"}, {"f2_1", "f4_2"}]
    assert statespace.format_matrix(mk2)[:2] == ["0", "0"]


def test_f3_needs_both_agents_at_one_time():
    f3 = statespace.transition_functions(intro())[2]
    assert f3.apply_sat(((1, 2), (2, 2))) == ((1, 3), (2, 3))
    assert f3.apply_sat(((1, 2), (2, 0))) is None  # Table 4: 0 unless c = [<(a,z),(b,z)>, H']
    assert f3(None, 0) is None  # f(0, t) = 0
    assert f3.apply_sat(((1, 2), (2, 0)), sync="wait") == ((1, 3), (2, 3))
    assert f3.apply_sat(((1, 2), (2, 0)), sync="equal") is None


def test_passive_objects_wait_for_agents():
    """sync="agents": a passive object (position 1) waits for the agent; an agent never
    waits implicitly; sync="equal" needs both at one time."""
    get = statespace.TransitionFunction(0, "f1", "get", 0, 1, (0, 1), (0, 1), 2, agents=(0,))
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
    assert statespace.sat_time(sat) == t_max
    assert statespace.evaluate(sat) == pytest.approx(e)


def test_e_with_t_max_zero_is_zero():  # ERRATA 13 choice
    assert statespace.evaluate(((1, 0), (2, 0))) == 0.0


def test_table4_as_printed_and_intro_model():
    """Table 4's functions give the printed M_K^1, M_K^2 exactly; intro.big through the engine
    gives the same courses, the pairs inside a SAT ordered by the engine's vertex order."""
    from airis.bigraphs.reproduce import PAPER, intro_oracles

    r = intro_oracles()
    assert r["M_F"] == PAPER["M_F"]
    assert r["table4"]["M_K^1"] == PAPER["M_K^1"] and r["table4"]["M_K^2"] == PAPER["M_K^2"]
    assert r["ours_match_up_to_order"]

"""The warehouse of paper 13, Sec. 3.3-3.4, planned and verified (our layout: ERRATA 13).

Paper: 666 states / 5325 transitions; the first walks are 15 steps, one robot, 21 time
units (Fig. 12); with mission time <= 20 two robots share the work in 18 steps (Fig. 13);
the walk search at N = 500 peaked at ~700 MB (ours: under 70 MB)."""

from __future__ import annotations

import tracemalloc

import pytest

from airis.bigraphs.goals import goal_states
from airis.bigraphs.parser import load_brs, model_path
from airis.bigraphs.reproduce import collision_patterns, warehouse_goal
from airis.bigraphs.search import find_walks
from airis.bigraphs.statespace import transition_functions
from airis.bigraphs.tts import explore
from airis.bigraphs.verify import verify_walk


@pytest.fixture(scope="module")
def warehouse():
    brs = load_brs(model_path("warehouse"))
    tts = explore(brs)
    return brs, tts, goal_states(tts, warehouse_goal(brs), brs)


def agents_used(tts, w):
    agents = set(tts.agents)
    return {o for a in w.schedule(transition_functions(tts)) for o in a.objects if o in agents}


def test_size_is_the_papers_order(warehouse):
    _, tts, goal = warehouse
    assert 666 / 2 < len(tts.states) < 666 * 2 and 5325 / 2 < len(tts.transitions) < 5325 * 2
    assert len(goal) == 1


def test_first_walks_are_15_steps_21_units_one_robot(warehouse):
    brs, tts, goal = warehouse
    tracemalloc.start()
    try:
        walks = find_walks(tts, goal, "first-n", n=500, l=25)
        peak_mb = tracemalloc.get_traced_memory()[1] / 2**20
    finally:
        tracemalloc.stop()
    assert walks and {w.length for w in walks} == {15}
    assert {w.mission_time for w in walks} == {21}
    assert all(len(agents_used(tts, w)) == 1 for w in walks)
    assert walks[0].rules == ("mov", "mov", "get1", "mov", "set1", "mov", "get2", "mov", "set2",
                              "mov", "get2", "mov", "set2", "mov", "mov")  # fmt: skip
    assert peak_mb < 70  # the paper: about 700 MB
    res = verify_walk(brs, tts, walks[0])
    assert res.ok and res.states_at_time[-1].d == 21


@pytest.mark.slow
def test_mission_time_20_needs_two_robots_and_18_steps(warehouse):
    brs, tts, goal = warehouse
    assert find_walks(tts, goal, "best-n", n=500, l=17, max_time=20) == []
    walks = find_walks(tts, goal, "best-n", n=500, l=25, max_time=20)
    assert walks and {w.length for w in walks} == {18}
    assert max(w.mission_time for w in walks) <= 20
    assert all(len(agents_used(tts, w)) == 2 for w in walks)
    for w in walks[:5]:
        assert verify_walk(brs, tts, w, max_time=20).ok
    # Fig. 14: these walks let both robots share an area while one carries an object
    pats = collision_patterns(brs)
    assert not verify_walk(brs, tts, walks[0], forbidden=pats).ok


@pytest.mark.slow
def test_warehouse3_size_is_the_papers_order():
    tts = explore(load_brs(model_path("warehouse3")))
    assert 5765 / 3 < len(tts.states) < 5765 * 3
    assert 70701 / 3 < len(tts.transitions) < 70701 * 3

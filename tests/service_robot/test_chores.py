"""The chores: each >= 90 % success over 50 seeded episodes with the default perception
rates and no collision; every branch of issue 14 item 7 reached; Mermaid lists every state;
episodes repeat with their seed; failures (no route, lost user) end unsuccessfully."""

from __future__ import annotations

import pickle

import pytest

from airis.errors import InputError
from airis.service_robot.chores import (
    CHORES,
    ChoreJob,
    Move,
    chore_class,
    mermaid,
    run_chore,
    summarize,
)
from airis.service_robot.perception import PerceptionRates

#: branch outcomes each chore must reach in its 50 episodes
BRANCHES = {
    "carry-bag": {"handed_over", "placed_on_table", "no_space", "too_heavy", "recipient_absent",
                  "recipient_busy"},
    "find-and-bring": {"delivered", "not_found", "place_given", "room_search", "user_lying"},
    "check-patients": {"ok", "bed_height_check", "call_staff", "emergency", "missing"},
    "store-groceries": {"stored", "ask_user", "put_back"},
    "clean-up": {"stored", "ask_user", "put_back"},
    "follow-me": {"arrived", "blocked", "replan"},
    "lay-table": {"forgotten_reported", "brought_plate", "brought_fork", "brought_spoon",
                  "brought_knife", "brought_cup"},
}  # fmt: skip


@pytest.fixture(scope="module", params=CHORES)
def episodes(request):
    return [run_chore(ChoreJob(request.param, seed=s)) for s in range(50)]


def test_fifty_episodes(episodes):
    s = summarize(episodes)
    assert s.success_rate >= 0.9, [(e.seed, e.outcome, e.expected, e.reason) for e in episodes
                                   if not e.success]  # fmt: skip
    assert s.collisions == 0
    assert s.mean_time_s > 0
    assert BRANCHES[s.chore] <= set(s.branches), set(s.branches)
    assert s.states[chore_class(s.chore).INITIAL] == 50 and s.states["done"] >= 45


def test_every_state_in_mermaid():
    for name in CHORES:
        text = mermaid(name)
        assert text.lstrip("-\n ").startswith("State Machine") or "stateDiagram" in text
        for state in chore_class(name).STATES:
            assert f'state "{state}"' in text, (name, state)


def test_check_patients_cases():
    """The bed-height check separates a covered patient from an empty bed."""
    eps = [run_chore(ChoreJob("check-patients", seed=s)) for s in range(10)]
    for e in eps:
        calls = e.outcome.split(",")
        assert calls == e.expected.split(",") and len(calls) == 6
    assert any("bed_height_check" in e.branches and "missing" in e.branches for e in eps)


def test_seeded_and_picklable():
    job = ChoreJob("clean-up", seed=7)
    assert pickle.loads(pickle.dumps(job)) == job
    assert run_chore(job) == run_chore(job)
    assert run_chore(job) != run_chore(ChoreJob("clean-up", seed=8))


def test_failures():
    def stuck(start, goal, seed, obstacles=()):
        return Move(False, False, 0.0, 0.0)

    e = run_chore(ChoreJob("lay-table", seed=0), mover=stuck)
    assert not e.success and e.states[-1] == "failed" and "failed" in e.reason

    def bump(start, goal, seed, obstacles=()):
        return Move(True, True, 1.0, 0.4)

    e = run_chore(ChoreJob("find-and-bring", seed=0), mover=bump)
    assert e.collided and not e.success
    blind = PerceptionRates(person_recall=0.0)
    e = run_chore(ChoreJob("follow-me", seed=0, rates=blind))
    assert e.outcome == "lost" and not e.success
    # an object recall of 0.5 still succeeds often, thanks to repeated looks
    weak = PerceptionRates(object_recall=0.6)
    ok = [run_chore(ChoreJob("store-groceries", seed=s, rates=weak)).success for s in range(20)]
    assert sum(ok) >= 16


def test_bad_job():
    with pytest.raises(InputError, match="chore"):
        ChoreJob("dance")
    with pytest.raises(InputError, match="seed"):
        ChoreJob("clean-up", seed=-1)

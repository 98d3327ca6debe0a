"""Tracking Transition Systems: closed-form state counts, the paper's examples, exports."""

from __future__ import annotations

import json
import re
import time
from math import comb

import pytest

from airis.bigraphs.bigraph import canonical_key
from airis.bigraphs.parser import load_brs, model_path, parse_brs
from airis.bigraphs.tts import explore, from_json, objects_along, to_dot, to_json


def tokens_model(k: int, m: int) -> str:
    """k identical tokens T among m places told apart by outer names."""
    places = [
        f"P{{p{i}}}" + (".(" + " | ".join(["T"] * k) + ")" if i == 0 else "") for i in range(m)
    ]
    return f"""ctrl P = 1;
ctrl T = 0;
# @category T agent
big s0 = {" | ".join(places)};
react mv = P{{x}}.(T | id) | P{{y}}.id -> P{{x}}.id | P{{y}}.(T | id);
begin brs init s0; rules = [ {{mv}} ]; end
"""


@pytest.mark.parametrize(("k", "m"), [(1, 3), (2, 2), (2, 3), (3, 3), (3, 4), (4, 2)])
def test_tokens_among_places_count(k, m):
    tts = explore(parse_brs(tokens_model(k, m)))
    assert len(tts.states) == comb(k + m - 1, k)
    assert not tts.truncated
    # every token can move to any other place: per state, sum over occupied places of
    # (tokens there) * (m - 1) transitions (identical tokens are different participants)
    assert len(tts.transitions) == k * (m - 1) * len(tts.states)


def test_intro_model_matches_table_3():
    tts = explore(load_brs(model_path("intro")))
    assert len(tts.states) == 3 and len(tts.transitions) == 4
    rows = [(t.label, t.src, t.dst, t.rule, t.agents, t.duration) for t in tts.transitions]
    assert rows == [
        ("f1", 0, 1, "r1", (1,), 2),
        ("f2", 0, 1, "r1", (2,), 2),
        ("f3", 0, 2, "r2", (1, 2), 1),
        ("f4", 1, 2, "r1", (2,), 2),
    ]
    assert tts.objects == {1: "U", 2: "U"} and tts.agents == (1, 2)
    # Table 3 row 1: Par = {(0, 0), (1, 1), (3, 2)} (state node, redex node)
    f1 = tts.transitions[0]
    assert sorted((v, u) for u, v in enumerate(f1.participation)) == [(0, 0), (1, 1), (3, 2)]
    assert sorted(f1.residue.values()) == [0, 1, 2, 3]
    # walk f2 then f4: agent 2 moves first, then agent 1 (state-0 ids)
    steps = objects_along(tts, [1, 3])
    assert [s["agents"] for s in steps] == [(2,), (1,)]


def test_paper_examples():
    e2 = explore(load_brs(model_path("example2")))
    assert (len(e2.states), len(e2.transitions)) == (6, 8)  # Table 17
    e1 = explore(load_brs(model_path("example1")))
    assert (len(e1.states), len(e1.transitions)) == (3, 2)  # Table 14
    assert e1.objects == {1: "B", 2: "B"}  # O is (wrongly) environment
    fixed = explore(load_brs(model_path("example1_fixed")))
    assert fixed.objects == {1: "B", 2: "O", 3: "B"}
    mov1 = next(t for t in fixed.transitions if t.rule == "mov1")
    assert mov1.agents == (1,) and mov1.objects == (1, 2)


def test_limits_truncate():
    brs = parse_brs(tokens_model(3, 4))
    small = explore(brs, max_states=5)
    assert len(small.states) == 5 and small.truncated
    shallow = explore(brs, max_steps=1)
    assert len(shallow.states) == 4 and shallow.truncated  # s0 and one token moved to p1..p3


def test_exports_parse_back():
    brs = load_brs(model_path("example2"))
    tts = explore(brs)
    data = json.loads(to_json(tts))
    assert len(data["states"]) == 6 and len(data["transitions"]) == 8
    back = from_json(to_json(tts))
    assert [canonical_key(s) for s in back.states] == [canonical_key(s) for s in tts.states]
    assert [(t.src, t.dst, t.label, t.agents, t.residue) for t in back.transitions] == [
        (t.src, t.dst, t.label, t.agents, t.residue) for t in tts.transitions
    ]
    dot = to_dot(tts)
    edges = re.findall(r"^\s*s(\d+) -> s(\d+) \[label=\"(f\d+): (\w+)", dot, re.M)
    assert [(int(a), int(b), f, r) for a, b, f, r in edges] == [
        (t.src, t.dst, t.label, t.rule) for t in tts.transitions
    ]
    assert len(re.findall(r"^\s*s\d+ \[", dot, re.M)) == 6
    # the state terms in the export parse back to the same states
    sig = "ctrl AT1 = 0; ctrl AT2 = 0; ctrl AT3 = 0; ctrl B = 0;\n"
    for s, d in zip(tts.states, data["states"], strict=True):
        again = parse_brs(sig + f"big s = {d['big']};\nbegin brs init s; end").initial
        assert canonical_key(again) == canonical_key(s)


def test_warehouse_two_robots():
    brs = load_brs(model_path("warehouse"))
    t0 = time.perf_counter()
    tts = explore(brs, keep_matches=False)
    seconds = time.perf_counter() - t0
    # paper: 666 states / 5325 transitions with the (unpublished) Fig. 11 layout
    assert len(tts.states) == 665
    assert len(tts.transitions) == 5344
    assert seconds < 30
    assert tts.agents == (1, 2) and sorted(tts.objects.values()) == ["A", "A", "OT1", "OT2", "OT2"]


@pytest.mark.slow
def test_warehouse_three_robots():
    tts = explore(load_brs(model_path("warehouse3")), keep_matches=False)
    # paper: 5765 states / 70 701 transitions
    assert 0.5 < len(tts.states) / 5765 < 2
    assert 0.5 < len(tts.transitions) / 70701 < 2

"""Walks of paper 13: parsing ``f1,f4`` / ``r1,r1`` and the schedule (who does what when)."""

from __future__ import annotations

import pytest

from airis.bigraphs import statespace, walks
from airis.errors import InputError

from .standins import intro


def test_parse_walk_labels_and_rules():
    t = intro()
    w = walks.parse_walk(t, "f1,f4")
    assert w.states == (0, 1, 2) and w.mission_time == 2
    w = walks.parse_walk(t, "r1,r1")
    assert w.labels == ("f1", "f4")
    with pytest.raises(InputError, match="walk is in s1"):
        walks.parse_walk(t, "f1,f3")
    with pytest.raises(InputError, match="neither"):
        walks.parse_walk(t, "f9")


def test_schedule():
    w = walks.parse_walk(intro(), "f1,f4")
    acts = w.schedule(statespace.transition_functions(intro()))
    assert [(a.label, a.objects, a.start, a.end) for a in acts] == [
        ("f1", (1,), 0, 2),
        ("f4", (2,), 0, 2),
    ]


# ----------------------------------------------------------------------------------------

"""Goals and patterns of paper 13: state ids, big definitions and expressions."""

from __future__ import annotations

import pytest

from airis.bigraphs import goals
from airis.errors import InputError


def test_goal_patterns_of_a_model():
    from airis.bigraphs.parser import load_brs, model_path
    from airis.bigraphs.tts import explore

    brs = load_brs(model_path("intro"))
    tts = explore(brs)
    assert goals.goal_states(tts, "s2", brs) == {2}  # a big definition (also a state)
    assert goals.goal_states(tts, "B.(U | U)", brs) == {2}  # an expression
    assert goals.goal_states(tts, "B.U", brs) == {1}  # a node without sites: exactly these children
    assert goals.goal_states(tts, "B.(U | id)", brs) == {1, 2}
    assert goals.goal_states(tts, "B.(U | U) | id", brs) == {2}  # root sites add nothing
    assert goals.goal_states(tts, lambda b: b.n_nodes == 4) == {0, 1, 2}
    with pytest.raises(InputError, match="neither a bigraph of the model"):
        goals.goal_states(tts, "B.(", brs)
    with pytest.raises(InputError, match="unknown pattern"):
        goals.goal_states(tts, "nothing")

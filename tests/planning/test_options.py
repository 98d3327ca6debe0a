"""``Options``: the paper's defaults, normalization, and every bad value refused with its
parameter before any work."""

from __future__ import annotations

import pytest

from airis.errors import InputError
from airis.planning.options import Options
from airis.planning.rrt import RRTOptions


def test_defaults_are_the_papers():
    o = Options()
    assert (o.map, o.trials, o.step, o.epsilons) == ("map1", 100, 30.0, (50.0, 30.0, 10.0))
    assert o.rrt == RRTOptions(step=30.0, max_samples=20000)
    assert o.baseline == "none" and o.n_ompl_trials == 0


def test_normalization():
    o = Options(epsilons="10, 50,10", trials=5.0, max_samples=1e3)
    assert o.epsilons == (50.0, 10.0)
    assert o.trials == 5 and isinstance(o.trials, int) and o.max_samples == 1000
    assert Options(baseline="ompl", trials=10, ompl_trials=3).n_ompl_trials == 3
    assert Options(baseline="ompl", trials=2, ompl_trials=30).n_ompl_trials == 2


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("seed", -1),
        ("trials", 0),
        ("trials", 2.5),
        ("trials", float("nan")),
        ("trials", 1e300),
        ("max_samples", float("inf")),
        ("max_samples", 10**9),
        ("step", float("nan")),
        ("step", -1.0),
        ("step", 1e300),
        ("ompl_time", 0.0),
        ("ompl_time", float("inf")),
        ("goal_bias", 1.5),
        ("epsilons", "a,b"),
        ("epsilons", ""),
        ("epsilons", "nan"),
        ("epsilons", "-1"),
        ("epsilons", "1e300"),
        ("baseline", "foo"),
        ("map", " "),
        ("ompl_trials", 0),
    ],
)
def test_bad_values_name_their_parameter(field, value):
    with pytest.raises(InputError) as ei:
        Options(**{field: value})
    assert ei.value.param == field
    assert "\n" not in str(ei.value)

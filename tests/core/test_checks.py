"""The shared validators: finite, in range, integral, bounded, each naming its parameter."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from airis.core.checks import (
    parse_floats,
    require_choice,
    require_finite,
    require_finite_vector,
    require_int,
    require_seed,
    require_size,
)
from airis.errors import InputError


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf, "1", None, True])
def test_require_finite_refuses(bad):
    with pytest.raises(InputError) as err:
        require_finite("step", bad)
    assert err.value.param == "step"


def test_require_finite_bounds():
    assert require_finite("x", 0.0, lo=0.0) == 0.0
    with pytest.raises(InputError, match="> 0"):
        require_finite("x", 0.0, lo=0.0, lo_open=True)
    with pytest.raises(InputError, match="<= 1"):
        require_finite("x", 1.5, hi=1.0)
    with pytest.raises(InputError, match="< 1"):
        require_finite("x", 1.0, hi=1.0, hi_open=True)


@given(st.floats(allow_nan=False, allow_infinity=False), st.floats(0, 10), st.floats(0, 10))
def test_require_finite_accepts_exactly_the_interval(v, a, b):
    lo, hi = min(a, b), max(a, b)
    inside = lo <= v <= hi
    try:
        assert require_finite("v", v, lo=lo, hi=hi) == v
        assert inside
    except InputError:
        assert not inside


def test_require_int_and_seed():
    assert require_int("n", 3, lo=1) == 3
    for bad in (2.5, "3", True, None):
        with pytest.raises(InputError, match="integer"):
            require_int("n", bad)
    with pytest.raises(InputError, match=">= 1"):
        require_int("n", 0, lo=1)
    assert require_seed(0) == 0
    with pytest.raises(InputError, match=">= 0") as err:
        require_seed(-1)
    assert err.value.param == "seed"
    with pytest.raises(InputError):
        require_seed(2**63)


def test_choices_vectors_and_lists():
    assert require_choice("search", "grid", ("grid", "cmaes")) == "grid"
    with pytest.raises(InputError, match="grid, cmaes"):
        require_choice("search", "bfs", ("grid", "cmaes"))
    assert require_finite_vector("start", ["1", 2.0]) == (1.0, 2.0)
    with pytest.raises(InputError, match="needs 3 values, got 2"):
        require_finite_vector("start", [1, 2], size=3)
    with pytest.raises(InputError, match="value 2 must be finite"):
        require_finite_vector("start", [1, "nan"])
    assert parse_floats("eps", "50, 30,10") == (50.0, 30.0, 10.0)
    for bad in ("", ",", "a,b"):
        with pytest.raises(InputError):
            parse_floats("eps", bad)


def test_require_size_before_allocation():
    assert require_size("step", 1000.0, limit=10_000) == 1000
    for bad in (1e12, math.inf, math.nan):
        with pytest.raises(InputError, match="limit") as err:
            require_size("step", bad, limit=10_000)
        assert err.value.param == "step"

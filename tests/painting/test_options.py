"""The options of a painting run: every bad value refused at construction, naming its field."""

import math

import pytest

from airis.errors import InputError
from airis.painting.mesh import parse_region
from airis.painting.options import Options


@pytest.mark.parametrize(
    "field, value",
    [
        ("radius", math.nan),
        ("radius", math.inf),
        ("radius", -1.0),
        ("radius", 0.0),
        ("radius", 1e300),
        ("radius", 0.5),  # d below √3 mm: Eq. 7's lattice pitch would be 0
        ("coverage", 0.0),
        ("coverage", 1.0),
        ("coverage", math.nan),
        ("h_min", -1.0),
        ("seed", -1),
        ("seed", 2**63),
        ("ga_seconds_per_1000", 0.0),
        ("ga_seconds_per_1000", 1e300),
        ("ga_generations", 0),
        ("ortools_time_s", math.inf),
        ("partition_step", 0.0),
        ("platform_margin", -1.0),
        ("solver", "lkh"),
        ("formula", "bogus"),
        ("fill", "bogus"),
        ("metric", "halton"),
        ("deposition", "x"),
        ("mesh", ""),
        ("region", "z>1000"),  # a RegionSpec, not its text
    ],
)
def test_bad_values_name_their_field(field, value):
    with pytest.raises(InputError) as err:
        Options(**{field: value})
    assert err.value.param == field


def test_defaults_are_the_papers():
    o = Options()
    assert (o.radius, o.coverage, o.formula, o.solver) == (50.0, 0.4, "exact", "ga")
    assert (o.sqp.position_tol_mm, o.sqp.axis_tol_deg) == (5.0, 5.0)
    assert str(o.region) == "z>1000" and o.mesh == "car"
    assert o.spacing_mm() == pytest.approx(49.19, abs=0.01)  # Eq. 6, exact overlap


def test_ga_budget():
    assert Options().ga_budget_s(3000) == pytest.approx(6.0)
    assert Options().ga_budget_s(10) == 1.0  # at least 1 s per zone
    assert Options(ga_generations=5).ga_budget_s(3000) is None  # generations, not time


def test_region_is_kept():
    box = parse_region("box:-500,-500,1400,500,500,2000")
    assert Options(region=box).region == box

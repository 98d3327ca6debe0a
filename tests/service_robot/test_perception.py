"""The oracle detector: rates validated, seeded looks repeat, per-look frequencies match the
rates, and the sequential vote's error against the gambler's-ruin closed form."""

from __future__ import annotations

import numpy as np
import pytest

from airis.errors import InputError
from airis.service_robot.perception import Perception, PerceptionRates, vote


def test_rates_validated():
    with pytest.raises(InputError, match="object_recall"):
        PerceptionRates(object_recall=1.5)
    with pytest.raises(InputError):
        PerceptionRates(bed_recall=float("nan"))


def test_seeded_looks_repeat():
    a = Perception(PerceptionRates(), np.random.default_rng(3))
    b = Perception(PerceptionRates(), np.random.default_rng(3))
    for _ in range(20):
        assert a.objects({"cup"}, {"cup", "fork"}) == b.objects({"cup"}, {"cup", "fork"})
        assert a.posture("lying", True) == b.posture("lying", True)


def test_frequencies_match_rates():
    r = PerceptionRates(object_recall=0.7, object_false_positive=0.2, covered_recall=0.3)
    p = Perception(r, np.random.default_rng(0))
    n = 20000
    seen = [p.objects({"cup"}, {"fork"}) for _ in range(n)]
    assert abs(np.mean(["cup" in s for s in seen]) - 0.7) < 0.015
    assert abs(np.mean(["fork" in s for s in seen]) - 0.2) < 0.015
    cov = [p.posture("lying", covered=True) for _ in range(n)]
    assert abs(np.mean([c is not None for c in cov]) - 0.3) < 0.015
    assert abs(np.mean([p.full(False) for _ in range(n)]) - r.full_false_positive) < 0.01
    assert abs(np.mean([p.bed_occupied(True) for _ in range(n)]) - r.bed_recall) < 0.01
    ghosts = [p.posture(None) for _ in range(n)]
    assert abs(np.mean([g is not None for g in ghosts]) - r.person_false_positive) < 0.005


@pytest.mark.parametrize("q", [0.7, 0.8])
def test_vote_error_matches_gamblers_ruin(q):
    """Two answers, right with probability q per look: the vote with margin m and no look
    limit is wrong with probability ((1-q)/q)^m (1 - ...) / (1 - ((1-q)/q)^(2m))."""
    rng = np.random.default_rng(1)
    m, n = 3, 20000
    wrong = sum(not vote(lambda: bool(rng.random() < q), margin=m, max_looks=10_000).value
                for _ in range(n))  # fmt: skip
    rho = (1 - q) / q
    expect = rho**m * (1 - rho**m) / (1 - rho ** (2 * m))
    assert abs(wrong / n - expect) < 4 * np.sqrt(expect / n) + 1e-3


def test_vote_limit_and_survey():
    v = vote(lambda: None, margin=2, max_looks=5)
    assert v.value is None and v.looks == 2 and v.decided
    flip = iter([True, False] * 10)
    v = vote(lambda: next(flip), margin=2, max_looks=6)
    assert v.looks == 6 and not v.decided
    p = Perception(PerceptionRates(object_recall=1.0, object_false_positive=0.0),
                   np.random.default_rng(0))  # fmt: skip
    s = p.survey({"cup"}, {"cup", "knife"}, margin=3)
    assert s.found == {"cup"} and s.looks == 3 and s.decided
    assert p.looks == 3

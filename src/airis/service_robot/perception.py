"""An oracle detector for CHARMIE's chores (paper 03, Ribeiro et al., Secs. 2.2.5 and 3).

The paper detects objects with Tiny-YOLOv3 (Sec. 2.2.5), people's poses with a pose
estimator (Sec. 3.3, Fig. 20: a patient "covered from the neck down ... does not always
detect successfully") and a bed's occupancy from its height variation; it gives no
detection rates (ERRATA 03: "no benchmark numbers"). Issue 14 item 7 asks for an oracle
with named rates instead of a vision stack: every look draws from the ground truth with

* ``object_recall``: each object that is there is reported;
* ``object_false_positive``: each candidate that is not there is reported anyway;
* ``person_recall`` / ``covered_recall``: a person's pose is estimated (uncovered / covered
  to the neck), ``posture_error``: the estimated posture is another one (uniform);
  ``person_false_positive``: a pose is estimated where nobody is (random posture);
* ``full_recall`` / ``full_false_positive``: a full place (shelf, table) is seen full / a
  place with room is seen full;
* ``bed_recall`` / ``bed_false_positive``: the bed-height check sees an occupied bed
  occupied / an empty bed occupied.

Looks are independent, so a chore may look again: :func:`vote` keeps looking until one
answer leads every other by ``margin`` looks (a sequential vote; with per-look accuracy
``p`` a wrong decision has probability about ``((1 - p) / p) ** margin``) or
``max_looks`` is reached, and :meth:`Perception.survey` does this for every candidate
object of one place at once. Every draw comes from the seeded generator the chore hands
in: the same seed gives the same looks. The default rates are ours.

Example:
    >>> p = Perception(PerceptionRates(), np.random.default_rng(0))
    >>> s = p.survey({"cup", "fork"}, {"cup", "fork", "knife"})
    >>> sorted(s.found), s.looks >= 3
    (['cup', 'fork'], True)
    >>> v = vote(lambda: p.posture("fallen"), margin=2)
    >>> v.value
    'fallen'
"""

from __future__ import annotations

import logging
from collections import Counter
from collections.abc import Callable, Collection, Hashable
from dataclasses import dataclass, fields
from typing import NamedTuple

import numpy as np

from airis.core.checks import require_finite, require_int
from airis.service_robot.world import POSTURES

logger = logging.getLogger(__name__)

__all__ = ["MARGIN", "MAX_LOOKS", "Perception", "PerceptionRates", "Survey", "Vote", "vote"]

#: looks one answer must lead by before a chore trusts it (ours)
MARGIN: int = 3
#: most looks a chore takes at one thing before it decides anyway (ours)
MAX_LOOKS: int = 15


@dataclass(frozen=True)
class PerceptionRates:
    """Per-look detection rates of the oracle (probabilities in [0, 1]; ours).

    Attributes:
        object_recall: an object that is there is reported.
        object_false_positive: a candidate object that is not there is reported.
        person_recall: an uncovered (or waist-covered) person's pose is estimated.
        covered_recall: the pose of a person covered to the neck is estimated (Fig. 20c).
        posture_error: an estimated pose has another posture (uniform over the others).
        person_false_positive: a pose is estimated where nobody is.
        full_recall: a full place is seen full.
        full_false_positive: a place with room is seen full.
        bed_recall: the bed-height check sees an occupied bed occupied.
        bed_false_positive: the bed-height check sees an empty bed occupied.

    Raises:
        InputError: a rate outside [0, 1] (``param`` names it).
    """

    object_recall: float = 0.85
    object_false_positive: float = 0.05
    person_recall: float = 0.9
    covered_recall: float = 0.4
    posture_error: float = 0.05
    person_false_positive: float = 0.02
    full_recall: float = 0.9
    full_false_positive: float = 0.05
    bed_recall: float = 0.9
    bed_false_positive: float = 0.05

    def __post_init__(self) -> None:
        for f in fields(self):
            v = require_finite(f.name, getattr(self, f.name), lo=0.0, hi=1.0)
            object.__setattr__(self, f.name, v)


class Vote(NamedTuple):
    """What :func:`vote` decided.

    Attributes:
        value: the answer with the most looks (ties: the first seen).
        looks: looks taken.
        decided: the answer led every other by the margin (False: ``max_looks`` ran out).
    """

    value: Hashable
    looks: int
    decided: bool


class Survey(NamedTuple):
    """What :meth:`Perception.survey` decided about one place.

    Attributes:
        found: the candidates judged there.
        looks: looks taken.
        decided: every candidate's tally reached the margin.
    """

    found: frozenset
    looks: int
    decided: bool


def vote(look: Callable[[], Hashable], margin: int = MARGIN, max_looks: int = MAX_LOOKS) -> Vote:
    """Look until one answer leads every other by ``margin`` looks, or ``max_looks``.

    Args:
        look: one look, returning a hashable answer (``None`` allowed: "saw nothing").
        margin: the lead that decides (>= 1).
        max_looks: the most looks (>= 1).
    """
    margin = require_int("margin", margin, lo=1)
    max_looks = require_int("max_looks", max_looks, lo=1)
    counts: Counter = Counter()
    for n in range(1, max_looks + 1):
        counts[look()] += 1
        ranked = counts.most_common(2)
        lead = ranked[0][1] - (ranked[1][1] if len(ranked) > 1 else 0)
        if lead >= margin:
            return Vote(ranked[0][0], n, True)
    return Vote(counts.most_common(1)[0][0], max_looks, False)


class Perception:
    """The oracle: each method is one look at the ground truth through the rates.

    Args:
        rates: the :class:`PerceptionRates`.
        rng: the seeded generator every draw comes from.
    """

    def __init__(self, rates: PerceptionRates, rng: np.random.Generator):
        self.rates, self.rng = rates, rng
        self.looks = 0  #: looks taken so far (all kinds)

    def _p(self, p: float) -> bool:
        self.looks += 1
        return bool(self.rng.random() < p)

    def objects(self, present: Collection[str], candidates: Collection[str]) -> frozenset:
        """One look at a place: the reported objects among ``present`` ∪ ``candidates``.

        Args:
            present: the objects that are there (ground truth).
            candidates: the objects the detector may name (its classes); those not present
                are false-positive candidates.
        """
        r = self.rates
        self.looks += 1
        names = sorted(set(present) | set(candidates))
        u = self.rng.random(len(names))
        return frozenset(
            n
            for n, x in zip(names, u, strict=True)
            if x < (r.object_recall if n in present else r.object_false_positive)
        )

    def survey(
        self,
        present: Collection[str],
        candidates: Collection[str],
        margin: int = MARGIN,
        max_looks: int = MAX_LOOKS,
    ) -> Survey:
        """Look at a place until every candidate's tally (+1 reported, −1 not) reaches
        ``±margin``, or ``max_looks``; the candidates with a positive tally are found.

        A candidate with a tally of 0 when the looks run out counts as absent.
        """
        margin = require_int("margin", margin, lo=1)
        max_looks = require_int("max_looks", max_looks, lo=1)
        names = sorted(set(present) | set(candidates))
        tally = dict.fromkeys(names, 0)
        n = 0
        for n in range(1, max_looks + 1):  # noqa: B007 (n is the looks taken)
            seen = self.objects(present, names)
            for k in names:
                if abs(tally[k]) < margin:
                    tally[k] += 1 if k in seen else -1
            if all(abs(t) >= margin for t in tally.values()):
                break
        decided = all(abs(t) >= margin for t in tally.values())
        return Survey(frozenset(k for k, t in tally.items() if t > 0), n, decided)

    def posture(self, truth: str | None, covered: bool = False) -> str | None:
        """One pose estimate: a posture of :data:`~airis.service_robot.world.POSTURES`, or
        None (no pose estimated).

        Args:
            truth: the person's posture, or None (nobody there).
            covered: the person is covered to the neck (Fig. 20c).
        """
        r = self.rates
        self.looks += 1
        if truth is None:
            if self.rng.random() < r.person_false_positive:
                return POSTURES[int(self.rng.integers(len(POSTURES)))]
            return None
        if truth not in POSTURES:
            raise ValueError(f"unknown posture {truth!r}")
        if self.rng.random() >= (r.covered_recall if covered else r.person_recall):
            return None
        if self.rng.random() < r.posture_error:
            others = [p for p in POSTURES if p != truth]
            return others[int(self.rng.integers(len(others)))]
        return truth

    def person_visible(self, truth: bool) -> bool:
        """One look for a tracked person (follow-me): seen when there with
        ``person_recall``, seen when gone with ``person_false_positive``."""
        r = self.rates
        return self._p(r.person_recall if truth else r.person_false_positive)

    def full(self, truth: bool) -> bool:
        """One look at a place's free space: whether it is seen full."""
        r = self.rates
        return self._p(r.full_recall if truth else r.full_false_positive)

    def bed_occupied(self, truth: bool) -> bool:
        """One bed-height check (Sec. 3.3): whether the bed is seen occupied."""
        r = self.rates
        return self._p(r.bed_recall if truth else r.bed_false_positive)

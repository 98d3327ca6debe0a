"""The options of one run of paper 06's experiment (``airis rrt``).

Every field is checked at construction (:mod:`airis.core.checks`): a bad value raises
:class:`~airis.errors.InputError` with ``param=`` the field, before any work.

Example:
    >>> Options(map="map2", trials=5, epsilons="10,50").epsilons
    (50.0, 10.0)
    >>> Options(seed=-1)
    Traceback (most recent call last):
    ...
    airis.errors.InputError: seed: must be >= 0, got -1
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass
from typing import Literal

from airis.core.checks import (
    parse_floats,
    require_choice,
    require_finite,
    require_finite_vector,
    require_int,
    require_seed,
)
from airis.errors import InputError
from airis.planning.polygon_map import PolygonMap
from airis.planning.rrt import RRTOptions

Baseline = Literal["none", "ompl"]
BASELINES = ("none", "ompl")

#: largest step λ and threshold ε [map units] (a sanity bound; the paper's maps are 600 px)
MAX_LENGTH = 1e9
#: largest number of trials of one run
MAX_TRIALS = 100_000
#: largest RRT sample budget per trial (the tree is preallocated: 32 bytes per sample)
MAX_SAMPLES = 10_000_000
#: largest OMPL time limit per solve [s]
MAX_OMPL_TIME = 3600.0


def _count(name: str, value: float, *, lo: int, hi: int) -> int:
    """An integer count; an integral float (a CLI value such as ``1e3``) is accepted."""
    if isinstance(value, float):
        v = require_finite(name, value, lo=lo, hi=hi)
        if not v.is_integer():
            raise InputError(f"must be an integer, got {v:g}", param=name)
        return int(v)
    if isinstance(value, numbers.Integral) and not isinstance(value, bool):
        return require_int(name, int(value), lo=lo, hi=hi)
    return require_int(name, value, lo=lo, hi=hi)  # raises: not an integer


@dataclass(frozen=True)
class Options:
    """One run: the map, the paper's RRT and post-processing choices, trials and peers.

    Attributes:
        map: ``map1`` ... ``map4`` (the paper's maps, reconstructed) or a map file
            (YAML/JSON), or a :class:`~airis.planning.polygon_map.PolygonMap`.
        epsilons: midpoint-interpolation thresholds ε [px] (paper: 50, 30, 10); a
            comma-separated string is parsed; stored decreasing without duplicates.
        trials: independent trials (paper: 100).
        seed: base seed; trial ``i`` uses ``np.random.default_rng(seed + i)``.
        step: RRT step λ [px] (paper: 30).
        max_samples: RRT sample budget per trial.
        goal_bias: probability of sampling the goal (paper: 0).
        triangular_rewiring: insert nodes with Algorithm 2 (the paper's experiments: no).
        baseline: ``none`` or ``ompl`` (OMPL's RRT, RRT-Connect and RRT* as peers).
        ompl_time: OMPL planning time limit per solve [s] (RRT* uses all of it).
        ompl_trials: run OMPL on the first ``ompl_trials`` trials only (``None``: all).
    """

    map: str | PolygonMap = "map1"
    epsilons: tuple[float, ...] | str = (50.0, 30.0, 10.0)
    trials: int = 100
    seed: int = 0
    step: float = 30.0
    max_samples: int = 20000
    goal_bias: float = 0.0
    triangular_rewiring: bool = False
    baseline: Baseline = "none"
    ompl_time: float = 0.5
    ompl_trials: int | None = None

    def __post_init__(self) -> None:
        def put(name: str, value) -> None:
            object.__setattr__(self, name, value)

        if isinstance(self.map, str):
            if not self.map.strip():
                raise InputError("no map given", param="map")
        elif not isinstance(self.map, PolygonMap):
            raise InputError(f"must be a map name, a file or a PolygonMap, got {self.map!r}",
                             param="map")  # fmt: skip
        eps = self.epsilons
        eps = (
            parse_floats("epsilons", eps)
            if isinstance(eps, str)
            else require_finite_vector("epsilons", eps)
        )
        if not eps:
            raise InputError("no values given", param="epsilons")
        for e in eps:
            require_finite("epsilons", e, lo=0.0, lo_open=True, hi=MAX_LENGTH)
        put("epsilons", tuple(sorted(set(eps), reverse=True)))
        put("trials", _count("trials", self.trials, lo=1, hi=MAX_TRIALS))
        put("seed", require_seed(self.seed))
        put("step", require_finite("step", self.step, lo=0.0, lo_open=True, hi=MAX_LENGTH))
        put("max_samples", _count("max_samples", self.max_samples, lo=1, hi=MAX_SAMPLES))
        put("goal_bias", require_finite("goal_bias", self.goal_bias, lo=0.0, hi=1.0))
        if not isinstance(self.triangular_rewiring, bool):
            raise InputError(f"must be true or false, got {self.triangular_rewiring!r}",
                             param="triangular_rewiring")  # fmt: skip
        require_choice("baseline", str(self.baseline), BASELINES)
        put("baseline", str(self.baseline))
        put("ompl_time", require_finite("ompl_time", self.ompl_time, lo=0.0, lo_open=True,
                                        hi=MAX_OMPL_TIME))  # fmt: skip
        if self.ompl_trials is not None:
            put("ompl_trials", _count("ompl_trials", self.ompl_trials, lo=1, hi=MAX_TRIALS))

    @property
    def rrt(self) -> RRTOptions:
        """The options of one RRT run (Algorithm 1)."""
        return RRTOptions(step=self.step, max_samples=self.max_samples,
                          goal_bias=self.goal_bias,
                          triangular_rewiring=self.triangular_rewiring)  # fmt: skip

    @property
    def n_ompl_trials(self) -> int:
        """How many trials run the OMPL planners (0 without the baseline)."""
        if self.baseline != "ompl":
            return 0
        return self.trials if self.ompl_trials is None else min(self.ompl_trials, self.trials)

"""Tracking bigraphs for multi-agent systems (paper 13: Cybulski & Zieliński 2021, "Design
and Verification of Multi-Agent Systems with the Use of Bigraphs", Appl. Sci. 11, 8291).

Concrete bigraphs and their algebra (:mod:`~airis.bigraphs.bigraph`), a BigraphER ``.big``
subset with the paper's categories, durations and tracking maps
(:mod:`~airis.bigraphs.parser`), redex patterns, matching and tracking rewriting
(:mod:`~airis.bigraphs.matching`), Tracking Transition Systems (:mod:`~airis.bigraphs.tts`,
Sec. 2.2), the state space ``SS`` with ``M_F``, ``M_K`` and ``E`` (Sec. 2.3-2.4, Table 21:
:mod:`~airis.bigraphs.statespace`), walks (:mod:`~airis.bigraphs.walks`), goals and
patterns (:mod:`~airis.bigraphs.goals`), the walk search of Table 22
(:mod:`~airis.bigraphs.search`), the four verification phases of Sec. 2.5
(:mod:`~airis.bigraphs.verify`) and Gantt charts (:mod:`~airis.bigraphs.gantt`). A run is
:func:`airis.bigraphs.pipeline.run` on :class:`~airis.bigraphs.options.Options`. Models:
``airis/data/bigraphs/*.big`` (:data:`MODELS`, :func:`model_path`).

ERRATA 13 choices: course histories name transition functions (``f1_1``), not rules;
``E(i) = 0`` when ``t_max = 0``; the warehouse layout is ours (Fig. 11 is not in the text),
so its state-space sizes are order-of-magnitude targets.
"""

from airis.bigraphs.bigraph import (
    Bigraph,
    Control,
    atom,
    barren,
    canonical_form,
    canonical_key,
    close,
    compose,
    format_big,
    ion,
    isomorphic,
    merge,
    nest,
    parallel,
    relabel,
    site,
    tensor,
)
from airis.bigraphs.matching import Match, Pattern, as_pattern, matches, rewrite
from airis.bigraphs.parser import MODELS, BigraphSyntaxError, load_brs, model_path, parse_brs
from airis.bigraphs.tts import (
    BRS,
    TTS,
    TrackingRule,
    Transition,
    explore,
    from_json,
    objects_along,
    to_dot,
    to_json,
)

__all__ = [
    "BRS",
    "MODELS",
    "TTS",
    "Bigraph",
    "BigraphSyntaxError",
    "Control",
    "Match",
    "Pattern",
    "TrackingRule",
    "Transition",
    "as_pattern",
    "atom",
    "barren",
    "canonical_form",
    "canonical_key",
    "close",
    "compose",
    "explore",
    "format_big",
    "from_json",
    "ion",
    "isomorphic",
    "load_brs",
    "matches",
    "merge",
    "model_path",
    "nest",
    "objects_along",
    "parallel",
    "parse_brs",
    "relabel",
    "rewrite",
    "site",
    "tensor",
    "to_dot",
    "to_json",
]

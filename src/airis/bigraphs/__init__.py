"""Tracking bigraphs for multi-agent systems (paper 13: Cybulski & Zieliński 2021, "Design
and Verification of Multi-Agent Systems with the Use of Bigraphs", Appl. Sci. 11, 8291).

Concrete bigraphs and their algebra (:mod:`~airis.bigraphs.bigraph`), a BigraphER ``.big``
subset with the paper's categories, durations and tracking maps
(:mod:`~airis.bigraphs.parser`), redex matching and tracking rewriting
(:mod:`~airis.bigraphs.matching`) and Tracking Transition Systems
(:mod:`~airis.bigraphs.tts`). Models: ``airis/data/bigraphs/*.big``.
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
from airis.bigraphs.matching import Match, matches, rewrite
from airis.bigraphs.parser import BigraphSyntaxError, data_path, load_brs, parse_brs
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
    "TTS",
    "Bigraph",
    "BigraphSyntaxError",
    "Control",
    "Match",
    "TrackingRule",
    "Transition",
    "atom",
    "barren",
    "canonical_form",
    "canonical_key",
    "close",
    "compose",
    "data_path",
    "explore",
    "format_big",
    "from_json",
    "ion",
    "isomorphic",
    "load_brs",
    "matches",
    "merge",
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

"""Goals and patterns of a model (paper 13, Sec. 3.3): which states a walk must reach and
which states it must avoid, given as state ids, bigraph names of the model or expressions in
its syntax.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from airis.bigraphs.matching import as_pattern, matches
from airis.bigraphs.parser import parse_brs
from airis.core.io import read_text
from airis.errors import InputError

if TYPE_CHECKING:
    from airis.bigraphs.tts import TTS


def goal_states(tts: TTS, goal: Any, brs: Any = None) -> set[int]:
    """States that satisfy ``goal``.

    ``goal`` is a set of state ids, a predicate on state bigraphs, a pattern bigraph, or a
    string: a state id (``"s5"`` or ``"5"``), the name of a bigraph of the model (``brs``),
    or a bigraph expression in the model's syntax. A state satisfies a pattern when the
    pattern occurs in it (:func:`~airis.bigraphs.matching.matches` of
    :func:`~airis.bigraphs.matching.as_pattern`).

    Raises:
        InputError: an unknown name, a malformed expression or a state id out of range.
    """
    n = len(tts.states)
    if isinstance(goal, (set, frozenset, list, tuple)):
        bad = [s for s in goal if not 0 <= int(s) < n]
        if bad:
            raise InputError(f"goal state(s) {bad} outside 0..{n - 1}")
        return {int(s) for s in goal}
    if isinstance(goal, str):
        text = goal.strip()
        sid = text[1:] if text[:1] in "sS" else text
        if sid.isdigit():
            if not 0 <= int(sid) < n:
                raise InputError(f"goal state {text!r} outside s0..s{n - 1}")
            return {int(sid)}
        goal = named_pattern(brs, text)
    if callable(goal):
        return {k for k, s in enumerate(tts.states) if goal(s)}
    pattern = as_pattern(goal)
    return {k for k, s in enumerate(tts.states) if matches(pattern, s)}


def named_pattern(brs: Any, text: str) -> Any:
    """A pattern bigraph: a ``big`` definition of the model called ``text``, or an expression
    in the model's syntax over its controls and definitions (e.g. ``"MA.(A.OT1 | A)"``).

    Raises:
        InputError: ``text`` names no bigraph of the model and is no valid expression.
    """
    defs = getattr(brs, "bigraphs", None) or {}
    if text in defs:
        return defs[text]
    names = ", ".join(sorted(defs)) or "none"
    path = getattr(brs, "path", None)
    if path is None:
        raise InputError(f"unknown pattern {text!r}; the model defines: {names}")
    source = read_text(path)
    at = source.find("begin brs")
    if at < 0:  # pragma: no cover - the parser requires the block
        at = len(source)
    synthetic = source[:at] + f"big _airis_pattern = {text};\n" + source[at:]
    try:
        return parse_brs(synthetic, path).bigraphs["_airis_pattern"]
    except InputError as err:
        msg = str(err).split(": ", 1)[-1]
        raise InputError(
            f"pattern {text!r} is neither a bigraph of the model ({names}) nor a valid "
            f"expression: {msg}"
        ) from None

"""Walks in the state space: behaviour policies (Cybulski & Zieliński, paper 13, Sec. 2.4).

A :class:`Walk` is a chain of transition functions from the initial state with the SAT
configuration after every step; :func:`walk_from_functions` replays functions from
``M_K^0``, :func:`parse_walk` reads the CLI's ``f1,f4`` / ``r1,r1`` form and
:meth:`Walk.schedule` gives who does what when (the Gantt chart's rows).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from airis.bigraphs.statespace import (
    SAT,
    Sync,
    TransitionFunction,
    evaluate,
    initial_sat,
    n_objects,
    sat_by_id,
    sat_time,
    transition_functions,
)
from airis.errors import InputError

if TYPE_CHECKING:
    from airis.bigraphs.tts import TTS


@dataclass(frozen=True)
class Walk:
    """A walk in the state space: a behaviour policy (Sec. 2.4).

    Attributes:
        states: visited states, ``length + 1`` of them (the first is the initial state).
        labels: transition-function labels, one per step.
        rules: reaction rules, one per step.
        transitions: indices into ``TTS.transitions``, one per step.
        sat: SAT configurations (positional), ``length + 1`` of them.
        mission_time: latest object time of the final SAT configuration.
        length: number of steps.
        score: ``E`` of the final SAT configuration (Sec. 3.4).
    """

    states: tuple[int, ...]
    labels: tuple[str, ...]
    rules: tuple[str, ...]
    transitions: tuple[int, ...]
    sat: tuple[SAT, ...]
    mission_time: int
    length: int
    score: float

    def schedule(self, functions: Sequence[TransitionFunction]) -> list[Activity]:
        """Who does what when: one :class:`Activity` per step, by object id."""
        out = []
        for k, tr in enumerate(self.transitions):
            f = functions[tr]
            before, after = self.sat[k], self.sat[k + 1]
            objs = f.objects(before)
            end = dict(after)
            stop = max((end[o] for o in objs), default=sat_time(before))
            out.append(Activity(k, f.label, f.rule, objs, stop - f.duration, stop))
        return out

    def as_dict(self) -> dict:
        """JSON-ready form."""
        return {
            "length": self.length,
            "mission_time": self.mission_time,
            "score": self.score,
            "labels": list(self.labels),
            "rules": list(self.rules),
            "states": list(self.states),
            "sat": [[list(p) for p in sat_by_id(s)] for s in (self.sat[0], self.sat[-1])],
        }


class Activity:
    """One scheduled action: step ``k`` of the walk, done by ``objects`` in ``[start, end)``."""

    __slots__ = ("end", "label", "objects", "rule", "start", "step")

    def __init__(self, step: int, label: str, rule: str, objects: tuple[int, ...], start: int,
                 end: int) -> None:  # fmt: skip
        self.step, self.label, self.rule = step, label, rule
        self.objects, self.start, self.end = objects, start, end

    def __repr__(self) -> str:
        return (
            f"Activity({self.label}/{self.rule}, objects={self.objects}, {self.start}-{self.end})"
        )


def walk_from_functions(
    functions: Sequence[TransitionFunction],
    n_obj: int,
    sync: Sync = "agents",
    init_state: int = 0,
) -> Walk:
    """Replay transition functions from ``M_K^0``; :class:`InputError` if they do not chain.

    Raises:
        InputError: a function leaves another state than the walk is in, or its
            participants are not at the same time (the course would be ``0``).
    """
    sat = initial_sat(n_obj)
    states, sats = [init_state], [sat]
    for f in functions:
        if f.src != states[-1]:
            raise InputError(
                f"walk element {f.label} leaves state s{f.src} but the walk is in s{states[-1]}"
            )
        nxt = f.apply_sat(sat, sync)
        if nxt is None:
            times = {o: t for o, t in sat}
            who = ", ".join(f"{o}@{times[o]}" for o in f.objects(sat))
            raise InputError(
                f"walk element {f.label} ({f.rule}) needs its objects at one time, they are "
                f"at {who} (the mission course would be 0)"
            )
        sat = nxt
        states.append(f.dst)
        sats.append(sat)
    return Walk(
        states=tuple(states),
        labels=tuple(f.label for f in functions),
        rules=tuple(f.rule for f in functions),
        transitions=tuple(f.index for f in functions),
        sat=tuple(sats),
        mission_time=sat_time(sat),
        length=len(functions),
        score=evaluate(sat),
    )


def parse_walk(tts: TTS, spec: str | Sequence[str], sync: Sync = "agents") -> Walk:
    """A walk from comma-separated transition-function labels or rule names.

    Each element is a label (``f4``) or a rule name (``r1``); a rule name picks the first
    transition of that rule leaving the current state whose participants are in sync (in the
    TTS's order). Labels are tried first.

    Raises:
        InputError: an unknown label/rule, or no such transition from the current state.
    """
    items = [s.strip() for s in spec.split(",")] if isinstance(spec, str) else list(spec)
    items = [s for s in items if s]
    fs = transition_functions(tts)
    by_label = {f.label: f for f in fs}
    rules = {f.rule for f in fs}
    chosen: list[TransitionFunction] = []
    state, sat = 0, initial_sat(n_objects(tts))
    for item in items:
        if item in by_label:
            f = by_label[item]
        elif item in rules:
            cands = [f for f in fs if f.rule == item and f.src == state]
            ok = [f for f in cands if f.apply_sat(sat, sync) is not None]
            if not ok:
                raise InputError(
                    f"walk element {item!r}: no transition of rule {item} leaves state s{state}"
                    + (" with its objects in sync" if cands else "")
                )
            f = ok[0]
        else:
            labels = ", ".join(sorted(by_label, key=_label_key)[:12])
            raise InputError(
                f"walk element {item!r} is neither a transition function ({labels}, ...) nor "
                f"a rule ({', '.join(sorted(rules))})"
            )
        chosen.append(f)
        nxt = f.apply_sat(sat, sync)
        if f.src == state and nxt is not None:
            state, sat = f.dst, nxt
    return walk_from_functions(chosen, n_objects(tts), sync)


def _label_key(label: str) -> tuple[int, str]:
    digits = "".join(ch for ch in label if ch.isdigit())
    return (int(digits) if digits else 0, label)

"""Behaviour-policy planning on a tracking transition system (Cybulski & Zieliński, paper 13).

The state space of Sec. 2.3, ``SS = (S, E, L, I, C, T, M_f)``, and the walk generation of
Sec. 2.4, held as:

* a **SAT configuration** ``i ∈ I`` is a tuple ``((object id, time), ...)``. Position ``k`` of
  the tuple is the ``k``-th mission object of the state (its vertex order), so a transition
  permutes the tuple the way its residue function permutes the object vertices, exactly as
  Table 4's ``f1(⟨(a, x), (b, y)⟩) = ⟨(b, y), (a, x + 2)⟩`` does. :func:`sat_by_id` gives the
  id-ordered view that Sec. 2.5 (Tables 16, 18) prints;
* a **mission course** ``c ∈ C = (I × 2^H) ∪ {0}`` is a :class:`Course`; the course ``0`` is
  ``None`` and a series ``K_s^t = c_1 + ... + c_m`` is a list (``0`` is the empty list);
* a **transition (mission progress) function** ``f ∈ T`` (Table 4) is a
  :class:`TransitionFunction`: ``f(c, t)`` permutes the SAT configuration and adds ``ΔT`` to
  the times of the objects taking part. Following Table 4's ``f3`` and assumption 5 of
  Sec. 2.3 ("all participants start cooperation at the same moment"), a function whose
  agents are at different times returns ``0``. ``sync`` says how passive objects join:
  ``"agents"`` (default) -- an action starts at the time of its agents, which must all be at
  that time, and a passive object that is earlier waits for them (it is not controlled and
  does nothing meanwhile; an agent can only wait through a rule such as ``stay``);
  ``"equal"`` -- every participant, passive ones too, must be at the same time (trs-ssp's
  literal rule; the shipped warehouse has no walk under it, since its objects sit in the
  warehouse at time 0 until a robot arrives); ``"wait"`` -- the action starts at the latest
  participant's time, agents included. The three agree on the paper's examples (Table 4 has
  agents only; Example 1's fix still needs its wait rule). ``f_null`` is an empty cell of
  ``M_F``;
* ``M_F^t`` (:func:`transition_matrix`), ``M_K^0`` (:func:`initial_matrix`), the convolution
  ``K_s^t ∘ F_{i,j}`` and the multiplication ``M_K^{t+1} = M_K^t · M_F^t`` (:func:`step`) of
  Sec. 2.4, symbolically, for small systems and the paper's worked example;
* the evaluation function ``E(i) = Σ_{(o, t) ∈ i} t / t_max`` of Sec. 3.4 (Table 21),
  :func:`evaluate`;
* the six walk-finding strategies of Table 22 (:class:`Strategy`) in :func:`find_walks`, on a
  compact array form of ``M_K^t`` (one row per mission course: state, SAT times and ids,
  parent row, transition) whose columns are capped at ``N`` courses per state after every
  multiplication ("first N" / "best N", Sec. 3.4), searched up to ``L`` steps.

ERRATA 13 choices: course histories ``H`` name transition functions (``f1_1``), not rules
(:meth:`Course.history` and :meth:`Course.rule_history` give both); ``E(i) = 0`` when
``t_max = 0`` (no object engaged yet, so no engagement to reward).

Choices where the paper is silent: a course that reaches a goal state is harvested and not
extended further (trs-ssp's ``forceNoIdling``); within a column of ``M_K^{t+1}`` the order is
the convolution's (source state, then transition function, then course), which "first N"
keeps; "best N" sorts by ``E`` (descending, ties in that order). The mission-time limit ``T``
prunes courses during the search (times never decrease along a walk, so a pruned course has
no admissible extension); forbidden patterns are checked on the scenario states at every time
``d`` built by the verification phases (Sec. 3.3.2), and "first" strategies continue to longer
walks when every walk of the first length is rejected.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from airis.errors import AirisError, InfeasibleError, InputError

if TYPE_CHECKING:
    from airis.bigraphs.tts import TTS

log = logging.getLogger(__name__)

SAT = tuple[tuple[int, int], ...]
Sync = Literal["agents", "equal", "wait"]
SYNC_MODES: tuple[str, ...] = ("agents", "equal", "wait")


class PlanningError(AirisError):
    """The walk search cannot go on (for instance an unlimited strategy outgrows memory)."""


class Strategy(StrEnum):
    """Walk-finding strategies of Table 22 (the CLI strings)."""

    FIRST = "first"  #: All first found: every walk of the shortest length
    FIRST_N = "first-n"  #: First N found: the shortest, columns capped by first N
    BEST_N = "best-n"  #: First N best found: the shortest, columns capped by best N (E)
    UP_TO_L = "up-to-l"  #: All up to a certain length
    FIRST_N_UP_TO_L = "first-n-up-to-l"  #: First N up to a certain length
    BEST_N_UP_TO_L = "best-n-up-to-l"  #: Best N up to a certain length

    @property
    def capped(self) -> bool:
        return self in (Strategy.FIRST_N, Strategy.BEST_N, Strategy.FIRST_N_UP_TO_L,
                        Strategy.BEST_N_UP_TO_L)  # fmt: skip

    @property
    def best(self) -> bool:
        return self in (Strategy.BEST_N, Strategy.BEST_N_UP_TO_L)

    @property
    def up_to_length(self) -> bool:
        return self in (Strategy.UP_TO_L, Strategy.FIRST_N_UP_TO_L, Strategy.BEST_N_UP_TO_L)

    @property
    def title(self) -> str:
        """The strategy's name in Table 22."""
        return _TITLES[self]


_TITLES = {
    Strategy.FIRST: "All first found",
    Strategy.FIRST_N: "First N found",
    Strategy.BEST_N: "First N best found",
    Strategy.UP_TO_L: "All up to a certain length",
    Strategy.FIRST_N_UP_TO_L: "First N up to a certain length",
    Strategy.BEST_N_UP_TO_L: "Best N up to a certain length",
}


def parse_strategy(name: str | Strategy) -> Strategy:
    """The :class:`Strategy` named ``name``; :class:`InputError` lists the valid names."""
    try:
        return Strategy(name)
    except ValueError:
        valid = ", ".join(s.value for s in Strategy)
        raise InputError(f"unknown strategy {name!r}; valid: {valid}") from None


# ----------------------------------------------------------------------------------------
# SAT configurations, mission courses, transition functions (Sec. 2.3, Table 4)


def initial_sat(n_objects: int) -> SAT:
    """``((1, 0), ..., (n_o, 0))``: every object starts the mission at time 0 (Sec. 2.4)."""
    return tuple((k + 1, 0) for k in range(n_objects))


def sat_by_id(sat: SAT) -> SAT:
    """The SAT configuration ordered by object id (the form Tables 16 and 18 print)."""
    return tuple(sorted(sat))


def sat_time(sat: SAT) -> int:
    """Mission time of a SAT configuration: the latest object time (0 for no objects)."""
    return max((t for _, t in sat), default=0)


def evaluate(item: SAT | Walk | Course) -> float:
    """The evaluation function of Sec. 3.4: ``E(i) = Σ_{(o_id, t) ∈ i} t / t_max``.

    ``t_max`` is the largest engagement of any object. ERRATA 13: ``E`` is undefined for
    ``t_max = 0``; we return 0 (nothing engaged). A :class:`Walk` or :class:`Course` is
    scored by its (final) SAT configuration.

    Example (Table 21):
        >>> evaluate(((1, 2), (2, 4), (3, 0)))
        1.5
    """
    if isinstance(item, Walk):
        sat = item.sat[-1]
    elif isinstance(item, Course):
        sat = item.sat
    else:
        sat = item
    t_max = sat_time(sat)
    if t_max <= 0:
        return 0.0
    return float(sum(t for _, t in sat)) / float(t_max)


@dataclass(frozen=True)
class TransitionFunction:
    """A mission progress function ``f_i`` of Table 4, one per TTS transition.

    Args:
        index: the transition's index in ``TTS.transitions``.
        label: the function's name (``f1``, ``f2``, ...).
        rule: the reaction rule of the transition.
        src: source state (row of ``M_F``).
        dst: destination state (column of ``M_F``).
        perm: ``perm[j]`` is the SAT position of the source state whose object sits at
            position ``j`` of the destination state (the residue function on objects).
        involved: SAT positions (0-based, in the source state) of the objects taking part.
        duration: ``ΔT`` of the action, in time units.
        agents: the positions in ``involved`` that are agents (``None``: all of them).
    """

    index: int
    label: str
    rule: str
    src: int
    dst: int
    perm: tuple[int, ...]
    involved: tuple[int, ...]
    duration: int
    agents: tuple[int, ...] | None = None

    def __post_init__(self) -> None:
        if self.agents is None:
            object.__setattr__(self, "agents", tuple(self.involved))
        if not set(self.agents) <= set(self.involved):
            raise ValueError(f"{self.label}: agents {self.agents} not among {self.involved}")
        if sorted(self.perm) != list(range(len(self.perm))):
            raise ValueError(f"{self.label}: perm {self.perm} is not a permutation")
        if any(not 0 <= k < len(self.perm) for k in self.involved):
            raise ValueError(f"{self.label}: involved {self.involved} out of range")
        if self.duration < 0:
            raise ValueError(f"{self.label}: negative duration {self.duration}")

    def apply_sat(self, sat: SAT, sync: Sync = "agents") -> SAT | None:
        """The SAT part of ``f(c, t)``; ``None`` is the course 0 (participants not in sync)."""
        if len(sat) != len(self.perm):
            raise ValueError(f"{self.label}: SAT of {len(sat)} objects, expected {len(self.perm)}")
        times = [t for _, t in sat]
        start = 0
        if self.involved:
            ts = [times[k] for k in self.involved]
            start = max(ts)
            if sync == "equal" and min(ts) != start:
                return None  # Table 4, f3: 0 unless all participants are at the same time z
            if sync == "agents" and any(times[k] != start for k in self.agents):
                return None  # the agents must be at the start; passive objects may wait
        new = list(sat)
        for k in self.involved:
            new[k] = (sat[k][0], start + self.duration)
        return tuple(new[p] for p in self.perm)

    def __call__(self, c: Course | None, t: int, sync: Sync = "agents") -> Course | None:
        """``f(c, t)``: the course after this function as the ``t + 1``-th action (Table 4)."""
        if c is None:
            return None
        sat = self.apply_sat(c.sat, sync)
        if sat is None:
            return None
        return Course(sat, (*c.steps, (self, t + 1)))

    def objects(self, sat: SAT) -> tuple[int, ...]:
        """Ids of the objects taking part when applied to ``sat`` (sorted)."""
        return tuple(sorted(sat[k][0] for k in self.involved))


@dataclass(frozen=True)
class Course:
    """A mission course ``[i, H] ∈ C`` (Sec. 2.3): a SAT configuration and its history.

    ``steps`` holds ``(transition function, t)`` pairs; ``H = {l_t}`` is :meth:`history`.
    """

    sat: SAT
    steps: tuple[tuple[TransitionFunction, int], ...] = ()

    def history(self) -> frozenset[str]:
        """``H`` with transition-function labels (ERRATA 13), e.g. ``{'f1_1', 'f4_2'}``."""
        return frozenset(f"{f.label}_{t}" for f, t in self.steps)

    def rule_history(self) -> frozenset[str]:
        """``H`` with rule names, as Sec. 2.4 prints it, e.g. ``{'r1_1', 'r1_2'}``."""
        return frozenset(f"{f.rule}_{t}" for f, t in self.steps)

    def __str__(self) -> str:
        sat = ", ".join(f"({o},{t})" for o, t in self.sat)
        hist = ", ".join(sorted(self.history(), key=lambda s: (int(s.rsplit("_", 1)[1]), s)))
        return f"[⟨{sat}⟩, {{{hist}}}]"


@dataclass(frozen=True)
class TransitionMatrix:
    """``M_F^t`` of Sec. 2.4: cell ``(i, j)`` is ``F_{i,j} = Σ_{k ∈ T_{i,j}} f_k``.

    An empty cell is ``f_null``. The matrix does not depend on ``t`` (the functions take
    ``t`` as an argument), as in the paper's example.
    """

    n_states: int
    functions: tuple[TransitionFunction, ...]
    cells: dict[tuple[int, int], tuple[TransitionFunction, ...]] = field(repr=False)

    def __getitem__(self, ij: tuple[int, int]) -> tuple[TransitionFunction, ...]:
        return self.cells.get(ij, ())

    def symbolic(self) -> list[list[str]]:
        """The matrix as the paper prints it: ``'f1 + f2'``, ``'f_null'``."""
        return [
            [" + ".join(f.label for f in self[i, j]) or "f_null" for j in range(self.n_states)]
            for i in range(self.n_states)
        ]


def make_matrix(n_states: int, functions: Iterable[TransitionFunction]) -> TransitionMatrix:
    """``M_F`` from a list of transition functions (in the TTS's order)."""
    fs = tuple(functions)
    cells: dict[tuple[int, int], list[TransitionFunction]] = {}
    for f in fs:
        if not (0 <= f.src < n_states and 0 <= f.dst < n_states):
            raise ValueError(f"{f.label}: states {f.src}->{f.dst} outside 0..{n_states - 1}")
        cells.setdefault((f.src, f.dst), []).append(f)
    return TransitionMatrix(n_states, fs, {k: tuple(v) for k, v in cells.items()})


# ----------------------------------------------------------------------------------------
# From the engine's tracking transition system


def n_objects(tts: TTS) -> int:
    """Number of mission objects ``n_o`` (agents and passive objects)."""
    return len(tts.objects)


def transition_functions(tts: TTS) -> list[TransitionFunction]:
    """One :class:`TransitionFunction` per TTS transition, in the TTS's order.

    The permutation comes from each transition's residue restricted to mission objects; the
    participants are the transition's ``objects``; ``ΔT`` is its ``duration``.
    """
    cached = getattr(tts, "_airis_transition_functions", None)
    if cached is not None:
        return cached
    out = [_function_of(tts, k, tr) for k, tr in enumerate(tts.transitions)]
    try:
        object.__setattr__(tts, "_airis_transition_functions", out)
    except (AttributeError, TypeError):  # pragma: no cover - slotted stand-ins
        pass
    return out


def _function_of(tts: TTS, k: int, tr: Any) -> TransitionFunction:
    perm = getattr(tr, "perm", None)
    if perm is None:
        perm = _object_permutation(tts, tr)
    return TransitionFunction(
        index=k,
        label=str(tr.label),
        rule=str(tr.rule),
        src=int(tr.src),
        dst=int(tr.dst),
        perm=tuple(int(p) for p in perm),
        involved=tuple(sorted(int(o) - 1 for o in tr.objects)),
        duration=int(tr.duration),
        agents=tuple(sorted(int(a) - 1 for a in getattr(tr, "agents", tr.objects))),
    )


def _object_permutation(tts: TTS, tr: Any) -> tuple[int, ...]:
    """``perm[j]``: source SAT position of the object at destination SAT position ``j``.

    From the transition's ``object_map`` (source object id -> destination object id), or
    else from its residue restricted to the mission-object vertices of both states.
    """
    n_o = n_objects(tts)
    omap = getattr(tr, "object_map", None)
    if omap:
        perm = [0] * n_o
        for a, b in omap.items():
            perm[int(b) - 1] = int(a) - 1
        return tuple(perm)
    src_obj = object_vertices(tts, tr.src)
    dst_obj = object_vertices(tts, tr.dst)
    pos = {v: k for k, v in enumerate(src_obj)}
    res = tr.residue
    return tuple(pos[res[v]] for v in dst_obj)


def object_vertices(tts: TTS, state: int) -> list[int]:
    """The vertices of ``state`` that are mission objects, in SAT order (vertex order)."""
    fn = getattr(tts, "mission_nodes", None) or getattr(tts, "object_vertices", None)
    if fn is None:
        raise ValueError("the TTS does not expose its mission-object vertices")
    return list(fn(state))


def transition_matrix(tts: TTS) -> TransitionMatrix:
    """``M_F`` of the TTS (Sec. 2.4)."""
    return make_matrix(len(tts.states), transition_functions(tts))


def initial_matrix(tts_or_states: TTS | int, n_obj: int | None = None) -> list[list[Course]]:
    """``M_K^0 = [[⟨(1,0), ..., (n_o,0)⟩, ∅] 0 ... 0]``: the initial state is state 0."""
    if isinstance(tts_or_states, int):
        n_states = tts_or_states
        if n_obj is None:
            raise ValueError("n_obj is required with a number of states")
    else:
        n_states = len(tts_or_states.states)
        n_obj = n_objects(tts_or_states) if n_obj is None else n_obj
    mk: list[list[Course]] = [[] for _ in range(n_states)]
    mk[0] = [Course(initial_sat(n_obj))]
    return mk


def convolve(
    series: Sequence[Course], fs: Sequence[TransitionFunction], t: int, sync: Sync = "agents"
) -> list[Course]:
    """``K_s^t ∘ F_{i,j}(x, t) = Σ_{k ∈ T_{i,j}} Σ_l f_k(c_l, t)`` (Sec. 2.4); 0s dropped."""
    out = []
    for f in fs:
        for c in series:
            r = f(c, t, sync)
            if r is not None:
                out.append(r)
    return out


def step(
    mk: Sequence[Sequence[Course]], mf: TransitionMatrix, t: int, sync: Sync = "agents"
) -> list[list[Course]]:
    """``M_K^{t+1} = M_K^t · M_F^t``: ``K_s^{t+1} = Σ_k K_k^t ∘ F_{k,s}(x, t)`` (Sec. 2.4)."""
    n = mf.n_states
    if len(mk) != n:
        raise ValueError(f"M_K has {len(mk)} columns, M_F {n}")
    return [
        [c for k in range(n) if mk[k] and mf[k, s] for c in convolve(mk[k], mf[k, s], t, sync)]
        for s in range(n)
    ]


def format_matrix(mk: Sequence[Sequence[Course]]) -> list[str]:
    """Each ``K_s`` as the paper prints it (``0`` for the empty series)."""
    return [" + ".join(str(c) for c in col) if col else "0" for col in mk]


# ----------------------------------------------------------------------------------------
# Walks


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


# ----------------------------------------------------------------------------------------
# Goals


def goal_states(tts: TTS, goal: Any, brs: Any = None) -> set[int]:
    """States that satisfy ``goal``.

    ``goal`` is a set of state ids, a predicate on state bigraphs, a pattern bigraph, or a
    string: a state id (``"s5"`` or ``"5"``), the name of a bigraph of the model (``brs``),
    or a bigraph expression in the model's syntax. A state satisfies a pattern when the
    pattern occurs in it (:func:`airis.bigraphs.matching.matches`).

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
    from airis.bigraphs.matching import matches

    pattern = as_pattern(goal)
    return {k for k, s in enumerate(tts.states) if matches(pattern, s)}


def as_pattern(b: Any) -> Any:
    """``b`` with the sites directly under its roots removed, for occurrence tests.

    A redex root already admits any further context beside its nodes, so a root-level site
    (``AT3.(O | id) | id``) adds nothing to "the pattern occurs", and the matcher rejects it.
    """
    if not any(p < 0 for p in b.site_parents):
        return b
    from airis.bigraphs.bigraph import Bigraph

    return Bigraph(b.controls, b.parents, b.ports, b.n_roots,
                   tuple(p for p in b.site_parents if p >= 0), b.outer_names, b.inner_names,
                   b.edges)  # fmt: skip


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
    from airis.bigraphs.parser import parse_brs

    source = path.read_text(encoding="utf-8")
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


# ----------------------------------------------------------------------------------------
# The capped convolution search (Table 22)


class _Layer:
    """``M_K^t`` as arrays: one row per mission course, rows grouped by state.

    Only the frontier keeps ``state`` and ``times``; earlier layers keep ``parent`` (row of
    the layer before) and ``tf`` (transition function) for rebuilding walks.
    """

    __slots__ = ("parent", "state", "tf", "times")

    def __init__(self, state, times, parent, tf) -> None:
        self.state, self.times, self.parent, self.tf = state, times, parent, tf

    def __len__(self) -> int:
        return int(self.parent.shape[0])

    def take(self, idx: np.ndarray) -> _Layer:
        return _Layer(None if self.state is None else self.state[idx],
                      None if self.times is None else self.times[:, idx],
                      self.parent[idx], self.tf[idx])  # fmt: skip

    @staticmethod
    def concat(parts: list[_Layer]) -> _Layer:
        if len(parts) == 1:
            return parts[0]
        return _Layer(np.concatenate([p.state for p in parts]),
                      np.concatenate([p.times for p in parts], axis=1),
                      np.concatenate([p.parent for p in parts]),
                      np.concatenate([p.tf for p in parts]))  # fmt: skip

    def retire(self) -> None:
        """Drop what only the frontier needs."""
        self.state = self.times = None

    def nbytes(self) -> int:
        return sum(getattr(self, s).nbytes for s in self.__slots__ if getattr(self, s) is not None)


def _scores(times: np.ndarray) -> np.ndarray:
    """``E`` for every course of a times array ``(n_o, K)`` (0 where ``t_max = 0``)."""
    if times.shape[0] == 0:
        return np.zeros(times.shape[1])
    tmax = times[0].astype(np.float64)
    total = tmax.copy()
    for row in times[1:]:
        np.maximum(tmax, row, out=tmax)
        total += row
    return np.divide(total, tmax, out=np.zeros_like(total), where=tmax > 0)


def _truncate(layer: _Layer, n: int | None, best: bool) -> _Layer:
    """Group rows by state (stable) and keep the first / best ``n`` of every group."""
    if len(layer) == 0:
        return layer
    if best:
        # one stable sort on "state ascending, E descending" (E lies in [0, n_o])
        span = layer.times.shape[0] + 2.0
        key = layer.state * span + (span - 1.0 - _scores(layer.times))
        order = np.argsort(key, kind="stable")
    else:
        order = np.argsort(layer.state, kind="stable")
    if n is not None:
        st = layer.state[order]
        first = np.r_[0, np.flatnonzero(st[1:] != st[:-1]) + 1]
        group_start = np.repeat(first, np.diff(np.r_[first, len(st)]))
        order = order[(np.arange(len(st)) - group_start) < n]
    return layer.take(order)


@dataclass
class SearchStats:
    """What a search did: steps taken, courses kept per step, memory of the kept layers."""

    steps: int = 0
    courses: list[int] = field(default_factory=list)
    layer_bytes: int = 0
    harvested: int = 0
    rejected: int = 0
    pairs: int = 0


class _Search:
    """Iterates ``M_K^{t+1} = M_K^t · M_F`` on arrays, capping every column.

    Convolution pairs (course, transition function) are made in blocks of about ``chunk``
    in the convolution's order; with "first N" a block skips the functions whose target
    column is already full, since later courses of a full column are cut anyway.
    """

    def __init__(
        self,
        functions: Sequence[TransitionFunction],
        n_states: int,
        n_obj: int,
        *,
        n: int | None,
        best: bool,
        sync: Sync,
        max_time: int | None,
        goals: set[int],
        chunk: int = 1 << 16,
        max_rows: int = 20_000_000,
        max_steps: int = 64,
    ) -> None:
        self.fs = list(functions)
        self.n_states, self.n_obj = n_states, n_obj
        self.n, self.best, self.sync, self.max_time = n, best, sync, max_time
        self.chunk, self.max_rows = chunk, max_rows
        t = len(self.fs)
        # transitions in convolution order: by source state, then by TTS order
        self.order = np.array(sorted(range(t), key=lambda k: (self.fs[k].src, k)), dtype=np.int64)
        self.src = np.array([f.src for f in self.fs], dtype=np.int64)
        self.dst = np.array([f.dst for f in self.fs], dtype=np.int32)
        max_dur = max((f.duration for f in self.fs), default=0)
        self.tdtype = np.int16 if max_dur * max_steps < np.iinfo(np.int16).max else np.int32
        self.dur = np.array([f.duration for f in self.fs], dtype=self.tdtype)
        # perm[j, k]: source position of destination position j under transition k
        self.perm = np.array([f.perm for f in self.fs], dtype=np.intp).reshape(t, n_obj).T.copy()
        mask = np.zeros((n_obj, t), dtype=bool)
        amask = np.zeros((n_obj, t), dtype=bool)
        for k, f in enumerate(self.fs):
            mask[list(f.involved), k] = True
            amask[list(f.agents or ()), k] = True
        self.mask, self.amask = mask, amask
        self.goal = np.zeros(n_states, dtype=bool)
        self.goal[list(goals)] = True
        self.layers: list[_Layer] = [
            _Layer(np.zeros(1, np.int32), np.zeros((n_obj, 1), self.tdtype),
                   np.full(1, -1, np.int32), np.full(1, -1, np.int32))
        ]  # fmt: skip
        self.stats = SearchStats(courses=[1])

    def _empty(self) -> _Layer:
        return _Layer(np.zeros(0, np.int32), np.zeros((self.n_obj, 0), self.tdtype),
                      np.zeros(0, np.int32), np.zeros(0, np.int32))  # fmt: skip

    def expand(self) -> _Layer:
        """One multiplication; returns the goal rows (removed from the new layer)."""
        cur = self.layers[-1]
        counts = np.bincount(cur.state, minlength=self.n_states).astype(np.int64)
        starts = np.r_[0, np.cumsum(counts)[:-1]]
        order = self.order[counts[self.src[self.order]] > 0]
        first_n = self.n is not None and not self.best
        filled = np.zeros(self.n_states, dtype=np.int64)
        parts: list[_Layer] = []
        pending = 0
        acc: _Layer | None = None
        k = 0
        while k < len(order):
            if first_n:
                order = np.concatenate([order[:k], order[k:][filled[self.dst[order[k:]]] < self.n]])
                if k >= len(order):
                    break
            per_t = counts[self.src[order[k:]]]
            csum = np.cumsum(per_t)
            stop = k + max(1, int(np.searchsorted(csum, self.chunk, side="right")))
            block, cnt = order[k:stop], per_t[: stop - k]
            k = stop
            total = int(cnt.sum())
            pt = np.repeat(block, cnt)
            within = np.arange(total) - np.repeat(np.cumsum(cnt) - cnt, cnt)
            rows = starts[self.src[pt]] + within
            self.stats.pairs += total
            new = self._apply(cur, rows, pt)
            if len(new) == 0:
                continue
            if self.n is not None:
                new = _truncate(new, self.n, self.best)  # cut within the block first
            parts.append(new)
            pending += len(new)
            if first_n:
                filled += np.bincount(new.state, minlength=self.n_states)
            if pending > 4 * self.chunk:
                acc = self._merge(acc, parts)
                parts, pending = [], 0
        layer = self._merge(acc, parts) if (parts or acc is not None) else self._empty()
        at_goal = self.goal[layer.state]
        goal_rows = layer.take(np.flatnonzero(at_goal))
        cur.retire()
        self.layers.append(layer.take(np.flatnonzero(~at_goal)))
        self.stats.steps += 1
        self.stats.courses.append(len(layer))
        return goal_rows

    def _merge(self, acc: _Layer | None, parts: list[_Layer]) -> _Layer:
        layer = _Layer.concat(([acc] if acc is not None else []) + parts)
        if self.n is not None:
            return _truncate(layer, self.n, self.best)
        if len(layer) > self.max_rows:
            raise PlanningError(
                f"more than {self.max_rows} mission courses after {len(self.layers)} steps;"
                " use a capped strategy (first-n, best-n, ...)"
            )
        return _truncate(layer, None, False)

    def _apply(self, cur: _Layer, rows: np.ndarray, pt: np.ndarray) -> _Layer:
        """``f(c, t)`` for every pair (course ``rows[i]``, function ``pt[i]``), row-wise."""
        n_pairs = len(rows)
        times = cur.times[:, rows]  # (n_o, P)
        keep = np.ones(n_pairs, dtype=bool)
        if self.n_obj:
            mask = self.mask[:, pt]
            # the participants that must be at the start time
            must = mask if self.sync == "equal" else self.amask[:, pt]
            big = np.iinfo(self.tdtype).max
            tmax = np.full(n_pairs, -1, dtype=self.tdtype)
            tmin = np.full(n_pairs, big, dtype=self.tdtype)
            for j in range(self.n_obj):
                col = times[j]
                np.maximum(tmax, np.where(mask[j], col, -1), out=tmax)
                np.minimum(tmin, np.where(must[j], col, big), out=tmin)
            if self.sync != "wait":
                keep = (tmin == tmax) | (tmin == big)  # Table 4's f3: 0 unless one time z
            end = (np.maximum(tmax, 0) + self.dur[pt]).astype(self.tdtype)
            new = np.where(mask, end[None, :], times)
            out = np.empty_like(new)
            cols = np.arange(n_pairs)
            for j in range(self.n_obj):
                out[j] = new[self.perm[j, pt], cols]
            times = out
            if self.max_time is not None:
                tm = times[0].copy()
                for row in times[1:]:
                    np.maximum(tm, row, out=tm)
                keep &= tm <= self.max_time
        idx = np.flatnonzero(keep)
        return _Layer(self.dst[pt[idx]], times[:, idx], rows[idx].astype(np.int32),
                      pt[idx].astype(np.int32))  # fmt: skip

    def prune(self) -> None:
        """Drop rows of earlier layers that no kept course descends from."""
        for k in range(len(self.layers) - 1, 0, -1):
            child, par = self.layers[k], self.layers[k - 1]
            live = np.zeros(len(par), dtype=bool)
            live[child.parent] = True
            if live.all():
                break
            idx = np.flatnonzero(live)
            remap = np.full(len(par), -1, dtype=np.int32)
            remap[idx] = np.arange(len(idx), dtype=np.int32)
            child.parent = remap[child.parent]
            self.layers[k - 1] = par.take(idx)

    def walks(self, goal_rows: _Layer) -> list[Walk]:
        """Rebuild the walks ending in ``goal_rows`` (courses of the step just made)."""
        if len(goal_rows) == 0:
            return []
        length = len(self.layers) - 1
        tf = np.empty((len(goal_rows), length), dtype=np.int64)
        tf[:, -1] = goal_rows.tf
        idx = goal_rows.parent.astype(np.int64)
        for k in range(length - 1, 0, -1):
            lay = self.layers[k]
            tf[:, k - 1] = lay.tf[idx]
            idx = lay.parent[idx].astype(np.int64)
        return [walk_from_functions([self.fs[j] for j in row], self.n_obj, self.sync)
                for row in tf.tolist()]  # fmt: skip

    def layer_bytes(self) -> int:
        return sum(lay.nbytes() for lay in self.layers)


def find_walks(
    tts: TTS,
    goal: Any,
    strategy: str | Strategy = Strategy.FIRST,
    *,
    n: int = 500,
    l: int = 50,
    max_time: int | None = None,
    forbidden: Sequence[Callable[[Any], bool]] = (),
    sync: Sync = "agents",
    brs: Any = None,
    stats: SearchStats | None = None,
    max_rows: int = 20_000_000,
) -> list[Walk]:
    """Walks from state 0 to a goal state with one of Table 22's strategies.

    Args:
        tts: the tracking transition system.
        goal: goal states (set of ids), a predicate or pattern (see :func:`goal_states`).
        strategy: a :class:`Strategy` or its CLI string.
        n: ``N``, the most mission courses kept per state after every multiplication
            (capped strategies; the most walks returned per length).
        l: ``L``, the most steps searched (the maximum walk length).
        max_time: ``T``, the longest admissible mission time (non-functional requirement,
            Sec. 3.3.1); ``None`` for no limit.
        forbidden: predicates on scenario states; a walk whose scenario contains a state at
            some time ``d`` satisfying one is rejected (Sec. 3.3.2). Needs the verification
            phases, so the rules: ``brs`` or ``tts.brs``.
        sync: ``"agents"`` (cooperating agents at one time, passive objects wait),
            ``"equal"`` (every participant at one time) or ``"wait"`` (start at the latest
            participant's time); see the module docstring.
        brs: the reactive system, for ``forbidden``.
        stats: filled with what the search did, if given.
        max_rows: safety limit on the courses of one step for unlimited strategies.

    Returns:
        The walks, by length, in column order (by ``E`` for best strategies). "First"
        strategies return those of the shortest admissible length only.

    Raises:
        InputError: bad ``n``, ``l``, ``max_time`` or goal.
        PlanningError: an unlimited strategy exceeds ``max_rows`` courses.
    """
    strat = parse_strategy(strategy)
    if n < 1:
        raise InputError(f"n must be at least 1, got {n}")
    if l < 0:
        raise InputError(f"l must be at least 0, got {l}")
    if max_time is not None and max_time < 0:
        raise InputError(f"max time must be at least 0, got {max_time}")
    goals = goal_states(tts, goal, brs)
    fs = transition_functions(tts)
    n_obj = n_objects(tts)
    accept = _acceptor(tts, forbidden, brs)
    st = stats if stats is not None else SearchStats()
    found: list[Walk] = []
    if 0 in goals:
        w = walk_from_functions([], n_obj, sync)
        if accept(w):
            found.append(w)
            if not strat.up_to_length:
                return found
    if not goals:
        return found
    search = _Search(fs, len(tts.states), n_obj, n=n if strat.capped else None,
                     best=strat.best, sync=sync, max_time=max_time, goals=goals,
                     max_rows=max_rows, max_steps=l)  # fmt: skip
    for _ in range(l):
        goal_rows = search.expand()
        if len(goal_rows):
            if strat.capped and len(goal_rows) > n:
                goal_rows = goal_rows.take(_best_rows(goal_rows, n, strat.best))
            walks = search.walks(goal_rows)
            ok = [w for w in walks if accept(w)]
            st.harvested += len(walks)
            st.rejected += len(walks) - len(ok)
            found.extend(ok)
            if ok and not strat.up_to_length:
                break
        if len(search.layers[-1]) == 0:
            break
        search.prune()
        st.layer_bytes = max(st.layer_bytes, search.layer_bytes())
    st.steps, st.courses = search.stats.steps, search.stats.courses
    st.pairs = search.stats.pairs
    log.debug("find_walks %s: %d steps, %d walks", strat, st.steps, len(found))
    return found


def _best_rows(rows: _Layer, n: int, best: bool) -> np.ndarray:
    """The ``n`` rows kept when several goal states together have more than ``n`` courses."""
    if best:
        return np.lexsort((np.arange(len(rows)), -_scores(rows.times)))[:n]
    return np.arange(n)


def _acceptor(tts: TTS, forbidden: Sequence[Callable[[Any], bool]], brs: Any) -> Callable:
    if not forbidden:
        return lambda w: True
    from airis.bigraphs.verify import verify_walk

    model = brs if brs is not None else getattr(tts, "brs", None)
    if model is None:
        raise ValueError("forbidden patterns need the reactive system (brs=...)")

    def accept(w: Walk) -> bool:
        v = verify_walk(model, tts, w, forbidden=forbidden, stop_at_violation=True)
        failure = v.error
        if failure is not None:
            raise failure  # the model is incorrect (Sec. 3.1): not a matter of this walk
        return v.ok

    return accept


def require_walks(walks: list[Walk], strategy: Strategy, l: int) -> list[Walk]:
    """``walks``, or :class:`InfeasibleError` when there is none."""
    if not walks:
        raise InfeasibleError(f"no walk to the goal within {l} steps ({strategy.value})",
                              reason="no-walk")  # fmt: skip
    return walks

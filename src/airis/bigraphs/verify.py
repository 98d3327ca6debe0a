"""Verification and visualisation of a behaviour policy: the four phases of paper 13, Sec. 2.5
(Cybulski & Zieliński), with the non-functional requirements of Sec. 3.3.

* **Phase 2** (:func:`extend_walk`, Scheme 3, Tables 10-11) turns a walk ``W`` into the
  extended walk ``W_M``: every element gets ``m_r(x) = par^{-1}(m_full(x))`` (UIs to the
  redex vertices), ``m'_full(x) = res^{-1}(m_full(x))`` (UIs to the vertices of the
  transition's output state), the first new UI ``n_x`` and ``(A_d, n_d)``, the ids of the
  objects taking part and the duration. ``Time_D`` is read off the transition function (the
  ids at its participating SAT positions and its ``ΔT``), which equals the time difference of
  the SAT configurations before and after it.
* **Phase 3** (:func:`state_at_time`, Scheme 2, Tables 7-9) builds the scenario state at time
  ``d`` from the state at ``d - 1``: elements are taken in walk order; one whose objects were
  skipped is put off (condition 3); one whose objects would finish after ``d``
  (``Objects_F``) is put off and its objects skipped (condition 4); the others go through
  Phase 4 (condition 5). It stops when no element is left (1) or every object is skipped (2).
* **Phase 4** (:func:`apply_transformation`, Scheme 1, Tables 5-6) checks
  ``c1 = IsUpdatePossible(s_0, m_0, r, m_r)`` on the state at the previous moment and then
  ``c2 = IsUpdatePossible(s_c, m_c, r, m_r)`` on the state being built -- the rule's redex
  occurs at exactly the vertices the UIs name -- and applies ``Update``: the rule is
  rewritten at that occurrence, surviving UIs follow the residue, new vertices get UIs from
  ``n_x`` on (in vertex order).
* **Phase 1** (:func:`verify_walk`, Scheme 4, Tables 12-13) is the entry point: it collects
  ``S_r``, the states at ``d = 0, 1, ...`` with their UI maps and SAT configurations (ordered
  by object id, as Tables 16 and 18 print them), and, after every successful Phase 3, checks
  the non-functional requirements (Sec. 3.3: mission time ``<= T``; forbidden patterns, e.g.
  two robots in one area while one carries an object, Fig. 14).

An incorrect model (Sec. 3.1, Table 16) ends with :class:`ModelError`, which names the time,
the walk element, its transition function and rule, the failed check (``c1``/``c2``) and the
state that could not be transformed. Where a rule has several occurrences at the same
vertices (different parameter splits or links), the first one is used.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from typing import TYPE_CHECKING, Any

from airis.bigraphs.matching import Match, Pattern, as_pattern, rewrite
from airis.bigraphs.statespace import (
    SAT,
    Sync,
    TransitionFunction,
    initial_sat,
    n_objects,
    sat_time,
    transition_functions,
)
from airis.bigraphs.walks import Walk
from airis.errors import AirisError

if TYPE_CHECKING:
    from airis.bigraphs.bigraph import Bigraph
    from airis.bigraphs.tts import TTS

log = logging.getLogger(__name__)

UIMap = dict[int, int]  #: unique identifier -> vertex (the paper's ``m`` functions)


class ModelError(AirisError):
    """The model is incorrect: a walk element's rule cannot be applied (Sec. 2.5, Phase 4).

    Attributes:
        d: the time whose scenario state could not be built.
        element: the walk element's position in the walk (0-based, ``n_w``).
        label: its transition function.
        rule: its reaction rule.
        c1: ``IsUpdatePossible`` on the state at time ``d - 1``.
        c2: ``IsUpdatePossible`` on the state being built (``None``: not checked, c1 failed).
        state: the bigraph that could not be transformed.
        ui_map: the UIs of ``state``.
        m_r: the UIs of the rule's redex vertices.
    """

    exit_code = 1

    def __init__(self, d: int, element: int, label: str, rule: str, c1: bool, c2: bool | None,
                 state: Any, ui_map: UIMap, m_r: UIMap) -> None:  # fmt: skip
        self.d, self.element, self.label, self.rule = d, element, label, rule
        self.c1, self.c2 = c1, c2
        self.state, self.ui_map, self.m_r = state, ui_map, m_r
        which = f"the state at time {d - 1}" if not c1 else f"the state being built for time {d}"
        which += f" ({state})"
        flags = "c1 = false" if not c1 else "c1 = true, c2 = false"
        super().__init__(
            f"model error at time {d}: rule {rule} ({label}, walk element {element}) cannot be "
            f"applied to {which} ({flags}): its redex is not at the vertices of UIs "
            f"{sorted(m_r)}"
        )


class RequirementError(AirisError):
    """A walk breaks a non-functional requirement (Sec. 3.3); exit code 1.

    Attributes:
        violations: the :class:`Violation` items, in time order.
    """

    exit_code = 1

    def __init__(self, violations: Sequence[Violation]) -> None:
        self.violations = list(violations)
        first = self.violations[0]
        more = f" (and {len(self.violations) - 1} more)" if len(self.violations) > 1 else ""
        super().__init__(f"requirement {first.requirement} violated: {first.detail}{more}")


@dataclass(frozen=True)
class WalkElement:
    """An element of the extended walk ``W_M`` (Sec. 2.5.2): ``(l, f, m_r, m_full, n_x, (A, d))``.

    Attributes:
        position: ``l``, the element's place in the walk.
        function: ``f``, its transition function.
        m_r: UIs to the vertices of the redex of ``f``'s rule.
        m_full: UIs to the vertices of ``f``'s output state.
        n_x: the first new UI for task elements the rule creates.
        objects: ``A``, ids of the objects taking part.
        duration: ``d``, how long the transformation takes.
    """

    position: int
    function: TransitionFunction
    m_r: UIMap
    m_full: UIMap
    n_x: int
    objects: frozenset[int]
    duration: int


@dataclass(frozen=True)
class StateAtTime:
    """One element of ``S_r``: the scenario state at time ``d``, its UIs and SAT configuration."""

    d: int
    state: Any
    ui_map: UIMap
    sat: SAT

    def as_dict(self) -> dict:
        return {
            "d": self.d,
            "state": str(self.state),
            "ui_map": {str(k): v for k, v in sorted(self.ui_map.items())},
            "sat": [list(p) for p in self.sat],
        }


@dataclass(frozen=True)
class Violation:
    """A non-functional requirement that the scenario breaks at time ``d``."""

    d: int
    requirement: str
    detail: str


@dataclass(frozen=True)
class Verification:
    """The result of Phase 1.

    Attributes:
        states_at_time: ``S_r``, in time order (up to the failure, if any).
        ok: the model passed and no non-functional requirement is violated.
        error: the model error, or ``None``.
        violations: broken non-functional requirements.
        extended: the extended walk ``W_M`` of Phase 2.
    """

    states_at_time: list[StateAtTime]
    ok: bool
    error: ModelError | None
    violations: list[Violation] = field(default_factory=list)
    extended: list[WalkElement] = field(default_factory=list)


# ----------------------------------------------------------------------------------------
# access to the engine's rules and transitions


def rule_of(brs: Any, tts: Any, name: str) -> Any:
    """The tracking reaction rule called ``name`` (``Corr_R``)."""
    for holder in (brs, tts, getattr(tts, "brs", None)):
        rules = getattr(holder, "rules", None)
        if rules is None:
            continue
        if isinstance(rules, dict):
            if name in rules:
                return rules[name]
            continue
        for r in rules:
            if getattr(r, "name", None) == name:
                return r
    raise ValueError(f"no rule {name!r} in the reactive system")


def redex_of(rule: Any) -> Bigraph:
    """``Corr_Red``: the redex of a rule."""
    return rule.redex


def participation(tts: Any, k: int) -> dict[int, int]:
    """``par`` of transition ``k``: redex vertex -> vertex of its input state."""
    tr = tts.transitions[k]
    par = getattr(tr, "participation", None)
    if par is None and getattr(tr, "match", None) is not None:
        par = tr.match.nodes
    if par is None:
        raise ValueError("the TTS transitions carry no participation function")
    return dict(par.items()) if isinstance(par, dict) else dict(enumerate(par))


def residue(tts: Any, k: int) -> dict[int, int]:
    """``res`` of transition ``k``: output-state vertex -> input-state vertex."""
    return dict(tts.transitions[k].residue)


def state_of(tts: Any, k: int) -> Bigraph:
    return tts.states[k]


# ----------------------------------------------------------------------------------------
# Phase 4


@lru_cache(maxsize=512)
def _compiled(redex: Bigraph) -> Pattern:
    return Pattern(redex)


@lru_cache(maxsize=65536)
def _occurrence_at(
    redex: Bigraph, state: Bigraph, want: tuple[tuple[int, int], ...]
) -> Match | None:
    """The first occurrence of ``redex`` in ``state`` with ``nodes[u] == v`` for ``want``."""
    for m in _compiled(redex).iter_matches(state):
        if all(m.nodes[u] == v for u, v in want):
            return m
    return None


@lru_cache(maxsize=65536)
def occurs(pattern: Bigraph, state: Bigraph) -> bool:
    """``pattern`` occurs in ``state`` (stops at the first occurrence; cached)."""
    return _compiled(pattern).occurs(state)


def _occurrence(redex: Bigraph, state: Bigraph, ui_map: UIMap, m_r: UIMap) -> Any | None:
    """The occurrence of ``redex`` in ``state`` whose vertices the UIs fix, or ``None``."""
    want: dict[int, int] = {}
    for ui, u in m_r.items():
        if ui not in ui_map:
            return None  # the task element does not exist in this state
        want[u] = ui_map[ui]
    if len(want) != redex.n_nodes:
        return None
    return _occurrence_at(redex, state, tuple(sorted(want.items())))


def is_update_possible(state: Bigraph, ui_map: UIMap, redex: Bigraph, m_r: UIMap) -> bool:
    """``IsUpdatePossible``: the redex occurs in ``state`` at the vertices the UIs name."""
    return _occurrence(redex, state, ui_map, m_r) is not None


def update(
    state: Bigraph, ui_map: UIMap, rule: Any, m_r: UIMap, n_x: int
) -> tuple[Any, UIMap, int]:
    """``Update``: rewrite ``state`` at the occurrence fixed by the UIs.

    Returns:
        ``(res_s, res_m, res_x)``: the new state, its UIs (survivors through the residue, new
        vertices numbered from ``n_x`` in vertex order) and the next new UI.
    """
    want = tuple(sorted((u, ui_map[ui]) for ui, u in m_r.items() if ui in ui_map))
    new_state, res = _rewrite_at(rule, state, want)
    return (new_state, *_follow(ui_map, res, new_state.n_nodes, n_x))


@lru_cache(maxsize=16384)
def _rewrite_at(rule: Any, state: Bigraph, want: tuple[tuple[int, int], ...]) -> tuple:
    """``rewrite`` at the occurrence with ``nodes[u] == v`` for ``want`` (cached)."""
    occ = None
    if len(want) == rule.redex.n_nodes:
        occ = _occurrence_at(redex_of(rule), state, want)
    if occ is None:
        raise ValueError("update called where IsUpdatePossible is false")
    return rewrite(state, rule, occ)


def _follow(ui_map: UIMap, res: dict[int, int], n_new: int, n_x: int) -> tuple[UIMap, int]:
    """``m'(x) = res^{-1}(m(x))``; vertices without a (first) residue get fresh UIs."""
    inv: dict[int, int] = {}
    for w in sorted(res):
        inv.setdefault(res[w], w)  # a copied parameter: the first copy keeps the UI
    out: UIMap = {}
    for ui, v in ui_map.items():
        if v in inv:
            out[ui] = inv[v]
    taken = set(out.values())
    for w in range(n_new):
        if w not in taken:
            out[n_x] = w
            n_x += 1
    return out, n_x


@dataclass(frozen=True)
class Phase4Result:
    """Output of Phase 4 (Table 6), or the failed check."""

    state: Any
    ui_map: UIMap
    n_x: int
    c1: bool = True
    c2: bool | None = True

    @property
    def ok(self) -> bool:
        return self.c1 and bool(self.c2)


def apply_transformation(s: Any, m_s: UIMap, rule: Any, m_r: UIMap, s_0: Any, m_0: UIMap,
                         n_x: int) -> Phase4Result:  # fmt: skip
    """Phase 4 (Scheme 1, Tables 5-6): check ``c1`` on ``s_0``, ``c2`` on ``s``; update ``s``.

    Args:
        s: currently constructed state; m_s: its UIs.
        rule: the reaction rule; m_r: UIs of its redex vertices.
        s_0: state at the previous moment; m_0: its UIs.
        n_x: the first new UI.
    """
    redex = redex_of(rule)
    c1 = is_update_possible(s_0, m_0, redex, m_r)
    if not c1:
        return Phase4Result(s, m_s, n_x, c1=False, c2=None)
    c2 = is_update_possible(s, m_s, redex, m_r)
    if not c2:
        return Phase4Result(s, m_s, n_x, c1=True, c2=False)
    res_s, res_m, res_x = update(s, m_s, rule, m_r, n_x)
    return Phase4Result(res_s, res_m, res_x)


# ----------------------------------------------------------------------------------------
# Phase 2


def extend_walk(tts: TTS, walk: Walk) -> list[WalkElement]:
    """Phase 2 (Scheme 3): the extended walk ``W_M`` of ``walk``."""
    fs = transition_functions(tts)
    s0 = state_of(tts, walk.states[0])
    n_x = s0.n_nodes
    m_full: UIMap = {v: v for v in range(s0.n_nodes)}
    out: list[WalkElement] = []
    for pos, k in enumerate(walk.transitions):
        f = fs[k]
        par_inv = {v: u for u, v in participation(tts, k).items()}
        m_r = {x: par_inv[v] for x, v in m_full.items() if v in par_inv}
        before = walk.sat[pos]
        objs = frozenset(before[p][0] for p in f.involved)
        n_x_elem = n_x
        n_out = state_of(tts, f.dst).n_nodes
        m_full, n_x = _follow(m_full, residue(tts, k), n_out, n_x)
        out.append(WalkElement(pos, f, m_r, dict(m_full), n_x_elem, objs, f.duration))
    return out


# ----------------------------------------------------------------------------------------
# Phase 3


@dataclass
class Phase3Result:
    """Output of Phase 3 (Table 9), or the Phase 4 failure."""

    unused: list[WalkElement]
    state: Any
    ui_map: UIMap
    sat: dict[int, int]
    error: ModelError | None = None


def objects_update(sat: dict[int, int], objects: frozenset[int], duration: int) -> dict[int, int]:
    """``Objects_U``: the objects taking part end ``duration`` after the latest of them."""
    out = dict(sat)
    if objects:
        start = max(sat[o] for o in objects)
        for o in objects:
            out[o] = start + duration
    return out


def objects_future(sat: dict[int, int], d: int) -> set[int]:
    """``Objects_F``: objects whose activity ends after time ``d``."""
    return {o for o, t in sat.items() if t > d}


def state_at_time(s_0: Any, m_0: UIMap, walk: Sequence[WalkElement], i_0: dict[int, int],
                  d: int, n_o: int, rules: Callable[[str], Any]) -> Phase3Result:  # fmt: skip
    """Phase 3 (Scheme 2, Tables 7-9): the scenario state at time ``d``.

    Args:
        s_0: state at ``d - 1``; m_0: its UIs.
        walk: the unused elements of the extended walk, in order.
        i_0: SAT configuration at ``d - 1`` (object id -> time).
        d: the time to build.
        n_o: number of objects.
        rules: ``Corr_R`` by rule name.
    """
    s_c, m_c, i_c = s_0, dict(m_0), dict(i_0)
    skipped: set[int] = set()
    unused: list[WalkElement] = []
    pending = list(walk)
    while pending:  # condition 1: the end of the walk
        if len(skipped) >= n_o and n_o > 0:  # condition 2: every object is skipped
            unused.extend(pending)
            break
        e = pending.pop(0)
        if e.objects & skipped:  # condition 3
            unused.append(e)
            continue
        i_n = objects_update(i_c, e.objects, e.duration)
        later = objects_future(i_n, d)
        if later:  # condition 4
            skipped |= later
            unused.append(e)
            continue
        i_c = i_n
        rule = rules(e.function.rule)
        res = apply_transformation(s_c, m_c, rule, e.m_r, s_0, m_0, e.n_x)
        if not res.ok:  # condition 5
            err = ModelError(
                d,
                e.position,
                e.function.label,
                e.function.rule,
                res.c1,
                res.c2,
                s_0 if not res.c1 else s_c,
                m_0 if not res.c1 else m_c,
                e.m_r,
            )
            return Phase3Result(unused + pending, s_c, m_c, i_c, err)  # fmt: skip
        s_c, m_c = res.state, res.ui_map
    return Phase3Result(unused, s_c, m_c, i_c)


# ----------------------------------------------------------------------------------------
# Phase 1


def _pattern_check(p: Any) -> Callable[[Any], bool]:
    if callable(p):
        return p
    pattern = as_pattern(p)
    return lambda s: occurs(pattern, s)


def verify_walk(
    brs: Any,
    tts: TTS,
    walk: Walk,
    *,
    forbidden: Sequence[Any] = (),
    max_time: int | None = None,
    stop_at_violation: bool = False,
) -> Verification:
    """Phase 1 (Scheme 4, Tables 12-13): verify the model on ``walk`` and build ``S_r``.

    Args:
        brs: the reactive system (its rules).
        tts: the tracking transition system ``walk`` lives in.
        walk: the behaviour policy.
        forbidden: patterns (bigraphs) or predicates on states; a scenario state at some time
            ``d`` in which one occurs violates the requirement (Sec. 3.3.2).
        max_time: ``T``, the longest admissible mission time (Sec. 3.3.1).
        stop_at_violation: stop at the first violated requirement.

    Returns:
        The :class:`Verification`; a model error is returned in ``error``, not raised.
    """
    n_o = n_objects(tts)
    checks = [(_pattern_name(p, k), _pattern_check(p)) for k, p in enumerate(forbidden)]

    def rules(name: str) -> Any:
        return rule_of(brs, tts, name)

    w_c = extend_walk(tts, walk)
    extended = list(w_c)
    d = 1
    s = state_of(tts, walk.states[0])
    m_s: UIMap = {v: v for v in range(s.n_nodes)}
    i_s = dict(initial_sat(n_o))
    s_r: list[StateAtTime] = []
    violations: list[Violation] = []
    d_max = sum(e.duration for e in w_c) + len(w_c) + 1
    while True:
        item = StateAtTime(d - 1, s, dict(m_s), tuple(sorted(i_s.items())))
        s_r.append(item)
        violations.extend(_violations(item, checks, max_time))
        if violations and stop_at_violation:
            break
        if not w_c:
            break
        if d > d_max:  # pragma: no cover - every element is applied by its end time
            raise RuntimeError("phase 1 did not terminate")
        res = state_at_time(s, m_s, w_c, i_s, d, n_o, rules)
        if res.error is not None:
            log.info("%s", res.error)
            return Verification(s_r, False, res.error, violations, extended)
        w_c, s, m_s, i_s = res.unused, res.state, res.ui_map, res.sat
        d += 1
    return Verification(s_r, not violations, None, violations, extended)


def _pattern_name(p: Any, k: int) -> str:
    return str(getattr(p, "name", None) or getattr(p, "__name__", None) or f"pattern {k + 1}")


def _violations(item: StateAtTime, checks: list, max_time: int | None) -> list[Violation]:
    out = []
    for name, check in checks:
        if check(item.state):
            out.append(Violation(item.d, "forbidden", f"{name} occurs at time {item.d}"))
    if max_time is not None and sat_time(item.sat) > max_time:
        out.append(Violation(item.d, "max-time",
                             f"mission time {sat_time(item.sat)} exceeds {max_time}"))  # fmt: skip
    return out


__all__ = [
    "ModelError",
    "Phase3Result",
    "Phase4Result",
    "RequirementError",
    "StateAtTime",
    "Sync",
    "Verification",
    "Violation",
    "WalkElement",
    "apply_transformation",
    "extend_walk",
    "is_update_possible",
    "state_at_time",
    "update",
    "verify_walk",
]

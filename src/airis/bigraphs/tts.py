"""Tracking reaction rules and Tracking Transition Systems (paper 13: Cybulski & Zieliński
2021, Sec. 2.2).

A tracking reaction rule is ``(B_redex : m -> O, B_reactum : m' -> O, eta, tau)``; here
:class:`TrackingRule` holds ``instantiation`` (the paper's ``eta : m' -> m``, reactum site ->
redex site), ``eta`` (the paper's ``tau : V_reactum -> V_redex``, the tracking / residue map
of nodes: reactum node -> redex node; untracked reactum nodes are new) and ``duration``
(``Delta T``, Table 20). A TTS is ``(Agt, Red, Lab, Apl, Par, Res, Tra)``: :func:`explore`
builds it breadth-first from the initial state of a :class:`BRS`, de-duplicating states by
:func:`~airis.bigraphs.bigraph.canonical_key` (states reached again are mapped onto the
stored representative by the canonical isomorphism, so Par and Res always refer to the
stored states' supports).

Stable API contract (used by the mission-planning layer)
---------------------------------------------------------
* ``TTS.states``: list of :class:`~airis.bigraphs.bigraph.Bigraph`, index = state id,
  state 0 = the initial state (kept with the support of the model file).
* ``TTS.transitions``: list of :class:`Transition`, with ``src: int``, ``dst: int``,
  ``rule: str``, ``label: str`` (``"f1"``, ``"f2"``, ... in list order: ERRATA 13, labels
  name transition functions, not rules), ``duration: int``, ``agents: tuple[int, ...]``
  and ``objects: tuple[int, ...]`` (1-based mission object ids, see below; ``objects`` =
  the agents plus the passive objects whose time changes: matched by the redex or carried
  inside a participating agent), ``participation: tuple[int, ...]`` (Par: redex node ->
  ``src`` node), ``residue: dict[int, int]`` (Res: ``dst`` node -> ``src`` node),
  ``object_map: dict[int, int]`` (object id in ``src`` -> object id in ``dst``) and
  ``match`` (the :class:`~airis.bigraphs.matching.Match`).
* Mission objects are the nodes whose control category is ``agent`` or ``passive``.
  Their ids are positional, as in the paper's SAT configurations and transition functions
  (Table 4): in every state, object id ``k`` is the ``k``-th mission-object node in node
  order. In state 0 these are the ids of the model; along a walk, compose ``object_map``
  (or call :func:`objects_along`) to follow the same physical object.
* ``TTS.objects: dict[int, str]`` (object id in state 0 -> control name),
  ``TTS.categories: dict[int, str]`` (id -> ``"agent"`` / ``"passive"``),
  ``TTS.agents: tuple[int, ...]`` (the ids that are agents), ``TTS.truncated: bool``.

Transitions that differ only by a redex automorphism (same rule, same matched state nodes,
same target) are listed once (Table 3 lists ``<s0, r2>`` once); different participants give
different transitions (``f1``, ``f2`` in Table 3). Priority classes follow BigraphER: the
rules of a class apply to a state only when no rule of an earlier class does.
"""

from __future__ import annotations

import json
import time
from collections import deque
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from airis.bigraphs.bigraph import Bigraph, Control, canonical_form, format_big
from airis.bigraphs.matching import Match, Pattern, check_redex, rewrite
from airis.errors import InputError

MISSION_CATEGORIES = ("agent", "passive")


# -- rules -------------------------------------------------------------------------------
def default_tracking(redex: Bigraph, reactum: Bigraph) -> tuple[tuple[int, int], ...]:
    """Tracking used when a rule gives none: the ``k``-th reactum node of each control is the
    residue of the ``k``-th redex node of that control (nodes in index order)."""
    pool: dict[str, list[int]] = {}
    for u in range(redex.n_nodes):
        pool.setdefault(redex.controls[u].name, []).append(u)
    taken: dict[str, int] = {}
    out = []
    for w in range(reactum.n_nodes):
        name = reactum.controls[w].name
        k = taken.get(name, 0)
        if k < len(pool.get(name, ())):
            out.append((w, pool[name][k]))
            taken[name] = k + 1
    return tuple(out)


def interface_problem(redex: Bigraph, reactum: Bigraph) -> str | None:
    """Why redex and reactum cannot form a rule (faces, matchability), or ``None``."""
    why = check_redex(redex)
    if why is not None:
        return why
    if reactum.inner_names:
        return "a reactum with inner names is not supported"
    if redex.n_roots != reactum.n_roots:
        return f"redex has {redex.n_roots} roots but reactum has {reactum.n_roots}"
    if set(redex.outer_names) != set(reactum.outer_names):
        return (
            f"redex outer names {sorted(redex.outer_names)} differ from reactum outer names "
            f"{sorted(reactum.outer_names)}"
        )
    points = redex.link_points
    for y in reactum.outer_names:
        if points[y] == 0 and reactum.link_points[y] > 0:
            return f"outer name {y} is idle in the redex but used in the reactum"
    return None


def instantiation_problem(redex: Bigraph, reactum: Bigraph, inst: Sequence[int]) -> str | None:
    """Why ``inst`` is not an instantiation map ``m' -> m``, or ``None``."""
    if len(inst) != reactum.n_sites:
        return f"instantiation map has {len(inst)} entries, the reactum has {reactum.n_sites} sites"
    for j, i in enumerate(inst):
        if not 0 <= i < redex.n_sites:
            return f"instantiation map sends reactum site {j} to {i}, not a redex site"
    return None


def tracking_problem(
    redex: Bigraph, reactum: Bigraph, eta: Sequence[tuple[int, int]]
) -> tuple[int, str] | None:
    """Why ``eta`` (reactum node -> redex node) is not a tracking map of the rule.

    Returns:
        ``None`` or ``(k, message)`` with ``k`` the index of the offending pair.
    """
    seen_w: set[int] = set()
    seen_u: dict[int, int] = {}
    for k, (w, u) in enumerate(eta):
        if not 0 <= w < reactum.n_nodes:
            return k, f"reactum node {w} out of range (reactum has {reactum.n_nodes} nodes)"
        if not 0 <= u < redex.n_nodes:
            return k, f"redex node {u} out of range (redex has {redex.n_nodes} nodes)"
        if w in seen_w:
            return k, f"reactum node {w} is tracked twice"
        if u in seen_u:
            return k, f"redex node {u} is the residue of reactum nodes {seen_u[u]} and {w}"
        a, b = reactum.controls[w].name, redex.controls[u].name
        if a != b:
            return k, f"maps reactum node {w} ({a}) to redex node {u} ({b}): controls differ"
        seen_w.add(w)
        seen_u[u] = w
    return None


@dataclass(frozen=True)
class TrackingRule:
    """A tracking reaction rule (paper 13 Sec. 2.2).

    Args:
        name: rule name.
        redex: pattern ``m -> O``.
        reactum: replacement ``m' -> O``.
        eta: tracking map as ``(reactum node, redex node)`` pairs (paper's ``tau``);
            ``None``: :func:`default_tracking`.
        duration: ``Delta T`` in time units (Table 20), ``>= 0``.
        instantiation: reactum site ``j`` -> redex site (paper's ``eta``); ``None``: identity.

    Raises:
        ValueError: inconsistent rule (use the parser for located user errors).
    """

    name: str
    redex: Bigraph
    reactum: Bigraph
    eta: tuple[tuple[int, int], ...] | None = None
    duration: int = 1
    instantiation: tuple[int, ...] | None = None

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        if self.eta is None:
            set_(self, "eta", default_tracking(self.redex, self.reactum))
        elif isinstance(self.eta, Mapping):
            set_(self, "eta", tuple(sorted(self.eta.items())))
        else:
            set_(self, "eta", tuple(tuple(p) for p in self.eta))
        if self.instantiation is None:
            set_(self, "instantiation", tuple(range(self.reactum.n_sites)))
        else:
            set_(self, "instantiation", tuple(self.instantiation))
        if self.duration < 0:
            raise ValueError(f"rule {self.name}: duration must be >= 0")
        why = interface_problem(self.redex, self.reactum)
        why = why or instantiation_problem(self.redex, self.reactum, self.instantiation)
        bad = tracking_problem(self.redex, self.reactum, self.eta)
        if why is None and bad is not None:
            why = bad[1]
        if why is not None:
            raise ValueError(f"rule {self.name}: {why}")

    @property
    def tracking(self) -> dict[int, int]:
        """The tracking map as a dict (reactum node -> redex node)."""
        return dict(self.eta)


@dataclass(frozen=True)
class BRS:
    """A tracking bigraphical reactive system as loaded from a ``.big`` file.

    Attributes:
        controls: the signature by name.
        bigraphs: the ``big`` definitions by name.
        rules: the ``react`` rules by name.
        init: name of the initial state.
        priorities: the priority classes (rule names), highest first.
        preds: predicate names of the ``begin brs`` block.
        path: the source file, if any.
    """

    controls: dict[str, Control]
    bigraphs: dict[str, Bigraph]
    rules: dict[str, TrackingRule]
    init: str
    priorities: tuple[tuple[str, ...], ...]
    preds: tuple[str, ...] = ()
    path: Path | None = None

    @property
    def initial(self) -> Bigraph:
        return self.bigraphs[self.init]


# -- transition system ------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class Transition:
    """One element of Tra (see the module docstring for the fields)."""

    src: int
    dst: int
    rule: str
    label: str
    agents: tuple[int, ...]
    objects: tuple[int, ...]
    duration: int
    participation: tuple[int, ...]
    residue: dict[int, int]
    object_map: dict[int, int]
    match: Match | None = None


@dataclass
class TTS:
    """A Tracking Transition System (see the module docstring for the contract)."""

    states: list[Bigraph]
    transitions: list[Transition]
    rules: dict[str, TrackingRule]
    objects: dict[int, str]
    categories: dict[int, str]
    agents: tuple[int, ...]
    truncated: bool = False
    keys: list[str] = field(default_factory=list, repr=False)
    seconds: float = 0.0

    def out(self, state: int) -> list[Transition]:
        """Transitions leaving ``state``."""
        return [t for t in self.transitions if t.src == state]

    def mission_nodes(self, state: int) -> tuple[int, ...]:
        """Nodes of the mission objects of ``state``: object id ``k`` is entry ``k - 1``."""
        return mission_nodes(self.states[state])


def mission_nodes(b: Bigraph) -> tuple[int, ...]:
    """Nodes whose control category is agent or passive, in node order."""
    return tuple(i for i, c in enumerate(b.controls) if c.category in MISSION_CATEGORIES)


def objects_along(tts: TTS, walk: Sequence[int]) -> list[dict[str, tuple[int, ...]]]:
    """The model's object ids (state-0 ids) taking part in each transition of a walk.

    Args:
        walk: transition indices into ``tts.transitions``, starting in state 0.

    Returns:
        one dict per step with ``"agents"`` and ``"objects"`` as state-0 object ids.
    """
    ids = {k: k for k in tts.objects}  # current positional id -> state-0 id
    out = []
    state = 0
    for t_index in walk:
        t = tts.transitions[t_index]
        if t.src != state:
            raise InputError(f"walk step {t.label} leaves state {t.src}, not state {state}")
        out.append(
            {
                "agents": tuple(ids[a] for a in t.agents),
                "objects": tuple(ids[o] for o in t.objects),
            }
        )
        ids = {t.object_map[a]: ids[a] for a in ids}
        state = t.dst
    return out


def _drop_caches(b: Bigraph) -> None:
    for name in ("children", "root_children", "link_points", "by_control"):
        b.__dict__.pop(name, None)


def explore(
    brs: BRS,
    max_states: int = 100_000,
    max_steps: int | None = None,
    keep_matches: bool = True,
) -> TTS:
    """Build the TTS of ``brs`` breadth-first from its initial state.

    Args:
        brs: the reactive system.
        max_states: stop adding states beyond this many (``truncated`` is then set).
        max_steps: do not expand states farther than this many transitions from state 0.
        keep_matches: store each transition's :class:`Match` (memory).

    Raises:
        InputError: a rule creates, deletes or loses track of mission objects (the paper's
            assumption 1 of Sec. 2.3: their number is constant).
    """
    t0 = time.perf_counter()
    rules = brs.rules
    patterns = {name: Pattern(rule.redex) for name, rule in rules.items()}
    init = brs.initial
    key0, order0 = canonical_form(init)
    states = [init]
    keys = [key0]
    orders = [order0]
    index = {key0: 0}
    depth = [0]
    mission = [mission_nodes(init)]
    transitions: list[Transition] = []
    truncated = False
    queue = deque([0])
    while queue:
        s = queue.popleft()
        if max_steps is not None and depth[s] >= max_steps:
            truncated = True
            continue
        state = states[s]
        src_obj = {v: k + 1 for k, v in enumerate(mission[s])}
        for klass in brs.priorities:
            fired = False
            for rule_name in klass:
                rule = rules[rule_name]
                seen: set = set()
                for m in patterns[rule_name].iter_matches(state):
                    new, residue = rewrite(state, rule, m)
                    key, order = canonical_form(new)
                    dst = index.get(key)
                    if dst is None:
                        if len(states) >= max_states:
                            truncated = True
                            continue
                        dst = len(states)
                        index[key] = dst
                        states.append(new)
                        keys.append(key)
                        orders.append(order)
                        depth.append(depth[s] + 1)
                        mission.append(mission_nodes(new))
                        queue.append(dst)
                        rep_res = residue
                    else:
                        rep_order = orders[dst]
                        rep_res = {}
                        for k, q in enumerate(rep_order):
                            w = order[k]
                            if w in residue:
                                rep_res[q] = residue[w]
                    sig = (m.image, dst)
                    if sig in seen:
                        continue
                    seen.add(sig)
                    fired = True
                    transitions.append(
                        _transition(
                            s,
                            dst,
                            rule,
                            len(transitions) + 1,
                            state,
                            m,
                            rep_res,
                            src_obj,
                            mission[dst],
                            keep_matches,
                        )
                    )
            if fired:
                break
        _drop_caches(state)
    objects = {k + 1: init.controls[v].name for k, v in enumerate(mission[0])}
    cats = {k + 1: str(init.controls[v].category) for k, v in enumerate(mission[0])}
    agents = tuple(k for k, c in cats.items() if c == "agent")
    return TTS(
        states,
        transitions,
        dict(rules),
        objects,
        cats,
        agents,
        truncated,
        keys,
        time.perf_counter() - t0,
    )


def _transition(src, dst, rule, number, state, m, residue, src_obj, dst_mission, keep):
    controls = state.controls
    agents = sorted(src_obj[v] for v in m.nodes if controls[v].category == "agent")
    objs = {src_obj[v] for v in m.nodes if v in src_obj}
    for v in m.nodes:
        if controls[v].category == "agent":
            objs.update(src_obj[w] for w in state.descendants(v) if w in src_obj)
    object_map: dict[int, int] = {}
    for k, q in enumerate(dst_mission):
        v = residue.get(q)
        if v is None or v not in src_obj:
            raise InputError(
                f"rule {rule.name}: object {controls[v].name if v is not None else '?'} of the "
                "target state is not the residue of a mission object (mission objects must be "
                "tracked and their number constant)"
            )
        object_map[src_obj[v]] = k + 1
    if len(object_map) != len(src_obj):
        raise InputError(f"rule {rule.name} deletes a mission object (their number is constant)")
    return Transition(
        src,
        dst,
        rule.name,
        f"f{number}",
        tuple(agents),
        tuple(sorted(objs)),
        rule.duration,
        m.nodes,
        residue,
        object_map,
        m if keep else None,
    )


# -- exports ----------------------------------------------------------------------------------
def bigraph_to_dict(b: Bigraph) -> dict:
    """A JSON-ready description of ``b`` (controls by name)."""
    return {
        "controls": [c.name for c in b.controls],
        "parents": list(b.parents),
        "ports": [list(p) for p in b.ports],
        "n_roots": b.n_roots,
        "site_parents": list(b.site_parents),
        "outer_names": list(b.outer_names),
        "inner_names": [list(p) for p in b.inner_names],
        "edges": list(b.edges),
        "big": format_big(b),
    }


def bigraph_from_dict(data: Mapping, controls: Mapping[str, Control]) -> Bigraph:
    """Inverse of :func:`bigraph_to_dict`."""
    return Bigraph(
        tuple(controls[c] for c in data["controls"]),
        tuple(data["parents"]),
        tuple(tuple(p) for p in data["ports"]),
        data["n_roots"],
        tuple(data["site_parents"]),
        tuple(data["outer_names"]),
        tuple(tuple(p) for p in data["inner_names"]),
        tuple(data["edges"]),
    )


def to_json(tts: TTS) -> str:
    """The TTS as JSON: controls, states, transitions (Par, Res, object maps), objects."""
    controls: dict[str, Control] = {}
    for b in tts.states:
        for c in b.controls:
            controls[c.name] = c
    data = {
        "controls": {
            n: {"arity": c.arity, "atomic": c.atomic, "active": c.active, "category": c.category}
            for n, c in sorted(controls.items())
        },
        "states": [bigraph_to_dict(b) for b in tts.states],
        "transitions": [
            {
                "src": t.src,
                "dst": t.dst,
                "rule": t.rule,
                "label": t.label,
                "agents": list(t.agents),
                "objects": list(t.objects),
                "duration": t.duration,
                "participation": list(t.participation),
                "residue": sorted([q, v] for q, v in t.residue.items()),
                "object_map": sorted([a, b] for a, b in t.object_map.items()),
            }
            for t in tts.transitions
        ],
        "objects": {str(k): v for k, v in tts.objects.items()},
        "categories": {str(k): v for k, v in tts.categories.items()},
        "agents": list(tts.agents),
        "rules": {n: {"duration": r.duration} for n, r in tts.rules.items()},
        "truncated": tts.truncated,
    }
    return json.dumps(data, indent=1)


def from_json(text: str) -> TTS:
    """Read back :func:`to_json` output (rules are not restored: ``TTS.rules`` is empty)."""
    data = json.loads(text)
    controls = {n: Control(n, **spec) for n, spec in data["controls"].items()}
    states = [bigraph_from_dict(s, controls) for s in data["states"]]
    transitions = [
        Transition(
            t["src"],
            t["dst"],
            t["rule"],
            t["label"],
            tuple(t["agents"]),
            tuple(t["objects"]),
            t["duration"],
            tuple(t["participation"]),
            {q: v for q, v in t["residue"]},
            {a: b for a, b in t["object_map"]},
        )
        for t in data["transitions"]
    ]
    return TTS(
        states,
        transitions,
        {},
        {int(k): v for k, v in data["objects"].items()},
        {int(k): v for k, v in data["categories"].items()},
        tuple(data["agents"]),
        data["truncated"],
    )


def to_dot(tts: TTS, terms: bool = True) -> str:
    """The TTS as a Graphviz digraph: states ``s<i>`` (tooltip: the BigraphER term), edges
    labelled ``f<k>: rule (agents)``."""

    def q(text: str) -> str:
        return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'

    lines = ["digraph tts {", "  rankdir=LR;", "  node [shape=circle];"]
    for i, b in enumerate(tts.states):
        attrs = f"label={q(f's{i}')}"
        if terms:
            attrs += f", tooltip={q(format_big(b))}"
        lines.append(f"  s{i} [{attrs}];")
    for t in tts.transitions:
        agents = ",".join(map(str, t.agents))
        lines.append(f"  s{t.src} -> s{t.dst} [label={q(f'{t.label}: {t.rule} ({agents})')}];")
    lines.append("}")
    return "\n".join(lines) + "\n"

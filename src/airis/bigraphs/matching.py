"""Occurrences of a redex in a state and tracking rewriting (paper 13, Sec. 2.2: reaction
rules ``(B_redex : m -> O, B_reactum : m' -> O, eta, tau)``; Sec. 2.5.1 Phase 4 applies one).

An occurrence of a redex ``R : m -> <n, Y>`` in a ground state ``S`` is a decomposition
``S = C o (R (x) id) o d``. It is found as an injective node embedding ``phi`` with:

* place graph: each redex node keeps its control and its parent (``phi`` of the redex
  parent, or, for children of redex root ``r``, one common state place ``root_places[r]``);
  a redex node without sites has exactly the children of its image, one with sites at least;
  the remaining children are the parameters ``d`` of its sites (every split among several
  sites is an occurrence of its own);
* activity: the context holding each redex root (that place and all its ancestors) has only
  active controls -- no reaction inside a passive node;
* context: a root place is neither matched nor below a matched node;
* link graph: a redex outer name ``y`` maps to the state link of its points (any link, two
  names may share one); a redex edge maps injectively to a state edge whose points are all
  images of the redex edge's points.

Restrictions (checked by :func:`check_redex`): redexes have no inner names, no site
directly under a root, and no empty root. Sites are parameters (subtrees); when the
reactum uses a parameter twice the copy's nodes track back to the originals.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Protocol

from airis.bigraphs.bigraph import Bigraph


class RewriteRule(Protocol):
    """What :func:`rewrite` needs of a rule (a :class:`~airis.bigraphs.tts.TrackingRule`)."""

    @property
    def reactum(self) -> Bigraph: ...

    @property
    def eta(self) -> tuple[tuple[int, int], ...] | None: ...

    @property
    def instantiation(self) -> tuple[int, ...] | None: ...


@dataclass(frozen=True)
class Match:
    """One occurrence of a redex in a state.

    Attributes:
        nodes: ``nodes[u]`` is the state node of redex node ``u`` (paper's Par, inverted).
        root_places: state place of each redex root (``>= 0`` node, ``< 0`` state root).
        links: ``(redex outer name, state link)`` pairs.
        edges: ``(redex edge, state edge)`` pairs.
        parameters: per redex site, the state nodes that are the roots of its parameter.
    """

    nodes: tuple[int, ...]
    root_places: tuple[int, ...]
    links: tuple[tuple[str, str], ...]
    edges: tuple[tuple[str, str], ...]
    parameters: tuple[tuple[int, ...], ...]

    @property
    def image(self) -> frozenset[int]:
        return frozenset(self.nodes)


def check_redex(redex: Bigraph) -> str | None:
    """Why ``redex`` cannot be matched by :func:`matches`, or ``None`` when it can."""
    if redex.inner_names:
        return "a redex with inner names is not supported"
    for p in redex.site_parents:
        if p < 0:
            return "a site directly under a redex root is not supported"
    for r in range(redex.n_roots):
        if not redex.root_children[r]:
            return f"redex root {r} holds no node"
    return None


class Pattern:
    """A redex compiled for matching: build it once, search many states with it.

    Example:
        >>> from airis.bigraphs.parser import load_brs, model_path
        >>> brs = load_brs(model_path("intro"))
        >>> pattern = Pattern(brs.rules["r1"].redex)
        >>> len(list(pattern.iter_matches(brs.initial))), pattern.occurs(brs.bigraphs["s2"])
        (2, False)

    Raises:
        ValueError: ``redex`` cannot be matched (:func:`check_redex` says why).
    """

    def __init__(self, redex: Bigraph):
        why = check_redex(redex)
        if why is not None:
            raise ValueError(why)
        self.redex = redex
        order: list[int] = []
        stack = [
            v for r in reversed(range(redex.n_roots)) for v in reversed(redex.root_children[r])
        ]
        while stack:
            v = stack.pop()
            order.append(v)
            stack.extend(reversed(redex.children[v]))
        self.order = order
        self.sites_under: dict[int, list[int]] = {}
        for j, p in enumerate(redex.site_parents):
            self.sites_under.setdefault(p, []).append(j)
        outer = set(redex.outer_names)
        self.port_kind = [tuple(x in outer for x in ps) for ps in redex.ports]
        self.points = redex.link_points

    def iter_matches(self, state: Bigraph) -> Iterator[Match]:
        """The occurrences of the redex in the ground ``state``, lazily (see :func:`matches`)."""
        return _iter_matches(self, state)

    def occurs(self, state: Bigraph) -> bool:
        """The redex occurs in ``state`` (stops at the first occurrence)."""
        return next(self.iter_matches(state), None) is not None


def as_pattern(b: Bigraph) -> Bigraph:
    """``b`` with the sites directly under its roots removed, for occurrence tests.

    A redex root already admits any further context beside its nodes, so a root-level site
    (``AT3.(O | id) | id``) adds nothing to "the pattern occurs", and the matcher rejects it.
    """
    if not any(p < 0 for p in b.site_parents):
        return b
    return Bigraph(b.controls, b.parents, b.ports, b.n_roots,
                   tuple(p for p in b.site_parents if p >= 0), b.outer_names, b.inner_names,
                   b.edges)  # fmt: skip


def _active_ok(state: Bigraph) -> list[bool]:
    """``ok[v]``: node ``v`` and all its ancestors are active."""
    n = state.n_nodes
    ok: list[bool | None] = [None] * n
    for v in range(n):
        path = []
        u = v
        while u >= 0 and ok[u] is None:
            path.append(u)
            u = state.parents[u]
        val = True if u < 0 else ok[u]
        for w in reversed(path):
            val = bool(val and state.controls[w].active)
            ok[w] = val
    return ok  # type: ignore[return-value]


def matches(redex: Bigraph, state: Bigraph) -> list[Match]:
    """All occurrences of ``redex`` in the ground ``state`` (see the module docstring).

    Occurrences that differ by an automorphism of the redex are all listed.
    """
    return list(Pattern(redex).iter_matches(state))


def _iter_matches(pat: Pattern, state: Bigraph) -> Iterator[Match]:
    redex = pat.redex
    order = pat.order
    nr = redex.n_nodes
    phi = [-1] * nr
    used: set[int] = set()
    root_place: list[int | None] = [None] * redex.n_roots
    sigma: dict[str, str] = {}
    tau: dict[str, str] = {}
    tau_used: set[str] = set()
    s_children = state.children
    s_parents = state.parents
    s_ports = state.ports
    s_points = state.link_points
    s_edges = set(state.edges)
    active_ok = _active_ok(state)
    r_parents = redex.parents
    r_children = redex.children
    r_ports = redex.ports
    r_names = [c.name for c in redex.controls]
    s_names = [c.name for c in state.controls]
    has_sites = [v in pat.sites_under for v in range(nr)]
    by_control = state.by_control

    def link_ok(u: int, v: int, undo: list) -> bool:
        for k, x in enumerate(r_ports[u]):
            sl = s_ports[v][k]
            if pat.port_kind[u][k]:
                got = sigma.get(x)
                if got is None:
                    sigma[x] = sl
                    undo.append(("s", x))
                elif got != sl:
                    return False
            else:
                got = tau.get(x)
                if got is None:
                    if sl not in s_edges or sl in tau_used or s_points[sl] != pat.points[x]:
                        return False
                    tau[x] = sl
                    tau_used.add(sl)
                    undo.append(("t", x))
                elif got != sl:
                    return False
        return True

    def rollback(undo: list) -> None:
        for kind, x in undo:
            if kind == "s":
                del sigma[x]
            else:
                tau_used.discard(tau.pop(x))

    def finish():
        for q in root_place:
            u = q
            while u is not None and u >= 0:
                if u in used:
                    return
                u = s_parents[u]
        # parameters: leftover children of images of redex nodes with sites
        per_node = []
        for u, sites in pat.sites_under.items():
            rest = [w for w in s_children[phi[u]] if w not in used]
            if len(sites) == 1:
                per_node.append([[(sites[0], tuple(rest))]])
            else:
                options = []
                for assign in itertools.product(range(len(sites)), repeat=len(rest)):
                    parts = [
                        (s, tuple(w for w, a in zip(rest, assign, strict=True) if a == k))
                        for k, s in enumerate(sites)
                    ]
                    options.append(parts)
                per_node.append(options)
        base = (
            tuple(phi),
            tuple(root_place),  # type: ignore[arg-type]
            tuple(sorted(sigma.items())),
            tuple(sorted(tau.items())),
        )
        for combo in itertools.product(*per_node):
            params: list[tuple[int, ...]] = [()] * redex.n_sites
            for parts in combo:
                for s, ws in parts:
                    params[s] = ws
            yield Match(*base, tuple(params))

    def rec(k: int):
        if k == len(order):
            yield from finish()
            return
        u = order[k]
        p = r_parents[u]
        if p >= 0:
            cands = s_children[phi[p]]
            r = None
        else:
            r = -p - 1
            q = root_place[r]
            cands = by_control.get(r_names[u], ()) if q is None else state.place_children(q)
        need = len(r_children[u])
        name = r_names[u]
        for v in cands:
            if v in used or s_names[v] != name:
                continue
            nkids = len(s_children[v])
            if nkids < need or (nkids != need and not has_sites[u]):
                continue
            new_root = False
            if r is not None and root_place[r] is None:
                q = s_parents[v]
                if q >= 0 and not active_ok[q]:
                    continue
                root_place[r] = q
                new_root = True
            undo: list = []
            if link_ok(u, v, undo):
                phi[u] = v
                used.add(v)
                yield from rec(k + 1)
                used.discard(v)
                phi[u] = -1
            rollback(undo)
            if new_root:
                root_place[r] = None

    yield from rec(0)


def rewrite(state: Bigraph, rule: RewriteRule, match: Match) -> tuple[Bigraph, dict[int, int]]:
    """Apply ``rule`` at ``match``: replace the redex image by the reactum.

    Returns:
        ``(new_state, residue)``: ``residue[w]`` is the node of ``state`` that node ``w`` of
        ``new_state`` is a residue of (paper's Res); new nodes are absent. Context nodes
        are ordered by the index of the node they are a residue of (so untouched
        nodes keep their place), new nodes last. Edges are renamed ``e0, e1, ...`` by first
        occurrence; idle edges are dropped.
    """
    reactum = rule.reactum
    image = set(match.nodes)
    param_roots = {w for ws in match.parameters for w in ws}
    in_param: set[int] = set()
    for w in param_roots:
        in_param.add(w)
        in_param.update(state.descendants(w))
    context = [v for v in range(state.n_nodes) if v not in image and v not in in_param]
    new_index = {v: i for i, v in enumerate(context)}
    controls = [state.controls[v] for v in context]
    parents: list[int] = []
    for v in context:
        p = state.parents[v]
        parents.append(new_index[p] if p >= 0 else p)
    ports: list[tuple[str, ...]] = [state.ports[v] for v in context]
    residue: dict[int, int] = {i: v for i, v in enumerate(context)}

    def place(p: int) -> int:
        """New index of a state place of the context."""
        return new_index[p] if p >= 0 else p

    # reactum nodes
    tracking = dict(rule.eta)
    sigma = dict(match.links)
    base = len(controls)
    fresh: dict[str, str] = {}
    for w in range(reactum.n_nodes):
        controls.append(reactum.controls[w])
        ports.append(
            tuple(
                sigma[x] if x in sigma else fresh.setdefault(x, f"\0{x}") for x in reactum.ports[w]
            )
        )
        if w in tracking:
            residue[base + w] = match.nodes[tracking[w]]
    for w in range(reactum.n_nodes):
        p = reactum.parents[w]
        parents.append(base + p if p >= 0 else place(match.root_places[-p - 1]))
    # parameters, instantiated by eta: reactum site j <- redex site inst[j]
    for j, p in enumerate(reactum.site_parents):
        target = base + p if p >= 0 else place(match.root_places[-p - 1])
        roots = match.parameters[rule.instantiation[j]]
        # a parameter used twice is copied; originals and copies track back to the original
        stack = [(w, target) for w in reversed(roots)]
        while stack:
            w, par = stack.pop()
            idx = len(controls)
            controls.append(state.controls[w])
            parents.append(par)
            ports.append(state.ports[w])
            residue[idx] = w
            stack.extend((c, idx) for c in reversed(state.children[w]))
    # order: residues by their old index (object positions stay put), then new nodes
    n_old = state.n_nodes
    perm = sorted(range(len(controls)), key=lambda i: (residue.get(i, n_old), i))
    pos = [0] * len(perm)
    for k, i in enumerate(perm):
        pos[i] = k
    # normalise edge names by first occurrence; idle edges disappear
    outer = set(state.outer_names)
    names: dict[str, str] = {}
    new_ports = []
    for i in perm:
        new_ports.append(
            tuple(x if x in outer else names.setdefault(x, f"e{len(names)}") for x in ports[i])
        )
    residue = {pos[i]: v for i, v in residue.items()}
    new_state = Bigraph._make(
        tuple(controls[i] for i in perm),
        tuple(pos[parents[i]] if parents[i] >= 0 else parents[i] for i in perm),
        tuple(new_ports),
        state.n_roots,
        (),
        state.outer_names,
        (),
        tuple(sorted(names.values())),
    )
    return new_state, residue

"""Concrete bigraphs (paper 13: Cybulski & Zieliński 2021, Sec. 2.2, after Milner 2009).

A bigraph ``B = (V_B, E_B, ctrl_B, G^P_B, G^L_B) : <m, X> -> <n, Y>`` is a place graph (a
forest of nodes under ``n`` roots, with ``m`` sites as holes) and a link graph (every port of
a node and every inner name ``x in X`` is linked to an edge of ``E_B`` or an outer name
``y in Y``). Here:

* the node support ``V_B`` is ``0 .. n_nodes - 1`` (node *i* is ``controls[i]``); tracking
  maps (participation, residue) refer to these indices;
* ``parents[i]`` is the place of node *i*: ``p >= 0`` a node, ``p < 0`` the root ``-p - 1``;
  ``site_parents[j]`` likewise for site *j*;
* ``ports[i][k]`` names the link of port *k* of node *i*: an outer name or an edge name;
  ``inner_names`` maps each inner name to its link;
* controls are identified by name within one signature.

``==`` compares concrete bigraphs (same support). Abstract equality (equality up to the
support, i.e. isomorphism) is ``canonical_key(a) == canonical_key(b)``: the key is the least
complete encoding over an exact individualisation-refinement search (colour refinement of
nodes and edges, branching on every non-singleton cell; sibling subtrees without ports or
sites are handled in closed form by sorted recursive codes, since equal codes are automorphic
there). Operations: :func:`compose` (``F o G``), :func:`tensor` (``F (x) G``, disjoint
names), :func:`parallel` (BigraphER's ``||``, shared outer names), :func:`merge` (``|``),
:func:`nest` (``F.G``) and :func:`close` (``/x``).
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Literal

Category = Literal["environment", "passive", "agent"]
CATEGORIES: tuple[str, ...] = ("environment", "passive", "agent")


@dataclass(frozen=True)
class Control:
    """A node type of the signature.

    Args:
        name: the control's name.
        arity: number of ports of a node with this control.
        atomic: atomic nodes hold no children.
        active: reactions may happen inside active nodes only.
        category: paper 13 Sec. 2.1 task element category (``None``: not categorised, treated
            as environment).
    """

    name: str
    arity: int = 0
    atomic: bool = False
    active: bool = True
    category: Category | None = None

    def __post_init__(self) -> None:
        if not self.name:
            raise ValueError("control name must be non-empty")
        if self.arity < 0:
            raise ValueError(f"control {self.name}: arity must be >= 0, got {self.arity}")
        if self.category is not None and self.category not in CATEGORIES:
            raise ValueError(f"control {self.name}: category must be one of {CATEGORIES}")


def _root(r: int) -> int:
    return -r - 1


@dataclass(frozen=True)
class Bigraph:
    """A concrete bigraph ``<m, X> -> <n, Y>`` (see the module docstring for the encoding).

    Args:
        controls: control of each node.
        parents: place of each node (``>= 0`` node index, ``< 0`` root ``-p - 1``).
        ports: link name of each port of each node.
        n_roots: number of roots ``n``.
        site_parents: place of each site (``m = len(site_parents)``).
        outer_names: outer names ``Y``.
        inner_names: ``(x, link)`` pairs, one per inner name ``x``.
        edges: edge names ``E_B`` (disjoint from the outer names).
    """

    controls: tuple[Control, ...] = ()
    parents: tuple[int, ...] = ()
    ports: tuple[tuple[str, ...], ...] = ()
    n_roots: int = 1
    site_parents: tuple[int, ...] = ()
    outer_names: tuple[str, ...] = ()
    inner_names: tuple[tuple[str, str], ...] = ()
    edges: tuple[str, ...] = field(default=())

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "controls", tuple(self.controls))
        set_(self, "parents", tuple(int(p) for p in self.parents))
        set_(self, "ports", tuple(tuple(p) for p in self.ports))
        set_(self, "site_parents", tuple(int(p) for p in self.site_parents))
        set_(self, "outer_names", tuple(sorted(set(self.outer_names))))
        set_(self, "inner_names", tuple(sorted(dict(self.inner_names).items())))
        set_(self, "edges", tuple(sorted(set(self.edges))))
        self._validate()

    @classmethod
    def _make(cls, controls, parents, ports, n_roots, site_parents, outer, inner, edges):
        """Trusted constructor for already normalised, valid data (no checks)."""
        b = object.__new__(cls)
        set_ = object.__setattr__
        set_(b, "controls", controls)
        set_(b, "parents", parents)
        set_(b, "ports", ports)
        set_(b, "n_roots", n_roots)
        set_(b, "site_parents", site_parents)
        set_(b, "outer_names", outer)
        set_(b, "inner_names", inner)
        set_(b, "edges", edges)
        return b

    def _validate(self) -> None:
        n = len(self.controls)
        if self.n_roots < 0:
            raise ValueError("n_roots must be >= 0")
        if len(self.parents) != n or len(self.ports) != n:
            raise ValueError("controls, parents and ports must have one entry per node")
        if set(self.outer_names) & set(self.edges):
            raise ValueError("outer names and edge names must be disjoint")
        links = set(self.outer_names) | set(self.edges)
        for i, (c, p, ps) in enumerate(zip(self.controls, self.parents, self.ports, strict=True)):
            if not isinstance(c, Control):
                raise ValueError(f"node {i}: control must be a Control")
            if not (-self.n_roots <= p < n) or p == i:
                raise ValueError(f"node {i}: parent {p} out of range")
            if p >= 0 and self.controls[p].atomic:
                raise ValueError(f"node {i}: parent {p} has atomic control {self.controls[p].name}")
            if len(ps) != c.arity:
                raise ValueError(f"node {i}: control {c.name} has arity {c.arity}, got {len(ps)}")
            for link in ps:
                if link not in links:
                    raise ValueError(f"node {i}: link {link!r} is neither outer name nor edge")
        for j, p in enumerate(self.site_parents):
            if not (-self.n_roots <= p < n):
                raise ValueError(f"site {j}: parent {p} out of range")
            if p >= 0 and self.controls[p].atomic:
                raise ValueError(f"site {j}: parent {p} has atomic control")
        for x, link in self.inner_names:
            if link not in links:
                raise ValueError(f"inner name {x!r}: link {link!r} is neither outer name nor edge")
        # acyclic place graph: every node reaches a root
        for i in range(n):
            seen = 0
            p = self.parents[i]
            while p >= 0:
                seen += 1
                if seen > n:
                    raise ValueError(f"node {i}: the place graph has a cycle")
                p = self.parents[p]

    # -- derived structure ------------------------------------------------------------------
    @property
    def n_nodes(self) -> int:
        return len(self.controls)

    @property
    def n_sites(self) -> int:
        return len(self.site_parents)

    @cached_property
    def children(self) -> tuple[tuple[int, ...], ...]:
        """Node children of each node, in index order."""
        out: list[list[int]] = [[] for _ in self.controls]
        for i, p in enumerate(self.parents):
            if p >= 0:
                out[p].append(i)
        return tuple(tuple(c) for c in out)

    @cached_property
    def root_children(self) -> tuple[tuple[int, ...], ...]:
        """Node children of each root, in index order."""
        out: list[list[int]] = [[] for _ in range(self.n_roots)]
        for i, p in enumerate(self.parents):
            if p < 0:
                out[-p - 1].append(i)
        return tuple(tuple(c) for c in out)

    def place_children(self, place: int) -> tuple[int, ...]:
        """Node children of a place (``>= 0`` node, ``< 0`` root)."""
        return self.children[place] if place >= 0 else self.root_children[-place - 1]

    @cached_property
    def link_points(self) -> dict[str, int]:
        """Number of points (ports and inner names) on each link."""
        count = dict.fromkeys(self.outer_names, 0)
        count.update(dict.fromkeys(self.edges, 0))
        for ps in self.ports:
            for link in ps:
                count[link] += 1
        for _, link in self.inner_names:
            count[link] += 1
        return count

    @cached_property
    def by_control(self) -> dict[str, tuple[int, ...]]:
        """Node indices of each control name."""
        out: dict[str, list[int]] = {}
        for i, c in enumerate(self.controls):
            out.setdefault(c.name, []).append(i)
        return {k: tuple(v) for k, v in out.items()}

    @property
    def is_ground(self) -> bool:
        """True when the inner face is empty (no sites, no inner names)."""
        return not self.site_parents and not self.inner_names

    def descendants(self, node: int) -> list[int]:
        """All nodes strictly below ``node``."""
        out: list[int] = []
        stack = list(self.children[node])
        while stack:
            v = stack.pop()
            out.append(v)
            stack.extend(self.children[v])
        return out

    def __or__(self, other: Bigraph) -> Bigraph:
        return merge(self, other)

    def __str__(self) -> str:
        return format_big(self)


# -- elementary bigraphs ----------------------------------------------------------------------
def empty() -> Bigraph:
    """The empty bigraph ``epsilon : 0 -> 0``."""
    return Bigraph(n_roots=0)


def barren() -> Bigraph:
    """The barren root ``1 : 0 -> 1`` (BigraphER's ``1``)."""
    return Bigraph(n_roots=1)


def site() -> Bigraph:
    """The identity place ``id : 1 -> 1`` (BigraphER's ``id``)."""
    return Bigraph(n_roots=1, site_parents=(-1,))


def ion(control: Control, names: Sequence[str] = ()) -> Bigraph:
    """One node with one site inside it, ports linked to outer names ``names``."""
    if control.atomic:
        raise ValueError(f"atomic control {control.name} cannot be an ion")
    return Bigraph((control,), (-1,), (tuple(names),), 1, (0,), tuple(names))


def atom(control: Control, names: Sequence[str] = ()) -> Bigraph:
    """One node without children, ports linked to outer names ``names``."""
    return Bigraph((control,), (-1,), (tuple(names),), 1, (), tuple(names))


def names_identity(names: Iterable[str]) -> Bigraph:
    """The link identity ``id_X : X -> X`` (no places)."""
    xs = tuple(sorted(set(names)))
    return Bigraph(n_roots=0, outer_names=xs, inner_names=tuple((x, x) for x in xs))


# -- operations --------------------------------------------------------------------------------
def _fresh_edges(taken: set[str], edges: Iterable[str]) -> dict[str, str]:
    """Rename ``edges`` apart from ``taken`` (identity where already free)."""
    out: dict[str, str] = {}
    counter = itertools.count()
    for e in edges:
        new = e
        while new in taken:
            new = f"e{next(counter)}"
        taken.add(new)
        out[e] = new
    return out


def _juxtapose(f: Bigraph, g: Bigraph, shared_outer: bool) -> Bigraph:
    if set(dict(f.inner_names)) & set(dict(g.inner_names)):
        raise ValueError("juxtaposition needs disjoint inner names")
    if not shared_outer and set(f.outer_names) & set(g.outer_names):
        raise ValueError("tensor product needs disjoint outer names (use parallel for ||)")
    outer = set(f.outer_names) | set(g.outer_names)
    taken = set(f.edges) | outer
    ren = _fresh_edges(taken, g.edges)
    nf = f.n_nodes

    def link(x: str) -> str:
        return ren.get(x, x)

    def place(p: int) -> int:
        return p + nf if p >= 0 else p - f.n_roots

    return Bigraph(
        f.controls + g.controls,
        f.parents + tuple(place(p) for p in g.parents),
        f.ports + tuple(tuple(link(x) for x in ps) for ps in g.ports),
        f.n_roots + g.n_roots,
        f.site_parents + tuple(place(p) for p in g.site_parents),
        tuple(outer),
        f.inner_names + tuple((x, link(y)) for x, y in g.inner_names),
        f.edges + tuple(ren.values()),
    )


def tensor(f: Bigraph, g: Bigraph) -> Bigraph:
    """Tensor product ``f (x) g``: side by side; names must be disjoint (ValueError)."""
    return _juxtapose(f, g, shared_outer=False)


def parallel(f: Bigraph, g: Bigraph) -> Bigraph:
    """Parallel product ``f || g`` (BigraphER): side by side, equal outer names shared."""
    return _juxtapose(f, g, shared_outer=True)


def merge(f: Bigraph, g: Bigraph) -> Bigraph:
    """Merge product ``f | g``: parallel product with all roots merged into one."""
    return join_roots(parallel(f, g))


def join_roots(b: Bigraph) -> Bigraph:
    """Merge all roots of ``b`` into one root."""
    return Bigraph(
        b.controls,
        tuple(-1 if p < 0 else p for p in b.parents),
        b.ports,
        1,
        tuple(-1 if p < 0 else p for p in b.site_parents),
        b.outer_names,
        b.inner_names,
        b.edges,
    )


def compose(f: Bigraph, g: Bigraph) -> Bigraph:
    """Composition ``f o g``: the roots of ``g`` fill the sites of ``f`` (in order) and the
    outer names of ``g`` are joined to the inner names of ``f``.

    Raises:
        ValueError: the outer face of ``g`` is not the inner face of ``f``.
    """
    if g.n_roots != f.n_sites:
        raise ValueError(f"compose: {g.n_roots} roots do not fill {f.n_sites} sites")
    f_inner = dict(f.inner_names)
    if set(g.outer_names) != set(f_inner):
        raise ValueError(
            f"compose: outer names {sorted(g.outer_names)} differ from inner names "
            f"{sorted(f_inner)}"
        )
    taken = set(f.edges) | set(f.outer_names)
    ren = _fresh_edges(taken, g.edges)
    nf = f.n_nodes

    def link(x: str) -> str:
        return ren[x] if x in ren else f_inner[x]

    def place(p: int) -> int:
        return p + nf if p >= 0 else f.site_parents[-p - 1]

    return Bigraph(
        f.controls + g.controls,
        f.parents + tuple(place(p) for p in g.parents),
        f.ports + tuple(tuple(link(x) for x in ps) for ps in g.ports),
        f.n_roots,
        tuple(place(p) for p in g.site_parents),
        f.outer_names,
        tuple((x, link(y)) for x, y in g.inner_names),
        f.edges + tuple(ren.values()),
    )


def nest(f: Bigraph, g: Bigraph) -> Bigraph:
    """Nesting ``f.g = (f || id_Y) o g`` with ``Y`` the outer names of ``g`` (names shared)."""
    if f.inner_names:
        raise ValueError("nest: the outer bigraph must have no inner names")
    return compose(parallel(f, names_identity(g.outer_names)), g)


def close(b: Bigraph, names: Iterable[str]) -> Bigraph:
    """Closure ``/x b``: turn outer names into edges.

    Raises:
        ValueError: a name is not an outer name of ``b``.
    """
    xs = set(names)
    missing = xs - set(b.outer_names)
    if missing:
        raise ValueError(f"close: {sorted(missing)} are not outer names")
    return Bigraph(
        b.controls,
        b.parents,
        b.ports,
        b.n_roots,
        b.site_parents,
        tuple(y for y in b.outer_names if y not in xs),
        b.inner_names,
        b.edges + tuple(xs),
    )


def relabel(b: Bigraph, perm: Sequence[int], edge_names: Mapping[str, str] | None = None):
    """A copy of ``b`` with node ``i`` renamed ``perm[i]`` and edges renamed by
    ``edge_names`` (an isomorphic bigraph with a different support)."""
    n = b.n_nodes
    if sorted(perm) != list(range(n)):
        raise ValueError("perm must be a permutation of the node indices")
    ren = dict(edge_names or {})

    def link(x: str) -> str:
        return ren.get(x, x)

    inv = [0] * n
    for i, j in enumerate(perm):
        inv[j] = i
    return Bigraph(
        tuple(b.controls[inv[j]] for j in range(n)),
        tuple(
            perm[b.parents[inv[j]]] if b.parents[inv[j]] >= 0 else b.parents[inv[j]]
            for j in range(n)
        ),
        tuple(tuple(link(x) for x in b.ports[inv[j]]) for j in range(n)),
        b.n_roots,
        tuple(perm[p] if p >= 0 else p for p in b.site_parents),
        b.outer_names,
        tuple((x, link(y)) for x, y in b.inner_names),
        tuple(link(e) for e in b.edges),
    )


# -- canonical form -------------------------------------------------------------------------------
def _rank(sigs: list) -> list[int]:
    table = {s: k for k, s in enumerate(sorted(set(sigs)))}
    return [table[s] for s in sigs]


class _Canon:
    """Exact canonical labelling by individualisation-refinement (see module docstring)."""

    def __init__(self, b: Bigraph):
        self.b = b
        n = b.n_nodes
        children = b.children
        sites_under: dict[int, list[int]] = {}
        for j, p in enumerate(b.site_parents):
            sites_under.setdefault(p, []).append(j)
        self.sites_under = sites_under
        # free subtrees: no ports and no sites anywhere below (closed-form codes)
        free = [False] * n
        code: list[str] = [""] * n
        for v in self._postorder():
            c = b.controls[v]
            if c.arity == 0 and v not in sites_under and all(free[w] for w in children[v]):
                free[v] = True
                code[v] = repr(c.name) + "(" + ",".join(sorted(code[w] for w in children[v])) + ")"
        self.free, self.code = free, code
        self.nf = [v for v in range(n) if not free[v]]  # non-free nodes
        self.nf_children = {v: [w for w in children[v] if not free[w]] for v in self.nf}
        self.free_children = {
            p: sorted((w for w in b.place_children(p) if free[w]), key=lambda w: code[w])
            for p in [*self.nf, *(_root(r) for r in range(b.n_roots))]
        }
        self.edge_points: dict[str, list[tuple[int, int]]] = {e: [] for e in b.edges}
        for v in self.nf:
            for k, x in enumerate(b.ports[v]):
                if x in self.edge_points:
                    self.edge_points[x].append((v, k))
        inner_on: dict[str, list[str]] = {}
        for x, y in b.inner_names:
            inner_on.setdefault(y, []).append(x)
        self.inner_on = {y: tuple(sorted(xs)) for y, xs in inner_on.items()}
        self.edge_list = list(b.edges)

    def _postorder(self) -> list[int]:
        out: list[int] = []
        b = self.b
        stack = [(v, False) for r in range(b.n_roots) for v in b.root_children[r]]
        while stack:
            v, done = stack.pop()
            if done:
                out.append(v)
            else:
                stack.append((v, True))
                stack.extend((w, False) for w in b.children[v])
        return out

    def initial(self) -> tuple[dict[int, int], dict[str, int]]:
        b = self.b
        nsig = [
            (
                b.controls[v].name,
                tuple(self.code[w] for w in self.free_children[v]),
                tuple(self.sites_under.get(v, ())),
            )
            for v in self.nf
        ]
        esig = [(len(self.edge_points[e]), self.inner_on.get(e, ())) for e in self.edge_list]
        return dict(zip(self.nf, _rank(nsig), strict=True)), dict(
            zip(self.edge_list, _rank(esig), strict=True)
        )

    def refine(self, ncol: dict[int, int], ecol: dict[str, int]):
        b = self.b
        nf, edges = self.nf, self.edge_list
        n_cells = len(set(ncol.values())) + len(set(ecol.values()))
        while True:
            nsig = []
            for v in nf:
                p = b.parents[v]
                links = tuple((1, ecol[x], "") if x in ecol else (0, 0, x) for x in b.ports[v])
                nsig.append(
                    (
                        ncol[v],
                        ncol[p] if p >= 0 else p,
                        tuple(sorted(ncol[w] for w in self.nf_children[v])),
                        links,
                    )
                )
            esig = [
                (ecol[e], tuple(sorted((ncol[v], k) for v, k in self.edge_points[e])))
                for e in edges
            ]
            ncol = dict(zip(nf, _rank(nsig), strict=True))
            ecol = dict(zip(edges, _rank(esig), strict=True))
            new_cells = len(set(ncol.values())) + len(set(ecol.values()))
            if new_cells == n_cells:
                return ncol, ecol
            n_cells = new_cells

    def encode(self, ncol: dict[int, int]) -> tuple[str, list[int]]:
        """Complete encoding for a discrete node colouring, and the node order it induces."""
        b = self.b
        order: list[int] = []
        pos: dict[int, int] = {}

        def visit(place: int) -> None:
            if place >= 0:
                kids = sorted(self.nf_children[place], key=ncol.__getitem__)
            else:
                nf_kids = (w for w in b.root_children[-place - 1] if not self.free[w])
                kids = sorted(nf_kids, key=ncol.__getitem__)
            for w in [*kids, *self.free_children[place]]:
                pos[w] = len(order)
                order.append(w)
                if self.free[w]:
                    visit_free(w)
                else:
                    visit(w)

        def visit_free(v: int) -> None:
            for w in sorted(b.children[v], key=self.code.__getitem__):
                pos[w] = len(order)
                order.append(w)
                visit_free(w)

        for r in range(b.n_roots):
            visit(_root(r))
        edge_id: dict[str, int] = {}
        parts = [f"R{b.n_roots}", "O" + ",".join(map(repr, b.outer_names))]
        outer = set(b.outer_names)
        for v in order:
            p = b.parents[v]
            links = []
            for x in b.ports[v]:
                if x in outer:
                    links.append("o" + repr(x))
                else:
                    links.append("e" + str(edge_id.setdefault(x, len(edge_id))))
            parts.append(
                f"{b.controls[v].name!r}^{pos[p] if p >= 0 else p}" + "{" + ",".join(links) + "}"
            )
        for p in b.site_parents:
            parts.append(f"S{pos[p] if p >= 0 else p}")
        for x, y in b.inner_names:
            lk = "o" + repr(y) if y in outer else "e" + str(edge_id.setdefault(y, len(edge_id)))
            parts.append(f"I{x!r}={lk}")
        parts.append(f"idle{len(b.edges) - len(edge_id)}")
        return ";".join(parts), order

    def search(self) -> tuple[str, list[int]]:
        best: list = [None, None]

        def rec(ncol: dict[int, int], ecol: dict[str, int]) -> None:
            ncol, ecol = self.refine(ncol, ecol)
            cells: dict[int, list[int]] = {}
            for v, c in ncol.items():
                cells.setdefault(c, []).append(v)
            target = None
            for c in sorted(cells):
                if len(cells[c]) > 1:
                    target = cells[c]
                    break
            if target is None:
                enc, order = self.encode(ncol)
                if best[0] is None or enc < best[0]:
                    best[0], best[1] = enc, order
                return
            tc = ncol[target[0]]
            for v in target:
                ind = {u: 2 * c + (0 if u == v else (1 if c == tc else 0)) for u, c in ncol.items()}
                rec(ind, ecol)

        ncol, ecol = self.initial()
        rec(ncol, ecol)
        return best[0], best[1]


def canonical_form(b: Bigraph) -> tuple[str, tuple[int, ...]]:
    """The canonical key of ``b`` and its canonical node order.

    Returns:
        ``(key, order)``: ``key`` is equal for two bigraphs iff they are isomorphic (equal up
        to support); ``order[k]`` is the node of ``b`` at canonical position ``k``, so for
        isomorphic ``a`` and ``b``, ``order_a[k] -> order_b[k]`` is an isomorphism.
    """
    key, order = _Canon(b).search()
    return key, tuple(order)


def canonical_key(b: Bigraph) -> str:
    """A string equal for two bigraphs iff they are isomorphic (see :func:`canonical_form`)."""
    return canonical_form(b)[0]


def isomorphic(a: Bigraph, b: Bigraph) -> bool:
    """Equality up to support (abstract equality)."""
    return canonical_key(a) == canonical_key(b)


# -- BigraphER-like text -------------------------------------------------------------------------
def format_big(b: Bigraph) -> str:
    """Render ``b`` as a BigraphER term (sites as ``id`` in site order of appearance; edges
    as closures ``/e``). Inner names are not rendered."""
    sites_under: dict[int, list[int]] = {}
    for j, p in enumerate(b.site_parents):
        sites_under.setdefault(p, []).append(j)

    def term(v: int) -> str:
        c = b.controls[v]
        head = c.name + ("{" + ", ".join(b.ports[v]) + "}" if c.arity else "")
        inner = place(v)
        return head if inner == "1" else f"{head}.({inner})" if "|" in inner else f"{head}.{inner}"

    def place(p: int) -> str:
        items = [term(w) for w in b.place_children(p)] + ["id" for _ in sites_under.get(p, ())]
        return " | ".join(items) if items else "1"

    body = " || ".join(
        f"({place(_root(r))})" if b.n_roots > 1 else place(_root(r)) for r in range(b.n_roots)
    )
    if b.edges:
        body = "".join(f"/{e} " for e in b.edges) + f"({body})"
    return body

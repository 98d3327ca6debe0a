"""Bigraph algebra laws and the exactness of the canonical key (reference: networkx
isomorphism on an independent encoding graph)."""

from __future__ import annotations

import networkx as nx
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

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

A = Control("A", 0)
B = Control("B", 0)
K = Control("K", 1)
L = Control("L", 2)
SIG = [A, B, K, L]


def id_names(*names: str) -> Bigraph:
    return Bigraph(n_roots=0, outer_names=names, inner_names=[(x, x) for x in names])


def test_composition_with_identity_and_nesting():
    b = merge(atom(A), atom(K, ["x"]))
    ident = parallel(site(), id_names("x"))
    assert isomorphic(compose(ident, b), b)
    assert isomorphic(compose(parallel(ion(B), id_names("x")), b), nest(ion(B), b))
    nested = nest(ion(B), merge(atom(A), atom(A)))
    assert [c.name for c in nested.controls] == ["B", "A", "A"]
    assert nested.parents == (-1, 0, 0)


def test_composition_is_associative():
    f = parallel(ion(A), id_names("y"))
    g = parallel(nest(ion(B), site()), id_names("y"))
    h = merge(atom(K, ["y"]), atom(A))
    left = compose(compose(f, g), h)
    right = compose(f, compose(g, h))
    assert left == right  # concrete equality: same support
    assert left.outer_names == ("y",)
    assert [c.name for c in left.controls] == ["A", "B", "K", "A"]


def test_compose_rejects_mismatched_faces():
    with pytest.raises(ValueError, match="roots"):
        compose(ion(A), parallel(barren(), barren()))


def test_tensor_merge_parallel():
    a, b = atom(K, ["x"]), atom(K, ["y"])
    t = tensor(a, b)
    assert t.n_roots == 2 and t.outer_names == ("x", "y")
    assert isomorphic(tensor(tensor(a, b), barren()), tensor(a, tensor(b, barren())))
    with pytest.raises(ValueError, match="disjoint"):
        tensor(a, a)
    shared = parallel(a, a)  # || shares the name x
    assert shared.outer_names == ("x",) and shared.link_points["x"] == 2
    m1, m2 = merge(a, atom(A)), merge(atom(A), a)
    assert m1.n_roots == 1 and isomorphic(m1, m2)  # merge commutes up to support
    assert not isomorphic(tensor(atom(A), atom(B)), tensor(atom(B), atom(A)))  # roots ordered
    assert isomorphic(merge(a, barren()), a)


def test_closure_makes_edges_and_keys_ignore_edge_names():
    b = close(merge(atom(K, ["x"]), atom(K, ["x"])), ["x"])
    assert b.edges == ("x",) and not b.outer_names
    c = relabel(b, [1, 0], {"x": "zz"})
    assert canonical_key(b) == canonical_key(c)
    # an edge is not an outer name, and linking matters
    assert canonical_key(b) != canonical_key(merge(atom(K, ["x"]), atom(K, ["x"])))
    apart = close(merge(atom(K, ["x"]), atom(K, ["y"])), ["x", "y"])
    assert canonical_key(b) != canonical_key(apart)


def test_canonical_order_is_an_isomorphism():
    b = close(merge(nest(ion(L, ["x", "y"]), atom(K, ["x"])), atom(K, ["y"])), ["x", "y"])
    c = relabel(b, [2, 0, 1], {"x": "p", "y": "q"})
    kb, ob = canonical_form(b)
    kc, oc = canonical_form(c)
    assert kb == kc
    iso = dict(zip(ob, oc, strict=True))
    for v in range(b.n_nodes):
        assert b.controls[v] == c.controls[iso[v]]
        p = b.parents[v]
        assert c.parents[iso[v]] == (iso[p] if p >= 0 else p)


def test_validation():
    with pytest.raises(ValueError, match="arity"):
        Bigraph((K,), (-1,), ((),))
    with pytest.raises(ValueError, match="cycle"):
        Bigraph((A, A), (1, 0), ((), ()))
    with pytest.raises(ValueError, match="atomic"):
        Bigraph((Control("T", 0, atomic=True), A), (-1, 0), ((), ()))


# -- random bigraphs ----------------------------------------------------------------------
@st.composite
def bigraphs(draw, max_nodes=7):
    n = draw(st.integers(0, max_nodes))
    n_roots = draw(st.integers(1, 2))
    controls = [draw(st.sampled_from(SIG)) for _ in range(n)]
    parents = []
    for i in range(n):
        # parents among earlier nodes keep the place graph a forest
        parents.append(draw(st.integers(-n_roots, i - 1)))
    n_sites = draw(st.integers(0, 2))
    site_parents = [draw(st.integers(-n_roots, n - 1)) for _ in range(n_sites)]
    outer = ["x", "y"][: draw(st.integers(0, 2))]
    n_edges = draw(st.integers(0, 3))
    edges = [f"e{k}" for k in range(n_edges)]
    links = outer + edges
    ports = []
    for c in controls:
        if links:
            ports.append(tuple(draw(st.sampled_from(links)) for _ in range(c.arity)))
        else:
            ports.append(None)
    if any(p is None and c.arity for p, c in zip(ports, controls, strict=True)):
        edges = edges or ["e0"]
        links = outer + edges
        ports = [
            p if p is not None else tuple("e0" for _ in range(c.arity))
            for p, c in zip(ports, controls, strict=True)
        ]
    ports = [p if p is not None else () for p in ports]
    inner = []
    if links and draw(st.booleans()):
        inner = [("w", draw(st.sampled_from(links)))]
    return Bigraph(controls, parents, ports, n_roots, site_parents, outer, inner, edges)


def shuffled(b: Bigraph, data) -> Bigraph:
    perm = data.draw(st.permutations(range(b.n_nodes)))
    names = data.draw(st.permutations([f"q{k}" for k in range(len(b.edges))]))
    return relabel(b, list(perm), dict(zip(b.edges, names, strict=True)))


def encoding_graph(b: Bigraph) -> nx.DiGraph:
    """An independent graph encoding: isomorphic graphs iff isomorphic bigraphs."""
    g = nx.DiGraph()
    for r in range(b.n_roots):
        g.add_node(("r", r), label=("root", r))
    for i, c in enumerate(b.controls):
        g.add_node(("n", i), label=("node", c.name))
        p = b.parents[i]
        g.add_edge(("n", p) if p >= 0 else ("r", -p - 1), ("n", i))
        for k, x in enumerate(b.ports[i]):
            g.add_node(("p", i, k), label=("port", k))
            g.add_edge(("n", i), ("p", i, k))
            g.add_edge(("p", i, k), ("l", x))
    for j, p in enumerate(b.site_parents):
        g.add_node(("s", j), label=("site", j))
        g.add_edge(("n", p) if p >= 0 else ("r", -p - 1), ("s", j))
    for y in b.outer_names:
        g.add_node(("l", y), label=("outer", y))
    for e in b.edges:
        g.add_node(("l", e), label=("edge",))
    for x, y in b.inner_names:
        g.add_node(("i", x), label=("inner", x))
        g.add_edge(("i", x), ("l", y))
    return g


def nx_isomorphic(a: Bigraph, b: Bigraph) -> bool:
    return nx.is_isomorphic(
        encoding_graph(a), encoding_graph(b), node_match=lambda u, v: u["label"] == v["label"]
    )


@settings(max_examples=150, deadline=None)
@given(bigraphs(), st.data())
def test_relabelled_copies_share_the_key(b, data):
    c = shuffled(b, data)
    assert canonical_key(b) == canonical_key(c)
    assert nx_isomorphic(b, c)


@settings(max_examples=300, deadline=None)
@given(bigraphs(max_nodes=5), bigraphs(max_nodes=5))
def test_keys_agree_with_networkx_isomorphism(a, b):
    assert (canonical_key(a) == canonical_key(b)) == nx_isomorphic(a, b)


def test_symmetric_link_structure_needs_branching():
    # two K-L rings of different shape but identical colour refinement (both 2-regular)
    def ring(sizes):
        parts = []
        names = []
        k = 0
        for size in sizes:
            ring_names = [f"l{k + i}" for i in range(size)]
            for i in range(size):
                parts.append(atom(L, [ring_names[i], ring_names[(i + 1) % size]]))
            names += ring_names
            k += size
        b = parts[0]
        for p in parts[1:]:
            b = merge(b, p)
        return close(b, names)

    six, three_three = ring([6]), ring([3, 3])
    assert six.n_nodes == three_three.n_nodes == 6
    assert canonical_key(six) != canonical_key(three_three)
    assert canonical_key(six) == canonical_key(relabel(six, [3, 4, 5, 0, 1, 2]))


def test_format_big_prints_terms():
    b = close(merge(nest(ion(A), merge(atom(K, ["x"]), site())), atom(K, ["x"])), ["x"])
    assert format_big(b) == "/x (A.(K{x} | id) | K{x})"

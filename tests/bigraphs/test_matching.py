"""Occurrences of redexes on hand-checked cases, and tracking rewriting."""

from __future__ import annotations

import pytest

from airis.bigraphs.bigraph import canonical_key
from airis.bigraphs.matching import Pattern, as_pattern, matches, rewrite
from airis.bigraphs.parser import parse_brs

SIG = """ctrl A = 0;
ctrl B = 0;
ctrl U = 0;
ctrl K = 1;
ctrl P = 0;
# @passive_control P
"""


def model(bigs: str, rules: str = "react r = U -> U;\n"):
    return parse_brs(SIG + bigs + rules + "begin brs init s; rules = [ {r} ]; end")


def count(redex: str, state: str) -> int:
    m = model(f"big s = {state};\nbig p = {redex};\n")
    return len(matches(m.bigraphs["p"], m.bigraphs["s"]))


@pytest.mark.parametrize(
    ("redex", "state", "n"),
    [
        ("U", "A.(U | U) | B", 2),
        ("A.(U | id)", "A.(U | U) | B", 2),
        ("A.U", "A.(U | U) | B", 0),  # no site: the children must be exactly these
        ("A.(U | U)", "A.(U | U) | B", 2),  # the two automorphic embeddings
        ("A.(U | id) | B.id", "A.(U | U) | B", 2),
        ("A.id || B.id", "A.U | B", 1),  # two regions in one place
        ("A.id | B.id", "A.U || B", 0),  # one region needs siblings
        ("U", "A.U | P.U | P.A.U", 1),  # nothing reacts inside a passive node
        ("P.id", "A.U | P.U | P.A.U", 2),  # passive nodes themselves match
        ("A.(U | id) | U", "A.(U | U)", 0),  # the other U is a parameter, not context
    ],
)
def test_occurrence_counts(redex, state, n):
    assert count(redex, state) == n


@pytest.mark.parametrize(
    ("redex", "state", "n"),
    [
        ("K{x}", "/e (K{e} | K{e}) | K{f}", 3),  # outer names match any link
        ("K{x} | K{x}", "/e (K{e} | K{e}) | K{f}", 2),  # the same link twice
        ("K{x} | K{y}", "/e (K{e} | K{e})", 2),  # two names may share a link
        ("/x (K{x} | K{x})", "/e (K{e} | K{e}) | K{f}", 2),  # closed edge = whole link
        ("/x (K{x} | K{x})", "/e (K{e} | K{e} | K{e})", 0),  # third point outside
        ("/x K{x}", "K{f} | /e K{e}", 1),  # an outer name is not an edge
    ],
)
def test_link_matching(redex, state, n):
    assert count(redex, state) == n


def test_parameters():
    m = model("big s = A.(U | B | B.U);\nbig p = A.(U | id);\n")
    s, p = m.bigraphs["s"], m.bigraphs["p"]
    ms = matches(p, s)
    # U at 1 leaves B, B.U; U at 4 is inside B, not a child of A
    assert len(ms) == 1
    assert ms[0].nodes == (0, 1) and ms[0].parameters == ((2, 3),)


def test_two_sites_split_the_parameter():
    m = model("big s = A.(U | B);\nbig p = A.(id | id);\n")
    assert len(matches(m.bigraphs["p"], m.bigraphs["s"])) == 4  # 2 children into 2 sites


def test_rewrite_moves_parameters_and_tracks_residues():
    m = model(
        "big s = A.(U | U) | B;\n",
        "react r = A.(U | id) | B.id -> A.id | B.(U | id);\n",
    )
    rule, s = m.rules["r"], m.bigraphs["s"]
    ms = matches(rule.redex, s)
    new, residue = rewrite(s, rule, ms[0])
    expect = model("big s = A.U | B.U;\n").bigraphs["s"]
    assert canonical_key(new) == canonical_key(expect)
    # every node is a residue; the moved U is node 1 of s, the parameter U node 2
    assert sorted(residue.values()) == [0, 1, 2, 3]
    moved = next(w for w, v in residue.items() if v == 1)
    assert new.controls[new.parents[moved]].name == "B"


def test_rewrite_with_instantiation_copies_and_discards():
    m = model(
        "big s = A.U | B.(U | U);\n",
        "react r = A.id | B.id -> A.id | B.id | A.id @[0, 1, 0];\n",
    )
    rule, s = m.rules["r"], m.bigraphs["s"]
    (mt,) = matches(rule.redex, s)
    new, residue = rewrite(s, rule, mt)
    expect = model("big s = A.U | B.(U | U) | A.U;\n").bigraphs["s"]
    assert canonical_key(new) == canonical_key(expect)
    # the copy's U tracks back to the original U (node 1)
    assert sorted(residue.values()).count(1) == 2
    assert len(residue) == new.n_nodes - 1 == 6  # the second A is new


def test_rewrite_links_fresh_edges_and_names():
    m = model(
        "big s = /e (K{e} | K{e} | A);\n",
        "react r = K{x} | A -> K{x} | /z (K{z} | K{z});\n",
    )
    rule, s = m.rules["r"], m.bigraphs["s"]
    ms = matches(rule.redex, s)
    assert len(ms) == 2
    new, _ = rewrite(s, rule, ms[0])
    expect = model("big s = /e (K{e} | K{e}) | /z (K{z} | K{z});\n").bigraphs["s"]
    assert canonical_key(new) == canonical_key(expect)


def test_pattern_api_matches_and_occurs():
    m = model("big s = A.(U | U) | B;\nbig p = A.(U | id);\nbig q = B.U;\n")
    pattern = Pattern(m.bigraphs["p"])
    assert list(pattern.iter_matches(m.bigraphs["s"])) == matches(m.bigraphs["p"], m.bigraphs["s"])
    assert pattern.occurs(m.bigraphs["s"])
    assert not Pattern(m.bigraphs["q"]).occurs(m.bigraphs["s"])


def test_as_pattern_drops_root_sites():
    m = model("big s = A.(U | U) | B;\nbig p = A.(U | id) | id;\n")
    p = m.bigraphs["p"]
    with pytest.raises(ValueError, match="site directly under a redex root"):
        Pattern(p)
    assert Pattern(as_pattern(p)).occurs(m.bigraphs["s"])

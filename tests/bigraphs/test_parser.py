"""The .big subset and its located errors."""

from __future__ import annotations

import pytest

from airis.bigraphs.bigraph import canonical_key, format_big
from airis.bigraphs.parser import BigraphSyntaxError, load_brs, model_path, parse_brs
from airis.errors import InputError

HEAD = """ctrl A = 0;
ctrl B = 0;
ctrl K = 1;
atomic ctrl T = 0;
"""
TAIL = """
begin brs
  init s0;
  rules = [ {r} ];
end
"""


def brs(body: str, tail: str = TAIL):
    return parse_brs(HEAD + body + tail)


def test_constructs():
    m = brs(
        """big t = A.(T | T);
big u = /e (A.(K{e} | id) || B.K{e} | 1) | t;
big s0 = t;
react r = A.(T | id) -> A.id;
"""
    )
    assert m.controls["T"].atomic and m.controls["K"].arity == 1
    t = m.bigraphs["t"]
    assert [c.name for c in t.controls] == ["A", "T", "T"] and t.parents == (-1, 0, 0)
    s0 = m.bigraphs["u"]
    # nodes in textual order; || gives two roots, then | merges with t into one root
    assert [c.name for c in s0.controls] == ["A", "K", "B", "K", "A", "T", "T"]
    assert s0.n_roots == 1 and s0.n_sites == 1 and len(s0.edges) == 1
    assert s0.ports[1] == s0.ports[3]
    assert m.init == "s0" and m.priorities == (("r",),)
    assert m.rules["r"].duration == 1


def test_sites_instantiation_and_annotations():
    m = brs(
        """# @category A agent
# @category T passive
# @passive_control B
big s0 = A.T | B;
react r = A.(T | id) | B.id -> A.id | B.(T | id) @[1, 0];
# @duration r 3
# @track r 0->0, 1->2, 2->1
""",
        "begin brs init s0; rules = [ {r}, (r) ]; end",
    )
    r = m.rules["r"]
    assert r.instantiation == (1, 0) and r.duration == 3 and r.tracking == {0: 0, 1: 2, 2: 1}
    assert m.controls["A"].category == "agent" and m.controls["T"].category == "passive"
    assert not m.controls["B"].active
    assert m.priorities == (("r",), ("r",))


def test_default_tracking_pairs_nodes_of_each_control_in_order():
    m = brs("big s0 = A.T | B;\nreact r = A.(T | id) | B.id -> B.(T | id) | A.id;\n")
    # reactum B(0) T(1) A(2) -> redex A(0) T(1) B(2)
    assert m.rules["r"].tracking == {0: 2, 1: 1, 2: 0}


def test_shipped_models_load_and_print_back():
    for name in ["intro", "example1", "example1_fixed", "example2", "warehouse", "warehouse3"]:
        m = load_brs(model_path(name))
        s0 = m.initial
        text = "".join(
            f"{'atomic ' if c.atomic else ''}ctrl {c.name} = {c.arity};\n"
            for c in m.controls.values()
        )
        again = parse_brs(text + f"big s0 = {format_big(s0)};\nbegin brs init s0; end")
        assert canonical_key(again.initial) == canonical_key(s0)


def error_at(text: str) -> BigraphSyntaxError:
    with pytest.raises(BigraphSyntaxError) as info:
        parse_brs(text, "m.big")
    return info.value


def test_syntax_error_has_line_and_column():
    err = error_at(HEAD + "big s0 = A.(T | ;\n")
    assert (err.line, err.column) == (5, 17)
    assert str(err).startswith("m.big:5:17: expected a term")
    assert isinstance(err, InputError)


def test_undeclared_control():
    err = error_at(HEAD + "big s0 = A | Zed;\n")
    assert (err.line, err.column) == (5, 14) and "undeclared control Zed" in str(err)


def test_arity_mismatch():
    err = error_at(HEAD + "big s0 = A |\n   K{a, b};\n")
    assert (err.line, err.column) == (6, 4) and "arity 1 but 2" in str(err)


def test_inconsistent_tracking_map():
    base = HEAD + "big s0 = A.T;\nreact r = A.(T | id) -> A.(T | id);\n# @track r 0->1, 1->0\n"
    err = error_at(base + TAIL)
    assert (err.line, err.column) == (7, 12) and "controls differ" in str(err)
    err = error_at(base.replace("0->1, 1->0", "0->0, 1->5") + TAIL)
    assert (err.line, err.column) == (7, 18) and "out of range" in str(err)


def test_unknown_rule_and_other_validation():
    err = error_at(
        HEAD + "big s0 = A;\nreact r = A -> B;\nbegin brs init s0; rules = [{r, q}]; end"
    )
    assert "unknown rule q" in str(err) and (err.line, err.column) == (7, 33)
    err = error_at(HEAD + "big s0 = A;\nreact r = A -> B | B || A;\n" + TAIL)
    assert "roots" in str(err) and err.line == 6
    err = error_at(HEAD + "big s0 = T.A;\n")
    assert "atomic" in str(err) and err.column == 11
    err = error_at(HEAD + "big s0 = A;\n# @duration nope 2\n" + TAIL)
    assert "undefined rule nope" in str(err) and err.line == 6
    err = error_at(HEAD + "big s0 = A;\n")
    assert "begin brs" in str(err)
    err = error_at(HEAD + "big s0 = A.id;\nreact r = A -> A;\n" + TAIL)
    assert "sites" in str(err)


def test_missing_file_is_an_input_error(tmp_path):
    with pytest.raises(InputError, match="file not found"):
        load_brs(tmp_path / "none.big")

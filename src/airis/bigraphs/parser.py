"""A subset of BigraphER's ``.big`` language plus paper-13 annotations (paper 13: Cybulski &
Zieliński 2021; the TBRS of Sec. 2.2 with the categories of Sec. 2.1 and the durations of
Table 20).

Supported BigraphER syntax (``src/airis/data/bigraphs/README.md`` has the full account)::

    ctrl A = 0;                 # control declaration with arity
    atomic ctrl Tok = 1;        # atomic: holds no children
    big s0 = /e A{e}.(U | U) || B{e} | 1;
    react r1 = A.(U | id) | B.id -> A.id | B.(U | id) @ [0, 1];
    begin brs
      init s0;
      rules = [ {r1, r2}, {r3} ];   # priority classes, highest first ( ( ) read as { } )
      preds = { p };                # optional
    end

Terms: ``K{x, y}`` a node (exactly arity names, lowercase), ``.`` nesting (binds tightest;
``A.B.C = A.(B.C)``), ``|`` merge, ``||`` parallel product (shared names), ``/x t`` and
``/{x, y} t`` closure of the following term, ``id`` a site (numbered left to right), ``1``
the barren root, a ``big`` name, parentheses. Controls start with an uppercase letter,
other identifiers with a lowercase letter or ``_``. Nodes are numbered in textual order.

Paper extensions, as structured comments so files stay BigraphER-readable::

    # @category U agent          (environment | passive | agent; default: environment)
    # @duration r1 2             (Delta T, default 1)
    # @track r1 0->0, 1->2, 2->1 (reactum node -> redex node; ``-`` for none;
                                 default: k-th node of each control -> k-th node of it)
    # @passive_control P         (reactions never happen inside P nodes)

Every error is a :class:`BigraphSyntaxError` ``file:line:column: message``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from airis.bigraphs.bigraph import (
    CATEGORIES,
    Bigraph,
    Control,
    atom,
    barren,
    close,
    ion,
    merge,
    nest,
    parallel,
    site,
)
from airis.bigraphs.tts import (
    BRS,
    TrackingRule,
    default_tracking,
    instantiation_problem,
    interface_problem,
    tracking_problem,
)
from airis.core.io import data_path, read_text
from airis.errors import InputError


class BigraphSyntaxError(InputError):
    """A ``.big`` file error located at ``path:line:column``.

    Args:
        message: what is wrong.
        path: the file (``None`` for text parsed from a string).
        line: 1-based line.
        column: 1-based column.
    """

    def __init__(
        self,
        message: str,
        path: str | Path | None = None,
        line: int | None = None,
        column: int | None = None,
    ):
        super().__init__(message, path=path, line=line)
        self.column = column
        where = [str(self.path) if self.path is not None else "<string>"]
        if line is not None:
            where.append(str(line))
            if column is not None:
                where.append(str(column))
        self.args = (":".join(where) + ": " + message,)


KEYWORDS = {"ctrl", "atomic", "big", "react", "begin", "brs", "end", "init", "rules", "preds", "id"}
_TOKEN = re.compile(
    r"(?P<ws>[ \t\r]+)|(?P<nl>\n)|(?P<comment>#[^\n]*)"
    r"|(?P<cident>[A-Z][A-Za-z0-9_']*)|(?P<ident>[a-z_][A-Za-z0-9_']*)|(?P<int>[0-9]+)"
    r"|(?P<sym>\|\||->|[|.(){}\[\],;=/@])"
)
_DIRECTIVE = re.compile(r"#\s*@(\w+)")


@dataclass(frozen=True)
class Token:
    kind: str  # cident, ident, int, sym, kw, eof
    text: str
    line: int
    col: int


@dataclass(frozen=True)
class Directive:
    name: str
    args: tuple[Token, ...]
    line: int
    col: int


def _tokenize(text: str, path):
    tokens: list[Token] = []
    directives: list[Directive] = []
    line, line_start, pos = 1, 0, 0
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        col = pos - line_start + 1
        if m is None:
            raise BigraphSyntaxError(f"unexpected character {text[pos]!r}", path, line, col)
        kind = m.lastgroup
        s = m.group()
        if kind == "nl":
            line += 1
            line_start = m.end()
        elif kind == "comment":
            d = _DIRECTIVE.match(s)
            if d is not None:
                args = []
                for a in re.finditer(r"->|,|[^\s,-]+|-", s[d.end() :]):
                    args.append(Token("arg", a.group(), line, col + d.end() + a.start()))
                directives.append(Directive(d.group(1), tuple(args), line, col + 1))
        elif kind != "ws":
            if kind == "ident" and s in KEYWORDS:
                kind = "kw"
            tokens.append(Token(kind, s, line, col))
        pos = m.end()
    tokens.append(Token("eof", "end of file", line, pos - line_start + 1))
    return tokens, directives


class _Parser:
    def __init__(self, text: str, path: Path | None):
        self.path = path
        self.tokens, self.directives = _tokenize(text, path)
        self.i = 0
        self.controls: dict[str, Control] = {}
        self.bigraphs: dict[str, Bigraph] = {}
        self.rule_parts: dict[str, tuple] = {}
        self.init: Token | None = None
        self.classes: list[list[Token]] = []
        self.preds: list[Token] = []
        self.categories: dict[str, tuple[str, Token]] = {}
        self.passive: dict[str, Token] = {}
        self._read_categories()

    # -- helpers ------------------------------------------------------------------------
    def error(self, message: str, tok: Token) -> BigraphSyntaxError:
        return BigraphSyntaxError(message, self.path, tok.line, tok.col)

    @property
    def tok(self) -> Token:
        return self.tokens[self.i]

    def next(self) -> Token:
        t = self.tokens[self.i]
        self.i += 1
        return t

    def accept(self, text: str) -> Token | None:
        t = self.tok
        if t.kind in ("sym", "kw", "int") and t.text == text:
            self.i += 1
            return t
        return None

    def expect(self, text: str, what: str | None = None) -> Token:
        t = self.accept(text)
        if t is None:
            raise self.error(f"expected {what or repr(text)}, found {self.tok.text!r}", self.tok)
        return t

    def expect_kind(self, kind: str, what: str) -> Token:
        t = self.tok
        if t.kind != kind:
            raise self.error(f"expected {what}, found {t.text!r}", t)
        self.i += 1
        return t

    # -- directives -----------------------------------------------------------------------
    def _read_categories(self) -> None:
        for d in self.directives:
            if d.name == "passive_control":
                if not d.args:
                    raise BigraphSyntaxError(
                        "@passive_control needs control names", self.path, d.line, d.col
                    )
                for a in d.args:
                    self.passive[a.text] = a
                continue
            if d.name != "category":
                continue
            if len(d.args) != 2:
                raise BigraphSyntaxError(
                    "@category takes a control and one of " + ", ".join(CATEGORIES),
                    self.path,
                    d.line,
                    d.col,
                )
            ctrl, cat = d.args
            if cat.text not in CATEGORIES:
                raise self.error(
                    f"unknown category {cat.text!r}; valid: {', '.join(CATEGORIES)}", cat
                )
            self.categories[ctrl.text] = (cat.text, ctrl)

    # -- grammar -----------------------------------------------------------------------------
    def parse(self) -> None:
        while self.tok.kind != "eof":
            t = self.tok
            if self.accept("atomic"):
                self.expect("ctrl")
                self.ctrl_decl(atomic=True)
            elif self.accept("ctrl"):
                self.ctrl_decl(atomic=False)
            elif self.accept("big"):
                name = self.expect_kind("ident", "a bigraph name")
                if name.text in self.bigraphs:
                    raise self.error(f"bigraph {name.text} is defined twice", name)
                self.expect("=")
                self.bigraphs[name.text] = self.expr()
                self.expect(";")
            elif self.accept("react"):
                self.react_decl(t)
            elif self.accept("begin"):
                self.brs_block()
            else:
                raise self.error(
                    f"expected 'ctrl', 'atomic', 'big', 'react' or 'begin', found {t.text!r}", t
                )

    def ctrl_decl(self, atomic: bool) -> None:
        name = self.expect_kind("cident", "a control name (uppercase first letter)")
        if name.text in self.controls:
            raise self.error(f"control {name.text} is declared twice", name)
        self.expect("=")
        arity = self.expect_kind("int", "the arity (an integer)")
        self.expect(";")
        cat = self.categories.get(name.text, (None, None))[0]
        active = name.text not in self.passive
        self.controls[name.text] = Control(name.text, int(arity.text), atomic, active, cat)

    def react_decl(self, start: Token) -> None:
        name = self.expect_kind("ident", "a rule name")
        if name.text in self.rule_parts:
            raise self.error(f"rule {name.text} is defined twice", name)
        self.expect("=")
        redex = self.expr()
        arrow = self.expect("->", "'->'")
        reactum = self.expr()
        inst = None
        at = self.accept("@")
        if at is not None:
            self.expect("[")
            inst = []
            if not self.accept("]"):
                while True:
                    inst.append(int(self.expect_kind("int", "a site index").text))
                    if self.accept("]"):
                        break
                    self.expect(",", "',' or ']'")
        self.expect(";")
        why = interface_problem(redex, reactum)
        if why is not None:
            raise self.error(f"rule {name.text}: {why}", arrow)
        if inst is not None:
            why = instantiation_problem(redex, reactum, inst)
            if why is not None:
                raise self.error(f"rule {name.text}: {why}", at)
        elif redex.n_sites < reactum.n_sites:
            raise self.error(
                f"rule {name.text}: the reactum has {reactum.n_sites} sites but the redex "
                f"{redex.n_sites}; give an instantiation map @[...]",
                arrow,
            )
        self.rule_parts[name.text] = (name, redex, reactum, inst)

    def brs_block(self) -> None:
        self.expect("brs")
        while not self.accept("end"):
            t = self.tok
            if self.accept("init"):
                self.init = self.expect_kind("ident", "the initial state's name")
                self.expect(";")
            elif self.accept("rules"):
                self.expect("=")
                self.expect("[")
                while True:
                    opener = self.tok
                    if not (self.accept("{") or self.accept("(")):
                        raise self.error(
                            f"expected a priority class '{{' or '(', found {opener.text!r}", opener
                        )
                    closer = "}" if opener.text == "{" else ")"
                    klass = []
                    if not self.accept(closer):
                        while True:
                            klass.append(self.expect_kind("ident", "a rule name"))
                            if self.accept(closer):
                                break
                            self.expect(",", f"',' or {closer!r}")
                    self.classes.append(klass)
                    if self.accept("]"):
                        break
                    self.expect(",", "',' or ']'")
                self.expect(";")
            elif self.accept("preds"):
                self.expect("=")
                self.expect("{")
                if not self.accept("}"):
                    while True:
                        self.preds.append(self.expect_kind("ident", "a predicate name"))
                        if self.accept("}"):
                            break
                        self.expect(",", "',' or '}'")
                self.expect(";")
            else:
                raise self.error(f"expected 'init', 'rules', 'preds' or 'end', found {t.text!r}", t)

    # -- terms ---------------------------------------------------------------------------------
    def expr(self) -> Bigraph:
        b = self.merge_expr()
        while self.accept("||"):
            b = parallel(b, self.merge_expr())
        return b

    def merge_expr(self) -> Bigraph:
        b = self.term()
        while self.tok.kind == "sym" and self.tok.text == "|":
            op = self.next()
            rhs = self.term()
            if b.n_roots == 0 or rhs.n_roots == 0:
                raise self.error("merge '|' needs terms with a region", op)
            b = merge(b, rhs)
        return b

    def term(self) -> Bigraph:
        t = self.tok
        if self.accept("/"):
            names = []
            if self.accept("{"):
                while True:
                    names.append(self.expect_kind("ident", "a name"))
                    if self.accept("}"):
                        break
                    self.expect(",", "',' or '}'")
            else:
                names.append(self.expect_kind("ident", "a name to close"))
            body = self.term()
            for n in names:
                if n.text not in body.outer_names:
                    raise self.error(f"cannot close {n.text}: not an outer name of the term", n)
            return close(body, [n.text for n in names])
        if t.kind == "cident":
            self.i += 1
            ctrl = self.controls.get(t.text)
            if ctrl is None:
                raise self.error(f"undeclared control {t.text}", t)
            names: list[str] = []
            if self.accept("{"):
                if not self.accept("}"):
                    while True:
                        names.append(self.expect_kind("ident", "a link name").text)
                        if self.accept("}"):
                            break
                        self.expect(",", "',' or '}'")
            if len(names) != ctrl.arity:
                raise self.error(
                    f"control {t.text} has arity {ctrl.arity} but {len(names)} link(s) given", t
                )
            dot = self.accept(".")
            if dot is None:
                return atom(ctrl, names)
            if ctrl.atomic:
                raise self.error(f"atomic control {t.text} cannot contain anything", dot)
            inner = self.term()
            if inner.n_roots != 1:
                raise self.error(f"nesting needs a term with one region, got {inner.n_roots}", dot)
            return nest(ion(ctrl, names), inner)
        if self.accept("id"):
            return site()
        if t.kind == "int":
            self.i += 1
            if t.text != "1":
                raise self.error(f"expected a term, found {t.text!r} (only '1' is a term)", t)
            return barren()
        if t.kind == "ident":
            self.i += 1
            b = self.bigraphs.get(t.text)
            if b is None:
                raise self.error(f"undefined bigraph {t.text}", t)
            return b
        if self.accept("("):
            b = self.expr()
            self.expect(")", "')'")
            return b
        raise self.error(f"expected a term, found {t.text!r}", t)

    # -- assembly ----------------------------------------------------------------------------------
    def build(self) -> BRS:
        for _, tok in self.categories.values():
            if tok.text not in self.controls:
                raise self.error(f"@category names undeclared control {tok.text}", tok)
        for tok in self.passive.values():
            if tok.text not in self.controls:
                raise self.error(f"@passive_control names undeclared control {tok.text}", tok)
        durations: dict[str, int] = {}
        tracks: dict[str, tuple[Directive, list[tuple[int, int]] | None]] = {}
        for d in self.directives:
            if d.name in ("category", "passive_control"):
                continue
            if d.name not in ("duration", "track"):
                raise BigraphSyntaxError(
                    f"unknown annotation @{d.name}; valid: @category, @duration, @track, "
                    "@passive_control",
                    self.path,
                    d.line,
                    d.col,
                )
            if not d.args:
                raise BigraphSyntaxError(f"@{d.name} needs a rule name", self.path, d.line, d.col)
            rule = d.args[0]
            if rule.text not in self.rule_parts:
                raise self.error(f"@{d.name} names undefined rule {rule.text}", rule)
            if d.name == "duration":
                if len(d.args) != 2 or not d.args[1].text.isdigit():
                    raise BigraphSyntaxError(
                        "@duration takes a rule name and a non-negative integer",
                        self.path,
                        d.line,
                        d.col,
                    )
                durations[rule.text] = int(d.args[1].text)
            else:
                tracks[rule.text] = (d, self._track_pairs(d))
        rules: dict[str, TrackingRule] = {}
        for name, (_tok, redex, reactum, inst) in self.rule_parts.items():
            if name in tracks:
                d, pairs = tracks[name]
                eta = tuple(pairs or ())
                bad = tracking_problem(redex, reactum, eta)
                if bad is not None:
                    k, why = bad
                    where = d.args[1 + 4 * k] if 1 + 4 * k < len(d.args) else d.args[0]
                    raise self.error(f"@track {name}: {why}", where)
            else:
                eta = default_tracking(redex, reactum)
            rules[name] = TrackingRule(
                name,
                redex,
                reactum,
                eta,
                durations.get(name, 1),
                tuple(inst) if inst is not None else None,
            )
        if self.init is None:
            raise self.error("missing 'begin brs init <state>; ... end' block", self.tokens[-1])
        if self.init.text not in self.bigraphs:
            raise self.error(f"undefined initial state {self.init.text}", self.init)
        init = self.bigraphs[self.init.text]
        if not init.is_ground:
            raise self.error(f"initial state {self.init.text} has sites or inner names", self.init)
        classes = []
        for klass in self.classes:
            for r in klass:
                if r.text not in rules:
                    valid = ", ".join(sorted(rules)) or "none defined"
                    raise self.error(f"unknown rule {r.text} in rules (defined: {valid})", r)
            classes.append(tuple(r.text for r in klass))
        for p in self.preds:
            if p.text not in self.bigraphs:
                raise self.error(f"undefined predicate {p.text}", p)
        return BRS(
            dict(self.controls),
            dict(self.bigraphs),
            rules,
            self.init.text,
            tuple(classes),
            tuple(p.text for p in self.preds),
            self.path,
        )

    def _track_pairs(self, d: Directive) -> list[tuple[int, int]] | None:
        args = d.args[1:]
        if len(args) == 1 and args[0].text == "-":
            return []
        pairs = []
        k = 0
        while k < len(args):
            chunk = args[k : k + 3]
            if (
                len(chunk) < 3
                or chunk[1].text != "->"
                or not chunk[0].text.isdigit()
                or not chunk[2].text.isdigit()
            ):
                bad = chunk[0] if chunk else d.args[0]
                raise self.error(
                    "@track expects 'reactum->redex' pairs separated by ',' (or '-')", bad
                )
            pairs.append((int(chunk[0].text), int(chunk[2].text)))
            k += 3
            if k < len(args):
                if args[k].text != ",":
                    raise self.error("expected ',' between @track pairs", args[k])
                k += 1
        return pairs


def parse_brs(text: str, path: str | Path | None = None) -> BRS:
    """Parse ``.big`` text (see the module docstring for the subset).

    Raises:
        BigraphSyntaxError: syntax or validation error, located by line and column.
    """
    p = _Parser(text, None if path is None else Path(path))
    p.parse()
    return p.build()


#: the shipped models (``airis/data/bigraphs/<name>.big``)
MODELS = ("intro", "example1", "example1_fixed", "example2", "warehouse", "warehouse3")


def model_path(name: str | Path) -> Path:
    """The ``.big`` file of a shipped model name (``"intro"``), or ``name`` as a path.

    Raises:
        InputError: ``name`` is neither a shipped model nor a path (a missing file that
            looks like a path is left to :func:`load_brs`, which names it).
    """
    text = str(name)
    if text in MODELS:
        return data_path("bigraphs", f"{text}.big")
    p = Path(text)
    if not text.strip() or (not p.exists() and not p.suffix and "/" not in text):
        raise InputError(f"no model {text!r}: give a .big file or one of {', '.join(MODELS)}")
    return p


def load_brs(path: str | Path) -> BRS:
    """Load a ``.big`` file (read through :func:`airis.core.io.read_text`).

    Raises:
        InputError: the file is missing, a folder, unreadable, binary or empty.
        BigraphSyntaxError: syntax or validation error, located by line and column.
    """
    return parse_brs(read_text(path), path)

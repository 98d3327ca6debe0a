"""The error policy: user-facing errors are AirisError subclasses, the CLI prints them as
one line with their exit code; everything else raised is a programmer error.

The source scan parses every module of ``src/airis`` with ``ast`` and resolves what each
``raise`` statement raises from the imported module's globals (classes directly;
functions and methods through their return annotation), so it does not depend on the
code paths the other tests happen to exercise.
"""

from __future__ import annotations

import ast
import builtins
import importlib
import inspect
import typing
from pathlib import Path

import click
import pytest
from typer.testing import CliRunner

import airis
from airis.errors import AirisError, InfeasibleError, InputError, RobotModelError

SRC = Path(airis.__file__).parent

#: builtin classes that signal a programmer error (bad argument, broken invariant, ...)
PROGRAMMER_ERRORS = (
    ValueError,
    TypeError,
    RuntimeError,
    NotImplementedError,
    ImportError,
    KeyError,
    AssertionError,
)
#: how a Typer command ends with an exit code (the CLI's AirisError handler raises it)
CLI_EXIT = (click.exceptions.Exit,)


def module_name(path: Path) -> str:
    rel = path.relative_to(SRC.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def source_files() -> list[Path]:
    return sorted(p for p in SRC.rglob("*.py") if "__pycache__" not in p.parts)


class RaiseScanner(ast.NodeVisitor):
    """Collects (line, node, enclosing class, enclosing functions) for every raise."""

    def __init__(self) -> None:
        self.found: list[tuple[int, ast.expr | None, str | None, tuple[ast.AST, ...]]] = []
        self._cls: list[str] = []
        self._fn: list[ast.AST] = []

    def visit_ClassDef(self, node: ast.ClassDef) -> None:
        self._cls.append(node.name)
        self.generic_visit(node)
        self._cls.pop()

    def visit_FunctionDef(self, node) -> None:
        self._fn.append(node)
        self.generic_visit(node)
        self._fn.pop()

    visit_AsyncFunctionDef = visit_FunctionDef

    def visit_Raise(self, node: ast.Raise) -> None:
        cls = self._cls[-1] if self._cls else None
        self.found.append((node.lineno, node.exc, cls, tuple(self._fn)))
        self.generic_visit(node)


def resolve_chain(expr: ast.expr, namespace: dict):
    """The object of a Name / dotted Attribute looked up in a namespace, else KeyError."""
    if isinstance(expr, ast.Name):
        if expr.id in namespace:
            return namespace[expr.id]
        if hasattr(builtins, expr.id):
            return getattr(builtins, expr.id)
        raise KeyError(expr.id)
    if isinstance(expr, ast.Attribute):
        base = resolve_chain(expr.value, namespace)
        try:
            return getattr(base, expr.attr)
        except AttributeError:
            raise KeyError(expr.attr) from None
    raise KeyError(ast.dump(expr))


def local_type(var: str, fns: tuple[ast.AST, ...], namespace: dict):
    """The class of a local (or closure) variable: a parameter annotation or
    ``var = Class(...)`` in the innermost enclosing function that binds it."""
    for fn in reversed(fns):
        for arg in [*fn.args.posonlyargs, *fn.args.args, *fn.args.kwonlyargs]:
            if arg.arg == var and arg.annotation is not None:
                ann = arg.annotation
                if isinstance(ann, ast.Constant) and isinstance(ann.value, str):
                    ann = ast.parse(ann.value, mode="eval").body
                return resolve_chain(ann, namespace)
        for node in ast.walk(fn):
            if (
                isinstance(node, ast.Assign)
                and len(node.targets) == 1
                and isinstance(node.targets[0], ast.Name)
                and node.targets[0].id == var
                and isinstance(node.value, ast.Call)
            ):
                return resolve_chain(node.value.func, namespace)
    raise KeyError(var)


def with_local_imports(namespace: dict, fns: tuple[ast.AST, ...]) -> dict:
    """The module namespace plus the ``import``s done inside the enclosing functions."""
    ns = dict(namespace)
    for fn in fns:
        for node in ast.walk(fn):
            if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                mod = importlib.import_module(node.module)
                for alias in node.names:
                    if hasattr(mod, alias.name):
                        ns[alias.asname or alias.name] = getattr(mod, alias.name)
            elif isinstance(node, ast.Import):
                for alias in node.names:
                    top = importlib.import_module(alias.name)
                    if alias.asname:
                        ns[alias.asname] = top
                    else:
                        ns[alias.name.split(".")[0]] = importlib.import_module(
                            alias.name.split(".")[0]
                        )
    return ns


def raised_class(callee, module) -> type:
    """What a raised object is: the class itself, or a factory's return annotation."""
    if inspect.isclass(callee):
        return callee
    hints = typing.get_type_hints(callee, globalns=vars(module))
    ret = hints.get("return")
    if not inspect.isclass(ret):
        raise KeyError(f"{callee!r} has no class return annotation")
    return ret


def classify(exc: ast.expr | None, cls: str | None, fns, module):
    """``("reraise", None)`` or ``("class", type)``; KeyError when unresolvable."""
    ns = with_local_imports(vars(module), fns)
    if exc is None:
        return "reraise", None
    target = exc.func if isinstance(exc, ast.Call) else exc
    if not isinstance(exc, ast.Call) and isinstance(exc, ast.Name) and exc.id not in ns:
        if not hasattr(builtins, exc.id):
            return "reraise", None  # ``raise err`` of a caught / stored exception
    if isinstance(target, ast.Attribute) and isinstance(target.value, ast.Name):
        owner = target.value.id
        if owner not in ns and not hasattr(builtins, owner):
            holder = ns[cls] if owner == "self" and cls else local_type(owner, fns, ns)
            return "class", raised_class(getattr(holder, target.attr), module)
    return "class", raised_class(resolve_chain(target, ns), module)


def scan() -> tuple[list[str], list[str], int]:
    offenders, unresolved, checked = [], [], 0
    for path in source_files():
        module = importlib.import_module(module_name(path))
        scanner = RaiseScanner()
        scanner.visit(ast.parse(path.read_text(encoding="utf-8"), filename=str(path)))
        for line, exc, cls, fns in scanner.found:
            where = f"{path.relative_to(SRC.parent)}:{line}"
            try:
                kind, klass = classify(exc, cls, fns, module)
            except (KeyError, AttributeError, NameError, TypeError) as err:
                unresolved.append(f"{where}: {err}")
                continue
            if kind == "reraise":
                continue
            checked += 1
            ok = issubclass(klass, (AirisError, *PROGRAMMER_ERRORS)) or (
                module.__name__.startswith("airis.cli") and issubclass(klass, CLI_EXIT)
            )
            if not ok:
                offenders.append(f"{where}: raises {klass.__module__}.{klass.__qualname__}")
    return offenders, unresolved, checked


def test_every_raise_is_an_airis_error_or_a_programmer_error():
    offenders, unresolved, checked = scan()
    assert checked > 50  # the scan does see the package's raises
    assert not unresolved, "cannot tell what these raise:\n" + "\n".join(unresolved)
    assert not offenders, "raises outside the error policy:\n" + "\n".join(offenders)


def test_scanner_flags_a_foreign_exception(tmp_path, monkeypatch):
    """The scan resolves and rejects what the policy forbids (control for the test above)."""
    pkg = tmp_path / "fakepkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "mod.py").write_text(
        "import subprocess\n"
        "from airis.errors import InputError\n"
        "class Reader:\n"
        "    def fail(self, m: str) -> OSError:\n"
        "        return OSError(m)\n"
        "    def go(self):\n"
        "        raise self.fail('x')\n"
        "def a():\n"
        "    raise subprocess.CalledProcessError(1, 'x')\n"
        "def b(r: Reader):\n"
        "    raise r.fail('y')\n"
        "def c():\n"
        "    raise InputError('fine')\n"
        "def d():\n"
        "    try:\n"
        "        pass\n"
        "    except OSError as err:\n"
        "        raise err\n"
        "def e():\n"
        "    from subprocess import CalledProcessError as CPE\n"
        "    raise CPE(1, 'x')\n"
        "def f(r: Reader):\n"
        "    def inner():\n"
        "        raise r.fail('z')\n"
        "    return inner\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(f"{__name__}.SRC", pkg)
    offenders, unresolved, checked = scan()
    assert unresolved == []
    assert checked == 6
    assert sorted(int(o.split(":")[1]) for o in offenders) == [7, 9, 11, 21, 24]


def test_error_classes_and_exit_codes():
    assert issubclass(InputError, AirisError) and InputError.exit_code == 2
    assert issubclass(InfeasibleError, AirisError) and InfeasibleError.exit_code == 1
    assert issubclass(RobotModelError, AirisError) and RobotModelError.exit_code == 1
    e = InputError("bad value", path="x.yaml", line=3)
    assert str(e) == "x.yaml:3: bad value" and e.line == 3
    assert InfeasibleError("nothing", "reach").reason == "reach"


@pytest.fixture(scope="module")
def runner():
    return CliRunner()


def test_cli_turns_an_input_error_into_one_line_and_exit_2(runner):
    from airis.cli.main import app

    r = runner.invoke(app, ["placement", "--trajectory", "/nonexistent.tum"])
    assert r.exit_code == 2
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith("error: ") and "/nonexistent.tum" in lines[0]
    assert "not found" in lines[0]
    assert "Traceback" not in r.output and "Traceback" not in r.stderr
    assert r.stdout == ""

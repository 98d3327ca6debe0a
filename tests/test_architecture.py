"""The layering rules, read from the import graph of ``src/airis`` (ast, no imports run).

* no import cycles between modules (package ``__init__`` re-exports aside);
* no system imports another system, core imports no system;
* no private name (``_x``) imported from another module;
* every core module is listed in ``core/README.md`` with its system users, and has at
  least two users or a named reason (``reason: ...``) there.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

import airis
from airis.systems import SYSTEMS

SRC = Path(airis.__file__).parent
SYSTEM_NAMES = {s.name for s in SYSTEMS}
NOT_SYSTEMS = {"core", "cli", "errors", "systems", "data"}


def _modules() -> dict[str, Path]:
    mods = {}
    for f in SRC.rglob("*.py"):
        parts = list(f.relative_to(SRC.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        mods[".".join(parts)] = f
    return mods


MODS = _modules()


def _edges() -> tuple[dict[str, set[str]], list[str]]:
    edges: dict[str, set[str]] = {}
    private: list[str] = []
    for name, f in MODS.items():
        tree = ast.parse(f.read_text(encoding="utf-8"))
        pkg = name if f.name == "__init__.py" else name.rsplit(".", 1)[0]
        out: set[str] = set()
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    up = pkg.split(".")[: len(pkg.split(".")) - node.level + 1]
                    base = ".".join(up + ([base] if base else []))
                if not base.startswith("airis"):
                    continue
                for a in node.names:
                    full = f"{base}.{a.name}"
                    target = full if full in MODS else base
                    if target in MODS and target != name:
                        out.add(target)
                    if a.name.startswith("_") and not a.name.startswith("__"):
                        private.append(f"{name} imports {a.name} from {base}")
            elif isinstance(node, ast.Import):
                out |= {a.name for a in node.names if a.name in MODS and a.name != name}
        # ``mod._private`` through a module bound by an import (``from airis.x import y``)
        bound = {}
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("airis"):
                for a in node.names:
                    if f"{node.module}.{a.name}" in MODS:
                        bound[a.asname or a.name] = f"{node.module}.{a.name}"
            elif isinstance(node, ast.Import):
                for a in node.names:
                    if a.asname and a.name in MODS:
                        bound[a.asname] = a.name
        for node in ast.walk(tree):
            if (
                isinstance(node, ast.Attribute)
                and isinstance(node.value, ast.Name)
                and node.value.id in bound
                and node.attr.startswith("_")
                and not node.attr.startswith("__")
            ):
                private.append(f"{name} uses {node.attr} of {bound[node.value.id]}")
        edges[name] = out
    return edges, private


EDGES, PRIVATE = _edges()


def _system(mod: str) -> str | None:
    parts = mod.split(".")
    return parts[1] if len(parts) > 1 and parts[1] not in NOT_SYSTEMS else None


def _is_core(mod: str) -> bool:
    return mod.split(".")[1:2] == ["core"]


def _cycles() -> list[list[str]]:
    """Strongly connected components of size > 1 (Tarjan), ignoring ``__init__`` edges."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    comps: list[list[str]] = []
    counter = [0]

    def visit(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in EDGES.get(v, ()):
            if MODS[w].name == "__init__.py" or MODS[v].name == "__init__.py":
                continue
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                comps.append(sorted(comp))

    for v in sorted(EDGES):
        if v not in index:
            visit(v)
    return comps


def test_no_import_cycles():
    assert _cycles() == []


def test_layers():
    bad = []
    for a, outs in EDGES.items():
        for b in outs:
            if _is_core(a) and _system(b):
                bad.append(f"core imports a system: {a} -> {b}")
            if _system(a) and _system(b) and _system(a) != _system(b):
                bad.append(f"system imports another system: {a} -> {b}")
    assert bad == []


def test_no_private_imports_across_modules():
    assert PRIVATE == []


def test_every_package_is_a_registered_system_or_a_layer():
    pkgs = {p.name for p in SRC.iterdir() if (p / "__init__.py").is_file()}
    assert pkgs - NOT_SYSTEMS <= SYSTEM_NAMES


def core_units() -> dict[str, set[str]]:
    """Core module (a file, or a subpackage as one unit) → the systems importing it."""
    users: dict[str, set[str]] = {}
    for m in MODS:
        if _is_core(m) and m != "airis.core":
            users.setdefault(".".join(m.split(".")[:3]), set())
    for a, outs in EDGES.items():
        for b in outs:
            if _is_core(b) and b != "airis.core" and _system(a):
                users[".".join(b.split(".")[:3])].add(_system(a))
    return users


def readme_rows() -> dict[str, str]:
    text = (SRC / "core" / "README.md").read_text(encoding="utf-8")
    rows = {}
    for line in text.splitlines():
        m = re.match(r"\|\s*`([a-z_][a-z0-9_]*)`\s*\|(.*)\|\s*$", line)
        if m:
            rows[m.group(1)] = m.group(2)
    return rows


@pytest.mark.parametrize("module", sorted(core_units()))
def test_core_module_listed_with_users_or_reason(module):
    short = module.rsplit(".", 1)[1]
    rows = readme_rows()
    assert short in rows, f"{short} missing from src/airis/core/README.md"
    users = core_units()[module]
    listed = set(re.findall(r"\b([a-z_]+)\b", rows[short].split("|")[-1])) & SYSTEM_NAMES
    assert users == listed, f"{short}: README lists {sorted(listed)}, imported by {sorted(users)}"
    if len(users) < 2:
        assert "reason:" in rows[short], f"{short} has {len(users)} system user(s), no reason"


def test_readme_lists_no_missing_core_module():
    units = {m.rsplit(".", 1)[1] for m in core_units()}
    assert set(readme_rows()) <= units

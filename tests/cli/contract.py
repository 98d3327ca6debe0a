"""Shared machinery of the contract tests (:mod:`tests.cli.test_contract`).

Each registered system has ``tests/<system>/cli_cases.py`` with:

* ``COMMAND``: the command words (``["rrt"]``, ``["bigraph", "explore"]``);
* ``POSITIONAL``: default positional arguments (``["intro"]``), default none;
* ``QUICK_ARGS``: options that make a run take a few seconds (the contract tests' "quick
  mode"; the command with no arguments at all is a slow test of its own);
* ``SEEDED``: the command takes ``--seed`` (default True);
* ``TIMING_KEYS``: JSON keys whose values are wall times (removed before comparing runs);
* ``FILE_FLAGS``: ``{flag: FileInput(...)}`` for every input file the command reads
  (``""`` for the positional argument): missing, empty, binary and truncated files;
* ``NUMBER_FLAGS``: ``{flag: [bad values]}`` (``None``: NaN, inf, -1 and 1e300);
* ``OUTPUT_DIRS`` (default ``["--out", "--plot"]``) and ``OUTPUT_FILES`` (``--program``,
  ...): a read-only folder, and a file where a folder is expected (or the reverse);
* ``EXTRA_CASES``: the system's own :class:`Case` list.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType
from typing import Any

from typer.testing import CliRunner

#: a folder nobody can create files in, root included (procfs)
READ_ONLY = Path("/proc/airis-read-only")
DEFAULT_BAD_NUMBERS = ("nan", "inf", "-1", "1e300")

_runner = CliRunner()


def invoke(args: Sequence[str]):
    from airis.cli.main import app

    return _runner.invoke(app, [str(a) for a in args])


def cases_module(system: str) -> ModuleType:
    return importlib.import_module(f"tests.{system}.cli_cases")


@dataclass(frozen=True)
class FileInput:
    """An input file flag: its suffix and a valid sample (truncated for one case)."""

    suffix: str
    sample: Path | None = None
    #: bytes of a truncated file; default: the sample's first half (cut mid-line)
    truncated: bytes | None = None


@dataclass(frozen=True)
class Case:
    """One bad-input case.

    Attributes:
        id: short name for the test id.
        args: extra arguments, after COMMAND, POSITIONAL and QUICK_ARGS; ``{tmp}`` is the
            test's folder.
        exit_code: 2 for bad input, 1 for an infeasible task.
        needles: substrings the one error line must contain (``{tmp}`` expanded).
        positional: replaces POSITIONAL when given.
        setup: creates the case's input files in the test folder.
        quick: append QUICK_ARGS (default) before ``args``.
        command: replaces COMMAND (another sub-command of the same system).
        files: input files to create, name → bytes.
    """

    id: str
    args: Sequence[str] = ()
    exit_code: int = 2
    needles: Sequence[str] = ()
    positional: Sequence[str] | None = None
    setup: Callable[[Path], Any] | None = None
    quick: bool = True
    files: dict[str, bytes] = field(default_factory=dict)
    command: Sequence[str] | None = None

    def _fmt(self, s: str, tmp: Path) -> str:
        return s.replace("{tmp}", str(tmp))

    def argv(self, cc: ModuleType, tmp: Path) -> list[str]:
        for name, data in self.files.items():
            (tmp / name).write_bytes(data)
        if self.setup is not None:
            self.setup(tmp)
        pos = self.positional if self.positional is not None else getattr(cc, "POSITIONAL", [])
        quick = list(getattr(cc, "QUICK_ARGS", [])) if self.quick else []
        cmd = self.command if self.command is not None else cc.COMMAND
        return [*cmd, *(self._fmt(p, tmp) for p in pos), *quick,
                *(self._fmt(a, tmp) for a in self.args)]  # fmt: skip

    def expected(self, tmp: Path) -> list[str]:
        return [self._fmt(n, tmp) for n in self.needles]


BINARY = bytes(range(256)) * 4


def _file_cases(flag: str, spec: FileInput) -> list[Case]:
    sfx = spec.suffix
    name = flag.lstrip("-") or "arg"

    def put(fname: str, data: bytes) -> dict[str, bytes]:
        return {fname: data}

    def use(fname: str) -> dict[str, Any]:
        path = "{tmp}/" + fname
        if flag:
            return {"args": [flag, path]}
        return {"positional": [path]}

    out = [
        Case(f"{name}-missing", needles=[f"missing{sfx}"], **use(f"missing{sfx}")),
        Case(f"{name}-empty", files=put(f"empty{sfx}", b""), needles=[f"empty{sfx}"],
             **use(f"empty{sfx}")),
        Case(f"{name}-binary", files=put(f"binary{sfx}", BINARY), needles=[f"binary{sfx}"],
             **use(f"binary{sfx}")),
        Case(f"{name}-folder", setup=lambda t: (t / f"folder{sfx}").mkdir(),
             needles=[f"folder{sfx}"], **use(f"folder{sfx}")),
    ]  # fmt: skip
    cut = spec.truncated
    if cut is None and spec.sample is not None:
        data = Path(spec.sample).read_bytes()
        cut = data[: len(data) // 2]
    if cut is not None:
        out.append(Case(f"{name}-truncated", files=put(f"truncated{sfx}", cut),
                        needles=[f"truncated{sfx}"], **use(f"truncated{sfx}")))  # fmt: skip
    return out


def bad_input_cases(system: str) -> list[Case]:
    """Every generated case of ``system`` plus its EXTRA_CASES."""
    cc = cases_module(system)
    cases: list[Case] = []
    for flag, spec in getattr(cc, "FILE_FLAGS", {}).items():
        cases += _file_cases(flag, spec)
    for flag, values in getattr(cc, "NUMBER_FLAGS", {}).items():
        for v in values or DEFAULT_BAD_NUMBERS:
            cases.append(Case(f"{flag.lstrip('-')}={v}", args=[f"{flag}={v}"], needles=[flag]))
    if getattr(cc, "SEEDED", True):
        cases.append(Case("seed=-1", args=["--seed=-1"], needles=["--seed"]))
    for flag in getattr(cc, "OUTPUT_DIRS", ["--out", "--plot"]):
        n = flag.lstrip("-")
        cases.append(Case(f"{n}-read-only", args=[flag, str(READ_ONLY / "run")], needles=[flag]))
        cases.append(Case(f"{n}-is-a-file", files={"afile": b"x"}, args=[flag, "{tmp}/afile"],
                          needles=[flag]))  # fmt: skip
    for flag, suffix in getattr(cc, "OUTPUT_FILES", {}).items():
        n = flag.lstrip("-")
        cases.append(Case(f"{n}-read-only", args=[flag, str(READ_ONLY / f"x{suffix}")],
                          needles=[flag]))  # fmt: skip
        cases.append(Case(f"{n}-is-a-folder", setup=lambda t: (t / "adir").mkdir(),
                          args=[flag, "{tmp}/adir"], needles=[flag]))  # fmt: skip
    cases += list(getattr(cc, "EXTRA_CASES", []))
    ids = [c.id for c in cases]
    assert len(ids) == len(set(ids)), f"duplicate case ids in {system}: {ids}"
    return cases


def snapshot(folder: Path) -> dict[str, int]:
    """Every file below ``folder`` with its size (to check that nothing was written)."""
    return {
        str(p.relative_to(folder)): p.stat().st_size
        for p in sorted(folder.rglob("*"))
        if p.is_file() or p.is_dir()
    }


def strip_timing(doc: Any, keys: set[str]) -> Any:
    """``doc`` without the timing keys (at any depth); every key ending ``_s`` or ``_ms``
    that is in ``keys`` or in the default set is removed."""
    default = {"elapsed_s", "runtime_s", "time_s", "wall_s", "stage_s"}
    drop = keys | default
    if isinstance(doc, dict):
        return {k: strip_timing(v, keys) for k, v in doc.items() if k not in drop}
    if isinstance(doc, list):
        return [strip_timing(v, keys) for v in doc]
    return doc

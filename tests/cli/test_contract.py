"""The system contract, checked on every registered system's command.

Each system's ``tests/<system>/cli_cases.py`` describes its command (see
:mod:`tests.cli.contract`); this file applies the same checks to all of them:

* the command with no arguments runs on its shipped default (a slow test);
* a quick run (``QUICK_ARGS``) exits 0 and ``--json`` prints only JSON;
* ``--out DIR`` writes ``config.json`` and ``result.json`` whose result is the ``--json``
  document;
* the same seeded run twice gives identical JSON apart from timing fields;
* the bad-input matrix: missing/empty/binary/truncated files, NaN/inf/huge/negative
  numbers, ``--seed -1``, output paths in a read-only folder and a folder where a file is
  expected, and the system's own cases: exit 2 (1 for an infeasible task), one stderr
  line naming the file or flag, no traceback, nothing written.
"""

from __future__ import annotations

import json

import pytest

from airis.systems import registered
from tests.cli.contract import (
    Case,
    bad_input_cases,
    cases_module,
    invoke,
    snapshot,
    strip_timing,
)

SYSTEMS = [s.name for s in registered()]


@pytest.mark.parametrize("system", SYSTEMS)
def test_quick_run_json_and_out(system, tmp_path, monkeypatch):
    cc = cases_module(system)
    monkeypatch.chdir(tmp_path)
    base = [*cc.COMMAND, *getattr(cc, "POSITIONAL", []), *cc.QUICK_ARGS]
    r = invoke([*base, "--json"])
    assert r.exit_code == 0, r.output + r.stderr
    doc = json.loads(r.stdout)  # only JSON on stdout
    assert isinstance(doc, dict) and doc
    out = tmp_path / "run"
    r = invoke([*base, "--out", str(out)])
    assert r.exit_code == 0, r.output + r.stderr
    config = json.loads((out / "config.json").read_text())
    result = json.loads((out / "result.json").read_text())
    assert isinstance(config, dict) and config
    ignore = set(getattr(cc, "TIMING_KEYS", ()))
    assert strip_timing(result, ignore) == strip_timing(doc, ignore)


@pytest.mark.slow
@pytest.mark.parametrize("system", SYSTEMS)
def test_runs_with_no_arguments(system, tmp_path, monkeypatch):
    """The shipped default: the command alone (``airis rrt``, ``airis bigraph explore``)."""
    cc = cases_module(system)
    monkeypatch.chdir(tmp_path)
    r = invoke(cc.COMMAND)
    assert r.exit_code == 0, r.output + r.stderr
    assert r.stdout.strip()
    assert list(tmp_path.iterdir()) == [], "a run without --out/--plot writes no file"


@pytest.mark.parametrize("system", SYSTEMS)
def test_seeded_runs_are_identical(system, tmp_path, monkeypatch):
    cc = cases_module(system)
    monkeypatch.chdir(tmp_path)
    seed = [] if not getattr(cc, "SEEDED", True) else ["--seed", "7"]
    docs = []
    for _ in range(2):
        r = invoke([*cc.COMMAND, *getattr(cc, "POSITIONAL", []), *cc.QUICK_ARGS, *seed, "--json"])
        assert r.exit_code == 0, r.output + r.stderr
        docs.append(strip_timing(json.loads(r.stdout), set(getattr(cc, "TIMING_KEYS", ()))))
    assert docs[0] == docs[1]


def _all_cases() -> list:
    params = []
    for system in SYSTEMS:
        for case in bad_input_cases(system):
            params.append(pytest.param(system, case, id=f"{system}-{case.id}"))
    return params


@pytest.mark.parametrize(("system", "case"), _all_cases())
def test_bad_input(system: str, case: Case, tmp_path, monkeypatch):
    cc = cases_module(system)
    monkeypatch.chdir(tmp_path)
    argv = case.argv(cc, tmp_path)
    before = snapshot(tmp_path)
    r = invoke(argv)
    assert "Traceback" not in r.output + r.stderr, r.output + r.stderr
    assert r.exit_code == case.exit_code, f"exit {r.exit_code}: {r.stderr}{r.output}"
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), r.stderr
    for needle in case.expected(tmp_path):
        assert needle in lines[0], f"{needle!r} not in {lines[0]!r}"
    assert r.stdout.strip() == "", r.stdout
    assert snapshot(tmp_path) == before, "the failing run wrote files"

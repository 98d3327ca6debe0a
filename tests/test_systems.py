"""The registry is the one list of systems: the README's status table, ``airis --help``,
``airis reproduce --list`` and the packages all agree with it."""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import json
import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

import airis
from airis.cli.main import app
from airis.systems import SYSTEMS, get, registered

README = Path(airis.__file__).parents[2] / "README.md"
runner = CliRunner()


def readme_status_rows() -> dict[str, list[str]]:
    rows = {}
    for line in README.read_text(encoding="utf-8").splitlines():
        cells = [c.strip().strip("*").strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 4 and re.fullmatch(r"\d\d", cells[0]):
            rows[cells[0]] = cells
    return rows


def test_readme_status_table_matches_the_registry():
    rows = readme_status_rows()
    assert sorted(rows) == sorted(s.paper for s in SYSTEMS)
    for s in SYSTEMS:
        _paper, title, where, status = rows[s.paper]
        assert title == s.title, s.name
        assert status == s.status, s.name
        assert f"`{s.name}`" in where, s.name
        if s.command:
            assert f"`airis {s.command}`" in where, s.name


@pytest.mark.parametrize("info", registered(), ids=lambda s: s.name)
def test_done_system_follows_the_contract(info):
    options = info.module("options")
    pipeline = info.module("pipeline")
    result = info.module("result")
    reproduce = info.module("reproduce")
    assert dataclasses.is_dataclass(options.Options)
    assert options.Options.__dataclass_params__.frozen, "Options is a frozen dataclass"
    options.Options()  # the shipped default is valid
    params = inspect.signature(pipeline.run).parameters
    assert list(params)[:2] == ["options", "progress"]
    assert hasattr(result.Result, "to_json") and hasattr(result.Result, "write")
    sig = inspect.signature(reproduce.section).parameters
    assert {"budget", "executor", "out", "progress"} <= set(sig)
    assert importlib.import_module(info.package).__doc__, "the package docstring names its paper"


def test_help_lists_every_system_and_version():
    import typer

    commands = set(typer.main.get_command(app).commands)
    assert commands == {s.command for s in registered()} | {"reproduce"}
    r = runner.invoke(app, ["--help"])
    assert r.exit_code == 0
    for s in SYSTEMS:
        assert s.title in r.output
    r = runner.invoke(app, ["--version"])
    assert r.exit_code == 0 and r.output.strip() == f"airis {airis.__version__}"


def test_reproduce_list_comes_from_the_registry():
    r = runner.invoke(app, ["reproduce", "--list", "--json"])
    assert r.exit_code == 0
    assert [d["name"] for d in json.loads(r.stdout)] == [s.name for s in SYSTEMS]


def test_unknown_system_is_one_line():
    r = runner.invoke(app, ["reproduce", "--systems", "nope", "--out", "x"])
    assert r.exit_code == 2
    assert r.stderr.strip().startswith("error: --systems: unknown system 'nope'")
    assert get("rrt").name == "planning"

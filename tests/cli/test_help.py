"""Every command's help reads as plain text: no RST markup, summaries not cut
mid-sentence, defaults stated once (by Typer, not again in the help string)."""

from __future__ import annotations

import re

import pytest
import typer
from typer.testing import CliRunner

from airis.cli.main import app

runner = CliRunner()


def _commands() -> list[list[str]]:
    root = typer.main.get_command(app)
    out = []

    def walk(cmd, path: list[str]) -> None:
        out.append(path)
        if hasattr(cmd, "commands"):  # a group (Typer vendors its own click classes)
            for name, sub in cmd.commands.items():
                walk(sub, [*path, name])

    walk(root, [])
    return out


@pytest.mark.parametrize("path", _commands(), ids=lambda p: " ".join(p) or "airis")
def test_help_is_plain_text(path):
    r = runner.invoke(app, [*path, "--help"], env={"COLUMNS": "100"})
    assert r.exit_code == 0, r.output
    text = r.output
    assert "``" not in text and ":func:" not in text and ":class:" not in text
    assert not re.search(r"\(default[: ]", text, re.I), "defaults are stated by Typer"
    for line in text.splitlines():  # command summaries are not cut at an abbreviation
        m = re.match(r"\s{2}(\S+)\s{2,}(.*)$", line)
        if m and not m.group(1).startswith("-"):
            summary = m.group(2).removesuffix("...")
            assert not re.search(r"\b(Sec|Eq|Eqs|Fig|e\.g|i\.e|et al)\.$", summary), line

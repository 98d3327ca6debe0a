"""The contract's shared pieces: run folders are all-or-nothing, sections render."""

from __future__ import annotations

import json
from dataclasses import dataclass

import pytest

from airis.core.report import Report
from airis.core.system import Section, render_section, write_run_dir


@dataclass(frozen=True)
class Opts:
    step: float = 0.1
    name: str = "x"


def test_run_folder_holds_config_result_and_artifacts(tmp_path):
    def artifacts(folder):
        (folder / "sub").mkdir()
        (folder / "sub" / "plot.png").write_bytes(b"png")
        return [folder / "sub" / "plot.png"]

    run = tmp_path / "a" / "run"
    written = write_run_dir(run, config=Opts(), result={"ok": 1}, artifacts=artifacts)
    assert sorted(p.relative_to(run).as_posix() for p in written) == [
        "config.json", "result.json", "sub/plot.png"]  # fmt: skip
    assert json.loads((run / "config.json").read_text()) == {"step": 0.1, "name": "x"}
    assert json.loads((run / "result.json").read_text()) == {"ok": 1}
    assert [p.name for p in run.iterdir() if p.name.startswith(".")] == []  # no stage left


def test_a_failing_artifact_leaves_nothing(tmp_path):
    def boom(folder):
        (folder / "half.csv").write_text("t,q0\n")
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        write_run_dir(tmp_path / "run", config={}, result={}, artifacts=boom)
    assert list(tmp_path.iterdir()) == []  # the folder it created is gone too


def test_a_failing_run_keeps_an_existing_folder_as_it_was(tmp_path):
    run = tmp_path / "run"
    run.mkdir()
    (run / "old.txt").write_text("keep")

    def boom(folder):
        raise RuntimeError("bug")

    with pytest.raises(RuntimeError):
        write_run_dir(run, config={}, result={}, artifacts=boom)
    assert [p.name for p in run.iterdir()] == ["old.txt"]


def test_the_current_folder_as_run_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    write_run_dir(".", config={"a": 1}, result={"b": 2})
    assert sorted(p.name for p in tmp_path.iterdir()) == ["config.json", "result.json"]


def test_render_section_reduced_and_error():
    body = Report("")
    body.table(["x"], [[1]])
    r = Report("t")
    render_section(r, Section("demo", "Paper 99: demo", "quick", ["10 of 100 trials"], body))
    render_section(r, Section("bad", "Paper 98: bad", error="boom"))
    html = r.html()
    assert "10 of 100 trials" in html and "<table>" in html
    assert '<p class="bad">error: boom</p>' in html

"""``airis reproduce`` checks every option before the first system starts: a bad one is one
line, exit 2, and nothing is written (issue 10: ``--rrt-trials 0`` was refused only after
the placement grids had run and written their figures)."""

from __future__ import annotations

import pytest

from tests.cli.contract import READ_ONLY, invoke, snapshot


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--rrt-trials", "0"], "--rrt-trials"),
        (["--rrt-trials=-3"], "--rrt-trials"),
        (["--step", "nan"], "--step"),
        (["--step", "inf"], "--step"),
        (["--step=-0.1"], "--step"),
        (["--step", "0.001", "--systems", "planning,placement"], "--step"),
        (["--rrt-trials", "5", "--systems", "bigraphs"], "--rrt-trials"),
        (["--runs", "Q7"], "Q7"),
        (["--runs", ","], "--runs"),
        (["--systems", "nope"], "--systems"),
        (["--systems", ","], "--systems"),
        (["--workers", "0"], "--workers"),
        (["--address", "auto"], "--address"),
        (["--out", str(READ_ONLY / "x")], "--out"),
        (["--out", "{tmp}/afile"], "--out"),
    ],
)
def test_bad_option_before_any_work(args, needle, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "afile").write_text("x")
    before = snapshot(tmp_path)
    argv = [a.replace("{tmp}", str(tmp_path)) for a in args]
    r = invoke(["reproduce", *argv])
    assert r.exit_code == 2, r.output + r.stderr
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and needle in lines[0], r.stderr
    assert "Traceback" not in r.output
    assert snapshot(tmp_path) == before


def test_a_failing_system_gets_a_red_section_and_the_others_run(tmp_path, monkeypatch):
    """One system raising does not stop the next; the report shows its error; exit 1."""
    import json

    from airis.systems import get

    info = get("bigraphs")
    mod = info.module("reproduce")

    def broken(*args, **kwargs):
        raise RuntimeError("boom in the test")

    monkeypatch.setattr(mod, "section", broken)
    out = tmp_path / "out"
    r = invoke(["reproduce", "--systems", "bigraphs,planning", "--rrt-trials", "1",
                "--out", str(out), "--executor", "inprocess"])  # fmt: skip
    assert r.exit_code == 1
    res = json.loads((out / "results.json").read_text())
    assert res["reproduce"]["systems"]["bigraphs"]["error"].endswith("boom in the test")
    assert res["reproduce"]["systems"]["planning"]["error"] is None
    html = (out / "report.html").read_text()
    assert 'class="bad"' in html and "boom in the test" in html

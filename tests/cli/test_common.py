"""The shared CLI pieces: output checks before work, flags for library parameters, one
line for click's usage errors."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
import typer

from airis.cli.common import (
    check_out_dir,
    check_output_file,
    check_plot,
    error_line,
    executor_for,
    handle_errors,
)
from airis.errors import InputError
from tests.cli.contract import READ_ONLY, invoke


def test_out_dir_rules(tmp_path):
    assert check_out_dir(None) is None
    assert check_out_dir(tmp_path / "new" / "run") == tmp_path / "new" / "run"
    (tmp_path / "f").write_text("x")
    with pytest.raises(InputError, match="--out must be a folder"):
        check_out_dir(tmp_path / "f")
    with pytest.raises(InputError, match="is a file"):
        check_out_dir(tmp_path / "f" / "run")
    with pytest.raises(InputError, match="cannot write"):
        check_out_dir(READ_ONLY / "run")
    assert not (tmp_path / "new").exists()  # checking writes nothing


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into any folder")
def test_read_only_folder_for_a_normal_user(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    inner = ro / "existing"
    inner.mkdir()
    ro.chmod(0o555)
    try:
        with pytest.raises(InputError, match="cannot write"):
            check_out_dir(ro / "run")
        assert check_out_dir(inner) == inner  # writable itself: runs stage inside it
    finally:
        ro.chmod(0o755)


def test_plot_and_output_files(tmp_path):
    t = check_plot(tmp_path / "figs")
    assert not t.single and t.file("a.png") == tmp_path / "figs" / "a.png"
    t = check_plot(tmp_path / "main.PNG")
    assert t.single and t.file("a.png") == tmp_path / "main.PNG"
    with pytest.raises(InputError, match="PNG"):
        check_plot(tmp_path / "fig.svg")
    with pytest.raises(InputError, match="not a folder"):
        check_output_file(tmp_path, "--program")
    with pytest.raises(InputError, match=r"\.csv"):
        check_output_file(tmp_path / "p.txt", "--program", suffixes=(".csv",))


def test_executor_flags():
    with pytest.raises(InputError, match="--workers"):
        executor_for("inprocess", 4, None)
    with pytest.raises(InputError, match="--address"):
        executor_for("local", None, "auto")
    with pytest.raises(InputError, match="--workers"):
        executor_for("local", 0, None)
    with executor_for("inprocess", None, None) as ex:
        assert ex.map(abs, [-1]) == [1]


def test_library_parameters_shown_as_flags(capsys):
    err = InputError("must be >= 0, got -1", param="max_samples")
    assert error_line(err) == "--max-samples: must be >= 0, got -1"
    assert error_line(err, {"max_samples": "-n"}) == "-n: must be >= 0, got -1"
    err = InputError("bad value", Path("m.yaml"), 3, param="epsilons")
    assert error_line(err, {"epsilons": "--epsilon"}) == "m.yaml:3: --epsilon: bad value"

    @handle_errors(flags={"seed": "--rng-seed"})
    def cmd():
        raise InputError("must be >= 0", param="seed")

    with pytest.raises(typer.Exit) as ex:
        cmd()
    assert ex.value.exit_code == 2
    assert capsys.readouterr().err.strip() == "error: --rng-seed: must be >= 0"


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["rrt", "--trials", "abc"], "--trials"),
        (["rrt", "--executor", "foo"], "--executor"),
        (["rrt", "--no-such-flag"], "--no-such-flag"),
        (["no-such-command"], "no-such-command"),
    ],
)
def test_usage_errors_are_one_line(args, needle):
    r = invoke(args)
    assert r.exit_code == 2
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: ") and needle in lines[0]


def test_version_and_bare_group():
    import airis

    r = invoke(["--version"])
    assert r.exit_code == 0 and r.stdout.strip() == f"airis {airis.__version__}"
    r = invoke(["bigraph"])
    assert r.exit_code == 0 and "explore" in r.stdout

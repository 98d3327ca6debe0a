"""``airis paint``: JSON keys, program file, plots, bad input (no partial file)."""

import json

import pytest
from typer.testing import CliRunner

from airis.cli.main import app

runner = CliRunner()
SMALL = ["--region", "box:-500,-500,1400,500,500,2000", "--solver", "2opt", "--no-compare",
         "--executor", "inprocess"]  # fmt: skip


def test_json_program_and_plots(tmp_path):
    prog = tmp_path / "program.csv"
    r = runner.invoke(app, ["paint", *SMALL, "--program", str(prog), "--plot",
                            str(tmp_path / "figs"), "--json"])  # fmt: skip
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    for k in ("surface_points", "compressed_points", "zones", "platform_order",
              "max_position_error_mm", "max_axis_error_deg", "tour_length_mm", "thickness",
              "runtime_s"):  # fmt: skip
        assert k in d
    assert set(d["thickness"]) >= {"mean", "min", "max", "cv"}
    assert d["max_position_error_mm"] <= 5 + 1e-6 and d["max_axis_error_deg"] <= 5 + 1e-6
    assert len(prog.read_text().splitlines()) == d["compressed_points"] + 1
    for name in ("points", "partition", "tours", "thickness"):
        assert (tmp_path / "figs" / f"{name}.png").stat().st_size > 5000


@pytest.mark.parametrize(
    "args, what, code",
    [
        (["--mesh", "missing.stl"], "missing.stl", 2),
        (["--region", "z>99999"], "selects no faces", 2),
        (["--region", "bogus"], "region", 2),
        (["--radius", "-1"], "radius", 2),
    ],
)
def test_bad_input(tmp_path, args, what, code):
    prog = tmp_path / "p.csv"
    r = runner.invoke(app, ["paint", *args, "--program", str(prog)])
    assert r.exit_code == code, r.output
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and what in lines[0]
    assert not prog.exists()


def test_empty_and_garbage_stl(tmp_path):
    for name, data in (("empty.stl", b""), ("junk.stl", b"not an stl at all\n" * 3)):
        f = tmp_path / name
        f.write_bytes(data)
        r = runner.invoke(app, ["paint", "--mesh", str(f), "--program", str(tmp_path / "p.csv")])
        assert r.exit_code == 2 and name in r.stderr, r.output
        assert not (tmp_path / "p.csv").exists()


def test_unreachable_region_exit_1(tmp_path):
    import trimesh

    wall = trimesh.creation.box(extents=(200, 1000, 4000))
    wall.apply_translation((0, 0, 2000))
    f = tmp_path / "wall.stl"
    wall.export(f)
    prog = tmp_path / "p.csv"
    r = runner.invoke(app, ["paint", "--mesh", str(f), "--region", "z>0", "--no-compare",
                            "--solver", "2opt", "--program", str(prog)])  # fmt: skip
    assert r.exit_code == 1 and "no platform position can reach" in r.stderr
    assert not prog.exists()


def test_out_folder_and_one_png(tmp_path):
    r = runner.invoke(app, ["paint", *SMALL, "--plot", str(tmp_path / "main.png"), "--out",
                            str(tmp_path / "run"), "--json"])  # fmt: skip
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert d["plots"] == [str(tmp_path / "main.png")]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["main.png", "run"]
    assert (tmp_path / "run" / "program.csv").is_file()
    assert json.loads((tmp_path / "run" / "config.json").read_text())["solver"] == "2opt"

"""The result of a painting run: its JSON keys (public, issue 5), the program CSV and the run
folder; the pipeline through an executor gives the same program."""

import json
from functools import cache

import numpy as np
import pytest

from airis.core.executor import LocalExecutor
from airis.painting.mesh import parse_region
from airis.painting.options import Options
from airis.painting.pipeline import STAGES, run
from airis.painting.result import PROGRAM_COLUMNS

SMALL = Options(region=parse_region("box:-500,-500,1400,500,500,2000"), ga_generations=3,
                compare_solvers=False)  # fmt: skip
#: the --json keys of issue 5 and of the later sessions (users script against them)
KEYS = ["surface_points", "compressed_points", "spacing_mm", "region_faces", "zones",
        "platform_order", "max_position_error_mm", "max_axis_error_deg", "sqp_targets",
        "tour_length_mm", "coverage_gap_mm", "thickness", "stage_s", "runtime_s", "mesh",
        "region", "solver"]  # fmt: skip


@cache
def small():
    return run(SMALL)


def test_json_keys():
    doc = small().to_json()
    assert list(doc) == KEYS
    assert list(doc["stage_s"]) == list(STAGES)
    assert doc["region"] == "box:-500,-500,1400,500,500,2000" and doc["solver"] == "ga"
    json.dumps(doc)


def test_run_folder(tmp_path):
    res = small()
    res.write(tmp_path / "run")
    names = sorted(p.name for p in (tmp_path / "run").iterdir())
    assert names == ["config.json", "partition.png", "points.png", "program.csv",
                     "result.json", "thickness.png", "tours.png"]  # fmt: skip
    config = json.loads((tmp_path / "run" / "config.json").read_text())
    assert config["ga_generations"] == 3 and config["region"]["kind"] == "box"
    assert json.loads((tmp_path / "run" / "result.json").read_text()) == json.loads(
        json.dumps(res.to_json())
    )
    lines = (tmp_path / "run" / "program.csv").read_text().splitlines()
    assert lines[0] == ",".join(PROGRAM_COLUMNS) and len(lines) == res.compressed_points + 1


def test_one_png_is_the_main_figure(tmp_path):
    paths = small().write_plots(tmp_path / "main.png")
    assert paths == [tmp_path / "main.png"] and paths[0].stat().st_size > 5000


def test_progress_reports_every_stage():
    seen = []
    run(SMALL, progress=lambda stage, done, total: seen.append(stage))
    assert [s for i, s in enumerate(seen) if i == 0 or seen[i - 1] != s] == list(STAGES)


@pytest.mark.slow
def test_the_zones_tours_through_local_workers_give_the_same_program():
    opt = Options(region=parse_region("box:-1200,-900,1400,1200,900,2000"), ga_generations=3)
    with LocalExecutor(2) as ex:
        par = run(opt, executor=ex)
    ref = run(opt)
    assert len(par.stops) > 1 and set(par.tour_length_mm) == {"ga", "ortools", "2opt"}
    np.testing.assert_array_equal(par.program, ref.program)
    assert par.tour_length_mm["ga"] == ref.tour_length_mm["ga"]

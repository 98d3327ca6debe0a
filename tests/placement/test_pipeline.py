"""The placement pipeline: one run gives the CLI's JSON, writes a run folder, reports
progress, and fails cleanly on bad files and missing extras."""

import json
import sys

import numpy as np
import pytest

from airis.core.executor import InProcessExecutor
from airis.errors import AirisError, InputError
from airis.placement import pipeline
from airis.placement.cell import load_cell
from airis.placement.options import Options
from airis.placement.paths import load_path_spec
from airis.placement.scenarios import path_file

SMALL = {"trajectory": "B2", "step": 0.09, "region": (-0.1, 0.35, -0.35, 0.1, 0.0, 0.15)}


@pytest.fixture(scope="module")
def b2():
    return pipeline.run(Options(**SMALL))


def test_run_gives_the_json_of_today(b2):
    d = b2.to_json()
    for k in ("candidates", "valid", "best", "worst", "average_f_f", "imp_W_B", "imp_A_B"):
        assert k in d
    assert d["trajectory"] == "B2" and d["robot"] == "ur3" and d["method"] == "grid"
    assert d["best"]["f_f"] <= d["average_f_f"] <= d["worst"]["f_f"]


def test_write_run_folder(b2, tmp_path):
    written = b2.write(tmp_path / "run")
    assert {p.name for p in written} == {"config.json", "result.json", "heatmap.png"}
    config = json.loads((tmp_path / "run" / "config.json").read_text())
    assert config["step"] == 0.09 and config["trajectory"] == "B2"
    assert config["samples"] == b2.trajectory.n and config["cell"]["name"] == "default"
    result = json.loads((tmp_path / "run" / "result.json").read_text())
    assert result["valid"] == b2.to_json()["valid"]


def test_progress_and_executor_are_used():
    calls = []
    res = pipeline.run(
        Options(**SMALL), progress=lambda *a: calls.append(a), executor=InProcessExecutor()
    )
    assert calls and all(stage == "grid B2" for stage, _, _ in calls)
    assert calls[-1][1] == calls[-1][2] == res.search.candidates


def test_cmaes_without_the_extra_names_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "cma", None)  # import cma raises ImportError
    with pytest.raises(AirisError, match=r"pip install 'airis\[placement\]'"):
        pipeline.run(Options(**SMALL, search="cmaes", budget=20))


def test_tiny_dt_is_refused_before_sampling():
    path = load_path_spec(path_file("B"))
    with pytest.raises(InputError) as exc:
        path.sample(0.2, dt=1e-9)
    assert exc.value.param == "dt" and "samples" in str(exc.value)


def _stl(tmp_path, name, vertices):
    facets = "".join(
        "facet normal 0 0 1\nouter loop\n"
        + "".join(f"vertex {x} {y} {z}\n" for x, y, z in tri)
        + "endloop\nendfacet\n"
        for tri in vertices
    )
    (tmp_path / name).write_text(f"solid t\n{facets}endsolid t\n")
    (tmp_path / "cell.yaml").write_text(f"meshes:\n  - {{name: m, file: {name}}}\n")
    return tmp_path / "cell.yaml"


def test_cell_mesh_is_checked_when_the_cell_is_read(tmp_path):
    ok = load_cell(_stl(tmp_path, "ok.stl", [[(0, 0, 0), (1, 0, 0), (0, 1, 0)]]))
    assert ok.obstacles[0].load().num_tris == 1
    for bad, text in [("nan", "non-finite"), ("inf", "non-finite")]:
        cell = _stl(tmp_path, f"{bad}.stl", [[(0, 0, 0), (bad, 0, 0), (0, 1, 0)]])
        with pytest.raises(InputError, match=text) as exc:
            load_cell(cell)
        assert exc.value.path == tmp_path / f"{bad}.stl"
    (tmp_path / "bin.stl").write_bytes(bytes(range(256)) * 4)
    (tmp_path / "cell.yaml").write_text("meshes:\n  - {name: m, file: bin.stl}\n")
    with pytest.raises(InputError, match=r"bin\.stl"):
        load_cell(tmp_path / "cell.yaml")


def test_binary_stl_is_read(tmp_path):
    rec = np.zeros(1, dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
    rec["v"] = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    (tmp_path / "b.stl").write_bytes(b"\0" * 80 + (1).to_bytes(4, "little") + rec.tobytes())
    (tmp_path / "cell.yaml").write_text("meshes:\n  - {name: m, file: b.stl}\n")
    assert load_cell(tmp_path / "cell.yaml").obstacles[0].load().num_tris == 1
    rec["v"][0, 1, 1] = np.nan
    (tmp_path / "b.stl").write_bytes(b"\0" * 80 + (1).to_bytes(4, "little") + rec.tobytes())
    with pytest.raises(InputError, match="non-finite"):
        load_cell(tmp_path / "cell.yaml")

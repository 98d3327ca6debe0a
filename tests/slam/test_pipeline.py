"""``slam.pipeline.run``: every method on short simulated runs, the JSON keys, the run folder,
and the paper's qualitative orderings on a corridor stretch (slow)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from airis.core.executor import LocalExecutor
from airis.errors import InputError
from airis.slam.options import METHODS, Options
from airis.slam.pipeline import run

KEYS = ("rte", "x_o", "y_o", "z_o", "ate_rmse", "ate_z_rmse", "rpe_trans_m", "rpe_rot_deg",
        "map_completeness", "map_error_p95", "processing_s", "realtime_factor", "ms_per_scan",
        "failed", "fail_reason")  # fmt: skip


@pytest.fixture(scope="module")
def short():
    return run(Options(scene="corridor", duration=3.0, methods=METHODS))


def test_json_document(short):
    d = short.to_json()
    for key in ("scene", "duration_s", "distance_m", "scans", "lidar_time_offset_s", "methods"):
        assert key in d
    assert d["scans"] == 30
    assert abs(d["lidar_time_offset_s"] - 0.037) < 1e-3  # the synchronisation's estimate
    assert set(d["methods"]) == set(METHODS)
    for f in d["methods"].values():
        for key in KEYS:
            assert key in f
        assert set(f["ms_per_scan"]) == {"median", "p95"}
    json.dumps(d)


def test_one_pose_per_l1_sweep(short):
    stamps = np.array([s.stamp for s in short.log.sweeps1])
    for est in short.estimates.values():
        assert np.array_equal(est.stamps, stamps)
        assert np.all(np.isfinite(est.poses))


def test_run_folder(short, tmp_path):
    short.write(tmp_path / "run")
    out = tmp_path / "run"
    lines = (out / "times.txt").read_text().split()
    assert len(lines) == 30
    for m in METHODS:
        rows = [r for r in (out / f"{m}.tum").read_text().splitlines() if not r.startswith("#")]
        assert len(rows) == 30
        assert len((out / f"{m}.kitti").read_text().splitlines()) == 30
        assert (out / f"{m}_map.pcd").exists()
    assert json.loads((out / "result.json").read_text()) == json.loads(json.dumps(short.to_json()))


def test_local_executor_gives_the_same_poses(short):
    with LocalExecutor(2) as ex:
        res = run(Options(scene="corridor", duration=3.0, methods="hsdlio,lidar_only"),
                  executor=ex)  # fmt: skip
    for m in ("hsdlio", "lidar_only"):
        assert np.allclose(res.estimates[m].poses, short.estimates[m].poses, atol=1e-9)


def test_unknown_scene():
    with pytest.raises(InputError, match="nosuch"):
        run(Options(scene="nosuch"))


@pytest.mark.slow
def test_stairs_order_the_methods_as_the_paper():
    """40 s of the stairs (two flights up): HSDLIO keeps the height, the single-lidar ablation
    (LIO-SAM's role) loses it (Table 2, Fig. 13), the lidar-only one (LeGO-LOAM's) fails or
    drifts. Bounds with a margin over the measured values (ATE 0.04-0.08 m against
    0.5-0.9 m), which depend on the noise draw."""
    res = run(Options(scene="stairs", duration=40.0, methods="hsdlio,single,lidar_only"))
    f = res.figures
    assert f["hsdlio"]["ate_rmse"] < 0.2
    assert f["single"]["ate_z_rmse"] > 3 * f["hsdlio"]["ate_z_rmse"]
    assert f["lidar_only"]["failed"] or f["lidar_only"]["ate_rmse"] > 3 * f["hsdlio"]["ate_rmse"]


def test_plots_folder_or_one_png(short, tmp_path):
    res = short.with_plots(tmp_path / "figs")
    assert sorted(p.name for p in res.plots) == ["height.png", "maps.png", "trajectories.png"]
    assert all(p.stat().st_size > 1000 for p in res.plots)
    one = short.with_plots(tmp_path / "t.png")
    assert one.plots == [tmp_path / "t.png"] and (tmp_path / "t.png").exists()
    assert "plots" in res.to_json()

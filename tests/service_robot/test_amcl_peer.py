"""The Nav2 AMCL peer through the amcl bindings (skipped when they are missing)."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from airis.errors import InputError


def test_missing_bindings_message(monkeypatch):
    from airis.service_robot import amcl_peer

    monkeypatch.setitem(sys.modules, "amcl", None)
    with pytest.raises(InputError, match="service_robot_gpl"):
        amcl_peer.import_amcl()


amcl = pytest.importorskip("amcl")

from airis.service_robot.amcl_peer import PeerFilter, update_times  # noqa: E402
from airis.service_robot.localization import (  # noqa: E402
    LocalizationJob,
    LocalizationOptions,
    load_grid,
    run_localization,
)


def test_map_conversion_keeps_cells():
    _, grid = load_grid("apartment")
    f = PeerFilter(grid, LocalizationOptions(particles=100, min_particles=100))
    del f  # builds and frees without error
    from airis.service_robot.amcl_peer import _peer_grid

    g = _peer_grid(amcl, grid)
    data = np.array(g.data).reshape(grid.height, grid.width)
    np.testing.assert_array_equal(data == 100, grid.occupancy >= 65)


def test_peer_tracks():
    opts = LocalizationOptions(init="gaussian", particles=500, min_particles=500, duration_s=8.0)
    r = run_localization(LocalizationJob(options=opts, seed=2, filter="nav2"))
    assert r.converged and r.position_rmse_m < 0.15


def test_update_times():
    from airis.service_robot.localization import simulate_route

    w, grid = load_grid("apartment")
    opts = LocalizationOptions(particles=300, min_particles=300, duration_s=4.0)
    tr = simulate_route(w, opts, 0)
    u = update_times(grid, tr.log, tr.truth[0], opts, updates=4)
    assert u.updates == 4 and u.ours_ms > 0 and u.peer_ms > 0

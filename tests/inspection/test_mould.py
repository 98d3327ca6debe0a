"""The blade-tip mould (paper 02 Sec. 3.2) and the mesh loader."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from airis.errors import InputError
from airis.inspection.mould import (
    MOULD_H,
    MOULD_L,
    MOULD_W,
    blade_tip_height,
    blade_tip_mesh,
    blade_tip_path,
    blade_tip_stl_bytes,
    load_mesh,
    write_blade_tip,
)


def test_shipped_stl_equals_the_generator():
    data = blade_tip_path().read_bytes()
    assert data == blade_tip_stl_bytes()
    assert len(data) <= 200_000


def test_mould_size_frame_and_closedness():
    mesh = load_mesh("blade_tip")
    assert mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0
    # x across (W), y along (L), z up (H), floor at z = 0
    np.testing.assert_allclose(mesh.bounds, [[0, 0, 0], [MOULD_W, MOULD_L, MOULD_H]], atol=1e-6)
    assert (MOULD_L, MOULD_H, MOULD_W) == (2.0, 0.8, 0.9)


def test_top_surface_has_concave_and_convex_parts():
    x = np.linspace(0.0, MOULD_W, 901)
    for y in (0.0, 1.0, 2.0):
        z = blade_tip_height(x, np.full_like(x, y))
        curv = np.gradient(np.gradient(z, x), x)
        assert curv.max() > 0.5 and curv.min() < -0.5  # concave trough, convex shoulders
    y = np.linspace(0.0, MOULD_L, 201)
    zy = blade_tip_height(np.zeros_like(y), y)
    assert np.all(np.diff(zy, 2) < 0)  # convex along the length


def test_facets_follow_the_analytic_surface():
    mesh = blade_tip_mesh()
    top = mesh.face_normals[:, 2] > 0.5
    c = mesh.triangles_center[top]
    np.testing.assert_allclose(c[:, 2], blade_tip_height(c[:, 0], c[:, 1]), atol=2e-4)
    h = 1e-6
    zx = (blade_tip_height(c[:, 0] + h, c[:, 1]) - blade_tip_height(c[:, 0] - h, c[:, 1])) / 2 / h
    zy = (blade_tip_height(c[:, 0], c[:, 1] + h) - blade_tip_height(c[:, 0], c[:, 1] - h)) / 2 / h
    n = np.column_stack([-zx, -zy, np.ones(len(c))])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    ang = np.degrees(np.arccos(np.clip(np.sum(n * mesh.face_normals[top], axis=1), -1, 1)))
    assert ang.max() < 0.6


def test_write_blade_tip_round_trip(tmp_path):
    p = write_blade_tip(tmp_path / "m.stl")
    assert p.read_bytes() == blade_tip_stl_bytes()
    assert len(load_mesh(p).faces) == len(blade_tip_mesh().faces)


@pytest.mark.parametrize("suffix", ["stl", "obj", "ply"])
def test_user_meshes(tmp_path, suffix):
    box = trimesh.creation.box((0.5, 0.4, 0.3))
    path = tmp_path / f"box.{suffix}"
    box.export(path)
    mesh = load_mesh(path)
    np.testing.assert_allclose(mesh.extents, [0.5, 0.4, 0.3], atol=1e-6)
    assert mesh.volume > 0


def test_inward_box_is_turned_outward(tmp_path):
    box = trimesh.creation.box((1.0, 1.0, 1.0))
    box.invert()
    path = tmp_path / "inv.stl"
    box.export(path)
    assert load_mesh(path).volume == pytest.approx(1.0)


@pytest.mark.parametrize(
    ("name", "content", "words"),
    [
        ("empty.stl", b"", "empty"),
        ("text.stl", b"hello world\n", "not an stl"),
        ("cut.stl", b"solid x\nfacet normal 0 0 1\n", "truncated"),
        ("cloud.ply", b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n"
                      b"property float y\nproperty float z\nend_header\n0 0 0\n1 1 1\n",
         "no facets"),
        ("mesh.dae", b"<xml/>", "unknown mesh format"),
    ],
)  # fmt: skip
def test_bad_files_are_one_line_input_errors(tmp_path, name, content, words):
    path = tmp_path / name
    path.write_bytes(content)
    with pytest.raises(InputError) as exc:
        load_mesh(path)
    msg = str(exc.value)
    assert "\n" not in msg and str(path) in msg and words in msg.lower()


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="not found"):
        load_mesh(tmp_path / "nope.stl")

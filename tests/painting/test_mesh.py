"""STL loading, region parsing/selection and the shipped car (paper 04, Sec. 2.1, 6.1)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh
from shapely.geometry import MultiPoint

from airis.errors import InputError
from airis.painting.car import make_car_mesh, write_car_stl
from airis.painting.mesh import (
    DEFAULT_ROOF,
    RegionSpec,
    car_stl_path,
    load_mesh,
    parse_region,
    select_faces,
)


@pytest.fixture(scope="module")
def car() -> trimesh.Trimesh:
    return load_mesh("car")


@pytest.mark.parametrize("file_type", ["ascii", "binary"])
def test_stl_round_trip(tmp_path, file_type):
    box = trimesh.creation.box(extents=(100.0, 200.0, 300.0))
    path = tmp_path / f"box_{file_type}.stl"
    path.write_bytes(
        trimesh.exchange.stl.export_stl_ascii(box).encode()
        if file_type == "ascii"
        else trimesh.exchange.stl.export_stl(box)
    )
    mesh = load_mesh(path)
    assert len(mesh.faces) == 12
    assert len(mesh.vertices) == 8  # shared vertices merged
    assert mesh.is_watertight
    assert mesh.volume == pytest.approx(100.0 * 200.0 * 300.0)


def test_inward_closed_mesh_is_turned_outward(tmp_path):
    box = trimesh.creation.box(extents=(10.0, 10.0, 10.0))
    box.invert()
    path = tmp_path / "inv.stl"
    path.write_bytes(trimesh.exchange.stl.export_stl(box))
    assert load_mesh(path).volume > 0.0


@pytest.mark.parametrize(
    "content",
    [
        b"",
        b"hello, this is not an STL file\n",
        bytes(range(256)) * 3,
        b"solid empty\nendsolid empty\n",
        b"\0" * 80 + b"\0\0\0\0",
        b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
        b"vertex 2 0 0\nendloop\nendfacet\nendsolid x\n",  # one degenerate facet
    ],
)
def test_bad_files_raise_input_error_naming_the_file(tmp_path, content):
    path = tmp_path / "bad.stl"
    path.write_bytes(content)
    with pytest.raises(InputError) as err:
        load_mesh(path)
    assert err.value.path == path
    assert "bad.stl" in str(err.value)


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        load_mesh(tmp_path / "nope.stl")


def test_parse_region_forms():
    assert parse_region("z>1200") == RegionSpec("z_above", z_min=1200.0)
    assert parse_region(" Z > 1e3 ") == RegionSpec("z_above", z_min=1000.0)
    box = parse_region("box:-1,-2,-3,4,5,6.5")
    assert box.lower == (-1.0, -2.0, -3.0) and box.upper == (4.0, 5.0, 6.5)
    nrm = parse_region("normal:30")
    assert nrm.kind == "normal" and nrm.max_angle == pytest.approx(math.radians(30))
    for text in ("z>1200", "box:-1,-2,-3,4,5,6.5", "normal:30"):
        assert parse_region(str(parse_region(text))) == parse_region(text)


@pytest.mark.parametrize(
    "text", ["z<3", "box:1,2,3", "box:1,1,1,0,2,2", "normal:200", "roof", "z>abc", ""]
)
def test_parse_region_rejects(text):
    with pytest.raises(InputError):
        parse_region(text)


def test_select_faces_criteria():
    box = trimesh.creation.box(extents=(2.0, 2.0, 2.0))  # centred at the origin
    top = select_faces(box, parse_region("z>0.5"))
    assert np.allclose(box.face_normals[top], [0, 0, 1])
    up = select_faces(box, parse_region("normal:10"))
    assert np.array_equal(up, top)
    sides = select_faces(box, parse_region("normal:90"))
    assert len(sides) == 10  # all but the bottom
    inside = select_faces(box, parse_region("box:0,-2,-2,2,2,2"))
    assert np.all(box.triangles_center[inside, 0] >= 0)
    with pytest.raises(InputError, match="the region selects no faces"):
        select_faces(box, parse_region("z>5"))


def test_car_is_closed_and_outward(car):
    assert car.is_watertight and car.is_winding_consistent
    assert car.volume > 0.0
    lo, hi = car.bounds
    assert lo[2] > 0.0 and hi[2] == pytest.approx(1600.0, abs=0.01)  # above ground z = 0
    assert np.allclose((lo[:2] + hi[:2]) / 2, 0.0, atol=0.01)  # centred on the z axis
    assert hi[0] - lo[0] > 2 * (hi[1] - lo[1])  # long axis along x


def test_shipped_stl_matches_generator(car, tmp_path):
    gen = make_car_mesh()
    assert len(car.faces) == len(gen.faces)
    assert np.allclose(
        np.sort(car.triangles_center, axis=0), np.sort(gen.triangles_center, axis=0), atol=0.01
    )
    path = write_car_stl(tmp_path / "car.stl")
    again = load_mesh(path)
    assert np.allclose(again.triangles, car.triangles, atol=0.011)  # regenerates the file
    assert car_stl_path().stat().st_size < 400_000


def test_car_roof_envelope_matches_paper(car):
    faces = select_faces(car, DEFAULT_ROOF)
    xy = car.triangles[faces].reshape(-1, 3)[:, :2]
    rect = MultiPoint([tuple(p) for p in np.unique(xy, axis=0)]).minimum_rotated_rectangle
    c = np.asarray(rect.exterior.coords)[:4]
    sides = sorted(np.linalg.norm(np.roll(c, -1, axis=0) - c, axis=1)[:2])
    assert sides[1] == pytest.approx(2635.0, rel=0.02)  # paper Fig. 26
    assert sides[0] == pytest.approx(1959.0, rel=0.02)
    z = car.triangles[faces][:, :, 2]
    assert z.max() - z.min() < 700.0  # fits (nearly) the 602 mm working cylinder
    # the roof region is the greenhouse: nothing of the lower body is selected
    assert np.all(car.triangles_center[faces, 2] > 1000.0)


@pytest.mark.parametrize("value", ["nan", "inf", "-inf"])
def test_non_finite_vertices_are_named_as_such(tmp_path, value):
    path = tmp_path / "nan.stl"
    path.write_bytes(
        b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 "
        + value.encode()
        + b"\nvertex 0 1 0\nendloop\nendfacet\nendsolid x\n"
    )
    with pytest.raises(InputError, match="non-finite") as err:
        load_mesh(path)
    assert err.value.path == path


def test_truncated_files_are_refused(tmp_path):
    text = car_stl_path().read_bytes()
    cut = tmp_path / "cut.stl"
    cut.write_bytes(text[: len(text) // 2])
    with pytest.raises(InputError, match="truncated"):
        load_mesh(cut)
    binary = tmp_path / "bin.stl"
    trimesh.creation.box(extents=(1.0, 1.0, 1.0)).export(binary, file_type="stl")
    assert len(load_mesh(binary).faces) == 12
    data = binary.read_bytes()
    binary.write_bytes(data[:-10])
    with pytest.raises(InputError, match="not an STL file"):
        load_mesh(binary)

"""PCD/PLY readers and writers, voxel downsampling."""

from __future__ import annotations

import struct

import numpy as np
import pytest

from airis.core.pointcloud import (
    POINT_DTYPE,
    read_cloud,
    read_pcd,
    read_ply,
    voxel_downsample,
    voxel_keys,
    write_cloud,
    write_pcd,
    write_ply,
    xyz,
)
from airis.errors import InputError


def _cloud(n=500, seed=0):
    rng = np.random.default_rng(seed)
    p = np.zeros(n, POINT_DTYPE)
    for f in "xyz":
        p[f] = rng.normal(0.0, 20.0, n)
    p["intensity"] = rng.uniform(0, 255, n)
    p["ring"] = rng.integers(0, 16, n)
    p["time"] = rng.uniform(0.0, 0.1, n)
    return p


def _lzf_literals(raw: bytes) -> bytes:
    """A valid LZF stream made only of literal runs (32 bytes each)."""
    out = bytearray()
    for k in range(0, len(raw), 32):
        chunk = raw[k : k + 32]
        out += bytes([len(chunk) - 1]) + chunk
    return bytes(out)


@pytest.mark.parametrize("binary", [True, False])
def test_pcd_round_trip_all_fields(tmp_path, binary):
    p = _cloud()
    path = write_pcd(tmp_path / "c.pcd", p, binary=binary)
    back = read_pcd(path)
    assert back.dtype == POINT_DTYPE
    assert back.tobytes() == p.tobytes()  # bitwise, ascii included (round-trip precision)


def test_pcd_many_types_and_counts(tmp_path):
    dt = np.dtype(
        [
            *[("x", "<f8"), ("y", "<f8"), ("z", "<f8"), ("label", "<i4"), ("rgb", "u1", (3,))],
            *[("t", "<u4"), ("s", "<i2"), ("w", "<u8"), ("normal", "<f4", (3,))],
        ]
    )
    rng = np.random.default_rng(1)
    a = np.zeros(40, dt)
    for name in dt.names:
        a[name] = rng.integers(0, 200, a[name].shape)
    a["x"] = rng.normal(size=40)
    for binary in (True, False):
        back = read_pcd(write_pcd(tmp_path / f"m{binary}.pcd", a, binary=binary))
        assert back.dtype == dt and back.tobytes() == a.tobytes()
    text = (tmp_path / "mFalse.pcd").read_text()
    assert "COUNT 1 1 1 1 3 1 1 1 3" in text and "TYPE F F F I U U I U F" in text


def test_hand_written_ascii_pcd_with_padding(tmp_path):
    path = tmp_path / "hand.pcd"
    path.write_text(
        "# .PCD v.7 - Point Cloud Data file format\n"
        "VERSION .7\nFIELDS x y z _ intensity\nSIZE 4 4 4 1 4\nTYPE F F F U F\n"
        "COUNT 1 1 1 1 1\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n"
        "1.5 2 3 0 10\n-1 -2 -3 0 0.25\nnan 0 0 0 7\n"
    )
    p = read_pcd(path)
    assert p.dtype.names == ("x", "y", "z", "intensity")
    np.testing.assert_array_equal(p["x"][:2], [1.5, -1.0])
    assert np.isnan(p["x"][2]) and p["intensity"][1] == np.float32(0.25)
    np.testing.assert_array_equal(xyz(p)[1], [-1.0, -2.0, -3.0])


def test_binary_compressed_pcd(tmp_path):
    p = _cloud(50)
    raw = b"".join(np.ascontiguousarray(p[name]).tobytes() for name in p.dtype.names)
    comp = _lzf_literals(raw)
    head = (
        "VERSION 0.7\nFIELDS x y z intensity ring time\nSIZE 4 4 4 4 2 4\nTYPE F F F F U F\n"
        "COUNT 1 1 1 1 1 1\nWIDTH 50\nHEIGHT 1\nPOINTS 50\nDATA binary_compressed\n"
    )
    path = tmp_path / "c.pcd"
    path.write_bytes(head.encode() + struct.pack("<II", len(comp), len(raw)) + comp)
    assert read_pcd(path).tobytes() == p.tobytes()


def test_lzf_back_references(tmp_path):
    # literal "ab", then a back reference of length 6 at distance 2 -> "abababab";
    # then a long reference (len code 7 + extra byte) at distance 1 -> 9 + 2 more 'b's
    stream = bytes([1]) + b"ab" + bytes([(4 << 5) | 0, 1]) + bytes([(7 << 5) | 0, 2, 0])
    expect = b"abababab" + b"b" * 11
    from airis.core.pointcloud import _lzf_decompress

    assert _lzf_decompress(stream, len(expect)) == expect
    with pytest.raises(ValueError):
        _lzf_decompress(stream, len(expect) + 1)


@pytest.mark.parametrize(
    ("mutate", "match"),
    [
        (lambda h, b: (h.replace("DATA binary", "DATA weird"), b), "unknown DATA"),
        (lambda h, b: (h.replace("SIZE 4 4 4 4 2 4", "SIZE 4 4 4"), b), r":4: .*SIZE has 3 values"),
        (lambda h, b: (h.replace("TYPE F F F F U F", "TYPE F F F F Q F"), b), "TYPE Q"),
        (lambda h, b: (h.replace("POINTS 500", "POINTS many"), b), "non-integer"),
        (lambda h, b: (h, b[:-7]), "truncated pcd data"),
        (lambda h, b: (h.replace("VERSION 0.7", "BOGUS 1"), b), "unknown key"),
        (lambda h, b: (h.split("DATA")[0], b""), "no DATA line"),
        (lambda h, b: (h.replace("FIELDS x y z", "FIELDS a b c"), b), "no x/y/z fields"),
    ],
)
def test_malformed_pcd(tmp_path, mutate, match):
    path = write_pcd(tmp_path / "ok.pcd", _cloud())
    data = path.read_bytes()
    cut = data.index(b"DATA binary\n") + len(b"DATA binary\n")
    head, body = mutate(data[:cut].decode(), data[cut:])
    bad = tmp_path / "bad.pcd"
    bad.write_bytes(head.encode() + body)
    with pytest.raises(InputError, match=match) as info:
        read_pcd(bad)
    assert "bad.pcd" in str(info.value)


def test_malformed_ascii_pcd_names_the_line(tmp_path):
    path = tmp_path / "a.pcd"
    path.write_text(
        "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\n"
        "HEIGHT 1\nPOINTS 3\nDATA ascii\n1 2 3\n4 5\n7 8 9\n"
    )
    with pytest.raises(InputError, match=r"a.pcd:11: expected 3 values, got 2"):
        read_pcd(path)
    path.write_text(path.read_text().replace("4 5\n", "4 5 x\n"))
    with pytest.raises(InputError, match="non-numeric value 'x'"):
        read_pcd(path)
    with pytest.raises(InputError, match="file not found"):
        read_pcd(tmp_path / "missing.pcd")


@pytest.mark.parametrize("binary", [True, False])
def test_ply_round_trip(tmp_path, binary):
    p = _cloud()
    back = read_ply(write_ply(tmp_path / "c.ply", p, binary=binary))
    assert back.dtype == POINT_DTYPE and back.tobytes() == p.tobytes()


def test_ply_big_endian_and_elements_before_vertex(tmp_path):
    rng = np.random.default_rng(2)
    v = rng.normal(size=(6, 3)).astype(">f8")
    head = (
        "ply\nformat binary_big_endian 1.0\ncomment made by hand\nelement camera 1\n"
        "property float fov\nelement vertex 6\nproperty double x\nproperty double y\n"
        "property double z\nproperty uchar quality\nelement face 0\n"
        "property list uchar int vertex_indices\nend_header\n"
    )
    rec = np.zeros(6, [("x", ">f8"), ("y", ">f8"), ("z", ">f8"), ("quality", "u1")])
    rec["x"], rec["y"], rec["z"], rec["quality"] = v[:, 0], v[:, 1], v[:, 2], 9
    path = tmp_path / "be.ply"
    path.write_bytes(head.encode() + np.float32(1.0).astype(">f4").tobytes() + rec.tobytes())
    p = read_ply(path)
    np.testing.assert_array_equal(xyz(p), v.astype(float))
    assert p["quality"].tolist() == [9] * 6


def test_ply_written_by_trimesh(tmp_path):
    trimesh = pytest.importorskip("trimesh")
    mesh = trimesh.creation.box(extents=(1.0, 2.0, 3.0))
    for encoding in ("binary", "ascii"):
        path = tmp_path / f"box_{encoding}.ply"
        path.write_bytes(mesh.export(file_type="ply", encoding=encoding))
        p = read_cloud(path)
        np.testing.assert_allclose(xyz(p), mesh.vertices, atol=1e-6)


def test_malformed_ply(tmp_path):
    path = write_ply(tmp_path / "c.ply", _cloud(20))
    data = path.read_bytes()
    (tmp_path / "t.ply").write_bytes(data[:-5])
    with pytest.raises(InputError, match="truncated ply data"):
        read_ply(tmp_path / "t.ply")
    (tmp_path / "h.ply").write_bytes(data.replace(b"property float x", b"property floaty x"))
    with pytest.raises(InputError, match=r"h.ply:4: malformed ply header"):
        read_ply(tmp_path / "h.ply")
    (tmp_path / "n.ply").write_bytes(b"not a ply\n")
    with pytest.raises(InputError, match="no 'ply' magic"):
        read_ply(tmp_path / "n.ply")
    with pytest.raises(InputError, match=r"expected \.pcd or \.ply"):
        read_cloud(tmp_path / "c.xyz")


def test_write_cloud_dispatch_and_atomic(tmp_path):
    p = _cloud(10)
    assert read_cloud(write_cloud(tmp_path / "a.pcd", p)).tobytes() == p.tobytes()
    assert read_cloud(write_cloud(tmp_path / "a.ply", p)).tobytes() == p.tobytes()
    with pytest.raises(ValueError):  # an unwritable field leaves no file behind
        write_ply(tmp_path / "b.ply", np.zeros(3, [("x", "<f4"), ("y", "<f4"), ("z", "<i8")]))
    assert sorted(f.name for f in tmp_path.iterdir()) == ["a.pcd", "a.ply"]


def test_voxel_downsample_against_a_loop():
    rng = np.random.default_rng(4)
    pts = rng.uniform(-3.0, 3.0, (3000, 3))
    voxel = 0.7
    keys = voxel_keys(pts, voxel)
    np.testing.assert_array_equal(keys, np.floor(pts / voxel))
    groups: dict[tuple, list[int]] = {}
    for k, key in enumerate(map(tuple, keys.tolist())):
        groups.setdefault(key, []).append(k)
    order = sorted(groups)
    centroid = np.array([pts[groups[k]].mean(axis=0) for k in order])
    first = np.array([pts[groups[k][0]] for k in order])
    np.testing.assert_allclose(voxel_downsample(pts, voxel), centroid, atol=1e-12)
    np.testing.assert_array_equal(voxel_downsample(pts, voxel, mode="first"), first)
    assert voxel_downsample(np.zeros((0, 3)), 1.0).shape == (0, 3)
    # far-apart coordinates (keys span > 2^62) fall back to row-unique
    far = np.array([[0.0, 0.0, 0.0], [1e17, -1e17, 1e17], [0.1, 0.1, 0.1]])
    assert voxel_downsample(far, 1.0).shape == (2, 3)


def test_xyz_requires_fields():
    with pytest.raises(InputError, match="no x/y/z fields"):
        xyz(np.zeros(3, [("a", "<f4")]))

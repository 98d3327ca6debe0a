"""ROS bag writing and reading (rosbag2 MCAP/sqlite3, ROS 1) through rosbags."""

from __future__ import annotations

import numpy as np
import pytest

from airis.core.bag import read_bag, write_bag
from airis.core.pointcloud import POINT_DTYPE
from airis.errors import InputError

rosbags = pytest.importorskip("rosbags")
from rosbags.rosbag1 import Writer as Writer1  # noqa: E402
from rosbags.rosbag2 import StoragePlugin  # noqa: E402
from rosbags.rosbag2 import Writer as Writer2  # noqa: E402
from rosbags.typesys import Stores, get_typestore  # noqa: E402

PC2 = "sensor_msgs/msg/PointCloud2"


def _cloud(rng, n):
    p = np.zeros(n, POINT_DTYPE)
    for f in "xyz":
        p[f] = rng.normal(0.0, 10.0, n)
    p["intensity"] = rng.uniform(0, 100, n)
    p["ring"] = rng.integers(0, 16, n)
    p["time"] = np.sort(rng.uniform(0.0, 0.1, n))
    return p


def _inputs(seed=0):
    rng = np.random.default_rng(seed)
    stamps = 100.0 + 0.1 * np.arange(12)
    l1 = [(s, s + rng.uniform(0.005, 0.04), _cloud(rng, 900), "lidar_201") for s in stamps]
    l2 = [
        (s + 0.037, s + 0.037 + rng.uniform(0.005, 0.04), _cloud(rng, 700), "lidar_202")
        for s in stamps
    ]
    t_imu = 99.9 + 0.005 * np.arange(300) + 1.234e-9
    imu = (t_imu, rng.normal(size=(300, 3)), rng.normal(size=(300, 3)), "imu")
    t_gps = 100.0 + 0.2 * np.arange(7)
    lla = np.column_stack([rng.uniform(40, 41, 7), rng.uniform(-3, 3, 7), rng.uniform(0, 9, 7)])
    gnss = (t_gps, lla, rng.uniform(0.5, 6, (7, 3)), "gps")
    return (
        {"/lidar_201/points": l1, "/lidar_202/points": l2},
        {"/imu/data": imu},
        {"/gps/fix": gnss},
    )


@pytest.mark.parametrize("storage", ["mcap", "sqlite3", "ros1"])
def test_round_trip(tmp_path, storage):
    clouds, imu, gnss = _inputs()
    path = tmp_path / ("rec.bag" if storage == "ros1" else "bag")
    write_bag(path, clouds=clouds, imu=imu, gnss=gnss, storage=storage)
    assert sorted(p.name for p in tmp_path.iterdir()) == [path.name]  # no temp left
    data = read_bag(path)
    assert data.topics == {
        "/lidar_201/points": PC2,
        "/lidar_202/points": PC2,
        "/imu/data": "sensor_msgs/msg/Imu",
        "/gps/fix": "sensor_msgs/msg/NavSatFix",
    }
    for topic, sweeps in clouds.items():
        got = data.clouds[topic]
        assert len(got) == len(sweeps)
        # the bag is in log (arrival) order; here arrival order == stamp order per topic
        for (stamp, arrival, points, _), msg in zip(sweeps, got, strict=True):
            assert msg.points.dtype == POINT_DTYPE
            assert msg.points.tobytes() == points.tobytes()
            assert abs(msg.stamp - stamp) < 1e-9 and abs(msg.arrival - arrival) < 1e-9
        assert data.has_point_time[topic]
    assert data.frame_ids["/lidar_202/points"] == "lidar_202"
    t, acc, gyro, _ = imu["/imu/data"]
    got_imu = data.imu["/imu/data"]
    np.testing.assert_allclose(got_imu.t, t, atol=1e-9, rtol=0)
    np.testing.assert_array_equal(got_imu.acc, acc)
    np.testing.assert_array_equal(got_imu.gyro, gyro)
    t, lla, var, _ = gnss["/gps/fix"]
    got_gnss = data.gnss["/gps/fix"]
    np.testing.assert_allclose(got_gnss.t, t, atol=1e-9, rtol=0)
    np.testing.assert_array_equal(got_gnss.lla, lla)
    np.testing.assert_array_equal(got_gnss.var_enu, var)


def test_arrival_order_preserved_and_messages_as_written(tmp_path):
    rng = np.random.default_rng(1)
    stamps = 0.1 * np.arange(10)
    arrivals = stamps + 0.2 - 0.15 * (np.arange(10) % 2)  # odd sweeps overtake even ones
    sweeps = [(s, a, _cloud(rng, 50), "l") for s, a in zip(stamps, arrivals, strict=True)]
    write_bag(tmp_path / "b", clouds={"/l": sweeps})
    got = read_bag(tmp_path / "b").clouds["/l"]
    order = np.argsort(arrivals, kind="stable")
    np.testing.assert_allclose([m.stamp for m in got], stamps[order], atol=1e-9)
    np.testing.assert_allclose([m.arrival for m in got], arrivals[order], atol=1e-9)
    assert not np.all(np.diff([m.stamp for m in got]) > 0)


def test_raw_message_fields(tmp_path):
    clouds, imu, gnss = _inputs()
    write_bag(tmp_path / "b", clouds=clouds, imu=imu, gnss=gnss)
    from rosbags.highlevel import AnyReader

    with AnyReader([tmp_path / "b"]) as reader:
        seen = set()
        for conn, _, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            if conn.msgtype == PC2 and PC2 not in seen:
                assert [(f.name, f.offset, f.datatype) for f in msg.fields] == [
                    ("x", 0, 7), ("y", 4, 7), ("z", 8, 7), ("intensity", 12, 7),
                    ("ring", 16, 4), ("time", 18, 7),
                ]  # fmt: skip
                assert msg.point_step == 22 and msg.row_step == 22 * msg.width
                assert msg.is_dense and msg.height == 1
            elif conn.msgtype == "sensor_msgs/msg/Imu":
                assert msg.orientation_covariance[0] == -1.0
            elif conn.msgtype == "sensor_msgs/msg/NavSatFix":
                assert msg.position_covariance_type == 2 and msg.status.status == 0
                assert msg.position_covariance[1] == 0.0
            seen.add(conn.msgtype)
        assert len(seen) == 3
    assert (tmp_path / "b" / "b.mcap").is_file()


# --- hand-made bags with other point layouts --------------------------------------------


def _pc2(store, stamp_ns, fields, rec, *, height=1, pad_row=0, frame="f", ros1=False):
    """A PointCloud2 from a structured record array (offsets taken from its dtype)."""
    t = store.types
    pf = t["sensor_msgs/msg/PointField"]
    codes = {"f4": 7, "f8": 8, "u4": 6, "u2": 4, "u1": 2, "i4": 5}
    flds = [
        pf(name=n, offset=rec.dtype.fields[n][1], datatype=codes[rec.dtype[n].str[1:]], count=1)
        for n in fields
    ]
    width = rec.size // height
    step = rec.dtype.itemsize
    rows = rec.view(np.uint8).reshape(height, width * step)
    rows = np.hstack([rows, np.full((height, pad_row), 0xAB, np.uint8)])
    time = t["builtin_interfaces/msg/Time"](sec=stamp_ns // 10**9, nanosec=stamp_ns % 10**9)
    hdr_kw = {"seq": 0} if ros1 else {}
    return t[PC2](
        header=t["std_msgs/msg/Header"](stamp=time, frame_id=frame, **hdr_kw),
        height=height,
        width=width,
        fields=flds,
        is_bigendian=rec.dtype["x"].byteorder == ">",
        point_step=step,
        row_step=width * step + pad_row,
        data=rows.reshape(-1),
        is_dense=False,
    )


def _write2(path, msgs, storage=StoragePlugin.MCAP):
    store = get_typestore(Stores.ROS2_HUMBLE)
    with Writer2(path, version=9, storage_plugin=storage) as w:
        conns = {}
        for topic, msgtype, ns, msg in msgs(store):
            if topic not in conns:
                conns[topic] = w.add_connection(topic, msgtype, typestore=store)
            w.write(conns[topic], ns, store.serialize_cdr(msg, msgtype))


def test_ros1_bag_with_t_uint32_ns_and_padding(tmp_path):
    store = get_typestore(Stores.ROS1_NOETIC)
    rng = np.random.default_rng(3)
    # Ouster-like layout: x y z pad intensity t ring pad, 2 rows with row padding
    dt = np.dtype(
        {
            "names": ["x", "y", "z", "intensity", "t", "ring"],
            "formats": ["<f4", "<f4", "<f4", "<f4", "<u4", "<u2"],
            "offsets": [0, 4, 8, 16, 20, 24],
            "itemsize": 32,
        }
    )
    rec = np.zeros(40, dt)
    for f in "xyz":
        rec[f] = rng.normal(size=40)
    rec["t"] = rng.integers(0, 100_000_000, 40)
    rec["ring"] = np.arange(40) % 16
    rec["intensity"] = 3.0
    rec["x"][5] = np.nan
    path = tmp_path / "os.bag"
    with Writer1(path) as w:
        c = w.add_connection("/os/points", PC2, typestore=store)
        msg = _pc2(store, 5_000_000_123, dt.names, rec, height=2, pad_row=8, ros1=True)
        w.write(c, 5_010_000_000, store.serialize_ros1(msg, PC2))
    data = read_bag(path, {"lidar1": "/os/points"})
    assert data.topic("lidar1") == "/os/points"
    (msg,) = data.clouds["/os/points"]
    keep = np.isfinite(rec["x"])
    assert msg.points.size == 39
    np.testing.assert_array_equal(msg.points["y"], rec["y"][keep])
    np.testing.assert_array_equal(msg.points["ring"], rec["ring"][keep])
    np.testing.assert_allclose(msg.points["time"], rec["t"][keep] * 1e-9, rtol=1e-7)
    assert msg.stamp == pytest.approx(5.000000123, abs=1e-9)
    assert msg.arrival == pytest.approx(5.01, abs=1e-9)


def test_timestamp_float64_absolute_relative_and_missing(tmp_path):
    rng = np.random.default_rng(4)
    dt_ts = np.dtype([("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("timestamp", "<f8")])
    dt_bare = np.dtype([("x", ">f4"), ("y", ">f4"), ("z", ">f4")])  # big-endian, no time
    stamp = 1_700_000_000_250_000_000
    absolute = np.zeros(30, dt_ts)
    relative = np.zeros(30, dt_ts)
    bare = np.zeros(30, dt_bare)
    offs = np.sort(rng.uniform(0.0, 0.1, 30))
    for f in "xyz":
        absolute[f] = relative[f] = bare[f] = rng.normal(size=30)
    absolute["timestamp"] = stamp * 1e-9 + offs
    relative["timestamp"] = offs

    def msgs(store):
        yield "/a", PC2, stamp, _pc2(store, stamp, dt_ts.names, absolute)
        yield "/r", PC2, stamp, _pc2(store, stamp, dt_ts.names, relative)
        yield "/b", PC2, stamp, _pc2(store, stamp, dt_bare.names, bare)

    _write2(tmp_path / "b", msgs, StoragePlugin.SQLITE3)
    data = read_bag(tmp_path / "b")
    np.testing.assert_allclose(data.clouds["/a"][0].points["time"], offs, atol=1e-6)
    np.testing.assert_allclose(data.clouds["/r"][0].points["time"], offs, rtol=1e-7)
    b = data.clouds["/b"][0].points
    assert not data.has_point_time["/b"] and np.all(b["time"] == 0.0)
    np.testing.assert_array_equal(b["z"], bare["z"].astype("<f4"))
    assert data.has_point_time["/a"] and data.has_point_time["/r"]


def test_cloud_without_xyz(tmp_path):
    dt = np.dtype([("a", "<f4"), ("b", "<f4"), ("x", "<f4")])

    def msgs(store):
        rec = np.zeros(4, dt)
        m = _pc2(store, 1, ["a", "b"], rec)
        yield "/bad", PC2, 1, m

    _write2(tmp_path / "b", msgs)
    with pytest.raises(InputError, match=r"/bad: PointCloud2 has no x/y/z fields \(fields: a, b\)"):
        read_bag(tmp_path / "b")


def test_topic_errors(tmp_path):
    clouds, imu, gnss = _inputs()

    def msgs(store):
        yield "/chatter", "std_msgs/msg/String", 1, store.types["std_msgs/msg/String"](data="hi")

    _write2(tmp_path / "s", msgs)
    write_bag(tmp_path / "b", clouds=clouds, imu=imu, gnss=gnss)
    with pytest.raises(InputError) as info:
        read_bag(tmp_path / "b", {"lidar1": "/lidar_201/points", "imu": "/x"})
    assert str(info.value).endswith(
        "topic /x not in the bag; it has: /gps/fix (sensor_msgs/msg/NavSatFix), /imu/data "
        "(sensor_msgs/msg/Imu), /lidar_201/points (sensor_msgs/msg/PointCloud2), "
        "/lidar_202/points (sensor_msgs/msg/PointCloud2)"
    )
    with pytest.raises(InputError, match=r"topic /gps/fix \(imu\) is sensor_msgs/msg/NavSatFix"):
        read_bag(tmp_path / "b", {"imu": "/gps/fix"})
    with pytest.raises(InputError, match="topic /chatter is std_msgs/msg/String; supported"):
        read_bag(tmp_path / "s", ["/chatter"])
    only = read_bag(tmp_path / "b", {"imu": "/imu/data"})
    assert list(only.imu) == ["/imu/data"] and not only.clouds and not only.gnss
    assert read_bag(tmp_path / "s").topics == {"/chatter": "std_msgs/msg/String"}


def test_imu_stamps_not_increasing(tmp_path):
    t = 0.005 * np.arange(30)
    t[16] = t[15]  # message 17 repeats the stamp of message 16
    write_bag(tmp_path / "b", imu={"/imu/data": (t, np.zeros((30, 3)), np.zeros((30, 3)), "i")})
    with pytest.raises(InputError, match="/imu/data: IMU stamps not increasing at message 17"):
        read_bag(tmp_path / "b")


def test_gnss_without_fix_dropped(tmp_path):
    def msgs(store):
        t = store.types
        for k, status in enumerate([0, -1, 2]):
            ns = (k + 1) * 200_000_000
            msg = t["sensor_msgs/msg/NavSatFix"](
                header=t["std_msgs/msg/Header"](
                    stamp=t["builtin_interfaces/msg/Time"](sec=0, nanosec=ns), frame_id="g"
                ),
                status=t["sensor_msgs/msg/NavSatStatus"](status=status, service=1),
                latitude=45.0 + k,
                longitude=7.0,
                altitude=100.0,
                position_covariance=np.diag([1.0, 2.0, 3.0]).reshape(9),
                position_covariance_type=2,
            )
            yield "/fix", "sensor_msgs/msg/NavSatFix", ns, msg

    _write2(tmp_path / "b", msgs)
    g = read_bag(tmp_path / "b").gnss["/fix"]
    np.testing.assert_allclose(g.t, [0.2, 0.6])
    np.testing.assert_array_equal(g.lla[:, 0], [45.0, 47.0])
    np.testing.assert_array_equal(g.var_enu, [[1.0, 2.0, 3.0]] * 2)


def test_bad_paths(tmp_path):
    with pytest.raises(InputError, match="bag not found"):
        read_bag(tmp_path / "nope")
    (tmp_path / "folder").mkdir()
    with pytest.raises(InputError, match="not a ros bag"):
        read_bag(tmp_path / "folder")
    (tmp_path / "junk.bag").write_bytes(b"this is not a bag\n")
    with pytest.raises(InputError, match="not a readable ros bag") as info:
        read_bag(tmp_path / "junk.bag")
    assert "junk.bag" in str(info.value)
    (tmp_path / "fake").mkdir()
    (tmp_path / "fake" / "metadata.yaml").write_text("rosbag2_bagfile_information: 3\n")
    with pytest.raises(InputError, match="not a readable ros bag"):
        read_bag(tmp_path / "fake")


def test_atomic_write_and_overwrite(tmp_path):
    clouds, imu, _ = _inputs()
    write_bag(tmp_path / "b", imu=imu)
    bad = np.zeros(3, [("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("big", "<i8")])
    with pytest.raises(ValueError, match="no PointField datatype"):
        write_bag(tmp_path / "b", clouds={"/c": [(0.0, 0.0, bad, "c")]})
    with pytest.raises(ValueError):
        write_bag(tmp_path / "new", clouds={"/c": [(0.0, 0.0, bad, "c")]})
    assert sorted(p.name for p in tmp_path.iterdir()) == ["b"]  # old bag intact, no temp
    assert list(read_bag(tmp_path / "b").imu) == ["/imu/data"]
    write_bag(tmp_path / "b", clouds=clouds)  # replaces the previous bag
    assert set(read_bag(tmp_path / "b").topics) == set(clouds)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["b"]


@pytest.mark.parametrize("storage", ["mcap", "ros1"])
def test_truncated_bag(tmp_path, storage):
    clouds, _, _ = _inputs()
    path = tmp_path / ("r.bag" if storage == "ros1" else "b")
    write_bag(path, clouds=clouds, storage=storage)
    f = path if storage == "ros1" else path / "b.mcap"
    f.write_bytes(f.read_bytes()[: f.stat().st_size // 2])
    with pytest.raises(InputError, match="ros bag") as info:
        read_bag(path)
    assert str(path) in str(info.value)


def test_required_optional_and_sweeps(tmp_path):
    from airis.core.gnss import GnssFixes
    from airis.core.imu import ImuData
    from airis.core.lidar import Sweep

    clouds, imu, gnss = _inputs()
    del clouds["/lidar_202/points"]
    write_bag(tmp_path / "b", clouds=clouds, imu=imu, gnss=gnss)
    data = read_bag(
        tmp_path / "b",
        required={"lidar1": "/lidar_201/points", "imu": "/imu/data"},
        optional={"lidar2": "/lidar_202/points", "gps": "/gps/fix", "none": None},
    )
    assert data.roles == {"lidar1": "/lidar_201/points", "imu": "/imu/data", "gps": "/gps/fix"}
    assert isinstance(data.imu["/imu/data"], ImuData)
    assert isinstance(data.gnss["/gps/fix"], GnssFixes)
    sweeps = data.sweeps("/lidar_201/points")
    assert all(isinstance(s, Sweep) for s in sweeps) and len(sweeps) == 12
    src = clouds["/lidar_201/points"][3]
    assert sweeps[3].topic == "/lidar_201/points"
    assert sweeps[3].arrival == pytest.approx(src[1], abs=1e-9)
    assert sweeps[3].points.tobytes() == src[2].tobytes()
    with pytest.raises(InputError, match=r"topic /lidar_202/points not in the bag"):
        read_bag(tmp_path / "b", required={"lidar2": "/lidar_202/points"})
    with pytest.raises(InputError, match=r"topic /imu/data \(gps\) is sensor_msgs/msg/Imu"):
        read_bag(tmp_path / "b", optional={"gps": "/imu/data"})

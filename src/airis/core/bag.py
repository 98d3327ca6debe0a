"""ROS bags of lidar sweeps, IMU samples and GNSS fixes, through ``rosbags``.

:func:`write_bag` writes a rosbag2 folder (MCAP or sqlite3 storage) or a ROS 1
``.bag`` file with ``sensor_msgs/msg/PointCloud2``, ``sensor_msgs/msg/Imu`` and
``sensor_msgs/msg/NavSatFix`` messages; :func:`read_bag` reads any of them back (or a
user's recording) into plain numpy arrays (:class:`BagData`).

Conventions:
    * A cloud message's ``header.stamp`` is the sweep stamp; its log (receive) time in
      the bag is the sweep's arrival, so a bag keeps the arrival order.
    * Clouds are written with the fields of the given structured array (normally
      :data:`~airis.core.pointcloud.POINT_DTYPE`: x y z intensity FLOAT32, ring UINT16,
      time FLOAT32), little-endian, packed (``point_step`` = the dtype's item size).
    * Read clouds always come back as :data:`~airis.core.pointcloud.POINT_DTYPE`. The
      per-point time may be ``time`` (float32 s after the stamp), ``t`` (uint32 ns after
      the stamp) or ``timestamp`` (float64 s; absolute when its median exceeds 1e8 s,
      else relative); it is converted to ``time`` in seconds after the header stamp.
      Without one, ``time`` is 0 and ``BagData.has_point_time[topic]`` is False.
      Missing ``intensity``/``ring`` read as 0. Non-finite points are dropped.
    * Imu: ``orientation_covariance[0] = -1`` (no orientation), acc/gyro with zero
      covariance. NavSatFix: ``position_covariance`` diagonal ENU variances,
      ``COVARIANCE_TYPE_DIAGONAL_KNOWN``; fixes with ``status < 0`` are dropped on read.
    * IMU (and GNSS) header stamps must increase strictly in the bag's order; they are
      not sorted.

:func:`write_scan_bag` / :func:`read_scan_bag` do the same for planar scans:
``sensor_msgs/msg/LaserScan`` with ``nav_msgs/msg/Odometry``, read into the
:class:`~airis.core.scan_log.ScanLog` of issue 14 (item 5, paper 03's AMCL inputs).

No paper equation is implemented here (issue 11, item 6: user data via rosbags).
"""

from __future__ import annotations

import contextlib
import functools
import logging
import math
import os
import shutil
import tempfile
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, NamedTuple

import numpy as np

from airis.core.pointcloud import POINT_DTYPE
from airis.errors import InputError

__all__ = [
    "GNSS_MSGTYPE",
    "IMU_MSGTYPE",
    "LASERSCAN_MSGTYPE",
    "ODOMETRY_MSGTYPE",
    "POINTCLOUD2_MSGTYPE",
    "ROSBAGS_INSTALL_HINT",
    "BagData",
    "CloudMessage",
    "read_bag",
    "read_scan_bag",
    "write_bag",
    "write_scan_bag",
]

logger = logging.getLogger(__name__)

POINTCLOUD2_MSGTYPE = "sensor_msgs/msg/PointCloud2"
IMU_MSGTYPE = "sensor_msgs/msg/Imu"
GNSS_MSGTYPE = "sensor_msgs/msg/NavSatFix"
_SUPPORTED = (POINTCLOUD2_MSGTYPE, IMU_MSGTYPE, GNSS_MSGTYPE)
# ROS 1 names its types without "/msg/"; rosbags maps them to the ROS 2 names
_ROLE_TYPES = {
    "lidar": POINTCLOUD2_MSGTYPE,
    "cloud": POINTCLOUD2_MSGTYPE,
    "points": POINTCLOUD2_MSGTYPE,
}
_ROLE_TYPES |= {"imu": IMU_MSGTYPE, "gnss": GNSS_MSGTYPE, "gps": GNSS_MSGTYPE}

# sensor_msgs/PointField datatypes
_PF_TO_NP = {1: "i1", 2: "u1", 3: "i2", 4: "u2", 5: "i4", 6: "u4", 7: "f4", 8: "f8"}
_NP_TO_PF = {v: k for k, v in _PF_TO_NP.items()}
_ABSOLUTE_STAMP_S = 1e8  # a `timestamp` field above this is absolute time


class CloudMessage(NamedTuple):
    """One PointCloud2 message: header ``stamp`` [s], log-time ``arrival`` [s], points."""

    stamp: float
    arrival: float
    points: np.ndarray


@dataclass
class BagData:
    """What :func:`read_bag` found.

    Attributes:
        path: the bag.
        topics: every topic in the bag and its message type.
        roles: the ``topics`` argument of :func:`read_bag` (role -> topic), or ``{}``.
        clouds: per PointCloud2 topic, its messages in the bag's (arrival) order.
        imu: per Imu topic, its samples (:class:`airis.core.imu.ImuData`) in the
            bag's order.
        gnss: per NavSatFix topic, its fixes (:class:`airis.core.gnss.GnssFixes`;
            no-fix messages dropped).
        frame_ids: per topic read, the ``header.frame_id`` of its first message.
        has_point_time: per cloud topic, whether its points carry a time field.
    """

    path: Path
    topics: dict[str, str]
    roles: dict[str, str] = field(default_factory=dict)
    clouds: dict[str, list[CloudMessage]] = field(default_factory=dict)
    imu: dict[str, Any] = field(default_factory=dict)
    gnss: dict[str, Any] = field(default_factory=dict)
    frame_ids: dict[str, str] = field(default_factory=dict)
    has_point_time: dict[str, bool] = field(default_factory=dict)

    def topic(self, role: str) -> str:
        """The topic read for ``role``."""
        return self.roles[role]

    def sweeps(self, topic: str) -> list:
        """The clouds of ``topic`` as :class:`airis.core.lidar.Sweep`, in arrival order."""
        from airis.core.lidar import Sweep

        return [Sweep(topic, m.stamp, m.points, m.arrival) for m in self.clouds[topic]]


# --------------------------------------------------------------------------- write


def _ns(t: float) -> int:
    return round(float(t) * 1e9)


#: What a missing ``rosbags`` package says.
ROSBAGS_INSTALL_HINT = "reading and writing ros bags needs rosbags: pip install 'airis[slam]'"


def _require_rosbags() -> None:
    try:
        import rosbags  # noqa: F401
    except ImportError:
        raise InputError(ROSBAGS_INSTALL_HINT) from None


def _typestore(ros1: bool):
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS1_NOETIC if ros1 else Stores.ROS2_HUMBLE)


class _Msgs:
    """Builds the three message types in one typestore."""

    def __init__(self, ros1: bool):
        self.store = _typestore(ros1)
        self.ros1 = ros1
        t = self.store.types
        self.Time = t["builtin_interfaces/msg/Time"]
        self.Header = t["std_msgs/msg/Header"]
        self.PointField = t["sensor_msgs/msg/PointField"]
        self.PointCloud2 = t[POINTCLOUD2_MSGTYPE]
        self.Imu = t[IMU_MSGTYPE]
        self.Quaternion = t["geometry_msgs/msg/Quaternion"]
        self.Vector3 = t["geometry_msgs/msg/Vector3"]
        self.NavSatFix = t[GNSS_MSGTYPE]
        self.NavSatStatus = t["sensor_msgs/msg/NavSatStatus"]
        self.seq = 0

    def header(self, stamp: float, frame_id: str):
        ns = _ns(stamp)
        time = self.Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)
        if self.ros1:
            self.seq += 1
            return self.Header(seq=self.seq, stamp=time, frame_id=frame_id)
        return self.Header(stamp=time, frame_id=frame_id)

    def serialize(self, msg: Any, msgtype: str) -> bytes:
        if self.ros1:
            return bytes(self.store.serialize_ros1(msg, msgtype))
        return bytes(self.store.serialize_cdr(msg, msgtype))

    def cloud(self, stamp: float, points: np.ndarray, frame_id: str):
        names = points.dtype.names
        if not names or not {"x", "y", "z"} <= set(names):
            raise ValueError("points must be a structured array with x, y, z fields")
        fields, formats, offset = [], [], 0
        for name in names:
            dt = points.dtype[name]
            key = dt.base.str[1:]
            if key not in _NP_TO_PF:
                raise ValueError(f"field {name!r} of type {dt} has no PointField datatype")
            count = int(np.prod(dt.shape)) if dt.shape else 1
            fields.append(
                self.PointField(name=name, offset=offset, datatype=_NP_TO_PF[key], count=count)
            )
            formats.append((name, "<" + key, dt.shape))
            offset += dt.itemsize
        packed = np.ascontiguousarray(points.astype(np.dtype(formats)))
        finite = bool(
            np.all(np.isfinite(points["x"]) & np.isfinite(points["y"]) & np.isfinite(points["z"]))
        )
        n = int(points.shape[0])
        return self.PointCloud2(
            header=self.header(stamp, frame_id),
            height=1,
            width=n,
            fields=fields,
            is_bigendian=False,
            point_step=offset,
            row_step=offset * n,
            data=packed.view(np.uint8).reshape(-1),
            is_dense=finite,
        )

    def imu(self, t: float, acc: np.ndarray, gyro: np.ndarray, frame_id: str):
        cov = np.zeros(9)
        no_orientation = cov.copy()
        no_orientation[0] = -1.0
        return self.Imu(
            header=self.header(t, frame_id),
            orientation=self.Quaternion(x=0.0, y=0.0, z=0.0, w=1.0),
            orientation_covariance=no_orientation,
            angular_velocity=self.Vector3(x=float(gyro[0]), y=float(gyro[1]), z=float(gyro[2])),
            angular_velocity_covariance=cov,
            linear_acceleration=self.Vector3(x=float(acc[0]), y=float(acc[1]), z=float(acc[2])),
            linear_acceleration_covariance=cov.copy(),
        )

    def fix(self, t: float, lla: np.ndarray, var: np.ndarray, frame_id: str):
        status = self.NavSatStatus(
            status=self.NavSatStatus.STATUS_FIX, service=self.NavSatStatus.SERVICE_GPS
        )
        return self.NavSatFix(
            header=self.header(t, frame_id),
            status=status,
            latitude=float(lla[0]),
            longitude=float(lla[1]),
            altitude=float(lla[2]),
            position_covariance=np.diag(np.asarray(var, dtype=float)).reshape(9),
            position_covariance_type=self.NavSatFix.COVARIANCE_TYPE_DIAGONAL_KNOWN,
        )


def write_bag(
    path: str | Path,
    *,
    clouds: Mapping[str, Sequence[tuple[float, float, np.ndarray, str]]] | None = None,
    imu: Mapping[str, tuple[np.ndarray, np.ndarray, np.ndarray, str]] | None = None,
    gnss: Mapping[str, tuple[np.ndarray, np.ndarray, np.ndarray, str]] | None = None,
    storage: Literal["mcap", "sqlite3", "ros1"] = "mcap",
) -> Path:
    """Write sweeps, IMU samples and GNSS fixes as a ROS bag, atomically.

    Args:
        path: the rosbag2 folder to create (replaced if it exists), or for
            ``storage="ros1"`` the ``.bag`` file.
        clouds: per topic, ``(stamp [s], arrival [s], points, frame_id)`` per sweep;
            ``points`` a structured array with x, y, z (and any numeric fields).
        imu: per topic, ``(t (N,) [s], acc (N, 3) [m/s^2], gyro (N, 3) [rad/s], frame_id)``.
        gnss: per topic, ``(t (N,) [s], lla (N, 3) [deg, deg, m], var_enu (N, 3) [m^2],
            frame_id)``.
        storage: rosbag2 storage plugin, or ``"ros1"`` for a ROS 1 bag.

    Returns:
        ``path``. Messages are written in log-time order (cloud arrival, IMU/GNSS stamp);
        a failure leaves nothing at ``path`` (the bag is built next to it and renamed).
    """
    _require_rosbags()
    path = Path(path)
    ros1 = storage == "ros1"
    if storage not in {"mcap", "sqlite3", "ros1"}:
        raise ValueError(f"storage must be mcap, sqlite3 or ros1, got {storage!r}")
    msgs = _Msgs(ros1)
    # every message as (log time ns, order, topic, msgtype, builder)
    queue: list[tuple[int, int, str, str, Any]] = []
    for topic, sweeps in (clouds or {}).items():
        for stamp, arrival, points, frame_id in sweeps:
            queue.append(
                (
                    _ns(arrival),
                    len(queue),
                    topic,
                    POINTCLOUD2_MSGTYPE,
                    (msgs.cloud, stamp, points, frame_id),
                )
            )
    for topic, (t, acc, gyro, frame_id) in (imu or {}).items():
        acc, gyro = np.asarray(acc, dtype=float), np.asarray(gyro, dtype=float)
        for k, tk in enumerate(np.asarray(t, dtype=float)):
            queue.append(
                (_ns(tk), len(queue), topic, IMU_MSGTYPE, (msgs.imu, tk, acc[k], gyro[k], frame_id))
            )
    for topic, (t, lla, var, frame_id) in (gnss or {}).items():
        lla, var = np.asarray(lla, dtype=float), np.asarray(var, dtype=float)
        for k, tk in enumerate(np.asarray(t, dtype=float)):
            queue.append(
                (_ns(tk), len(queue), topic, GNSS_MSGTYPE, (msgs.fix, tk, lla[k], var[k], frame_id))
            )
    queue.sort(key=lambda item: (item[0], item[1]))
    _write_messages(path, storage, msgs,
                    [(ns, topic, msgtype, functools.partial(build, *args))
                     for ns, _, topic, msgtype, (build, *args) in queue])  # fmt: skip
    logger.debug("wrote %d messages to %s", len(queue), path)
    return path


def _write_messages(path: Path, storage: str, msgs: _Msgs,
                    items: Sequence[tuple[int, str, str, Callable[[], Any]]]) -> None:  # fmt: skip
    """Write ``(log time ns, topic, msgtype, build())`` in order as a bag at ``path``,
    atomically: built next to it and renamed (a failure leaves nothing there)."""
    from rosbags.rosbag1 import Writer as Writer1
    from rosbags.rosbag2 import StoragePlugin
    from rosbags.rosbag2 import Writer as Writer2

    path.parent.mkdir(parents=True, exist_ok=True)
    tmpdir = Path(tempfile.mkdtemp(prefix=f".{path.name}.", dir=path.parent))
    target = tmpdir / path.name
    try:
        if storage == "ros1":
            writer: Any = Writer1(target)
        else:
            plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
            writer = Writer2(target, version=9, storage_plugin=plugin)
        with writer:
            conns: dict[str, Any] = {}
            for ns, topic, msgtype, build in items:
                if topic not in conns:
                    conns[topic] = writer.add_connection(topic, msgtype, typestore=msgs.store)
                writer.write(conns[topic], ns, msgs.serialize(build(), msgtype))
        _replace(target, path)
    finally:
        shutil.rmtree(tmpdir, ignore_errors=True)


def _replace(src: Path, dst: Path) -> None:
    """Move ``src`` to ``dst``, replacing a previous ``dst`` (file or folder)."""
    if not dst.exists() and not dst.is_symlink():
        os.replace(src, dst)
        return
    old = src.parent / (dst.name + ".old")
    os.replace(dst, old)
    try:
        os.replace(src, dst)
    except BaseException:
        os.replace(old, dst)
        raise
    if old.is_dir():
        shutil.rmtree(old, ignore_errors=True)
    else:
        with contextlib.suppress(OSError):
            old.unlink()


# --------------------------------------------------------------------------- read


def _expected_type(role: str) -> str | None:
    low = role.lower()
    for prefix, msgtype in _ROLE_TYPES.items():
        if low.startswith(prefix):
            return msgtype
    return None


def _topic_list(topics: Mapping[str, str]) -> str:
    return ", ".join(f"{name} ({msgtype})" for name, msgtype in sorted(topics.items()))


def _stamp(header: Any) -> float:
    return header.stamp.sec + header.stamp.nanosec * 1e-9


def _cloud_dtype(msg: Any, topic: str, path: Path) -> np.dtype:
    endian = ">" if msg.is_bigendian else "<"
    names, formats, offsets = [], [], []
    for f in msg.fields:
        if f.datatype not in _PF_TO_NP or f.name in names:
            continue
        names.append(f.name)
        fmt = endian + _PF_TO_NP[f.datatype]
        formats.append(fmt if f.count <= 1 else (fmt, (int(f.count),)))
        offsets.append(int(f.offset))
    if not {"x", "y", "z"} <= set(names):
        raise InputError(
            f"{topic}: PointCloud2 has no x/y/z fields "
            f"(fields: {', '.join(f.name for f in msg.fields) or 'none'})",
            path,
        )
    try:
        return np.dtype(
            {
                "names": names,
                "formats": formats,
                "offsets": offsets,
                "itemsize": int(msg.point_step),
            }
        )
    except ValueError as exc:
        raise InputError(f"{topic}: malformed PointCloud2 fields: {exc}", path) from None


def _decode_cloud(msg: Any, stamp: float, topic: str, path: Path) -> tuple[np.ndarray, bool]:
    dtype = _cloud_dtype(msg, topic, path)
    n_row, n_col = int(msg.height), int(msg.width)
    step, row_step = int(msg.point_step), int(msg.row_step)
    data = np.asarray(msg.data, dtype=np.uint8)
    if n_row * n_col == 0:
        raw = np.zeros(0, dtype=dtype)
    else:
        if row_step < n_col * step or data.size < n_row * row_step - (row_step - n_col * step):
            raise InputError(
                f"{topic}: PointCloud2 data holds {data.size} bytes, expected "
                f"{n_row} rows of {row_step}",
                path,
            )
        if row_step != n_col * step:
            pad = np.zeros(n_row * row_step, dtype=np.uint8)
            pad[: data.size] = data[: pad.size]
            data = np.ascontiguousarray(pad.reshape(n_row, row_step)[:, : n_col * step])
        raw = np.frombuffer(data.tobytes(), dtype=dtype, count=n_row * n_col)
    x, y, z = (raw[c].astype(np.float32) for c in "xyz")
    keep = np.isfinite(x) & np.isfinite(y) & np.isfinite(z)
    out = np.zeros(int(keep.sum()), dtype=POINT_DTYPE)
    out["x"], out["y"], out["z"] = x[keep], y[keep], z[keep]
    names = set(dtype.names)
    if "intensity" in names:
        out["intensity"] = raw["intensity"][keep]
    if "ring" in names:
        out["ring"] = raw["ring"][keep]
    has_time = True
    if "time" in names:
        out["time"] = raw["time"][keep]
    elif "t" in names:  # integer: ns after the stamp (Ouster); float: s
        t = raw["t"][keep].astype(np.float64)
        out["time"] = t * 1e-9 if raw.dtype["t"].kind in "iu" else t
    elif "timestamp" in names:
        ts = raw["timestamp"][keep].astype(np.float64)
        if raw.dtype["timestamp"].kind in "iu":  # integer stamps are ns
            ts = ts * 1e-9
        if ts.size and float(np.median(ts)) > _ABSOLUTE_STAMP_S:
            ts = ts - stamp
        out["time"] = ts
    else:
        has_time = False
    return out, has_time


def _check_increasing(t: np.ndarray, topic: str, what: str, path: Path) -> None:
    bad = np.flatnonzero(np.diff(t) <= 0.0)
    if bad.size:
        raise InputError(f"{topic}: {what} stamps not increasing at message {bad[0] + 2}", path)


def _open_reader(path: str | Path) -> tuple[Path, Any]:
    """``(bag path, opened AnyReader)``: a rosbag2 folder (or a ``.mcap`` / ``.db3`` file in
    one, read as its folder) or a ROS 1 ``.bag``; one-line errors otherwise."""
    path = Path(path)
    _require_rosbags()
    from rosbags.highlevel import AnyReader

    if not path.exists():
        raise InputError("bag not found", path)
    if (
        path.is_file()
        and path.suffix in (".mcap", ".db3")
        and (path.parent / "metadata.yaml").is_file()
    ):
        path = path.parent
    is_ros1 = path.is_file() and path.suffix == ".bag"
    if not is_ros1 and not (path.is_dir() and (path / "metadata.yaml").is_file()):
        raise InputError(
            "not a ros bag (expected a rosbag2 folder with metadata.yaml or a ros 1 .bag file)",
            path,
        )
    try:
        reader = AnyReader([path], default_typestore=_typestore(False))
        reader.open()
    except Exception as exc:  # rosbags raises several unrelated error types
        msg = " ".join(str(exc).split()) or type(exc).__name__
        raise InputError(f"not a readable ros bag: {msg[:160]}", path) from None
    return path, reader


def read_bag(
    path: str | Path,
    topics: Mapping[str, str] | Sequence[str] | None = None,
    *,
    required: Mapping[str, str] | None = None,
    optional: Mapping[str, str | None] | None = None,
) -> BagData:
    """Read PointCloud2, Imu and NavSatFix topics of a ROS bag.

    Args:
        path: a rosbag2 folder (MCAP or sqlite3) or a ROS 1 ``.bag`` file.
        topics: role -> topic (``{"lidar1": "/lidar_201/points", "imu": "/imu/data"}``),
            a list of topics, or None (with no ``required``/``optional``) for every
            topic of a supported type. Each must be in the bag. A role starting with
            ``lidar``/``cloud``/``points``, ``imu`` or ``gnss``/``gps`` requires
            PointCloud2, Imu or NavSatFix on its topic.
        required: more role -> topic entries that must be in the bag (as ``topics``).
        optional: role -> topic entries read only when the topic is in the bag
            (``None`` topics are skipped); a present one is type-checked the same way.

    Returns:
        The messages as arrays (:class:`BagData`).

    Raises:
        InputError: missing path, not a bag, a requested topic not in the bag (listing
            the bag's topics), a topic of the wrong or an unsupported message type, a
            PointCloud2 without x/y/z, IMU or GNSS stamps not increasing.
    """
    path, reader = _open_reader(path)
    roles: dict[str, str] | None = None
    if topics is not None or required is not None or optional is not None:
        roles = {}
        if topics is not None:
            roles |= dict(topics) if isinstance(topics, Mapping) else {t: t for t in topics}
        roles |= dict(required or {})
        present = {c.topic for c in reader.connections}
        roles |= {r: t for r, t in (optional or {}).items() if t is not None and t in present}
    try:
        return _read(reader, path, roles)
    except InputError:
        raise
    except Exception as exc:
        if not type(exc).__module__.startswith("rosbags") and not isinstance(
            exc, (EOFError, OSError, KeyError, IndexError, ValueError)
        ):
            raise
        msg = " ".join(str(exc).split()) or type(exc).__name__
        raise InputError(f"corrupt ros bag: {msg[:160]}", path) from None
    finally:
        reader.close()


def _read(reader: Any, path: Path, roles: dict[str, str] | None) -> BagData:
    from airis.core.gnss import GnssFixes
    from airis.core.imu import ImuData

    available = {c.topic: c.msgtype for c in reader.connections}
    if roles is None:
        roles = {}
        wanted = {t: m for t, m in available.items() if m in _SUPPORTED}
    else:
        wanted = {}
        for role, topic in roles.items():
            if topic not in available:
                raise InputError(
                    f"topic {topic} not in the bag; it has: "
                    f"{_topic_list(available) or 'no topics'}",
                    path,
                )
            msgtype = available[topic]
            expected = _expected_type(role)
            if expected is not None and msgtype != expected:
                raise InputError(f"topic {topic} ({role}) is {msgtype}, expected {expected}", path)
            if msgtype not in _SUPPORTED:
                raise InputError(
                    f"topic {topic} is {msgtype}; supported: {', '.join(_SUPPORTED)}", path
                )
            wanted[topic] = msgtype
    data = BagData(path=path, topics=available, roles=roles)
    imu_rows: dict[str, list[tuple[float, ...]]] = {}
    gnss_rows: dict[str, list[tuple[float, ...]]] = {}
    conns = [c for c in reader.connections if c.topic in wanted]
    for t in wanted:
        if wanted[t] == POINTCLOUD2_MSGTYPE:
            data.clouds[t] = []
        elif wanted[t] == IMU_MSGTYPE:
            imu_rows[t] = []
        else:
            gnss_rows[t] = []
    if conns:
        for conn, log_ns, raw in reader.messages(connections=conns):
            topic = conn.topic
            try:
                msg = reader.deserialize(raw, conn.msgtype)
            except Exception as exc:
                raise InputError(f"{topic}: cannot decode message: {exc}", path) from None
            data.frame_ids.setdefault(topic, msg.header.frame_id)
            stamp = _stamp(msg.header)
            if conn.msgtype == POINTCLOUD2_MSGTYPE:
                points, has_time = _decode_cloud(msg, stamp, topic, path)
                data.has_point_time[topic] = data.has_point_time.get(topic, True) and has_time
                data.clouds[topic].append(CloudMessage(stamp, log_ns * 1e-9, points))
            elif conn.msgtype == IMU_MSGTYPE:
                a, w = msg.linear_acceleration, msg.angular_velocity
                imu_rows[topic].append((stamp, a.x, a.y, a.z, w.x, w.y, w.z))
            else:
                if msg.status.status < 0:
                    continue
                cov = np.asarray(msg.position_covariance, dtype=float)
                gnss_rows[topic].append(
                    (stamp, msg.latitude, msg.longitude, msg.altitude, cov[0], cov[4], cov[8])
                )
    for topic, rows in imu_rows.items():
        a = np.array(rows, dtype=float).reshape(-1, 7)
        _check_increasing(a[:, 0], topic, "IMU", path)
        data.imu[topic] = ImuData(a[:, 0].copy(), a[:, 1:4].copy(), a[:, 4:7].copy())
    for topic, rows in gnss_rows.items():
        a = np.array(rows, dtype=float).reshape(-1, 7)
        _check_increasing(a[:, 0], topic, "GNSS", path)
        data.gnss[topic] = GnssFixes(a[:, 0].copy(), a[:, 1:4].copy(), a[:, 4:7].copy())
    logger.debug("read %s from %s", wanted, path)
    return data


# --------------------------------------------------------------------------- planar scans

LASERSCAN_MSGTYPE = "sensor_msgs/msg/LaserScan"
ODOMETRY_MSGTYPE = "nav_msgs/msg/Odometry"


def _yaw_of(q: Any) -> float:
    """Yaw [rad] of a quaternion message (x, y, z, w), the z-y-x convention's first angle."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def write_scan_bag(
    path: str | Path,
    t: np.ndarray,
    ranges: np.ndarray,
    odom_t: np.ndarray,
    odom: np.ndarray,
    *,
    angle_min: float,
    angle_increment: float,
    range_min: float = 0.02,
    range_max: float = 5.6,
    scan_topic: str = "/scan",
    odom_topic: str = "/odom",
    storage: Literal["mcap", "sqlite3", "ros1"] = "mcap",
) -> Path:
    """Write ``sensor_msgs/LaserScan`` and ``nav_msgs/Odometry`` messages as a ROS bag,
    atomically (for tests and the simulator; log time = header stamp).

    Args:
        path: the rosbag2 folder (or ROS 1 ``.bag`` file for ``storage="ros1"``).
        t: (T,) scan stamps [s].
        ranges: (T, N) ranges [m] (``inf`` allowed: written as is, as ROS drivers do).
        odom_t: (K,) odometry stamps [s].
        odom: (K, 3) odometry poses (x, y, yaw) [m, m, rad] (frame ``odom``, child
            ``base_link``; yaw as a z-axis quaternion).
        angle_min: bearing of beam 0 [rad].
        angle_increment: bearing step [rad].
        range_min: the message's range_min [m].
        range_max: the message's range_max [m].
        scan_topic: the LaserScan topic.
        odom_topic: the Odometry topic.
        storage: ``"mcap"``, ``"sqlite3"`` or ``"ros1"``.

    Returns:
        ``path``; a failure leaves nothing there.
    """
    _require_rosbags()
    if storage not in {"mcap", "sqlite3", "ros1"}:
        raise ValueError(f"storage must be mcap, sqlite3 or ros1, got {storage!r}")
    ros1 = storage == "ros1"
    msgs = _Msgs(ros1)
    types = msgs.store.types
    laser_t, odom_cls = types[LASERSCAN_MSGTYPE], types[ODOMETRY_MSGTYPE]
    pose_cov_t = types["geometry_msgs/msg/PoseWithCovariance"]
    twist_cov_t = types["geometry_msgs/msg/TwistWithCovariance"]
    pose_t, point_t = types["geometry_msgs/msg/Pose"], types["geometry_msgs/msg/Point"]
    twist_t = types["geometry_msgs/msg/Twist"]
    t = np.asarray(t, float).reshape(-1)
    ranges = np.asarray(ranges, float)
    odom_t = np.asarray(odom_t, float).reshape(-1)
    odom = np.asarray(odom, float)
    if ranges.shape[0] != t.size or odom.shape != (odom_t.size, 3):
        raise ValueError(f"shapes differ: t {t.shape} ranges {ranges.shape}, "
                         f"odom_t {odom_t.shape} odom {odom.shape}")  # fmt: skip
    n = ranges.shape[1]

    def scan(k):
        return laser_t(
            header=msgs.header(t[k], "laser"),
            angle_min=float(angle_min),
            angle_max=float(angle_min + (n - 1) * angle_increment),
            angle_increment=float(angle_increment),
            time_increment=0.0,
            scan_time=0.1,
            range_min=float(range_min),
            range_max=float(range_max),
            ranges=ranges[k].astype(np.float32),
            intensities=np.zeros(0, np.float32),
        )

    def od(k):
        x, y, yaw = (float(v) for v in odom[k])
        q = msgs.Quaternion(x=0.0, y=0.0, z=math.sin(0.5 * yaw), w=math.cos(0.5 * yaw))
        zero = msgs.Vector3(x=0.0, y=0.0, z=0.0)
        return odom_cls(
            header=msgs.header(odom_t[k], "odom"),
            child_frame_id="base_link",
            pose=pose_cov_t(pose=pose_t(position=point_t(x=x, y=y, z=0.0), orientation=q),
                            covariance=np.zeros(36)),
            twist=twist_cov_t(twist=twist_t(linear=zero, angular=zero), covariance=np.zeros(36)),
        )  # fmt: skip

    queue = [(_ns(tk), 0, k, scan_topic, LASERSCAN_MSGTYPE, scan) for k, tk in enumerate(t)]
    queue += [(_ns(tk), 1, k, odom_topic, ODOMETRY_MSGTYPE, od) for k, tk in enumerate(odom_t)]
    queue.sort(key=lambda q: (q[0], q[1], q[2]))
    path = Path(path)
    _write_messages(path, storage, msgs,
                    [(ns, topic, msgtype, functools.partial(build, k))
                     for ns, _, k, topic, msgtype, build in queue])  # fmt: skip
    return path


def _pick_topic(available: dict[str, str], topic: str | None, msgtype: str, path: Path) -> str:
    if topic is not None:
        if topic not in available:
            raise InputError(
                f"topic {topic} not in the bag; it has: {_topic_list(available) or 'no topics'}",
                path,
            )
        if available[topic] != msgtype:
            raise InputError(f"topic {topic} is {available[topic]}, expected {msgtype}", path)
        return topic
    found = sorted(name for name, m in available.items() if m == msgtype)
    if len(found) != 1:
        what = "no" if not found else "several"
        raise InputError(
            f"{what} {msgtype} topics; name one (the bag has: "
            f"{_topic_list(available) or 'no topics'})",
            path,
        )
    return found[0]


def read_scan_bag(
    path: str | Path,
    *,
    scan_topic: str | None = None,
    odom_topic: str | None = None,
    range_min: float | None = None,
    range_max: float | None = None,
):
    """Read ``sensor_msgs/LaserScan`` and ``nav_msgs/Odometry`` into a
    :class:`~airis.core.scan_log.ScanLog`.

    Conventions: scans ordered by header stamp (equal stamps: an InputError); bearings
    ``angle_min + k · angle_increment`` of the first scan (every scan must have the same
    beam count); a range that is non-finite or outside the message's [range_min,
    range_max] (narrowed by the ``range_min``/``range_max`` arguments when given) is
    ``np.inf``; the odometry pose at each scan stamp is linearly interpolated between
    the two nearest odometry stamps (yaw, from the quaternion, unwrapped first); scans
    before the first or after the last odometry stamp are dropped (logged).

    Args:
        path: a rosbag2 folder (MCAP or sqlite3) or a ROS 1 ``.bag`` file.
        scan_topic: the LaserScan topic (None: the bag's only one).
        odom_topic: the Odometry topic (None: the bag's only one).
        range_min: a tighter lower range limit [m] (e.g. the URG-04LX's 0.02).
        range_max: a tighter upper range limit [m] (e.g. 5.6).

    Raises:
        InputError: not a bag; a missing topic, none or several of a type (listing the
            bag's topics); a topic of the wrong type; no odometry covering any scan;
            beam counts that differ; repeated scan stamps.
    """
    from airis.core.scan_log import ScanLog

    path, reader = _open_reader(path)
    scans: list[tuple[float, np.ndarray, float, float, float, float]] = []
    odo: list[tuple[float, float, float, float]] = []
    try:
        available = {c.topic: c.msgtype for c in reader.connections}
        st = _pick_topic(available, scan_topic, LASERSCAN_MSGTYPE, path)
        ot = _pick_topic(available, odom_topic, ODOMETRY_MSGTYPE, path)
        conns = [c for c in reader.connections if c.topic in (st, ot)]
        for conn, _, raw in reader.messages(connections=conns):
            try:
                msg = reader.deserialize(raw, conn.msgtype)
            except Exception as exc:
                raise InputError(f"{conn.topic}: cannot decode message: {exc}", path) from None
            stamp = _stamp(msg.header)
            if conn.topic == st:
                r = np.asarray(msg.ranges, dtype=float)
                lo, hi = float(msg.range_min), float(msg.range_max)
                scans.append((stamp, r, float(msg.angle_min), float(msg.angle_increment), lo, hi))
            else:
                p = msg.pose.pose
                odo.append((stamp, p.position.x, p.position.y, _yaw_of(p.orientation)))
    except InputError:
        raise
    except Exception as exc:
        if not type(exc).__module__.startswith("rosbags") and not isinstance(
            exc, (EOFError, OSError, KeyError, IndexError, ValueError)
        ):
            raise
        msg = " ".join(str(exc).split()) or type(exc).__name__
        raise InputError(f"corrupt ros bag: {msg[:160]}", path) from None
    finally:
        reader.close()
    if not scans:
        raise InputError(f"topic {st} holds no LaserScan message", path)
    if not odo:
        raise InputError(f"topic {ot} holds no Odometry message", path)
    scans.sort(key=lambda s: s[0])
    n = scans[0][1].size
    if n < 2:
        raise InputError(f"{st}: a scan needs at least 2 beams, got {n}", path)
    for k, s in enumerate(scans):
        if s[1].size != n:
            raise InputError(f"{st}: scan {k + 1} has {s[1].size} beams, the first {n}", path)
        if k and not s[0] > scans[k - 1][0]:
            raise InputError(f"{st}: scan {k + 1} repeats the stamp {s[0]:.9f} s", path)
    o = np.array(sorted(odo), dtype=float)
    keep = np.concatenate(([True], np.diff(o[:, 0]) > 0.0))  # drop repeated odometry stamps
    o = o[keep]
    t = np.array([s[0] for s in scans])
    inside = (t >= o[0, 0]) & (t <= o[-1, 0])
    if not inside.any():
        raise InputError(
            f"no scan lies within the odometry stamps [{o[0, 0]:.3f}, {o[-1, 0]:.3f}] s", path
        )
    if not inside.all():
        logger.info("%s: %d scans outside the odometry time span dropped", path, (~inside).sum())
    idx = np.flatnonzero(inside)
    yaw = np.unwrap(o[:, 3])
    odom = np.column_stack([np.interp(t[idx], o[:, 0], o[:, c]) for c in (1, 2)] +
                           [np.interp(t[idx], o[:, 0], yaw)])  # fmt: skip
    odom[:, 2] = (odom[:, 2] + math.pi) % (2.0 * math.pi) - math.pi
    ranges = np.empty((idx.size, n))
    for row, k in enumerate(idx):
        r, _, _, lo, hi = scans[k][1:]
        lo = lo if range_min is None else max(lo, float(range_min))
        hi = hi if range_max is None else min(hi, float(range_max))
        with np.errstate(invalid="ignore"):
            bad = ~np.isfinite(r) | (r < lo) | (r > hi)
        ranges[row] = np.where(bad, np.inf, r)
    a0, da = scans[0][2], scans[0][3]
    angles = a0 + da * np.arange(n)
    return ScanLog(np.ascontiguousarray(t[idx]), np.ascontiguousarray(odom), ranges, angles)

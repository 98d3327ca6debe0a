"""The dual-lidar rig's extrinsics (paper 05, Eq. 5-7) and their YAML file.

Every pose is given in the horizontal lidar's frame L1 (the paper's "frame coordinate
system"): a point of sensor S maps into L1 as ``p_L1 = R p_S + xyz`` with
``R = Rz(yaw) · Ry(pitch) · Rx(roll)`` of ``rpy_deg``. The paper's values: L2 rotated
θ = −77.94° about y (Eq. 6), H = (−0.177, 0, −0.213) m (Eq. 5); the IMU under L1 by
translation only (Eq. 7), H_I = (x_I, 0, −0.125) m, x_I printed as "−0.62.66" (ERRATA 05:
garbled, a parameter, default −0.063 m). The GPS antenna sits at L1's origin.

File (``extrinsics.yaml``, written by ``airis slam simulate``, read by ``airis slam run``)::

    frame: lidar_201
    lidar1: {topic: /lidar_201/points, xyz: [0, 0, 0], rpy_deg: [0, 0, 0]}
    lidar2: {topic: /lidar_202/points, xyz: [-0.177, 0, -0.213], rpy_deg: [0, -77.94, 0]}
    imu: {topic: /imu/data, xyz: [-0.063, 0, -0.125], rpy_deg: [0, 0, 0]}
    gps: {topic: /gps/fix, xyz: [0, 0, 0], origin_lla: [28.13, 112.99, 50.0]}

``lidar2``, ``gps`` and ``origin_lla`` are optional (single-lidar rigs, no GPS; without
``origin_lla`` the first fix is the ENU origin).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import yaml

from airis.core.geometry import pose_from_xyz_rpy, rigid_transform
from airis.core.io import parse_errors, read_text
from airis.core.results import atomic_write
from airis.errors import InputError
from airis.slam.options import TOPIC_GPS, TOPIC_IMU, TOPIC_L1, TOPIC_L2, Topics

__all__ = ["PAPER_L2_RPY_DEG", "PAPER_L2_XYZ", "Extrinsics", "read_extrinsics"]

#: Eq. 6: L2 rotated θ = −77.94° about y
PAPER_L2_RPY_DEG = (0.0, -77.94, 0.0)
#: Eq. 5: H_L2^L1 = (−0.177, 0, −0.213) m
PAPER_L2_XYZ = (-0.177, 0.0, -0.213)
#: Eq. 7: z of the IMU under L1 [m]
PAPER_IMU_Z = -0.125

_SENSOR_KEYS = {"topic", "xyz", "rpy_deg"}
_TOP_KEYS = {"frame", "lidar1", "lidar2", "imu", "gps"}


@dataclass(frozen=True)
class Extrinsics:
    """Sensor poses in L1 (4×4 ``T_L1_sensor``), the topics, and the ENU origin.

    Attributes:
        T_L1_L2: the vertical lidar (``None``: a single-lidar rig).
        T_L1_I: the IMU.
        gps_xyz: the GPS antenna in L1 [m].
        origin_lla: the ENU origin (lat, lon [deg], alt [m]); ``None``: the first fix.
        topics: the topic names.
        frame: L1's frame id.
    """

    T_L1_L2: np.ndarray | None
    T_L1_I: np.ndarray
    gps_xyz: np.ndarray
    origin_lla: tuple[float, float, float] | None = None
    topics: Topics = field(default_factory=Topics)
    frame: str = "lidar_201"

    @classmethod
    def paper(cls, x_imu: float = -0.063, origin_lla=None) -> Extrinsics:
        """The paper's rig (Eq. 5-7) with the IMU's x at ``x_imu``."""
        return cls(
            T_L1_L2=pose_from_xyz_rpy(PAPER_L2_XYZ, PAPER_L2_RPY_DEG),
            T_L1_I=pose_from_xyz_rpy((x_imu, 0.0, PAPER_IMU_Z), (0.0, 0.0, 0.0)),
            gps_xyz=np.zeros(3),
            origin_lla=None if origin_lla is None else tuple(float(v) for v in origin_lla),
        )

    def with_topics(self, topics: Topics) -> Extrinsics:
        return replace(self, topics=topics)

    def to_yaml(self) -> str:
        """The extrinsics file's text."""

        def sensor(topic: str, T: np.ndarray) -> dict:
            from scipy.spatial.transform import Rotation

            rpy = Rotation.from_matrix(T[:3, :3]).as_euler("xyz", degrees=True)
            return {"topic": topic, "xyz": [round(float(v), 9) for v in T[:3, 3]],
                    "rpy_deg": [round(float(v), 9) + 0.0 for v in rpy]}  # fmt: skip

        doc: dict = {"frame": self.frame,
                     "lidar1": sensor(self.topics.lidar1, np.eye(4))}  # fmt: skip
        if self.T_L1_L2 is not None:
            doc["lidar2"] = sensor(self.topics.lidar2, self.T_L1_L2)
        doc["imu"] = sensor(self.topics.imu, self.T_L1_I)
        gps: dict = {"topic": self.topics.gps, "xyz": [float(v) for v in self.gps_xyz]}
        if self.origin_lla is not None:
            gps["origin_lla"] = [float(v) for v in self.origin_lla]
        doc["gps"] = gps
        head = ("# sensor poses in the horizontal lidar L1: p_L1 = R p_sensor + xyz,\n"
                "# R = Rz(yaw) Ry(pitch) Rx(roll) of rpy_deg (paper 05, Eq. 5-7)\n")  # fmt: skip
        return head + yaml.safe_dump(doc, sort_keys=False, default_flow_style=None)

    def write(self, path: str | Path) -> Path:
        with atomic_write(path) as f:
            f.write(self.to_yaml())
        return Path(path)


def _vector(path: Path, where: str, value, n: int = 3) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{where}: expected {n} numbers, got {value!r}", path) from None
    if a.shape != (n,) or not np.all(np.isfinite(a)):
        raise InputError(f"{where}: expected {n} finite numbers, got {value!r}", path)
    return a


def _sensor(path: Path, name: str, entry) -> tuple[str | None, np.ndarray]:
    if not isinstance(entry, dict):
        raise InputError(f"{name}: expected a mapping with xyz and rpy_deg", path)
    unknown = set(entry) - _SENSOR_KEYS - ({"origin_lla"} if name == "gps" else set())
    if unknown:
        raise InputError(f"{name}: unknown key {sorted(unknown)[0]!r}", path)
    if "xyz" not in entry:
        raise InputError(f"{name}: missing 'xyz'", path)
    xyz = _vector(path, f"{name}.xyz", entry["xyz"])
    rpy = _vector(path, f"{name}.rpy_deg", entry.get("rpy_deg", [0.0, 0.0, 0.0]))
    topic = entry.get("topic")
    if topic is not None and (not isinstance(topic, str) or not topic.strip()):
        raise InputError(f"{name}.topic: expected a topic name, got {topic!r}", path)
    T = rigid_transform(f"{name}", pose_from_xyz_rpy(xyz, rpy))
    return topic, T


def read_extrinsics(path: str | Path) -> Extrinsics:
    """Read an extrinsics YAML (the module's format).

    Raises:
        InputError: an unreadable or malformed file, naming it and the entry.
    """
    path = Path(path)
    text = read_text(path)
    with parse_errors(path, "YAML"):
        doc = yaml.safe_load(text)
    if not isinstance(doc, dict):
        raise InputError("expected a mapping of sensors (lidar1, lidar2, imu, gps)", path)
    unknown = set(doc) - _TOP_KEYS
    if unknown:
        raise InputError(f"unknown key {sorted(unknown, key=str)[0]!r}", path)
    for need in ("imu",):
        if need not in doc:
            raise InputError(f"missing '{need}'", path)
    t1, T1 = _sensor(path, "lidar1", doc.get("lidar1", {"xyz": [0, 0, 0]}))
    if not np.allclose(T1, np.eye(4), atol=1e-9):
        raise InputError("lidar1: L1 is the reference frame; its pose must be the identity",
                         path)  # fmt: skip
    t2, T2 = (None, None) if "lidar2" not in doc else _sensor(path, "lidar2", doc["lidar2"])
    ti, TI = _sensor(path, "imu", doc["imu"])
    gps = doc.get("gps") or {"xyz": [0, 0, 0]}
    tg, TG = _sensor(path, "gps", gps)
    origin = None
    if isinstance(gps, dict) and gps.get("origin_lla") is not None:
        o = _vector(path, "gps.origin_lla", gps["origin_lla"])
        if not (-90.0 <= o[0] <= 90.0 and -180.0 <= o[1] <= 360.0):
            raise InputError(f"gps.origin_lla: latitude/longitude out of range: {o.tolist()}",
                             path)  # fmt: skip
        origin = (float(o[0]), float(o[1]), float(o[2]))
    topics = Topics(lidar1=t1 or TOPIC_L1, lidar2=t2 or TOPIC_L2, imu=ti or TOPIC_IMU,
                    gps=tg or TOPIC_GPS)  # fmt: skip
    frame = doc.get("frame", "lidar_201")
    return Extrinsics(T_L1_L2=T2, T_L1_I=TI, gps_xyz=TG[:3, 3].copy(), origin_lla=origin,
                      topics=topics, frame=str(frame))  # fmt: skip

"""Independent references for our dynamics: MuJoCo's inverse dynamics on the same URDF.

MuJoCo (extra ``validation``) gets a copy of the URDF without ``<visual>``/``<collision>``
(the meshes do not matter for dynamics) and a ``<mujoco><compiler/>`` block that keeps
the URDF inertias as written: no inertia from geometry, no balancing, no body fusing.
The URDF has no ``<dynamics>``, so armature, damping and friction loss are zero; gravity
is MuJoCo's default −9.81 m/s² along z, as Pinocchio's.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from airis.errors import AirisError


def mujoco_urdf_string(path: str | Path) -> str:
    """URDF text MuJoCo can compile with the inertias kept exactly."""
    root = ET.parse(path).getroot()
    for link in root.iter("link"):
        for tag in ("visual", "collision"):
            for el in link.findall(tag):
                link.remove(el)
    ext = ET.SubElement(root, "mujoco")
    ET.SubElement(
        ext,
        "compiler",
        discardvisual="true",
        inertiafromgeom="false",
        balanceinertia="false",
        fusestatic="false",
        angle="radian",
    )
    return ET.tostring(root, encoding="unicode")


def _mujoco():
    try:
        import mujoco
    except ImportError as exc:  # pragma: no cover - depends on the extra
        raise ImportError("MuJoCo is not installed: pip install 'airis[placement]'") from exc
    return mujoco


def mujoco_model(urdf: str | Path):
    """A ``mujoco.MjModel`` of the URDF (see module docstring)."""
    return _mujoco().MjModel.from_xml_string(mujoco_urdf_string(urdf))


def mujoco_inverse_dynamics(
    urdf_or_model, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray
) -> np.ndarray:
    """MuJoCo's ``mj_inverse`` joint forces for rows of (q, q̇, q̈) (N, nv) [N·m].

    Raises:
        AirisError: a joint limit constraint is active at some sample (then MuJoCo's
            answer includes constraint forces and is not comparable).
    """
    mujoco = _mujoco()
    model = urdf_or_model
    if isinstance(urdf_or_model, str | Path):
        model = mujoco_model(urdf_or_model)
    data = mujoco.MjData(model)
    q, qd, qdd = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, qd, qdd))
    out = np.empty_like(q)
    for i in range(len(q)):
        data.qpos[:] = q[i]
        data.qvel[:] = qd[i]
        data.qacc[:] = qdd[i]
        mujoco.mj_inverse(model, data)
        if np.any(data.qfrc_constraint):
            raise AirisError(f"MuJoCo: a joint limit is active at sample {i}")
        out[i] = data.qfrc_inverse
    return out

"""Robotic cell description: obstacle primitives in the world frame, loaded from YAML.

Format (metres, world frame; the world origin is on the table top, z up)::

    boxes:
      - {name: table, center: [0.0, 0.0, -0.05], size: [3.0, 3.0, 0.1]}
      - {name: fixture, center: [0.3, 0.0, 0.05], size: [0.1, 0.1, 0.1],
         quaternion: [0, 0, 0, 1]}      # optional, xyzw
    planes:                              # optional: solid half-space n·x <= offset
      - {name: wall, normal: [-1, 0, 0], offset: -0.6}
    meshes:                              # optional: STL/OBJ, path relative to the file
      - {name: part, file: part.stl, position: [0, 0, 0], scale: 1.0}

The default cell is a 3 m × 3 m table, 0.75 m high, whose top is the plane z = 0.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import yaml

from airis.core.io import read_text
from airis.errors import InputError
from airis.placement.collision import Box, Mesh, Obstacle, Plane, table_box


@dataclass(frozen=True)
class Cell:
    """The static environment of a robot.

    Attributes:
        obstacles: primitives in the world frame.
        name: label (file name).
    """

    obstacles: tuple[Obstacle, ...]
    name: str = "default"

    def to_dict(self) -> dict:
        out: dict = {"name": self.name, "boxes": [], "planes": [], "meshes": []}
        for o in self.obstacles:
            if isinstance(o, Box):
                out["boxes"].append(
                    {
                        "name": o.name,
                        "center": o.center.tolist(),
                        "size": o.size.tolist(),
                        "quaternion": o.quaternion.tolist(),
                    }
                )
            elif isinstance(o, Plane):
                out["planes"].append(
                    {"name": o.name, "normal": o.normal.tolist(), "offset": o.offset}
                )
            else:
                out["meshes"].append(
                    {
                        "name": o.name,
                        "file": str(o.file),
                        "position": o.position.tolist(),
                        "scale": o.scale,
                    }
                )
        return out


def default_cell() -> Cell:
    """A table slab whose top is the plane z = 0 (the paper's cell: no other obstacles)."""
    return Cell((table_box(),), name="default")


_KEYS = {"boxes", "planes", "meshes"}


def load_cell(path: str | Path) -> Cell:
    """Read a cell YAML file (see module docstring); errors name the file and entry."""
    path = Path(path)
    text = read_text(path)
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        line = getattr(getattr(exc, "problem_mark", None), "line", None)
        raise InputError(
            f"invalid YAML: {getattr(exc, 'problem', exc)}",
            path=path,
            line=None if line is None else line + 1,
        ) from None
    if not isinstance(doc, dict):
        raise InputError(
            "a cell file must be a mapping with 'boxes' (and optional 'planes', 'meshes')",
            path=path,
        )
    unknown = set(doc) - _KEYS - {"name", "description"}
    if unknown:
        raise InputError(f"unknown key(s) {sorted(unknown)}; valid: {sorted(_KEYS)}", path=path)
    obstacles: list[Obstacle] = []
    builders = {
        "boxes": lambda e: Box(
            str(e["name"]), e["center"], e["size"], e.get("quaternion", [0, 0, 0, 1])
        ),
        "planes": lambda e: Plane(str(e["name"]), e["normal"], float(e.get("offset", 0.0))),
        "meshes": lambda e: Mesh(
            str(e["name"]),
            (path.parent / e["file"]),
            e.get("position", [0, 0, 0]),
            float(e.get("scale", 1.0)),
        ),
    }
    allowed = {
        "boxes": {"name", "center", "size", "quaternion"},
        "planes": {"name", "normal", "offset"},
        "meshes": {"name", "file", "position", "scale"},
    }
    for key in ("boxes", "planes", "meshes"):
        entries = doc.get(key) or []
        if not isinstance(entries, list):
            raise InputError(f"'{key}' must be a list", path=path)
        for k, e in enumerate(entries):
            try:
                if not isinstance(e, dict):
                    raise TypeError("entry must be a mapping")
                extra = set(e) - allowed[key]
                if extra:
                    raise TypeError(
                        f"unknown field(s) {sorted(extra)}; valid: {sorted(allowed[key])}"
                    )
                obstacles.append(builders[key](e))
            except KeyError as exc:
                raise InputError(f"{key}[{k}]: missing field {exc}", path=path) from None
            except (TypeError, ValueError) as exc:
                raise InputError(f"{key}[{k}]: {exc}", path=path) from None
    names = [o.name for o in obstacles]
    if len(set(names)) != len(names):
        raise InputError(f"obstacle names must be unique, got {names}", path=path)
    for o in obstacles:
        if isinstance(o, Mesh):
            o.load()  # a bad mesh file fails here, before any work
    return Cell(tuple(obstacles), name=path.stem)

"""The registry of airis systems: one entry per paper of the book.

``airis reproduce``, ``airis --help`` and the README's status table are read from here
(a test checks the README against it). A system is ``done`` when its package follows the
system contract (:mod:`airis.core.system`): ``airis.<name>.options.Options``,
``airis.<name>.pipeline.run``, ``airis.<name>.reproduce.section`` and a CLI command
``airis <command>`` in ``airis.cli.<cli_module>``.

Example:
    >>> get("planning").command
    'rrt'
    >>> [s.name for s in registered()][:2]
    ['mobile_manipulation', 'inspection']
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from types import ModuleType
from typing import Literal

from airis.errors import InputError


@dataclass(frozen=True)
class SystemInfo:
    """One paper's system.

    Attributes:
        name: the package, ``airis.<name>``.
        paper: the paper's number in the book (``"01"`` .. ``"14"``).
        title: what the system does.
        status: ``done`` (runs, reproduces) or ``planned``.
        command: the CLI command (``airis <command>``), for done systems.
        cli_module: the module of ``airis.cli`` that defines the command.
    """

    name: str
    paper: str
    title: str
    status: Literal["done", "planned"] = "planned"
    command: str | None = None
    cli_module: str | None = None

    @property
    def package(self) -> str:
        return f"airis.{self.name}"

    def module(self, part: str) -> ModuleType:
        """``airis.<name>.<part>`` (``"reproduce"``, ``"pipeline"``, ``"options"``)."""
        return importlib.import_module(f"{self.package}.{part}")


SYSTEMS: tuple[SystemInfo, ...] = (
    SystemInfo("mobile_manipulation", "01",
               "mobile-manipulator planning with manipulability maximization",
               "done", "mobile-manipulator", "mobile_manipulator"),
    SystemInfo("inspection", "02", "wind-turbine blade inspection with a mobile manipulator",
               "done", "inspection", "inspection"),
    SystemInfo("service_robot", "03", "CHARMIE service robot: navigation, AMCL, arm, chores",
               "done", "service-robot", "service_robot"),
    SystemInfo("painting", "04", "spray painting large objects with a nine-axis UR5",
               "done", "paint", "paint"),
    SystemInfo("slam", "05", "dual-LiDAR inertial SLAM", "done", "slam", "slam"),
    SystemInfo("planning", "06", "RRT with post-triangular processing and midpoint interpolation",
               "done", "rrt", "rrt"),
    SystemInfo("omni_tracks", "07", "omnidirectional tracked locomotion"),
    SystemInfo("regrasping", "08", "pivoting and tumbling regrasping"),
    SystemInfo("gripper_control", "09", "position/force gripper control"),
    SystemInfo("teleoperation", "10", "haptic teleoperation of an impact hammer",
               "done", "teleop", "teleop"),
    SystemInfo("haptic_recognition", "11", "CNN haptic object recognition"),
    SystemInfo("placement", "12", "robot placement for minimum joint wear",
               "done", "placement", "placement"),
    SystemInfo("bigraphs", "13", "design and verification of multi-agent systems with bigraphs",
               "done", "bigraph", "bigraph"),
    SystemInfo("ux_evaluation", "14", "UX evaluation of AR-supported human-robot collaboration"),
)  # fmt: skip


def registered() -> list[SystemInfo]:
    """The systems that run (status ``done``), in paper order."""
    return [s for s in SYSTEMS if s.status == "done"]


def get(name: str) -> SystemInfo:
    """The registered system called ``name`` (package name or CLI command).

    Raises:
        InputError: no such done system (the message lists the choices).
    """
    for s in registered():
        if name in (s.name, s.command):
            return s
    raise InputError(
        f"unknown system {name!r}; choose from {', '.join(s.name for s in registered())}",
        param="systems",
    )

"""The ROS modules the bridge uses, imported on demand (nothing at module import time)."""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from types import ModuleType
from typing import Any

from auranav.ros.debian_ros import require_ros
from auranav.ros.message_package import load_message_package


@dataclass(frozen=True)
class RosModules:
    """The message modules (each a package's ``msg``) and the time class.

    Parameters
    ----------
    std_msgs, geometry_msgs, nav_msgs, tf2_msgs, rosgraph_msgs, actionlib_msgs : module
        ROS's message packages.
    auranav_msgs, auranav_srvs : module
        auranav's own messages and services (generated).
    Time : type
        ``genpy.Time``.
    """

    std_msgs: ModuleType
    geometry_msgs: ModuleType
    nav_msgs: ModuleType
    tf2_msgs: ModuleType
    rosgraph_msgs: ModuleType
    actionlib_msgs: ModuleType
    auranav_msgs: ModuleType
    auranav_srvs: ModuleType
    Time: Any


def load_ros_modules() -> RosModules:
    """Import ROS (see :func:`~auranav.ros.debian_ros.require_ros`) and auranav's messages.

    Returns
    -------
    RosModules
    """
    require_ros()
    msg, srv = load_message_package()

    def pkg(name: str) -> ModuleType:
        return importlib.import_module(f"{name}.msg")

    genpy = importlib.import_module("genpy")
    return RosModules(
        std_msgs=pkg("std_msgs"),
        geometry_msgs=pkg("geometry_msgs"),
        nav_msgs=pkg("nav_msgs"),
        tf2_msgs=pkg("tf2_msgs"),
        rosgraph_msgs=pkg("rosgraph_msgs"),
        actionlib_msgs=pkg("actionlib_msgs"),
        auranav_msgs=msg,
        auranav_srvs=srv,
        Time=genpy.Time,
    )

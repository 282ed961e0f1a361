"""Find Debian's ROS 1 Python packages and make them importable in auranav's interpreter.

Debian ships ROS 1 (rospy, actionlib, rosbag, genpy, tf2_ros and the message packages) as
``python3-*`` packages in ``/usr/lib/python3/dist-packages``, built for ``/usr/bin/python3``.
auranav runs in its own virtual environment, often made from another interpreter. Both are
CPython 3.11 here, and CPython keeps its ABI within a minor version, so the pure-Python ROS
modules and the few compiled ones they use (``_yaml``, ``netifaces``, ``_tf2_py``) load in
either. The decision (README, "ROS 1 bridge"): the bridge runs in auranav's interpreter and
appends Debian's directory to ``sys.path`` *at the end*, only in a process that asks for ROS
(:func:`require_ros`), so auranav's own packages (numpy, PyYAML, zenoh) always win, and no
``.pth`` file changes every other process of the environment. The other way round (the bridge
under ``/usr/bin/python3``) would need auranav, numpy, scipy, OpenCV and zenoh a second time for
Debian's interpreter.

The directory is ``$AURANAV_ROS_PYTHONPATH`` if set (``os.pathsep``-separated), else
``/usr/lib/python3/dist-packages``. A different minor version is refused with a clear error.
"""

from __future__ import annotations

import importlib
import os
import sys
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType

from auranav.errors import AuranavError

DEBIAN_DIST_PACKAGES = Path("/usr/lib/python3/dist-packages")
"""Where Debian installs its Python 3 packages."""
ROS_PYTHONPATH_ENV = "AURANAV_ROS_PYTHONPATH"
"""Environment variable that overrides where the ROS Python packages are looked for."""
DEBIAN_ROS_PACKAGES = (
    "ros-core python3-rospy python3-actionlib python3-rosbag python3-genpy python3-tf2-ros "
    "ros-geometry-msgs ros-nav-msgs ros-std-msgs ros-actionlib-msgs"
)
"""The Debian packages the bridge needs (``apt-get install -y`` these)."""
REQUIRED_MODULES = (
    "rospy",
    "actionlib",
    "rosbag",
    "genpy",
    "genmsg",
    "std_msgs.msg",
    "geometry_msgs.msg",
    "nav_msgs.msg",
    "actionlib_msgs.msg",
    "tf2_msgs.msg",
    "rosgraph_msgs.msg",
)
"""Modules the bridge imports from ROS."""


class RosUnavailable(AuranavError):
    """ROS 1's Python packages cannot be imported here (the message says what to install)."""


@dataclass(frozen=True)
class RosInstall:
    """Where the ROS Python packages were found.

    Parameters
    ----------
    paths : tuple of Path
        The directories appended to ``sys.path``.
    message_dirs : dict
        ROS package name -> directory of its ``.msg`` files (``/usr/share/<pkg>/msg``), the
        search path of message generation.
    """

    paths: tuple[Path, ...]
    message_dirs: dict[str, Path]


def ros_python_paths() -> tuple[Path, ...]:
    """Return the directories the ROS Python packages are looked for in.

    Returns
    -------
    tuple of Path
        ``$AURANAV_ROS_PYTHONPATH`` split at ``os.pathsep``, or Debian's dist-packages.
    """
    configured = os.environ.get(ROS_PYTHONPATH_ENV, "")
    if configured.strip():
        return tuple(Path(p) for p in configured.split(os.pathsep) if p.strip())
    return (DEBIAN_DIST_PACKAGES,)


def require_ros() -> RosInstall:
    """Make ROS 1's Python packages importable (idempotent) and check they are complete.

    Returns
    -------
    RosInstall
        The paths used and the message directories found.

    Raises
    ------
    RosUnavailable
        If a required module is missing (with the apt-get line that installs it) or the ROS
        packages were built for another Python minor version.
    """
    paths = ros_python_paths()
    for path in paths:
        rospy_dir = path / "rospy"
        if rospy_dir.is_dir():
            _check_same_minor(path)
        text = str(path)
        if path.is_dir() and text not in sys.path:
            sys.path.append(text)
    missing = []
    for name in REQUIRED_MODULES:
        try:
            importlib.import_module(name)
        except ImportError as error:
            missing.append(f"{name} ({error})")
    if missing:
        raise RosUnavailable(
            f"ROS 1 is not installed for this Python (looked in {', '.join(map(str, paths))}; "
            f"missing {'; '.join(missing)}); install it with: "
            f"sudo apt-get install -y {DEBIAN_ROS_PACKAGES}"
        )
    return RosInstall(paths, _message_dirs())


def _check_same_minor(path: Path) -> None:
    """Refuse compiled ROS helpers built for another CPython minor version than ours."""
    ours = f"cpython-{sys.version_info.major}{sys.version_info.minor}"
    builds = {p.name.split(".")[1] for p in path.glob("*.cpython-*.so") if p.name.count(".") >= 2}
    if builds and not any(b.startswith(ours) for b in builds):
        raise RosUnavailable(
            f"the ROS packages in {path} are built for {', '.join(sorted(builds))}, "
            f"this is {ours} ({sys.executable}): run auranav with a Python of that minor version"
        )


def _message_dirs() -> dict[str, Path]:
    """Return package -> ``.msg`` directory of every message package in ``/usr/share``."""
    found: dict[str, Path] = {}
    for msg_dir in Path("/usr/share").glob("*/msg"):
        if any(msg_dir.glob("*.msg")):
            found[msg_dir.parent.name] = msg_dir
    return found


def ros_available() -> str | None:
    """Return ``None`` when ROS 1 can be used here, else the reason (for skipping tests).

    Returns
    -------
    str or None
        Why not, or None.
    """
    try:
        require_ros()
    except RosUnavailable as error:
        return str(error)
    return None


def module(name: str) -> ModuleType:
    """Import and return a ROS module (after :func:`require_ros`).

    Parameters
    ----------
    name : str
        E.g. ``"rospy"`` or ``"geometry_msgs.msg"``.

    Returns
    -------
    module
        The imported module.
    """
    require_ros()
    return importlib.import_module(name)

"""auranav's own ROS message package ``auranav_msgs``: definitions shipped, Python generated.

The definitions (``.msg``, ``.srv``, ``.action``, written for auranav) ship as package data in
``auranav/ros/auranav_msgs`` with a ``package.xml``, so a ROS user can also build them in a
catkin workspace. :func:`load_message_package` generates their Python code with Debian's
``genpy`` at run time (each ``.action`` first expanded into its seven messages, as
actionlib's convention defines them: ``Action``, ``ActionGoal``, ``ActionResult``,
``ActionFeedback``, ``Goal``, ``Result``, ``Feedback``), into a cache directory named by the
hash of the definitions, and puts that directory on ``sys.path``. A rospy client in another
process imports the same code after ``PYTHONPATH=$(auranav ros msgs)``.
"""

from __future__ import annotations

import hashlib
import importlib
import os
import shutil
import sys
import tempfile
from pathlib import Path
from types import ModuleType

from auranav.errors import AuranavError
from auranav.ros.debian_ros import require_ros

PACKAGE = "auranav_msgs"
"""Name of the message package."""
DEFINITIONS = Path(__file__).parent / PACKAGE
"""The shipped definitions (``msg/``, ``srv/``, ``action/``, ``package.xml``)."""
CACHE_ENV = "AURANAV_ROS_MSG_CACHE"
"""Environment variable naming the cache directory of generated code."""


def _action_messages(name: str, text: str) -> dict[str, str]:
    """Return the seven message definitions of action ``name`` (``goal --- result --- fb``)."""
    parts = _split_sections(text)
    if len(parts) != 3:
        raise AuranavError(
            f"{DEFINITIONS / 'action' / (name + '.action')}: an action has 3 sections "
            f"(goal, result, feedback) separated by '---', got {len(parts)}"
        )
    goal, result, feedback = parts
    return {
        f"{name}Goal": goal,
        f"{name}Result": result,
        f"{name}Feedback": feedback,
        f"{name}ActionGoal": f"Header header\nactionlib_msgs/GoalID goal_id\n{name}Goal goal\n",
        f"{name}ActionResult": (
            f"Header header\nactionlib_msgs/GoalStatus status\n{name}Result result\n"
        ),
        f"{name}ActionFeedback": (
            f"Header header\nactionlib_msgs/GoalStatus status\n{name}Feedback feedback\n"
        ),
        f"{name}Action": (
            f"{name}ActionGoal action_goal\n{name}ActionResult action_result\n"
            f"{name}ActionFeedback action_feedback\n"
        ),
    }


def _split_sections(text: str) -> list[str]:
    sections = [""]
    for line in text.splitlines():
        if line.startswith("---"):
            sections.append("")
        else:
            sections[-1] += line + "\n"
    return sections


def _definitions() -> tuple[dict[str, str], dict[str, str]]:
    """Return (message name -> text, service name -> text), actions expanded."""
    messages = {p.stem: p.read_text() for p in sorted((DEFINITIONS / "msg").glob("*.msg"))}
    for path in sorted((DEFINITIONS / "action").glob("*.action")):
        messages.update(_action_messages(path.stem, path.read_text()))
    services = {p.stem: p.read_text() for p in sorted((DEFINITIONS / "srv").glob("*.srv"))}
    return messages, services


def _cache_root() -> Path:
    configured = os.environ.get(CACHE_ENV)
    if configured:
        return Path(configured)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "auranav" / "ros_msgs"


def generated_python_dir() -> Path:
    """Generate (once per definition hash) and return the directory holding ``auranav_msgs``.

    Returns
    -------
    Path
        A directory to put on ``sys.path`` / ``PYTHONPATH``.

    Raises
    ------
    RosUnavailable
        Without ROS's genpy.
    """
    install = require_ros()
    messages, services = _definitions()
    digest = hashlib.sha256()
    for kind, table in (("msg", messages), ("srv", services)):
        for name, text in sorted(table.items()):
            digest.update(f"{kind}/{name}\n{text}\n".encode())
    root = _cache_root()
    target = root / digest.hexdigest()[:16]
    if (target / PACKAGE / "msg" / "__init__.py").is_file():
        return target
    root.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix="gen-", dir=root))
    try:
        _generate(work, messages, services, install.message_dirs)
        try:
            work.rename(target)
        except OSError:  # another process was faster: use its copy
            if not (target / PACKAGE / "msg" / "__init__.py").is_file():
                raise
    finally:
        if work.exists():
            shutil.rmtree(work, ignore_errors=True)
    return target


def _generate(
    work: Path, messages: dict[str, str], services: dict[str, str], deps: dict[str, Path]
) -> None:
    import genpy.generate_initpy
    import genpy.generator

    sources = work / "definitions"
    msg_src, srv_src = sources / "msg", sources / "srv"
    msg_src.mkdir(parents=True)
    srv_src.mkdir(parents=True)
    for name, text in messages.items():
        (msg_src / f"{name}.msg").write_text(text)
    for name, text in services.items():
        (srv_src / f"{name}.srv").write_text(text)
    search_path = {pkg: [str(path)] for pkg, path in deps.items()}
    search_path[PACKAGE] = [str(msg_src)]
    package_dir = work / PACKAGE
    for generator, src, ext, out in (
        (genpy.generator.MsgGenerator(), msg_src, "msg", package_dir / "msg"),
        (genpy.generator.SrvGenerator(), srv_src, "srv", package_dir / "srv"),
    ):
        files = [str(p) for p in sorted(src.glob(f"*.{ext}"))]
        if generator.generate_messages(PACKAGE, files, str(out), search_path) != 0:
            raise AuranavError(f"genpy failed on the {ext} definitions of {DEFINITIONS}")
        genpy.generate_initpy.write_modules(str(out))
    (package_dir / "__init__.py").write_text("")
    shutil.rmtree(sources)


def load_message_package() -> tuple[ModuleType, ModuleType]:
    """Return the ``auranav_msgs.msg`` and ``auranav_msgs.srv`` modules (generating them).

    Returns
    -------
    tuple of module
        ``(msg, srv)``.
    """
    directory = str(generated_python_dir())
    if directory not in sys.path:
        sys.path.insert(0, directory)
    return importlib.import_module(f"{PACKAGE}.msg"), importlib.import_module(f"{PACKAGE}.srv")

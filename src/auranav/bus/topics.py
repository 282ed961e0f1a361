"""Topic names: one function per name, so nobody retypes a string (DESIGN.md section 5).

Per robot ``R`` (the AMiRo convention plus the thesis's schema topics):

==============================  ===============================  ===================
function                        name                             message
==============================  ===============================  ===================
``cmd_vel(R)``                  ``/R/cmd_vel``                   DriveCommand
``odom(R)``                     ``/R/odom``                      Odometry
``pose(R)``                     ``/R/pose``                      PoseFix
``proximity_ring(R)``           ``/R/proximity_ring/values``     RingValues
``proximity_floor(R)``          ``/R/proximity_floor/values``    FloorValues
``rfid_tag_list(R)``            ``/R/rfid_tag_list``             RfidReading
``interconnection(R)``          ``/R/interconnection``           MotorAction
``feedback(R)``                 ``/R/feedback``                  Feedback
``call(R, schema)``             ``/R/call_<schema>``             an action
==============================  ===============================  ===================

A name is ``/`` followed by segments separated by ``/``; a segment starts with a letter or ``_``
and holds letters, digits and ``_``. :func:`key_expr` turns a name into a zenoh key expression
(no leading slash). Services and actions live under their own name; the topics they use are
spelled by the ``service_*`` and ``action_*`` functions here (the wire layout, in one place).
"""

from __future__ import annotations

import enum
import re

from auranav.bus.errors import TopicNameError

_SEGMENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def validate_segment(segment: str, *, what: str = "name segment") -> str:
    """Return ``segment`` if it is a valid single name segment (a robot, node or schema name).

    Parameters
    ----------
    segment : str
        The candidate, e.g. ``"amiro1"``.
    what : str
        What the segment is, for the error message.

    Returns
    -------
    str
        ``segment`` unchanged.

    Raises
    ------
    TopicNameError
        If it is empty or holds other characters than letters, digits and ``_`` (or starts
        with a digit).
    """
    if not isinstance(segment, str) or _SEGMENT.fullmatch(segment) is None:
        raise TopicNameError(
            str(segment),
            f"a {what} must start with a letter or '_' and hold only letters, digits and '_'",
        )
    return segment


def validate_topic(name: str) -> str:
    """Return ``name`` if it is a valid topic, service or action name.

    Parameters
    ----------
    name : str
        The candidate, e.g. ``"/amiro1/cmd_vel"``.

    Returns
    -------
    str
        ``name`` unchanged.

    Raises
    ------
    TopicNameError
        If it does not start with ``/`` or a segment is invalid.
    """
    if not isinstance(name, str) or not name.startswith("/"):
        raise TopicNameError(str(name), "a topic name starts with '/'")
    for segment in name[1:].split("/"):
        if _SEGMENT.fullmatch(segment) is None:
            raise TopicNameError(
                name,
                f"segment {segment!r} must start with a letter or '_' "
                "and hold only letters, digits and '_'",
            )
    return name


def join(*segments: str) -> str:
    """Return the topic name ``/seg1/seg2/...``, each segment validated.

    Parameters
    ----------
    *segments : str
        The segments, without slashes.

    Returns
    -------
    str
        The name.
    """
    if not segments:
        raise TopicNameError("", "a topic name needs at least one segment")
    return "/" + "/".join(validate_segment(s) for s in segments)


def key_expr(name: str) -> str:
    """Return the zenoh key expression of a topic name (the name without its leading slash).

    Parameters
    ----------
    name : str
        A valid topic name.

    Returns
    -------
    str
        E.g. ``"amiro1/cmd_vel"``.
    """
    return validate_topic(name)[1:]


# --- the robot topics of DESIGN.md section 5 --------------------------------------------------


def cmd_vel(robot: str) -> str:
    """Return ``/R/cmd_vel`` (DriveCommand: v, omega), the robot's drive command.

    Parameters
    ----------
    robot : str
        Robot name, e.g. ``"amiro1"``.

    Returns
    -------
    str
        The topic name.
    """
    return join(robot, "cmd_vel")


def odom(robot: str) -> str:
    """Return ``/R/odom`` (Odometry), the wheel odometry.

    Parameters
    ----------
    robot : str
        Robot name.

    Returns
    -------
    str
        The topic name.
    """
    return join(robot, "odom")


def pose(robot: str) -> str:
    """Return ``/R/pose`` (PoseFix), the tracking fix in the map frame.

    Parameters
    ----------
    robot : str
        Robot name.

    Returns
    -------
    str
        The topic name.
    """
    return join(robot, "pose")


def proximity_ring(robot: str) -> str:
    """Return ``/R/proximity_ring/values`` (RingValues), the 8 ring sensors.

    Parameters
    ----------
    robot : str
        Robot name.

    Returns
    -------
    str
        The topic name.
    """
    return join(robot, "proximity_ring", "values")


def proximity_floor(robot: str) -> str:
    """Return ``/R/proximity_floor/values`` (FloorValues), the 4 floor sensors.

    Parameters
    ----------
    robot : str
        Robot name.

    Returns
    -------
    str
        The topic name.
    """
    return join(robot, "proximity_floor", "values")


def rfid_tag_list(robot: str) -> str:
    """Return ``/R/rfid_tag_list`` (RfidReading), the tags in reading range.

    Parameters
    ----------
    robot : str
        Robot name.

    Returns
    -------
    str
        The topic name.
    """
    return join(robot, "rfid_tag_list")


def interconnection(robot: str) -> str:
    """Return ``/R/interconnection`` (MotorAction), every motor schema's output.

    Parameters
    ----------
    robot : str
        Robot name.

    Returns
    -------
    str
        The topic name.
    """
    return join(robot, "interconnection")


def feedback(robot: str) -> str:
    """Return ``/R/feedback`` (Feedback), the gains schemas set on each other.

    Parameters
    ----------
    robot : str
        Robot name.

    Returns
    -------
    str
        The topic name.
    """
    return join(robot, "feedback")


def call(robot: str, schema: str | enum.Enum) -> str:
    """Return ``/R/call_<schema>``, the action that starts and stops a motor schema.

    Parameters
    ----------
    robot : str
        Robot name.
    schema : str or Enum
        The schema id; an enum member contributes its (string) value.

    Returns
    -------
    str
        The action name, e.g. ``/amiro1/call_stay_on_path``.
    """
    schema_id = schema.value if isinstance(schema, enum.Enum) else schema
    if not isinstance(schema_id, str):
        raise TopicNameError(repr(schema), "a schema id must be a string (or a str-valued enum)")
    validate_segment(schema_id, what="schema id")
    return join(robot, f"call_{schema_id}")


# --- the wire layout of services and actions --------------------------------------------------


def service_request(service: str) -> str:
    """Return the topic a service's requests go to, ``<service>/request``.

    Parameters
    ----------
    service : str
        The service name.

    Returns
    -------
    str
        The topic name.
    """
    return validate_topic(service) + "/request"


def service_reply(service: str, node: str, client: int) -> str:
    """Return the reply topic of one client of a service, ``<service>/reply/<node>_c<client>``.

    Parameters
    ----------
    service : str
        The service name.
    node : str
        The calling bus's node name.
    client : int
        The client's number within that node.

    Returns
    -------
    str
        The topic name.
    """
    return validate_topic(service) + f"/reply/{validate_segment(node, what='node name')}_c{client}"


def action_goal(action: str) -> str:
    """Return ``<action>/goal`` (ActionGoal).

    Parameters
    ----------
    action : str
        The action name.

    Returns
    -------
    str
        The topic name.
    """
    return validate_topic(action) + "/goal"


def action_cancel(action: str) -> str:
    """Return ``<action>/cancel`` (ActionCancel).

    Parameters
    ----------
    action : str
        The action name.

    Returns
    -------
    str
        The topic name.
    """
    return validate_topic(action) + "/cancel"


def action_status(action: str) -> str:
    """Return ``<action>/status`` (ActionStatus).

    Parameters
    ----------
    action : str
        The action name.

    Returns
    -------
    str
        The topic name.
    """
    return validate_topic(action) + "/status"


def action_feedback(action: str) -> str:
    """Return ``<action>/feedback`` (ActionFeedback).

    Parameters
    ----------
    action : str
        The action name.

    Returns
    -------
    str
        The topic name.
    """
    return validate_topic(action) + "/feedback"


def action_result(action: str) -> str:
    """Return ``<action>/result`` (ActionResult).

    Parameters
    ----------
    action : str
        The action name.

    Returns
    -------
    str
        The topic name.
    """
    return validate_topic(action) + "/result"

"""The mission planner's services in ROS: ``/mission/submit``, ``/mission/status`` and ``cancel``.

A rospy service handler runs in a thread of rospy's; it hands the bus call to the bus's
thread (:class:`~auranav.ros.inbox.Inbox`) and waits for the reply (at most
:data:`REPLY_TIMEOUT_S` of real time). A planner error reaches the ROS caller as a failed
service call with the planner's text.
"""

from __future__ import annotations

import threading
from typing import Any

from auranav.bus.bus import Bus
from auranav.bus.future import Future
from auranav.planning.messages import (
    MISSION_CANCEL,
    MISSION_STATUS,
    MISSION_SUBMIT,
    CancelOrder,
    OrderQuery,
    OrderReport,
    SubmitOrder,
)
from auranav.ros.inbox import Inbox
from auranav.ros.mapping import RosMapping

REPLY_TIMEOUT_S = 10.0
"""Real seconds a ROS caller waits for the planner's reply."""
BUS_TIMEOUT_S = 5.0
"""Bus seconds the bridge waits for the planner's reply."""


class MissionServices:
    """Serve the mission planner's submit, status and cancel as ROS services.

    Parameters
    ----------
    bus : Bus
        The bus (used in its own thread only).
    inbox : Inbox
        Where rospy's threads leave their work.
    mapping : RosMapping
        Message conversion.
    rospy : module
        ROS's ``rospy``.
    """

    def __init__(self, bus: Bus, inbox: Inbox, mapping: RosMapping, rospy: Any) -> None:
        self.inbox = inbox
        self.mapping = mapping
        self.rospy = rospy
        srvs = mapping.ros.auranav_srvs
        self._submit = bus.service_client(MISSION_SUBMIT, SubmitOrder, OrderReport)
        self._status = bus.service_client(MISSION_STATUS, OrderQuery, OrderReport)
        self._cancel = bus.service_client(MISSION_CANCEL, CancelOrder, OrderReport)
        self.services = [
            rospy.Service(MISSION_SUBMIT, srvs.SubmitOrder, self._on_submit),
            rospy.Service(MISSION_STATUS, srvs.OrderStatus, self._on_status),
            rospy.Service(MISSION_CANCEL, srvs.CancelOrder, self._on_cancel),
        ]

    def _on_submit(self, request: Any) -> Any:
        message = SubmitOrder(str(request.robot), str(request.station), float(request.time_limit_s))
        report = self._call(lambda: self._submit.call(message, timeout_s=BUS_TIMEOUT_S))
        return self.mapping.ros.auranav_srvs.SubmitOrderResponse(
            report=self.mapping.order_report(report)
        )

    def _on_status(self, request: Any) -> Any:
        query = OrderQuery(int(request.order_id))
        report = self._call(lambda: self._status.call(query, timeout_s=BUS_TIMEOUT_S))
        return self.mapping.ros.auranav_srvs.OrderStatusResponse(
            report=self.mapping.order_report(report)
        )

    def _on_cancel(self, request: Any) -> Any:
        message = CancelOrder(int(request.order_id), str(request.reason))
        report = self._call(lambda: self._cancel.call(message, timeout_s=BUS_TIMEOUT_S))
        return self.mapping.ros.auranav_srvs.CancelOrderResponse(
            report=self.mapping.order_report(report)
        )

    def _call(self, send: Any) -> OrderReport:
        """Make a bus call in the bus's thread and wait here (a rospy thread) for its reply."""
        done = threading.Event()
        box: list[Future[OrderReport]] = []

        def start() -> None:
            future: Future[OrderReport] = send()
            box.append(future)
            future.add_done_callback(lambda _: done.set())

        self.inbox.put(start)
        if not done.wait(REPLY_TIMEOUT_S):
            raise self.rospy.ServiceException(
                f"the mission planner did not answer within {REPLY_TIMEOUT_S:g} s"
            )
        future = box[0]
        error = future.exception()
        if error is not None:
            raise self.rospy.ServiceException(str(error))
        return future.result()

    def close(self) -> None:
        """Stop serving."""
        for service in self.services:
            service.shutdown("bridge stopping")

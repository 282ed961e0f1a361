"""A plain rospy client: submit an order, cancel it once it runs, follow it to its end.

Usage: order_cancel.py ROBOT STATION TIMEOUT_S. Prints one JSON object: the cancel service's
reply, the reply to a second cancel, the final status, and the error text of a cancel of an
order id that does not exist.
"""

import json
import sys
import time

import rospy
from auranav_msgs.srv import CancelOrder, OrderStatus, SubmitOrder

robot, station, timeout_s = sys.argv[1], sys.argv[2], float(sys.argv[3])
rospy.init_node("order_cancel", anonymous=True)
rospy.wait_for_service("/mission/cancel", timeout_s)
submit = rospy.ServiceProxy("/mission/submit", SubmitOrder)
status = rospy.ServiceProxy("/mission/status", OrderStatus)
cancel = rospy.ServiceProxy("/mission/cancel", CancelOrder)
report = submit(robot=robot, station=station, time_limit_s=0.0).report
deadline = time.monotonic() + timeout_s
while report.status == "queued" and time.monotonic() < deadline:
    time.sleep(0.25)
    report = status(order_id=report.order_id).report
running = report.status
cancelled = cancel(order_id=report.order_id, reason="test").report
again = cancel(order_id=report.order_id, reason="").report
final = status(order_id=report.order_id).report
try:
    cancel(order_id=9999, reason="")
    unknown = ""
except rospy.ServiceException as error:
    unknown = str(error)
print(
    json.dumps(
        {
            "before": running,
            "cancelled": cancelled.status,
            "reason": cancelled.reason,
            "again": again.status,
            "final": final.status,
            "unknown": unknown,
        }
    ),
    flush=True,
)

"""A plain rospy client: wait until an order has ended; print its report as one JSON object.

Usage: order_status.py ORDER_ID TIMEOUT_S.
"""

import json
import sys
import time

import rospy
from auranav_msgs.srv import OrderStatus

order_id, timeout_s = int(sys.argv[1]), float(sys.argv[2])
rospy.init_node("order_status", anonymous=True)
rospy.wait_for_service("/mission/status", timeout_s)
status = rospy.ServiceProxy("/mission/status", OrderStatus)
deadline = time.monotonic() + timeout_s
report = status(order_id=order_id).report
while report.status in ("queued", "running") and time.monotonic() < deadline:
    time.sleep(0.25)
    report = status(order_id=order_id).report
print(json.dumps({"order_id": report.order_id, "status": report.status, "reason": report.reason}))

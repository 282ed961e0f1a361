"""A plain rospy client of the mission planner: submit an order, follow it to its end.

Usage: order_client.py ROBOT STATION TIMEOUT_S [--until-running]. Prints one JSON object
with the final (or, with --until-running, the first running) report.
"""

import json
import sys
import time

import rospy
from auranav_msgs.srv import OrderStatus, SubmitOrder

robot, station, timeout_s = sys.argv[1], sys.argv[2], float(sys.argv[3])
until_running = "--until-running" in sys.argv[4:]
rospy.init_node("order_client", anonymous=True)
rospy.wait_for_service("/mission/submit", timeout_s)
submit = rospy.ServiceProxy("/mission/submit", SubmitOrder)
status = rospy.ServiceProxy("/mission/status", OrderStatus)
report = submit(robot=robot, station=station, time_limit_s=0.0).report
deadline = time.monotonic() + timeout_s
while report.status in ("queued", "running") and time.monotonic() < deadline:
    if until_running and report.status == "running":
        break
    time.sleep(0.25)
    report = status(order_id=report.order_id).report
print(
    json.dumps(
        {
            "order_id": report.order_id,
            "status": report.status,
            "reason": report.reason,
            "target_tag": report.target_tag,
            "started_s": report.started_s,
            "ended_s": report.ended_s,
        }
    ),
    flush=True,
)

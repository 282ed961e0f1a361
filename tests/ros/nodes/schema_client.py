"""A plain rospy actionlib client: drive a robot along one leg with its motor schemas.

Usage: schema_client.py ROBOT INITIAL_TAG TARGET_TAG TIMEOUT_S. Starts move_robot (no goal) and
stay_on_path, then runs move_to_target to its result with a SimpleActionClient and prints one
JSON object: the final state and the result's fields.
"""

import json
import sys
import time

import actionlib
import rospy
from actionlib_msgs.msg import GoalStatus
from auranav_msgs.msg import LegSchemaAction, LegSchemaGoal, SchemaAction, SchemaGoal

robot, initial, target, timeout_s = (
    sys.argv[1],
    int(sys.argv[2]),
    int(sys.argv[3]),
    float(sys.argv[4]),
)
rospy.init_node("schema_client", anonymous=True)


def client(schema, spec):
    c = actionlib.SimpleActionClient(f"/{robot}/call_{schema}", spec)
    if not c.wait_for_server(rospy.Duration(timeout_s)):
        print(json.dumps({"error": f"no server /{robot}/call_{schema}"}), flush=True)
        sys.exit(1)
    return c


move_robot = client("move_robot", SchemaAction)
stay = client("stay_on_path", LegSchemaAction)
move = client("move_to_target", LegSchemaAction)
move_robot.send_goal(SchemaGoal())
leg = LegSchemaGoal(initial_tag=initial, target_tag=target, last_tag=-1)
stay.send_goal(leg)
feedback = []
move.send_goal(leg, feedback_cb=lambda f: feedback.append(f.text))
deadline = time.monotonic() + timeout_s  # real seconds: the fleet runs on its own clock
while move.get_state() in (GoalStatus.PENDING, GoalStatus.ACTIVE) and time.monotonic() < deadline:
    time.sleep(0.05)
state = move.get_state()
result = move.get_result()
stay.cancel_goal()
move_robot.cancel_goal()
time.sleep(0.5)
print(
    json.dumps(
        {
            "state": GoalStatus.to_string(state) if hasattr(GoalStatus, "to_string") else state,
            "state_code": state,
            "text": move.get_goal_status_text(),
            "success": result.success if result else None,
            "event": result.event if result else None,
            "tag_id": result.tag_id if result else None,
            "next_leg_key": result.next_leg_key if result else None,
            "feedback": feedback[-3:],
            "move_robot_state": move_robot.get_state(),
        }
    ),
    flush=True,
)

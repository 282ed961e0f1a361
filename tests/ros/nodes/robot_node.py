"""A rospy node that plays a robot living in ROS (for mode robot): auranav's AMiRo model, no bus.

Usage: robot_node.py SCENARIO ROBOT [--no-rfid] [--pose-tf]. Integrates the Twist on
/ROBOT/cmd_vel with the simulator's drive model (its 0.3 s command watchdog included) on the
wall clock, and publishes what a real AMiRo and a tracking system would: /ROBOT/odom
(nav_msgs/Odometry, header stamped with ROS time), /ROBOT/pose (PoseStamped in map),
/ROBOT/proximity_ring/values and /ROBOT/proximity_floor/values (UInt16MultiArray),
/ROBOT/rfid_tag_list (UInt32MultiArray; not with --no-rfid); with --pose-tf the map pose goes
to /tf as map -> ROBOT/base_link instead of /ROBOT/pose. Prints ``READY robot_node``, and
``ZERO_TWIST <s>`` for each zero Twist that follows a moving one (s: seconds since the previous
Twist), ``TAG <id>`` on a tag read.
Runs under auranav's interpreter (it needs the sensor models) with Debian's rospy.
"""

import math
import sys
import threading
import time

from auranav.ros.debian_ros import require_ros

require_ros()

import rospy  # noqa: E402
from geometry_msgs.msg import (  # noqa: E402
    Point,
    Pose,
    PoseStamped,
    PoseWithCovariance,
    Quaternion,
    Transform,
    TransformStamped,
    Twist,
    TwistWithCovariance,
    Vector3,
)
from nav_msgs.msg import Odometry  # noqa: E402
from std_msgs.msg import Header, UInt16MultiArray, UInt32MultiArray  # noqa: E402
from tf2_msgs.msg import TFMessage  # noqa: E402

from auranav.scenario.spec import load_scenario  # noqa: E402
from auranav.sim.simulator import AmiroSim  # noqa: E402

scenario_name, robot = sys.argv[1], sys.argv[2]
rfid = "--no-rfid" not in sys.argv[3:]
pose_tf = "--pose-tf" in sys.argv[3:]  # the map pose as the tf map -> ROBOT/base_link
scenario = load_scenario(scenario_name)
spec = next(r for r in scenario.robots if r.name == robot)
world = scenario.world
sim = AmiroSim(
    world, [spec], tags=world.tags, obstacles=scenario.sim.obstacles, config=scenario.sim.config
)
rates = sim.config.rates
rospy.init_node(f"{robot}_driver")
lock = threading.Lock()
pending = {}
last_twist = {"t": None, "moving": False}


def on_twist(twist):
    now = time.monotonic()
    v, w = float(twist.linear.x), float(twist.angular.z)
    with lock:
        pending[robot] = (v, w)
        if v == 0.0 and w == 0.0 and last_twist["moving"]:
            since = now - last_twist["t"] if last_twist["t"] is not None else -1.0
            print(f"ZERO_TWIST {since:.3f}", flush=True)
        last_twist["t"], last_twist["moving"] = now, (v != 0.0 or w != 0.0)


rospy.Subscriber(f"/{robot}/cmd_vel", Twist, on_twist, queue_size=10)
odom_pub = rospy.Publisher(f"/{robot}/odom", Odometry, queue_size=10)
pose_pub = rospy.Publisher(f"/{robot}/pose", PoseStamped, queue_size=10)
ring_pub = rospy.Publisher(f"/{robot}/proximity_ring/values", UInt16MultiArray, queue_size=10)
floor_pub = rospy.Publisher(f"/{robot}/proximity_floor/values", UInt16MultiArray, queue_size=10)
tf_pub = rospy.Publisher("/tf", TFMessage, queue_size=100)
rfid_pub = rospy.Publisher(f"/{robot}/rfid_tag_list", UInt32MultiArray, queue_size=10)


def pose_msg(x, y, th):
    return Pose(
        position=Point(x, y, 0.0),
        orientation=Quaternion(0.0, 0.0, math.sin(th / 2), math.cos(th / 2)),
    )


def every(hz):
    return max(1, round(1.0 / (hz * rates.step_s)))


odom_every, floor_every = every(rates.odom_hz), every(rates.floor_publish_hz)
obs, info = sim.reset(seed=scenario.seed)
time.sleep(1.0)  # let subscribers connect
print("READY robot_node", flush=True)
start = time.monotonic()
seen_tags = set()
while not rospy.is_shutdown():
    due = int((time.monotonic() - start) / rates.step_s)
    if sim.steps >= due:
        time.sleep(rates.step_s / 4)
        continue
    for _ in range(min(50, due - sim.steps)):
        with lock:
            commands = dict(pending)
            pending.clear()
        obs, _, _, _, info = sim.step(commands)
        updated = info["updated"]
        now = rospy.Time.now()
        index = sim.steps
        if index % floor_every == 0:
            floor_pub.publish(UInt16MultiArray(data=[int(v) for v in obs["floor"][0]]))
        if "ring" in updated:
            ring_pub.publish(UInt16MultiArray(data=[int(v) for v in obs["ring"][0]]))
        if rfid and "rfid" in updated:
            tags = [int(t) for t in obs["rfid"][0]]
            rfid_pub.publish(UInt32MultiArray(data=tags))
            for tag in tags:
                if tag not in seen_tags:
                    print(f"TAG {tag}", flush=True)
            seen_tags = set(tags)
        if index % odom_every == 0:
            (x, y, th), (v, w) = obs["odom"][0].tolist(), obs["odom_twist"][0].tolist()
            odom_pub.publish(
                Odometry(
                    header=Header(stamp=now, frame_id=f"{robot}/odom"),
                    child_frame_id=f"{robot}/base_link",
                    pose=PoseWithCovariance(pose=pose_msg(x, y, th)),
                    twist=TwistWithCovariance(
                        twist=Twist(linear=Vector3(v, 0, 0), angular=Vector3(0, 0, w))
                    ),
                )
            )
        if "pose" in updated:
            x, y, th = obs["pose"][0].tolist()
            header = Header(stamp=now, frame_id="map")
            if pose_tf:
                pose = pose_msg(x, y, th)
                transform = Transform(translation=Vector3(x, y, 0.0), rotation=pose.orientation)
                tf_pub.publish(
                    TFMessage(
                        transforms=[
                            TransformStamped(
                                header=header,
                                child_frame_id=f"{robot}/base_link",
                                transform=transform,
                            )
                        ]
                    )
                )
            else:
                pose_pub.publish(PoseStamped(header=header, pose=pose_msg(x, y, th)))

"""A plain rospy node (Debian's /usr/bin/python3): count a robot's topics over a window of ROS time.

Usage: topic_probe.py ROBOT WARMUP_S WINDOW_S. With /use_sim_time set, ROS time is the fleet's
/clock, so the rates printed (one JSON object on stdout) are rates against the simulated clock.
A message with a header stamp (odometry, pose, tf) counts by its stamp, one without (the arrays)
by the ROS time of its arrival: a stamped rate does not depend on how late the bridge or this
node was scheduled, an unstamped one only at the window's two ends.
"""

import json
import sys
import threading

import rospy
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from std_msgs.msg import UInt16MultiArray, UInt32MultiArray
from tf2_msgs.msg import TFMessage

robot, warmup_s, window_s = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
rospy.init_node("topic_probe", anonymous=True)
topics = {
    f"/{robot}/odom": Odometry,
    f"/{robot}/pose": PoseStamped,
    f"/{robot}/proximity_ring/values": UInt16MultiArray,
    f"/{robot}/proximity_floor/values": UInt16MultiArray,
    f"/{robot}/rfid_tag_list": UInt32MultiArray,
    "/tf": TFMessage,
}
lock = threading.Lock()
counts = {name: 0 for name in topics}
last = {}
window = {"start": None, "end": None}


def stamp_of(message):
    """The message's header stamp in ROS seconds, or None (no header)."""
    header = getattr(message, "header", None)
    if header is None and getattr(message, "transforms", None):
        header = message.transforms[0].header
    return header.stamp.to_sec() if header is not None else None


def callback(name):
    def on_message(message):
        now = stamp_of(message)
        if now is None:
            now = rospy.get_time()
        with lock:
            if window["start"] is not None and window["start"] <= now < window["end"]:
                counts[name] += 1
            last[name] = message

    return on_message


for name, kind in topics.items():
    rospy.Subscriber(name, kind, callback(name), queue_size=1000)
while not rospy.is_shutdown() and rospy.get_time() <= 0:
    rospy.sleep(0.01)
start = rospy.get_time() + warmup_s
with lock:
    window["start"], window["end"] = start, start + window_s
while not rospy.is_shutdown() and rospy.get_time() < start + window_s + 2.0:  # late ones too
    rospy.sleep(0.05)
odom = last.get(f"/{robot}/odom")
pose = last.get(f"/{robot}/pose")
ring = last.get(f"/{robot}/proximity_ring/values")
floor = last.get(f"/{robot}/proximity_floor/values")
tf = last.get("/tf")
print(
    json.dumps(
        {
            "rates_hz": {name: counts[name] / window_s for name in topics},
            "odom_frames": [odom.header.frame_id, odom.child_frame_id] if odom else None,
            "pose_frame": pose.header.frame_id if pose else None,
            "ring_len": len(ring.data) if ring else None,
            "floor_len": len(floor.data) if floor else None,
            "tf_frames": (
                [tf.transforms[0].header.frame_id, tf.transforms[0].child_frame_id] if tf else None
            ),
        }
    ),
    flush=True,
)

"""ROS bridge benchmark: sensor message -> drive command through the bridge, beside zenoh.

A plain rospy node (Debian's Python, a process of its own) plays the robot: it publishes one
``/amiro1/proximity_ring/values`` (std_msgs/UInt16MultiArray) at a time and waits for the
``/amiro1/cmd_vel`` Twist that answers it. This process runs the mode-robot bridge
(:class:`~auranav.ros.robot_bridge.RobotBridge`, its inbox and watchdog on the executor) and an
echo controller on the bus (RingValues -> DriveCommand at once, as ``bench_transport.py``'s), so
each round trip crosses TCPROS twice, the rospy threads, the inbox and the bus. Beside it, in the
same run, ``bench_transport.py``'s zenoh round trip between two processes (codec and loopback TCP
twice). The third row is the bridge as ``--attach`` runs it: its bus a zenoh transport and the
echo controller a process of its own (``bench_transport``'s), so the round trip crosses TCPROS
twice and zenoh twice. A roscore of the benchmark's own runs on a free loopback port.

Targets (a loaded 2-core machine): ROS median <= 10 ms, p99 <= 50 ms.

Run: ``.venv/bin/python bench/bench_ros_latency.py`` (``--count 2000`` for steadier figures).
"""

from __future__ import annotations

import argparse
import json
import os
import socket
import statistics
import sys
import tempfile
import textwrap
import threading
from pathlib import Path
from typing import Any

from auranav.bus import Bus, Codec, DriveCommand, Executor, RingValues, WallClock
from auranav.bus.zenoh_config import ZenohSettings, free_loopback_endpoint
from auranav.bus.zenoh_transport import ZenohTransport
from auranav.ros.bridge_process import init_ros_node
from auranav.ros.debian_ros import ros_available
from auranav.ros.mapping import RosMapping, TimeMap
from auranav.ros.message_package import generated_python_dir
from auranav.ros.robot_bridge import RobotBridge
from auranav.ros.ros_modules import load_ros_modules
from auranav.runtime.processes import ManagedProcess
from auranav.runtime.registry import runtime_registry
from bench_transport import CONTROLLER, _p, _zenoh
from targets import Targets

MEDIAN_TARGET_S = 0.010
P99_TARGET_S = 0.050
ROBOT = "amiro1"

ECHO_ROBOT = textwrap.dedent(
    """
    import json, sys, threading, time
    import rospy
    from geometry_msgs.msg import Twist
    from std_msgs.msg import UInt16MultiArray
    count = int(sys.argv[1])
    rospy.init_node("bench_robot")
    answered = threading.Condition()
    seen = set()  # the ring values answered since the last publish (zero Twists of the
    # watchdog may come in between: an answer is never overwritten)
    def on_twist(t):
        with answered:
            seen.add(round(t.linear.x * 1e6))
            answered.notify_all()
    rospy.Subscriber("/amiro1/cmd_vel", Twist, on_twist, queue_size=10)
    ring = rospy.Publisher("/amiro1/proximity_ring/values", UInt16MultiArray, queue_size=10)
    while ring.get_num_connections() == 0:
        time.sleep(0.05)
    time.sleep(1.0)
    latencies = []
    for k in range(count + 50):
        value = 1000 + k % 60000
        with answered:
            seen.clear()
        start = time.perf_counter()
        ring.publish(UInt16MultiArray(data=[0, 0, 0, value, 0, 0, 0, 0]))
        with answered:
            if not answered.wait_for(lambda: value in seen, 5.0):
                print(json.dumps({"error": f"no answer to ring message {k}"}), flush=True)
                sys.exit(1)
        if k >= 50:
            latencies.append(time.perf_counter() - start)
    print(json.dumps({"latencies": latencies}), flush=True)
    """
)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _ros_round_trips(count: int, home: Path) -> dict[str, list[float]]:
    """Round trips through the bridge, echo in-process and echo over zenoh (one roscore)."""
    port = _free_port()
    env = {
        "ROS_MASTER_URI": f"http://127.0.0.1:{port}",
        "ROS_IP": "127.0.0.1",
        "ROS_HOME": str(home),
    }
    os.environ.update(env)
    core = ManagedProcess("roscore", ["roscore", "-p", str(port)], env=env).start()
    try:
        core.wait_for_line("started core service", 120)
        ros = load_ros_modules()
        rospy, _ = init_ros_node(use_sim_time=False)
        mapping = RosMapping(ros, TimeMap())
        robot_env = {**env, "PYTHONPATH": str(generated_python_dir())}
        found = {
            "in-process": _in_process_bridge(count, rospy, mapping, robot_env),
            "attached": _attached_bridge(count, rospy, mapping, robot_env),
        }
        rospy.signal_shutdown("benchmark done")
        return found
    finally:
        core.stop()


def _in_process_bridge(count: int, rospy: Any, mapping: RosMapping, env: dict) -> list[float]:
    """Measure the bridge with the echo controller on its own in-process bus (``ros bridge``)."""
    bus = Bus(clock=WallClock(start_ns=0), node="bench_bridge")
    cmd = bus.publisher(f"/{ROBOT}/cmd_vel", DriveCommand)
    bus.subscribe(
        f"/{ROBOT}/proximity_ring/values",
        RingValues,
        lambda m: cmd.publish(DriveCommand(m.ticks[3] * 1e-6, 0.0, m.stamp_s)),
    )
    return _through_bridge(count, bus, rospy, mapping, env)


def _attached_bridge(count: int, rospy: Any, mapping: RosMapping, env: dict) -> list[float]:
    """Measure the bridge on zenoh, the echo controller a process of its own (``--attach``).

    The bridge's transport is the zenoh hub (as in ``bench_transport``'s zenoh row), so each
    round trip also crosses zenoh twice: codec, loopback TCP, the controller process.
    """
    hub = free_loopback_endpoint()
    transport = ZenohTransport.open(
        ZenohSettings(hub=hub, role="hub"), Codec(runtime_registry()), sender="ros_bridge"
    )
    controller = ManagedProcess("controller", [sys.executable, "-c", CONTROLLER, hub])
    try:
        bus = Bus(transport, WallClock(start_ns=0), node="ros_bridge")
        transport.add_type_source(bus.topic_type)
        controller.start()
        return _through_bridge(
            count,
            bus,
            rospy,
            mapping,
            env,
            before=lambda: _controller_ready(controller, transport),
        )
    finally:
        controller.kill()
        transport.close()


def _controller_ready(controller: ManagedProcess, transport: ZenohTransport) -> None:
    controller.wait_for_line("READY", 60)
    transport.wait_for_subscribers(f"/{ROBOT}/proximity_ring/values", 10.0)


def _through_bridge(
    count: int,
    bus: Bus,
    rospy: Any,
    mapping: RosMapping,
    env: dict,
    *,
    before: Any = None,
) -> list[float]:
    """Run the mode-robot bridge on ``bus`` against the echo robot; return its latencies."""
    executor = Executor(bus)
    bridge = RobotBridge(bus, [ROBOT], mapping, rospy, mission=False)
    bridge.add_to(executor)
    if before is not None:
        before()
    stop = threading.Event()
    spinner = threading.Thread(
        target=lambda: executor.run_until_done(stop.is_set, timeout_s=3600), daemon=True
    )
    spinner.start()
    robot = ManagedProcess(
        "robot", ["/usr/bin/python3", "-c", ECHO_ROBOT, str(count)], env=env
    ).start()
    try:
        line = robot.wait_for_line(r"^\{", 600)
    finally:
        robot.stop()
        stop.set()
        executor.stop()
        spinner.join(10)
        bridge.close()
    report = json.loads(line)
    if "error" in report:
        raise RuntimeError(report["error"])
    latencies: list[float] = report["latencies"]
    return latencies


def main() -> int:
    """Measure both round trips and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=500, help="round trips of each")
    args = parser.parse_args()
    reason = ros_available()
    if reason is not None:
        print(f"bench_ros_latency: ROS 1 unavailable: {reason}", file=sys.stderr)
        return 1
    lat_z, _, _, _ = _zenoh(args.count, 1000)
    with tempfile.TemporaryDirectory(prefix="bench_ros_") as home:
        found = _ros_round_trips(args.count, Path(home))
    lat_r, lat_a = found["in-process"], found["attached"]
    print(f"sensor -> drive command round trip, {args.count} each")
    print(f"{'path':<56} {'median ms':>10} {'p99 ms':>8}")
    rows = [
        ("zenoh, 2 processes (bench_transport)", lat_z),
        ("ROS 1 bridge: rospy node <-> bridge <-> bus", lat_r),
        ("ROS 1 bridge attached: rospy <-> bridge <-> zenoh <-> node", lat_a),
    ]
    for name, lat in rows:
        print(f"{name:<56} {statistics.median(lat) * 1e3:>10.2f} {_p(lat, 0.99) * 1e3:>8.2f}")
    for name, lat in (("ROS", lat_r), ("attached", lat_a)):
        print(
            f"ratio {name} / zenoh: median "
            f"{statistics.median(lat) / statistics.median(lat_z):.1f}x, "
            f"p99 {_p(lat, 0.99) / _p(lat_z, 0.99):.1f}x"
        )
    targets = Targets("bench_ros_latency")
    med, p99 = statistics.median(lat_r), _p(lat_r, 0.99)
    targets.check(
        "ROS median ms", med * 1e3, med <= MEDIAN_TARGET_S, f"<= {MEDIAN_TARGET_S * 1e3:g}"
    )
    targets.check("ROS p99 ms", p99 * 1e3, p99 <= P99_TARGET_S, f"<= {P99_TARGET_S * 1e3:g}")
    return targets.report()


if __name__ == "__main__":
    sys.exit(main())

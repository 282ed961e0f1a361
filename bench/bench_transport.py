"""Transport benchmark: sensor message -> drive command, in-process against zenoh across processes.

A "controller" subscribes ``/amiro1/proximity_ring/values`` (RingValues, 8 ticks) and answers
each message with a DriveCommand on ``/amiro1/cmd_vel``. Measured in one run, same messages:

- latency: one ring message at a time, time until its drive command is delivered back
  (median and p99 over ``--count`` round trips);
- sustained rate: ``--burst`` ring messages published as fast as possible, the rate at which
  their drive commands come back (messages per second, both directions counted once).

In-process: two buses on one InProcessTransport, delivered by this thread. Zenoh: this process is
the hub (zenoh router on a loopback port); the controller is a second process, a client of it;
every message crosses the codec and the loopback TCP link twice. Peak memory (max RSS) of this
process and of the child is printed beside the times.

Run: ``.venv/bin/python bench/bench_transport.py`` (add ``--count 5000`` for steadier figures).
"""

from __future__ import annotations

import argparse
import resource
import statistics
import sys
import textwrap
import time
from collections.abc import Callable

from auranav.bus import Bus, Codec, DriveCommand, InProcessTransport, RingValues, WallClock
from auranav.bus.transport import Transport
from auranav.bus.zenoh_config import ZenohSettings, free_loopback_endpoint
from auranav.bus.zenoh_transport import ZenohTransport
from auranav.runtime.processes import ManagedProcess
from auranav.runtime.registry import runtime_registry

RING = "/amiro1/proximity_ring/values"
CMD = "/amiro1/cmd_vel"

CONTROLLER = textwrap.dedent(
    """
    import signal, sys
    from auranav.bus import Bus, Codec, DriveCommand, Executor, RingValues, WallClock
    from auranav.bus.zenoh_config import ZenohSettings
    from auranav.bus.zenoh_transport import ZenohTransport
    from auranav.runtime.registry import runtime_registry
    transport = ZenohTransport.open(ZenohSettings(hub=sys.argv[1]), Codec(runtime_registry()),
                                    sender="bench_controller")
    bus = Bus(transport, WallClock(start_ns=0), node="controller")
    cmd = bus.publisher("/amiro1/cmd_vel", DriveCommand)
    bus.subscribe("/amiro1/proximity_ring/values", RingValues,
                  lambda m: cmd.publish(DriveCommand(m.ticks[3] * 1e-6, 0.0, m.stamp_s)))
    transport.wait_for_subscribers("/amiro1/cmd_vel", 10.0)
    executor = Executor(bus)
    stopping = []
    executor.add(lambda: executor.stop() if stopping else None, rate_hz=20)
    signal.signal(signal.SIGTERM, lambda *_: (stopping.append(1), executor.stop()))
    print("READY", flush=True)
    executor.spin()
    import resource
    print("MAXRSS", resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, flush=True)
    transport.close()
    """
)


def _ring(k: int, clock: WallClock) -> RingValues:
    return RingValues(tuple((k + i) % 65536 for i in range(8)), clock.now_s())


def _measure(
    transport: Transport,
    bus: Bus,
    pump: Callable[[], None],
    count: int,
    burst: int,
) -> tuple[list[float], float]:
    """Return (latencies in s, sustained round-trip rate in messages/s)."""
    clock = bus.clock
    assert isinstance(clock, WallClock)
    got: list[int] = []
    bus.subscribe(CMD, DriveCommand, lambda m: got.append(1))
    ring = bus.publisher(RING, RingValues)
    latencies: list[float] = []
    for k in range(count + 50):
        before = len(got)
        start = time.perf_counter()
        ring.publish(_ring(k, clock))
        while len(got) == before:
            pump()
        if k >= 50:  # warm-up
            latencies.append(time.perf_counter() - start)
    got.clear()
    start = time.perf_counter()
    for k in range(burst):
        ring.publish(_ring(k, clock))
        if k % 64 == 0:
            transport.deliver()
    deadline = time.monotonic() + 30
    while len(got) < burst and time.monotonic() < deadline:
        pump()
    elapsed = time.perf_counter() - start
    return latencies, len(got) / elapsed


def _in_process(count: int, burst: int) -> tuple[list[float], float]:
    transport = InProcessTransport()
    clock = WallClock(start_ns=0)
    sensors = Bus(transport, clock, node="sensors")
    controller = Bus(transport, clock, node="controller")
    cmd = controller.publisher(CMD, DriveCommand)
    controller.subscribe(
        RING, RingValues, lambda m: cmd.publish(DriveCommand(m.ticks[3] * 1e-6, 0.0, m.stamp_s))
    )
    return _measure(transport, sensors, transport.deliver, count, burst)


def _zenoh(count: int, burst: int) -> tuple[list[float], float, int, int]:
    hub = free_loopback_endpoint()
    codec = Codec(runtime_registry())
    transport = ZenohTransport.open(ZenohSettings(hub=hub, role="hub"), codec, sender="bench")
    child = ManagedProcess("controller", [sys.executable, "-c", CONTROLLER, hub])
    try:
        child.start()
        child.wait_for_line("READY", 30)
        bus = Bus(transport, WallClock(start_ns=0), node="sensors")
        transport.wait_for_subscribers(RING, 10.0)

        def pump() -> None:
            transport.wait(0.05)
            transport.deliver()

        latencies, rate = _measure(transport, bus, pump, count, burst)
        child.stop(grace_s=10)
        line = child.wait_for_line("^MAXRSS", 5)
        child_kb = int(line.split()[1])
    finally:
        child.kill()
        transport.close()
    size = len(codec.dumps(_ring(1, WallClock()))) + 3
    return latencies, rate, child_kb, size


def _p(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))]


def main() -> int:
    """Run both transports and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=2000, help="latency round trips")
    parser.add_argument("--burst", type=int, default=20000, help="messages of the rate test")
    args = parser.parse_args()
    lat_in, rate_in = _in_process(args.count, args.burst)
    rss_in_kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    lat_z, rate_z, child_kb, frame_bytes = _zenoh(args.count, args.burst)
    rss_kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    rows = [
        ("in-process", lat_in, rate_in),
        ("zenoh, 2 processes", lat_z, rate_z),
    ]
    print(f"sensor -> drive command, {args.count} round trips, {args.burst} in the rate test")
    print(f"{'transport':<20} {'median us':>10} {'p99 us':>9} {'rate msg/s':>11}")
    for name, lat, rate in rows:
        med, p99 = statistics.median(lat) * 1e6, _p(lat, 0.99) * 1e6
        print(f"{name:<20} {med:>10.1f} {p99:>9.1f} {rate:>11.0f}")
    print(
        f"ratios zenoh / in-process: median latency "
        f"{statistics.median(lat_z) / statistics.median(lat_in):.1f}x, p99 "
        f"{_p(lat_z, 0.99) / _p(lat_in, 0.99):.1f}x, rate {rate_in / rate_z:.1f}x lower"
    )
    print(f"frame size of a RingValues message: {frame_bytes} bytes")
    print(
        f"peak memory (max RSS): this process {rss_in_kb / 1024:.0f} MB after in-process, "
        f"{rss_kb / 1024:.0f} MB after zenoh; controller process {child_kb / 1024:.0f} MB"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())

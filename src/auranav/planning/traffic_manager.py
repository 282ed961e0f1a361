"""Fleet traffic management: two-way spurs, merges at gateways, parking (deterministic).

The plan sequencers ask (:class:`~auranav.planning.messages.PermitRequest`, service
``/traffic/permit`` or :meth:`TrafficManager.permit` directly); the manager grants or holds.
It knows every robot's position from ``/R/pose`` and decides from the route graph's geometry
(:class:`TrafficMap`) only, with ties broken by request order and robot name, so a run with
the same inputs gives the same decisions.

- **Spurs** (two-way dead ends, Stock 1 and 2): one robot at a time. ``ENTER_SPUR`` at the
  descent fork is granted when nobody is inside and nobody asked earlier; the others hold where
  they asked, on the loop just before the descent fork: upstream of the spur's gateway, so the
  robot leaving the spur never meets them head-on, and transit traffic overtakes them on the wide
  transit band. The holder releases the spur at its gateway (``RELEASE``). One-way side loops
  need no permit (wait-for-obstacle queues robots before their station).
- **Merges**: a robot within ``merge_approach_m`` of its gateway may join the loop only when no
  moving robot on the loop is within ``merge_window_m`` behind the merge point (or
  ``merge_ahead_m`` past it): its front sensors (+-67.5 deg) cannot see traffic from behind.
  Robots that are stopped (holding for a spur, parked, queued) do not count, so a robot waiting
  at the descent fork can never lock the spur's leaving robot in. A granted merge stays granted
  until ``RELEASE`` at the gateway.
- **Parking**: a robot without orders stays on its station if that is a one-way side loop's
  station no other order needs; otherwise it gets a spot on the loop at least
  ``fork_clearance_m`` (along the loop) from every fork, spots ``parking_spacing_m`` apart.
"""

from __future__ import annotations

import logging
import math
from collections import deque
from collections.abc import Callable, Collection, Iterable
from dataclasses import dataclass, field, replace
from functools import partial
from typing import TYPE_CHECKING, Any

from auranav.bus import topics
from auranav.bus.bus import Bus, Publisher
from auranav.bus.clock import Clock
from auranav.bus.executor import Executor, Job
from auranav.bus.messages import PoseFix
from auranav.errors import InputError
from auranav.planning.config import TrafficConfig
from auranav.planning.following import Advice, LoopMotion, advise
from auranav.planning.messages import (
    TRAFFIC_PERMIT,
    PermitAnswer,
    PermitKind,
    PermitRequest,
    PlanState,
    plan_state_topic,
)
from auranav.planning.traffic_map import ParkingChoice, SideTrack, TrafficMap
from auranav.planning.wait_for_graph import WaitEdge, WaitForWatch, find_cycle
from auranav.schemas.traffic_advice import TrafficAdvice, traffic_advice_topic

if TYPE_CHECKING:
    from auranav.bus.services import ServiceServer

STATIONARY_S = 1.0
"""A robot that moved less than ``STATIONARY_M`` for this long counts as stopped."""
STATIONARY_M = 0.01
SPEED_WINDOW_S = 1.0
"""A robot's speed along the loop is measured over this much of its recent track."""
FORCED_PASS_S = 15.0
"""How long a robot told to pass (to break a wait-for cycle) may pass what stands ahead."""
QUEUE_RANGE_M = 0.25
"""A queued robot waits for the nearest robot this close in its front sensors' cone."""
QUEUE_HALF_ANGLE_RAD = math.radians(67.5)
NOT_DRIVING = frozenset({"idle", "done", "failed"})
"""Plan states of a robot without a running plan."""
DECISIONS_KEPT = 20_000
"""Decisions the manager keeps for inspection (a waiting robot asks again several times a
second, so an unbounded log would grow with the run)."""

_log = logging.getLogger(__name__)


@dataclass
class _Seen:
    position_m: tuple[float, float]
    moved_s: float
    anchor_m: tuple[float, float]
    s_m: float = 0.0
    d_m: float = 0.0
    unwrapped_m: float = 0.0
    track: deque[tuple[float, float, tuple[float, float]]] = field(default_factory=deque)
    """Recent (time, unwrapped arc length, position) samples, ``SPEED_WINDOW_S`` long."""
    slow_since_s: float | None = None
    heading_rad: float = 0.0

    def speed_mps(self) -> float:
        """Speed along the loop over the recent track (0 with one sample)."""
        if len(self.track) < 2:
            return 0.0
        (t0, s0, _), (t1, s1, _) = self.track[0], self.track[-1]
        return (s1 - s0) / (t1 - t0) if t1 > t0 else 0.0

    def ground_speed_mps(self) -> float:
        """Speed over the ground, any direction (0 with one sample).

        The chord of the recent track over its time. A robot driving up a spur towards the
        loop, or across it, moves at its full speed while its speed along the loop is about 0.
        """
        if len(self.track) < 2:
            return 0.0
        (t0, _, p0), (t1, _, p1) = self.track[0], self.track[-1]
        return math.dist(p0, p1) / (t1 - t0) if t1 > t0 else 0.0


class TrafficManager:
    """Grant or hold the plan sequencers' permits (one manager for the fleet).

    Parameters
    ----------
    traffic_map : TrafficMap
        The geometry.
    config : TrafficConfig
        Windows, clearances.
    clock : Clock
        The bus clock (for "stopped" and logs).
    """

    def __init__(self, traffic_map: TrafficMap, config: TrafficConfig, clock: Clock) -> None:
        self.map = traffic_map
        self.config = config
        self.clock = clock
        self._seen: dict[str, _Seen] = {}
        self._plans: dict[str, PlanState] = {}
        self._advice_pubs: dict[str, Publisher[TrafficAdvice]] = {}
        self.last_advice: dict[str, Advice] = {}
        """The advice last published to each robot."""
        self._waits: dict[str, tuple[str, tuple[str, ...]]] = {}
        """Robots held for a permit: robot -> (``spur`` or ``merge``, the robots it waits for)."""
        self._forced_pass: dict[str, float] = {}
        """Robots told to pass what stands ahead until a time (a wait-for cycle resolved)."""
        self._forced_merge: set[str] = set()
        self.wait_for = WaitForWatch()
        """The wait-for cycles detected, resolved and unresolved (with a log)."""
        self.abort_robot: Callable[[str, str], None] | None = None
        """How the manager ends a robot's plan (robot, reason) to break a cycle nothing else
        breaks; set by whoever runs the plan sequencers (None: it cannot)."""
        self._spur_holder: dict[int, str] = {}
        self._spur_waiting: dict[int, list[str]] = {}
        self._merging: dict[int, str] = {}
        self._parked: dict[str, ParkingChoice] = {}
        self.spots = traffic_map.parking_spots(config)
        self.needed_stations: set[int] = set()
        """Station tags that queued or running orders go to (kept up to date by the caller)."""
        self._logged = 0
        self.decisions: deque[tuple[float, str, str, int, bool, str]] = deque(
            maxlen=DECISIONS_KEPT
        )
        """The last :data:`DECISIONS_KEPT` decisions ``(t_s, robot, kind, tag, granted,
        reason)``, oldest first (bounded: robots ask again and again while they wait)."""

    # --- positions ------------------------------------------------------------------------------

    def attach(self, bus: Bus, robots: Iterable[str]) -> None:
        """Follow ``/R/pose`` of every robot in ``robots`` on ``bus``.

        Parameters
        ----------
        bus : Bus
            The bus the tracking fixes arrive on.
        robots : iterable of str
            Robot names.
        """
        for robot in robots:
            bus.subscribe(topics.pose(robot), PoseFix, partial(self._on_fix, robot))
            bus.subscribe(plan_state_topic(robot), PlanState, self._on_plan_state)
            self._advice_pubs[robot] = bus.publisher(traffic_advice_topic(robot), TrafficAdvice)

    def add_to(self, executor: Executor) -> list[Job]:
        """Schedule the advice to every robot on the loop (``config.advice_rate_hz``).

        Parameters
        ----------
        executor : Executor
            The executor of the manager's bus.

        Returns
        -------
        list of Job
        """
        return [
            executor.add(self.publish_advice, self.config.advice_rate_hz, name="traffic"),
            executor.add(
                self.check_wait_for, 1.0 / self.config.wait_for_check_s, name="traffic/wait-for"
            ),
        ]

    def _on_plan_state(self, state: PlanState) -> None:
        self._plans[state.robot] = state

    def _on_fix(self, robot: str, fix: PoseFix) -> None:
        self.update_pose(robot, (fix.pose.x_m, fix.pose.y_m))
        self._seen[robot].heading_rad = fix.pose.theta_rad

    def update_pose(self, robot: str, position_m: tuple[float, float]) -> None:
        """Record where ``robot`` is now.

        Parameters
        ----------
        robot : str
            Robot name.
        position_m : tuple of float
            World (x, y) in metres.
        """
        now = self.clock.now_s()
        seen = self._seen.get(robot)
        s_m, d_m = self.map.loop_coordinates(position_m)
        if seen is None:
            seen = _Seen(position_m, now, position_m, s_m, d_m, s_m)
            self._seen[robot] = seen
        else:
            if math.dist(position_m, seen.anchor_m) >= STATIONARY_M:
                seen.moved_s, seen.anchor_m = now, position_m
            length = self.map.length_m
            step = (s_m - seen.s_m + length / 2) % length - length / 2
            seen.position_m, seen.s_m, seen.d_m = position_m, s_m, d_m
            seen.unwrapped_m += step
        seen.track.append((now, seen.unwrapped_m, position_m))
        while len(seen.track) > 2 and now - seen.track[1][0] >= SPEED_WINDOW_S:
            seen.track.popleft()
        # slow is judged by the speed over the ground: a robot coming up a spur to merge drives
        # at full speed while its speed along the loop is about 0 (it is followed, not passed)
        slow = self.config.slow_fraction * self.config.nominal_speed_mps
        if seen.ground_speed_mps() < slow and self.driving(robot):
            if seen.slow_since_s is None:
                seen.slow_since_s = now
        else:
            seen.slow_since_s = None

    def pose(self, robot: str) -> tuple[float, float, float] | None:
        """Return the last known ``(x, y, heading)`` of ``robot`` (None if never seen)."""
        seen = self._seen.get(robot)
        return (*seen.position_m, seen.heading_rad) if seen else None

    def position(self, robot: str) -> tuple[float, float] | None:
        """Return the last known position of ``robot`` (None if never seen)."""
        seen = self._seen.get(robot)
        return seen.position_m if seen else None

    def driving(self, robot: str) -> bool:
        """Return whether ``robot`` has a plan running (as its last plan state says)."""
        state = self._plans.get(robot)
        return state is not None and state.state not in NOT_DRIVING

    # --- car-following --------------------------------------------------------------------------

    def motions(self) -> dict[str, LoopMotion]:
        """Return what the manager knows of every robot near the loop.

        Returns
        -------
        dict of str to LoopMotion
            Robots within ``near_loop_m`` of the loop's centre line.
        """
        now = self.clock.now_s()
        out = {}
        for name, seen in self._seen.items():
            if abs(seen.d_m) > self.config.near_loop_m:
                continue
            still = now - seen.moved_s
            plan = self._plans.get(name)
            held = plan.hold if plan is not None and self.driving(name) else ""
            out[name] = LoopMotion(
                s_m=seen.s_m,
                d_m=seen.d_m,
                speed_mps=seen.speed_mps(),
                still_s=still if still >= STATIONARY_S else 0.0,
                slow_s=0.0 if seen.slow_since_s is None else now - seen.slow_since_s,
                driving=self.driving(name),
                held=held,
            )
        return out

    def advice(self) -> dict[str, Advice]:
        """Return whom each robot near the loop follows and whether it may pass.

        Returns
        -------
        dict of str to Advice
        """
        motions = self.motions()
        now = self.clock.now_s()
        out = {}
        for name in motions:
            advice = advise(name, motions, self.map.length_m, self.config)
            if not advice.may_pass and self._forced_pass.get(name, -math.inf) > now:
                advice = replace(
                    advice,
                    may_pass=True,
                    passable=True,
                    reason=f"passing to resolve a wait-for cycle: {advice.reason}",
                )
            out[name] = advice
        return out

    def publish_advice(self) -> None:
        """Publish every robot's advice on ``/R/traffic`` (robots off the loop get none)."""
        now = self.clock.now_s()
        for name, advice in self.advice().items():
            publisher = self._advice_pubs.get(name)
            if publisher is None:
                continue
            self.last_advice[name] = advice
            publisher.publish(
                TrafficAdvice(
                    name,
                    advice.leader,
                    advice.gap_m,
                    advice.leader_speed_mps,
                    advice.may_pass,
                    advice.reason,
                    now,
                    advice.passable,
                )
            )

    def _stopped(self, robot: str) -> bool:
        seen = self._seen[robot]
        return self.clock.now_s() - seen.moved_s >= STATIONARY_S

    # --- wait-for graph -------------------------------------------------------------------------

    def wait_edges(self) -> list[WaitEdge]:
        """Return who waits for whom now (see :mod:`auranav.planning.wait_for_graph`).

        Returns
        -------
        list of WaitEdge
            Permit holds (``spur``, ``merge``), robots standing behind the robot they follow on
            the loop (``follow``), and robots queued by wait-for-obstacle behind the nearest
            robot in their front sensors' cone (``queue``).
        """
        edges = [
            WaitEdge(robot, blocker, kind)
            for robot, (kind, blockers) in self._waits.items()
            if self.driving(robot)
            for blocker in blockers
        ]
        for robot, advice in self.last_advice.items():
            if advice.leader and not advice.may_pass and self._stopped(robot):
                edges.append(WaitEdge(robot, advice.leader, "follow"))
        for robot, plan in self._plans.items():
            if robot not in self._seen:
                continue
            if plan.hold == "queue" and self.driving(robot) and self._stopped(robot):
                blocker = self._nearest_ahead(robot)
                if blocker:
                    edges.append(WaitEdge(robot, blocker, "queue"))
        return edges

    def _nearest_ahead(self, robot: str) -> str:
        """Return the nearest robot in ``robot``'s front cone within the queue range ("")."""
        me = self._seen[robot]
        best, best_m = "", QUEUE_RANGE_M
        for name, other in sorted(self._seen.items()):
            if name == robot:
                continue
            dx = other.position_m[0] - me.position_m[0]
            dy = other.position_m[1] - me.position_m[1]
            distance = math.hypot(dx, dy)
            bearing = math.atan2(dy, dx) - me.heading_rad
            bearing = math.atan2(math.sin(bearing), math.cos(bearing))
            if distance < best_m and abs(bearing) <= QUEUE_HALF_ANGLE_RAD:
                best, best_m = name, distance
        return best

    def check_wait_for(self) -> None:
        """Drop reservations of robots without a plan; detect and resolve wait-for cycles."""
        now = self.clock.now_s()
        for robot in sorted(self._seen):
            if self.driving(robot) or robot not in self._plans:
                continue
            self._waits.pop(robot, None)
            for gate, holder in list(self._merging.items()):
                if holder == robot:
                    del self._merging[gate]
                    _log.info("%s has no plan: its merge at %s is released", robot, gate)
            for station, holder in list(self._spur_holder.items()):
                if holder == robot:
                    del self._spur_holder[station]
                    _log.info("%s has no plan: its spur of %s is released", robot, station)
            for queue in self._spur_waiting.values():
                if robot in queue:
                    queue.remove(robot)
        cycle = find_cycle(self.wait_edges())
        if self.wait_for.observe(now, cycle):
            _log.warning("%s", self.wait_for.log[-1][1])
            self._resolve(cycle, now)
        for when, text in self.wait_for.log[self._logged :]:
            self.decisions.append((when, "", "wait_for", -1, True, text))
        self._logged = len(self.wait_for.log)

    def _resolve(self, cycle: tuple[WaitEdge, ...], now: float) -> None:
        """Break a wait-for cycle: one robot passes, yields its turn, or gives up its plan."""
        for edge in cycle:
            if edge.kind == "follow":
                self._forced_pass[edge.waiter] = now + FORCED_PASS_S
                self._note(now, f"{edge.waiter} passes {edge.blocker} (resolving the cycle)")
                return
        for edge in cycle:
            if edge.kind == "merge":
                self._forced_merge.add(edge.waiter)
                for gate, holder in list(self._merging.items()):
                    if holder == edge.blocker:
                        del self._merging[gate]
                self._note(now, f"{edge.waiter} merges before {edge.blocker} (resolving the cycle)")
                return
        for edge in cycle:
            if edge.kind == "spur":
                for queue in self._spur_waiting.values():
                    if edge.blocker in queue and edge.waiter in queue:
                        queue.remove(edge.waiter)
                        queue.insert(queue.index(edge.blocker), edge.waiter)
                        self._note(now, f"{edge.waiter} goes before {edge.blocker} at the spur")
                        return
        victim = cycle[0].waiter
        if self.abort_robot is not None:
            self._note(now, f"{victim} gives up its plan (resolving the cycle)")
            self.abort_robot(victim, "gave way to resolve a wait-for cycle")

    def _note(self, now: float, text: str) -> None:
        self.wait_for.log.append((now, text))
        _log.warning("%s", text)

    # --- permits --------------------------------------------------------------------------------

    def permit(self, request: PermitRequest) -> PermitAnswer:
        """Answer one request.

        Parameters
        ----------
        request : PermitRequest
            Who asks for what.

        Returns
        -------
        PermitAnswer
            Granted, or held with the reason.
        """
        if request.kind is PermitKind.ENTER_SPUR:
            answer = self._enter_spur(request.robot, request.tag_id)
        elif request.kind is PermitKind.MERGE:
            answer = self._merge(request.robot, request.tag_id)
        elif request.kind is PermitKind.RELEASE:
            answer = self._release(request.robot, request.tag_id)
        else:
            choice = self.parking(request.robot, request.tag_id, self.needed_stations)
            x, y = choice.position_m
            answer = PermitAnswer(True, choice.reason, x, y, choice.stay)
        self.decisions.append(
            (
                self.clock.now_s(),
                request.robot,
                request.kind.value,
                request.tag_id,
                answer.granted,
                answer.reason,
            )
        )
        return answer

    def _occupants(self, track: SideTrack) -> list[str]:
        margin = self.config.spur_region_margin_m
        return sorted(
            robot
            for robot, seen in self._seen.items()
            if self.map.inside(track, seen.position_m, margin)
        )

    def _enter_spur(self, robot: str, descent_tag: int) -> PermitAnswer:
        track = self.map.track_by(descent=descent_tag)
        if track is None or not track.two_way:
            return PermitAnswer(True)
        holder = self._spur_holder.get(track.station_tag)
        if holder == robot:
            return PermitAnswer(True)
        waiting = self._spur_waiting.setdefault(track.station_tag, [])
        if robot not in waiting:
            waiting.append(robot)
        where = f"spur of {track.station}"
        if holder is not None:
            return self._hold(robot, "spur", (holder,), f"{where} held by {holder}")
        inside = [r for r in self._occupants(track) if r != robot]
        if inside:
            return self._hold(robot, "spur", inside, f"{where} occupied by {', '.join(inside)}")
        if waiting[0] != robot:
            return self._hold(robot, "spur", (waiting[0],), f"{where}: {waiting[0]} asked first")
        waiting.pop(0)
        self._spur_holder[track.station_tag] = robot
        self._waits.pop(robot, None)
        return PermitAnswer(True)

    def _merge(self, robot: str, gateway_tag: int) -> PermitAnswer:
        if self._merging.get(gateway_tag) == robot:
            return PermitAnswer(True)
        here = self.position(robot)
        gate_m = self.map.tags_m.get(gateway_tag)
        if gate_m is None:
            return PermitAnswer(False, f"unknown gateway tag {gateway_tag}")
        if here is None:
            return PermitAnswer(False, f"no pose of {robot} yet")
        if math.dist(here, gate_m) > self.config.merge_approach_m:
            return PermitAnswer(True)  # not near the merge yet: drive on, ask again
        other = self._merging.get(gateway_tag)
        if other is not None:
            return self._hold(robot, "merge", (other,), f"{other} is merging at {gateway_tag}")
        if robot in self._forced_merge:
            self._forced_merge.discard(robot)
            self._merging[gateway_tag] = robot
            self._waits.pop(robot, None)
            return PermitAnswer(True, "granted to resolve a wait-for cycle")
        s_gate, _ = self.map.loop_position(gate_m)
        waiting = {r for queue in self._spur_waiting.values() for r in queue}
        for name in sorted(self._seen):
            if name == robot or name in waiting or name in self._parked or self._stopped(name):
                continue
            s, d = self.map.loop_position(self._seen[name].position_m)
            if d > self.config.on_loop_m:
                continue
            behind = self.map.behind_m(s, s_gate)
            if behind <= self.config.merge_window_m:
                return self._hold(
                    robot,
                    "merge",
                    (name,),
                    f"yielding to {name}, {behind:.2f} m behind the merge at {gateway_tag}",
                )
            if self.map.length_m - behind <= self.config.merge_ahead_m:
                return self._hold(
                    robot, "merge", (name,), f"yielding to {name} beside the merge at {gateway_tag}"
                )
        self._merging[gateway_tag] = robot
        self._waits.pop(robot, None)
        return PermitAnswer(True)

    def _hold(self, robot: str, kind: str, blockers: Iterable[str], reason: str) -> PermitAnswer:
        """Refuse a permit: ``robot`` now waits for ``blockers`` (an edge of the wait-for graph)."""
        self._waits[robot] = (kind, tuple(blockers))
        return PermitAnswer(False, reason)

    def _release(self, robot: str, gateway_tag: int) -> PermitAnswer:
        self._waits.pop(robot, None)
        if self._merging.get(gateway_tag) == robot:
            del self._merging[gateway_tag]
        track = self.map.track_by(gateway=gateway_tag)
        if track is not None and self._spur_holder.get(track.station_tag) == robot:
            del self._spur_holder[track.station_tag]
        self._parked.pop(robot, None)
        return PermitAnswer(True)

    def spur_holder(self, station_tag: int) -> str | None:
        """Return the robot that holds the spur of ``station_tag`` (None if free)."""
        return self._spur_holder.get(station_tag)

    # --- parking --------------------------------------------------------------------------------

    def parking(self, robot: str, at_tag: int, needed: Collection[int]) -> ParkingChoice:
        """Choose where ``robot`` (without orders, standing at tag ``at_tag``) parks.

        Parameters
        ----------
        robot : str
            Robot name.
        at_tag : int
            The station it stands on (or last waypoint).
        needed : collection of int
            Station tags other robots' orders go to.

        Returns
        -------
        ParkingChoice
            Stay on a one-way side loop's station nobody needs; else the free loop spot
            nearest ahead of the robot.
        """
        track = next((t for t in self.map.side_tracks if t.station_tag == at_tag), None)
        if track is not None and not track.two_way and at_tag not in needed:
            choice = ParkingChoice(True, self.map.tags_m[at_tag], f"stays on {track.station}")
            self._parked[robot] = choice
            return choice
        taken = {c.position_m for r, c in self._parked.items() if r != robot and not c.stay}
        free = [spot for spot in self.spots if spot not in taken]
        if not free:
            raise InputError(
                f"no free parking spot for {robot}: {len(self.spots)} spots, all taken"
            )
        here = self.position(robot) or self.map.tags_m.get(at_tag) or free[0]
        s_here, _ = self.map.loop_position(here)
        spot = min(free, key=lambda p: (self.map.behind_m(s_here, self.map.loop_position(p)[0]), p))
        why = "in a spur" if track is not None and track.two_way else "its station is needed"
        if track is None:
            why = "not on a station"
        choice = ParkingChoice(
            False, spot, f"parks on the loop at ({spot[0]:.2f}, {spot[1]:.2f}): {why}"
        )
        self._parked[robot] = choice
        return choice

    def unpark(self, robot: str) -> None:
        """Forget ``robot``'s parking spot (it has a new order)."""
        self._parked.pop(robot, None)


def serve_traffic(bus: Bus, manager: TrafficManager) -> ServiceServer[Any, Any]:
    """Serve ``/traffic/permit`` on ``bus``.

    Parameters
    ----------
    bus : Bus
        The manager's bus.
    manager : TrafficManager
        The manager.

    Returns
    -------
    ServiceServer
    """
    return bus.serve(TRAFFIC_PERMIT, PermitRequest, PermitAnswer, manager.permit)

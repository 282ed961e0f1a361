"""The traffic manager's reservations for those who watch the fleet: a list and a bus topic.

:func:`held_places` lists the shared places the traffic manager has granted (today the two-way
spurs and their holders). The in-process runner hands that list to its view and recorder
directly; the planner process of a distributed fleet publishes it with
:func:`publish_reservations` on :data:`~auranav.planning.messages.TRAFFIC_RESERVATIONS` at a low
rate (a typed message, never pickle), where ``auranav view`` and ``auranav record`` read it.
"""

from __future__ import annotations

from auranav.bus.bus import Bus
from auranav.bus.executor import Executor, Job
from auranav.planning.messages import TRAFFIC_RESERVATIONS, Reservation, TrafficReservations
from auranav.planning.traffic_manager import TrafficManager

RESERVATIONS_HZ = 2.0
"""Rate of :data:`~auranav.planning.messages.TRAFFIC_RESERVATIONS` (bus time)."""


def held_places(traffic: TrafficManager) -> tuple[Reservation, ...]:
    """Return the shared places the traffic manager has granted, with their holders.

    Parameters
    ----------
    traffic : TrafficManager
        The fleet's traffic manager.

    Returns
    -------
    tuple of Reservation
        One per held two-way spur, in the map's order of side tracks.
    """
    out = []
    for track in traffic.map.side_tracks:
        if track.two_way:
            holder = traffic.spur_holder(track.station_tag)
            if holder is not None:
                out.append(Reservation(f"spur of {track.station}", holder))
    return tuple(out)


def publish_reservations(
    bus: Bus, traffic: TrafficManager, executor: Executor, *, rate_hz: float = RESERVATIONS_HZ
) -> Job:
    """Publish :func:`held_places` on the reservations topic at ``rate_hz``.

    Parameters
    ----------
    bus : Bus
        The traffic manager's bus.
    traffic : TrafficManager
        The traffic manager.
    executor : Executor
        Runs the publishing job.
    rate_hz : float
        Messages per second of bus time (the state changes a few times a minute).

    Returns
    -------
    Job
    """
    publisher = bus.publisher(TRAFFIC_RESERVATIONS, TrafficReservations)

    def publish() -> None:
        publisher.publish(TrafficReservations(held_places(traffic), bus.clock.now_s()))

    return executor.add(publish, rate_hz=rate_hz, name="reservations")

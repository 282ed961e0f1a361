"""Generated transport orders: a seeded round of stations for every robot.

A robot's *round* is the stations other than its start in a random order (seeded by the
scenario's seed), cut to ``orders_per_robot``; each order goes from the robot's previous
station to the next.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from auranav.sim.robot_spec import RobotSpec
from auranav.world.placement import station_at
from auranav.world.world import World


@dataclass(frozen=True)
class Order:
    """A transport order: drive ``robot`` to station ``to``.

    Parameters
    ----------
    robot : str
        Robot name.
    to : str
        Target station as written (resolved by the planner, so an unknown one fails the order).
    source : str
        ``file`` or ``generator``.
    """

    robot: str
    to: str
    source: str = "file"


def generate_round(
    stations: Sequence[str], start: str | None, count: int | None, rng: np.random.Generator
) -> list[str]:
    """Return one robot's round: the stations other than ``start`` in a random order.

    Parameters
    ----------
    stations : sequence of str
        Every station name.
    start : str or None
        The robot's start station (left out), None for a robot starting on the loop.
    count : int or None
        Cut the round to this many orders (None: all of them).
    rng : numpy.random.Generator
        The scenario's generator.

    Returns
    -------
    list of str
        Target stations in order.
    """
    others = [s for s in stations if s != start]
    order = [others[i] for i in rng.permutation(len(others))]
    return order if count is None else order[:count]


def generated_orders(
    world: World, robots: Sequence[RobotSpec], count: int | None, seed: int
) -> list[Order]:
    """Return a round of orders for every robot, robot after robot, from one seeded generator.

    Parameters
    ----------
    world : World
        Its stations are the targets; a robot's start station is left out of its round.
    robots : sequence of RobotSpec
        The robots with their start poses.
    count : int or None
        Orders per robot (None: every other station).
    seed : int
        Seed of the generator.

    Returns
    -------
    list of Order
        ``source="generator"``.
    """
    rng = np.random.default_rng(seed)
    names = [t.station for t in world.stations if t.station is not None]
    out = []
    for robot in robots:
        start = station_at(world, robot.x_m, robot.y_m)
        for target in generate_round(names, start, count, rng):
            out.append(Order(robot.name, target, "generator"))
    return out


def orders_per_robot(orders: Sequence[Order]) -> int | None:
    """Return the most generated orders any robot has, None when none was generated.

    Parameters
    ----------
    orders : sequence of Order
        A scenario's orders.

    Returns
    -------
    int or None
    """
    per = Counter(o.robot for o in orders if o.source == "generator")
    return max(per.values()) if per else None

"""The AMiRo simulator: model core (no bus) and the driver that puts it on the bus.

Public API::

    from auranav.sim import AmiroSim, RobotSpec, SimConfig, TrackingLog
    from auranav.sim.driver import SimDriver   # the bus side (imports auranav.bus)
    sim = AmiroSim(world, [RobotSpec("amiro1", 1.0, 1.965, 0.0)], tags=world.tags)
    obs, info = sim.reset(seed=7)
    obs, reward, terminated, truncated, info = sim.step({"amiro1": (0.1, 0.0)})
"""

from auranav.sim.amiro import AmiroBody
from auranav.sim.collisions import CollisionEvent
from auranav.sim.config import DriveConfig, NoiseConfig, RateConfig, SimConfig
from auranav.sim.floor_map import FloorMap, TagPosition
from auranav.sim.obstacles import BoxObstacle, CylinderObstacle
from auranav.sim.robot_spec import RobotSpec
from auranav.sim.scenario_input import SimScenario, parse_sim_scenario, read_sim_scenario
from auranav.sim.simulator import AmiroSim
from auranav.sim.tracking_log import TrackingLog

__all__ = [
    "AmiroBody",
    "AmiroSim",
    "BoxObstacle",
    "CollisionEvent",
    "CylinderObstacle",
    "DriveConfig",
    "FloorMap",
    "NoiseConfig",
    "RateConfig",
    "RobotSpec",
    "SimConfig",
    "SimScenario",
    "TagPosition",
    "TrackingLog",
    "parse_sim_scenario",
    "read_sim_scenario",
]

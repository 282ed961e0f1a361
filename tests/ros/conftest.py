"""The ROS tests' fixtures (see ros_harness)."""

from ros_harness import ros_master

__all__ = ["ros_master"]

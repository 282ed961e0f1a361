"""The ROS 1 bridge: auranav's robots in ROS, ROS robots driven by auranav, ROS bags.

Debian's ROS 1 (``apt-get install ros-core python3-rospy python3-actionlib python3-rosbag
python3-genpy python3-tf2-ros ros-geometry-msgs ros-nav-msgs ros-std-msgs``) is built for
``/usr/bin/python3``; :mod:`auranav.ros.debian_ros` makes it importable in auranav's own
interpreter. Nothing here imports rospy at module import time: the package imports without ROS.
"""

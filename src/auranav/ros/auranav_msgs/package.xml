<?xml version="1.0"?>
<package format="2">
  <name>auranav_msgs</name>
  <version>0.1.0</version>
  <description>Messages, services and actions of auranav's ROS 1 bridge: the motor schemas'
    actions (/R/call_SCHEMA) and the mission planner's services (/mission/submit|status|cancel).
  </description>
  <maintainer email="auranav@example.invalid">auranav developers</maintainer>
  <license>Apache-2.0</license>
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <build_depend>actionlib_msgs</build_depend>
  <build_depend>std_msgs</build_depend>
  <exec_depend>message_runtime</exec_depend>
  <exec_depend>actionlib_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
</package>

# The ROS bridge tests' scenario: the runtime tests' three robots on their stations, with
# sensor-age limits of 3 s of bus time. A robot node killed mid-order must fail the order on a
# stale input (the tf pose keeps the stamp of its last transform), before the stall monitor's
# 6 s window can call the robot stalled; the runtime tests allow 15 s for their slower fleets.
name: ros_robot
description: three robots on their stations, stale inputs after 3 s
world: aal
seed: 2
time_limit_s: 600
dwell_s: 1
preset:
  name: default
  overrides:
    perception: {max_ring_age_s: 3.0, max_floor_age_s: 3.0, max_rfid_age_s: 3.0,
                 max_odom_age_s: 3.0, max_fix_age_s: 3.0}
robots:
  - {name: amiro1, station: Stock 1}
  - {name: amiro2, station: Testing}
  - {name: amiro3, station: Assembly 1}

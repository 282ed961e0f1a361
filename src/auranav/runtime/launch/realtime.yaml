# The default demo for the distributed runtime: the same three robots and orders as the built-in
# 'default' scenario, with sensor-age limits that allow for process scheduling on a loaded
# machine (every component in its own process, real time): a message 0.2 s late is a fault in
# one deterministic process, but ordinary jitter across processes on two shared cores.
name: realtime
description: the default demo with sensor-age limits for components in separate processes
world: aal
seed: 2
time_limit_s: 1200
dwell_s: 5
preset:
  name: default
  overrides:
    perception: {max_ring_age_s: 1.0, max_floor_age_s: 1.0, max_rfid_age_s: 1.0,
                 max_odom_age_s: 1.0, max_fix_age_s: 1.0}
robots:
  - {name: amiro1, station: Stock 1}
  - {name: amiro2, station: Testing}
  - {name: amiro3, station: Assembly 1}
generator: {orders_per_robot: 4}

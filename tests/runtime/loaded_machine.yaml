# The runtime tests' scenario: the shipped 'realtime' demo (three robots on their stations) with
# sensor-age limits for a loaded 2-core machine. Every component runs in its own process and CI
# runs the whole suite beside other work (other developers' fleets at the same high priority):
# a process can wait seconds for a core. A stale input is still a fault (the schemas fail the
# order), only the limit allows for that jitter: 15 s of bus time (the fleets of the tests run at
# real time; seen exceeded: 3 s with load 16 on 2 cores, 3 s of wall time with load 30, 7.6 s with
# load 47). A robot whose simulator stalls stops by its drive watchdog (0.3 s of simulated time).
name: loaded_machine
description: the realtime demo with sensor-age limits for a loaded machine
world: aal
seed: 2
time_limit_s: 600
dwell_s: 1
preset:
  name: default
  overrides:
    perception: {max_ring_age_s: 15.0, max_floor_age_s: 15.0, max_rfid_age_s: 15.0,
                 max_odom_age_s: 15.0, max_fix_age_s: 15.0}
robots:
  - {name: amiro1, station: Stock 1}
  - {name: amiro2, station: Testing}
  - {name: amiro3, station: Assembly 1}

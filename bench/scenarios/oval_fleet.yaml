# The fleet benchmark's second world (bench/bench_fleet.py): the built-in oval, a 6.97 m
# transit loop driven clockwise with one side loop (Depot) and two dead-end spurs (Dock,
# Charger). The benchmark runs it with --robots 5: three robots on the stations, two on the
# loop, each with a round of two generated orders (10 orders in all).
name: oval fleet
description: robots on the built-in oval, a round of two generated orders each
world: oval
seed: 1
time_limit_s: 1500
dwell_s: 5
preset: default
robots:
  - {name: amiro1, station: Depot}
generator: {orders_per_robot: 2}

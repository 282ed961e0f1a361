# The default demo: three AMiRos on the Assembly Line, each doing one round of transport orders
# (four other stations, in a seeded random order), with the tuned default schema preset. Each
# robot dwells 5 s on a station between orders (loading), so queues form before busy stations;
# seed 2 also makes robots take turns in a stock spur and yield at merges.
name: default
description: three robots on the Assembly Line, one round of station-to-station orders each
world: aal
seed: 2
time_limit_s: 1200
dwell_s: 5
preset: default
robots:
  - {name: amiro1, station: Stock 1}
  - {name: amiro2, station: Testing}
  - {name: amiro3, station: Assembly 1}
generator: {orders_per_robot: 4}

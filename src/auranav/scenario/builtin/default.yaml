# The default demo: three AMiRos on the Assembly Line, each doing one round of transport orders
# (every other station once, in a seeded random order), with the tuned default schema preset.
name: default
description: three robots on the Assembly Line, one round of station-to-station orders each
world: aal
seed: 7
time_limit_s: 1200
preset: default
robots:
  - {name: amiro1, station: Stock 1}
  - {name: amiro2, station: Testing}
  - {name: amiro3, station: Assembly 1}
generator: {orders_per_robot: 4}

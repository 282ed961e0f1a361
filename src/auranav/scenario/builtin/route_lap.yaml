# The route of the thesis's first run (section 7), driven by our default preset: Assembly 2 ->
# around the transit loop -> Assembly 2, the robot starting on the station facing away from its
# route (it must turn round first).
name: route_lap
description: the thesis's first route (Assembly 2 around the loop back to Assembly 2, starting backwards) with the default preset
world: aal
seed: 1
time_limit_s: 300
preset: default
robots:
  - {name: amiro1, station: Assembly 2, facing: away}
orders:
  - {robot: amiro1, to: Assembly 2}

# The thesis's first run (section 7) with the thesis preset (the original's gains): Assembly 2
# -> around the transit loop -> Assembly 2, the robot starting on the station facing away from
# its route (it must turn round first).
name: thesis_lap
description: the thesis's first run, Assembly 2 around the loop back to Assembly 2, starting backwards
world: aal
seed: 1
time_limit_s: 300
preset: thesis
robots:
  - {name: amiro1, station: Assembly 2, facing: away}
orders:
  - {robot: amiro1, to: Assembly 2}

# The route of the thesis's second run (section 7), driven by our default preset:
# Stock 2 -> Assembly 2.
name: route_stock
description: the thesis's second route (Stock 2 to Assembly 2) with the default preset
world: aal
seed: 2
time_limit_s: 300
preset: default
robots:
  - {name: amiro1, station: Stock 2}
orders:
  - {robot: amiro1, to: Assembly 2}

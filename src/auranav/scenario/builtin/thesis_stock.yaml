# The thesis's second run (section 7) with the thesis preset (the original's gains):
# Stock 2 -> Assembly 2.
name: thesis_stock
description: the thesis's second run, Stock 2 to Assembly 2
world: aal
seed: 2
time_limit_s: 300
preset: thesis
robots:
  - {name: amiro1, station: Stock 2}
orders:
  - {robot: amiro1, to: Assembly 2}

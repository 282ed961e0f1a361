# auranav tune route_lap at 0.15 m/s: objective xte, best of 24 trials: trial 22 (0.9159)
# training seeds 1, 2, 3, 4 (the study database is not kept in the repository)
# held-out seeds: default at 0.1 m/s: mean of worst per-order mean xte 0.866 mm, every order, no collision
# held-out seeds: default at 0.15 m/s: mean of worst per-order mean xte 1.322 mm, every order, no collision
# held-out seeds: tuned at 0.15 m/s: mean of worst per-order mean xte 0.892 mm, every order, no collision
# held-out worlds: default at 0.1 m/s: mean of worst per-order mean xte 1.287 mm, every order, no collision
# held-out worlds: default at 0.15 m/s: mean of worst per-order mean xte 1.671 mm, every order, no collision
# held-out worlds: tuned at 0.15 m/s: mean of worst per-order mean xte 1.236 mm, every order, no collision
name: default
overrides:
  move_robot:
    heading_gain_per_s: 10.8366
    max_turn_radps: 7.47787
    nominal_speed_mps: 0.15
    window_s: 0.0721983
  move_to_target:
    lookahead_m: 0.00671352
    period_s: 0.0184971
    speed_mps: 0.15
  perception:
    fix_weight: 0.358972
  stay_on_path:
    gain_mps: 0.0761583

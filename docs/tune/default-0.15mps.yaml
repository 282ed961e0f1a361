# auranav tune thesis_lap at 0.15 m/s: objective xte, best of 22 trials: trial 11 (0.8302)
# training seeds 1, 2; study fast.study.db
# held-out seeds: default at 0.1 m/s: mean of worst per-order mean xte 0.866 mm, every order, no collision
# held-out seeds: default at 0.15 m/s: mean of worst per-order mean xte 1.322 mm, every order, no collision
# held-out seeds: tuned at 0.15 m/s: mean of worst per-order mean xte 0.894 mm, every order, no collision
name: default
overrides:
  move_robot:
    heading_gain_per_s: 12.8621
    max_turn_radps: 6.55961
    nominal_speed_mps: 0.15
    window_s: 0.0234212
  move_to_target:
    lookahead_m: 0.00923313
    period_s: 0.016171
    speed_mps: 0.15
  perception:
    fix_weight: 0.612735
  stay_on_path:
    gain_mps: 0.0443119

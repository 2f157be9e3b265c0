# A 10-degree incline rising ahead, no rocks: climb 6 m.
name: slope_10deg
seed: 41
world:
  terrain: {size_m: 20, rms_slope_deg: 2, slope_deg: 10}
  rocks: {random: false}
rover:
  start: {x_m: -5, y_m: 0, yaw_deg: 0}
nav:
  preset: robust  # the paper's pipeline with its extensions on (README, "The navigator")
goal: {kind: line, x_m: 1, heading_deg: 0}
limits: {max_time_s: 90}
# measured on seeds 0..7 (robust preset): 8 of 8 succeed
expect: {seeds: 0..7, success_rate: {min: 0.75}}

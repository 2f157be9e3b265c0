# Open plain, no rocks: cross the line 8 m ahead.
name: open_plain
seed: 21
world:
  terrain: {size_m: 20, rms_slope_deg: 2}
  rocks: {random: false}
rover:
  start: {x_m: -5, y_m: 0, yaw_deg: 0}
nav:
  preset: robust  # the paper's pipeline with its extensions on (README, "The navigator")
goal: {kind: line, x_m: 3, heading_deg: 0}
limits: {max_time_s: 90}
# measured on seeds 0..7 (robust preset): 8 of 8 succeed; 0.6 false alarms per 10 m
expect: {seeds: 0..7, success_rate: {min: 0.75}, false_alarms_per_10m: {max: 2}}

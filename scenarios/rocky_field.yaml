# A rocky field (k = 0.16, Viking 2): failure is an acceptable, recorded outcome.
name: rocky_field
seed: 33
world:
  terrain: {size_m: 30}
  rocks: {k: 0.16, d_min_m: 0.1, d_max_m: 1.5, clear_radius_m: 1.0}
rover:
  start: {x_m: -5, y_m: 0, yaw_deg: 0}
nav:
  preset: robust  # the paper's pipeline with its extensions on (README, "The navigator")
goal: {kind: line, x_m: 5, heading_deg: 0}
limits: {max_time_s: 150}
# measured on seeds 0..7 (robust preset): 0 of 8 succeed, 8 collide; 0.9 false alarms per 10 m
expect: {seeds: 0..7, false_alarms_per_10m: {max: 5}}

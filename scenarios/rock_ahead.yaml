# One rock dead ahead on gentle ground: turn around it and cross the line.
name: rock_ahead
seed: 11
world:
  terrain: {size_m: 20, rms_slope_deg: 2}
  rocks:
    random: false
    explicit:
      - {x_m: -1.0, y_m: 0.0, diameter_m: 0.5, height_m: 0.3}
rover:
  start: {x_m: -5, y_m: 0, yaw_deg: 0}
nav:
  preset: robust  # the paper's pipeline with its extensions on (README, "The navigator")
goal: {kind: line, x_m: 2, heading_deg: 0}
limits: {max_time_s: 90}
# measured on seeds 0..7 (robust preset): 5 of 8 succeed, 3 collide
expect: {seeds: 0..7, success_rate: {min: 0.32}}

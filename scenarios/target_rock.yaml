# Target tracking: the operator clicks a rock 4 m ahead; stop within 1 m of it.
name: target_rock
seed: 51
world:
  terrain: {size_m: 20, rms_slope_deg: 2}
  rocks:
    random: false
    explicit:
      - {x_m: -1.0, y_m: 0.3, diameter_m: 0.5, height_m: 0.3}
rover:
  start: {x_m: -5, y_m: 0, yaw_deg: 0}
nav:
  preset: robust
  heading: {enabled: false}
  # the paper stops at the target when its TTC is small; avoidance (priority) must not turn away
  # first, so its threshold is under the stop TTC
  target: {stop_ttc_s: 5.0}
  avoid: {ttc_threshold_s: 2.0}
goal: {kind: target, target_rock: 1, stop_within_m: 1.0}
limits: {max_time_s: 90}
# measured on seeds 0..7 (robust preset): 5 of 8 succeed, 2 stop short, 1 loses the target; 0.0 false alarms per 10 m
expect: {seeds: 0..7, success_rate: {min: 0.32}, false_alarms_per_10m: {max: 3}}

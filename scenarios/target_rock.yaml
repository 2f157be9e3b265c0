# Target tracking: the operator clicks a rock 4 m ahead; stop within 1 m of it.
base: common/course.yaml
name: target_rock
seed: 51
world:
  rocks:
    explicit:
      - {x_m: -1.0, y_m: 0.3, diameter_m: 0.5, height_m: 0.3}
nav:
  heading: {enabled: false}
  # the paper stops at the target when its TTC is small; avoidance (priority) must not turn away
  # first, so its threshold is under the stop TTC
  target: {stop_ttc_s: 5.0}
  avoid: {ttc_threshold_s: 2.0}
goal: {kind: target, target_rock: 1, stop_within_m: 1.0}
# measured on seeds 0..7 (robust preset): 6 of 8 succeed, 2 lose the target; 1.00 false alarms per 10 m
expect: {seeds: 0..7, success_rate: {min: 0.32}, false_alarms_per_10m: {max: 3}}

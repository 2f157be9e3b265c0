# Two rocks with a 0.9 m gap between them on the path (the rover is 0.33 m wide).
base: common/course.yaml
name: gap
seed: 14
world:
  rocks:
    explicit:
      - {x_m: -1.0, y_m: 0.75, diameter_m: 0.6, height_m: 0.3}
      - {x_m: -1.0, y_m: -0.75, diameter_m: 0.6, height_m: 0.3}
goal: {kind: line, x_m: 2, heading_deg: 0}
# measured on seeds 0..7 (robust preset): 8 of 8 succeed; 0.18 false alarms per 10 m
expect: {seeds: 0..7, success_rate: {min: 0.75}, false_alarms_per_10m: {max: 3}}

# A wall of rocks across the path with one 1.2 m opening, 1.5 m left of the path.
base: common/course.yaml
name: wall_opening
seed: 15
world:
  rocks:
    explicit:
      - {x_m: -1.0, y_m: -3.0, diameter_m: 0.6, height_m: 0.35}
      - {x_m: -1.0, y_m: -2.4, diameter_m: 0.6, height_m: 0.35}
      - {x_m: -1.0, y_m: -1.8, diameter_m: 0.6, height_m: 0.35}
      - {x_m: -1.0, y_m: -1.2, diameter_m: 0.6, height_m: 0.35}
      - {x_m: -1.0, y_m: -0.6, diameter_m: 0.6, height_m: 0.35}
      - {x_m: -1.0, y_m: 0.0, diameter_m: 0.6, height_m: 0.35}
      - {x_m: -1.0, y_m: 0.6, diameter_m: 0.6, height_m: 0.35}
      - {x_m: -1.0, y_m: 2.4, diameter_m: 0.6, height_m: 0.35}
      - {x_m: -1.0, y_m: 3.0, diameter_m: 0.6, height_m: 0.35}
      - {x_m: -1.0, y_m: 3.6, diameter_m: 0.6, height_m: 0.35}
goal: {kind: line, x_m: 2, heading_deg: 0}
limits: {max_time_s: 120}
# measured on seeds 0..7 (robust preset): 7 of 8 succeed, 1 collides; 1.27 false alarms per 10 m
expect: {seeds: 0..7, false_alarms_per_10m: {max: 3}}

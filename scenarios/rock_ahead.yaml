# One rock dead ahead on gentle ground: turn around it and cross the line.
base: common/course.yaml
name: rock_ahead
seed: 11
world:
  rocks:
    explicit:
      - {x_m: -1.0, y_m: 0.0, diameter_m: 0.5, height_m: 0.3}
goal: {kind: line, x_m: 2, heading_deg: 0}
# measured on seeds 0..7 (robust preset): 6 of 8 succeed, 2 collide
expect: {seeds: 0..7, success_rate: {min: 0.32}}

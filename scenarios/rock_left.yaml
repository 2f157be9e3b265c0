# A rock left of the path, overlapping it: swerve right.
base: common/course.yaml
name: rock_left
seed: 12
world:
  rocks:
    explicit:
      - {x_m: -1.0, y_m: 0.25, diameter_m: 0.5, height_m: 0.3}
goal: {kind: line, x_m: 2, heading_deg: 0}
# measured on seeds 0..7 (robust preset): 8 of 8 succeed
expect: {seeds: 0..7, success_rate: {min: 0.75}}

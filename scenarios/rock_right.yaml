# A rock right of the path, overlapping it: swerve left.
base: common/course.yaml
name: rock_right
seed: 13
world:
  rocks:
    explicit:
      - {x_m: -1.0, y_m: -0.25, diameter_m: 0.5, height_m: 0.3, angular: true}
goal: {kind: line, x_m: 2, heading_deg: 0}
# measured on seeds 0..7 (robust preset): 7 of 8 succeed, 1 collides
expect: {seeds: 0..7, success_rate: {min: 0.5}}

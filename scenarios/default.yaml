# The nominal rock field of the Spirit landing site (k = 0.05, docs/domain.md section 1) on 30 m x 30 m
# of fractional-Brownian terrain; the rover starts 10 m behind the origin facing +x.
base: common/field.yaml
name: default
seed: 1
world:
  terrain: {spacing_m: 0.1}
  rocks: {k: 0.05}
rover:
  start: {x_m: -10, y_m: 0, yaw_deg: 0}
goal: {x_m: 10}  # cross x = 10 m, 20 m ahead of the start
limits: {max_time_s: 240}
# measured on seeds 0..7 (robust preset): 4 of 8 succeed, 4 collide; 1.67 false alarms per 10 m
expect: {seeds: 0..7, false_alarms_per_10m: {max: 3}}

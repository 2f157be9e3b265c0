# The nominal rock field of the Spirit landing site (k = 0.05, DOMAIN.md section 1) on 30 m x 30 m
# of fractional-Brownian terrain; the rover starts at the origin facing +x.
name: default
seed: 1
world:
  terrain:
    size_m: 30
    spacing_m: 0.1
  rocks:
    k: 0.05
    d_min_m: 0.1
    d_max_m: 1.5
    clear_radius_m: 1.0
rover:
  start: {x_m: -10, y_m: 0, yaw_deg: 0}

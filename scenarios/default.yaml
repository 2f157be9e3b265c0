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
nav:
  # extensions of the paper, on in the closed loop (see README, "The navigator in the loop"):
  derotate: {enabled: true}               # remove the gyro-measured rotation from the flow
  heading: {enabled: true, goal_deg: 0, clear_frames: 14}   # hold the goal heading when nothing else is active
  # the ground within ~1 m fills the lowest rows and comes closer than any threshold: clusters
  # under 60 % of the image height are not obstacles; 3 s at 0.2 m/s is 0.6 m
  avoid: {ttc_threshold_s: 3.0, roi_bottom: 0.6}
goal:
  kind: line          # cross x = 10 m, 20 m ahead of the start
  x_m: 10
  heading_deg: 0
limits:
  max_time_s: 240
expect: {outcome: "collision"}   # observed: see README, "Regression suite"

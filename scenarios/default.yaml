# The nominal rock field of the Spirit landing site (k = 0.05, docs/domain.md section 1) on 30 m x 30 m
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
  # under 60 % of the image height are not obstacles; 3 s at 0.2 m/s is 0.6 m. Clusters above a
  # third of the height are not obstacles either: that is the skyline, whose features slide along
  # the sky's edge and so get small TTCs (docs/scorecard.md); a hazard rock within reach has its
  # centroid lower (a 0.3 m rock 1 m ahead: row ~100 of 280)
  avoid: {ttc_threshold_s: 3.0, roi_top: 0.33, roi_bottom: 0.6}
goal:
  kind: line          # cross x = 10 m, 20 m ahead of the start
  x_m: 10
  heading_deg: 0
limits:
  max_time_s: 240
# measured on seeds 0..7: 1 of 8 succeed, 7 collide; 9.0 false alarms per 10 m
expect: {seeds: 0..7, false_alarms_per_10m: {max: 18}}

# The nominal field (k = 0.05, Spirit/Gusev): drive 10 m.
# Observed: it crosses the line at 65 s after 15 avoidance turns. (With the earlier camera it
# touched a 9 cm rock at t = 11 s.)
name: nominal_field
seed: 32
world:
  terrain: {size_m: 30}
  rocks: {k: 0.05, d_min_m: 0.1, d_max_m: 1.5, clear_radius_m: 1.0}
rover:
  start: {x_m: -5, y_m: 0, yaw_deg: 0}
nav:
  derotate: {enabled: true}
  heading: {enabled: true, goal_deg: 0, clear_frames: 14}
  avoid: {ttc_threshold_s: 3.0, roi_bottom: 0.6}
goal: {kind: line, x_m: 5, heading_deg: 0}
limits: {max_time_s: 150}
expect: {outcome: "success"}  # measured (it collided with the earlier camera)

# Open plain, no rocks: cross the line 8 m ahead.
# Observed: 28 avoidance turns with no rock in the world (false TTC alarms) make it drive 12.8 m
# for the 8 m; it crosses the line at 84 s of the 90. (With the earlier camera, 21 turns left it
# short at the time limit.)
name: open_plain
seed: 21
world:
  terrain: {size_m: 20, rms_slope_deg: 2}
  rocks: {random: false}
rover:
  start: {x_m: -5, y_m: 0, yaw_deg: 0}
nav:
  derotate: {enabled: true}
  heading: {enabled: true, goal_deg: 0, clear_frames: 14}
  avoid: {ttc_threshold_s: 3.0, roi_bottom: 0.6}
goal: {kind: line, x_m: 3, heading_deg: 0}
limits: {max_time_s: 90}
expect: {outcome: "success"}  # measured (it timed out with the earlier camera)

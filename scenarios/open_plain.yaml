# Open plain, no rocks: cross the line 8 m ahead.
# Observed: 21 avoidance turns with no rock in the world (false TTC alarms), each followed by
# straight driving, leave it 2.6 m off course at the time limit; timeout is the recorded
# outcome, not the goal.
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
expect: {outcome: "timeout"}

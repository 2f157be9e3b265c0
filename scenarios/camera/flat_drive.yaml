# The camera's own test drive: straight at top speed across a flat, rock-free plain, scripted
# (no navigator in the loop), so that the frames differ only by the camera's translation.
# `roverloop record` scores stock OpenCV LK on these frames against the true flow
# (meta.json score.camera_reference); the same drive over rms_slope_deg: 2 is
# --set world.terrain.rms_slope_deg=2.
name: flat_drive
seed: 21
world:
  terrain: {size_m: 20, rms_slope_deg: 0.01}
  rocks: {random: false}
rover:
  start: {x_m: -5, y_m: 0, yaw_deg: 0}
drive:
  mode: script
  script: [{t_s: 0, forward: 1.0, turn: 0.0}]
goal: {kind: line, x_m: 5, heading_deg: 0}
limits: {max_time_s: 60}

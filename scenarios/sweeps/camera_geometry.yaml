# The camera's geometry, vision against the oracle: the shipped mount (12 degrees down, a
# 50-degree field of view), tilted 17 degrees down (the lowest row meets the ground 0.36 m from
# the camera, not 0.43 m) and a 65-degree field of view. The navigator is given the camera it
# has (episode set-up). Nominal field, tuning seeds 0..99, not scored (600 episodes, about
# 20 minutes on 2 cores). Result: docs/navigator.md, section 6 ("The camera's geometry").
name: camera_geometry
scenarios: [../nominal_field.yaml]
grid:
  nav.perception: [vision, oracle]
zip:
  - camera.tilt_deg: [12, 17, 12]
    camera.hfov_deg: [50, 50, 65]
seeds: 0..99
set: [limits.max_time_s=120]
timeout_s: 900

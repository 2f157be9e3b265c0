# Camera rate against rover speed (zipped with the TTC threshold so that it keeps the same
# distance, 0.6 m): does a faster rover need a faster camera? Sparse field, 20 seeds.
name: fps_x_speed
scenarios: [../sparse_field.yaml]
grid:
  camera.fps: [3.5, 7, 14]
zip:
  - rover.max_speed_mps: [0.1, 0.2, 0.3]
    nav.avoid.ttc_threshold_s: [6, 3, 2]
seeds: 0..19
set: [limits.max_time_s=200]
timeout_s: 900

# The sweep of the Slurm test: 2 x 2 configurations x 3 seeds of short episodes.
name: tiny
scenarios: [../../scenarios/open_plain.yaml]
grid:
  rover.max_speed_mps: [0.1, 0.2]
  nav.avoid.ttc_threshold_s: [2, 3]
seeds: 0..2
set: [limits.max_time_s=2.5, goal.kind=distance, goal.distance_m=0.3, world.terrain.size_m=12,
      camera.shadow_map_px=0]
timeout_s: 120

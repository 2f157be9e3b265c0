# How often does the navigator get through 10 m of rock field, by avoidance TTC threshold and
# rock abundance k? 3 x 3 configurations x 20 seeds = 180 episodes.
name: ttc_threshold_x_k
scenarios: [../nominal_field.yaml]
grid:
  nav.avoid.ttc_threshold_s: [2, 3, 4]
  world.rocks.k: [0.02, 0.05, 0.16]
seeds: 0..19
set: [limits.max_time_s=120]
timeout_s: 600

# Is the oracle's lead its feature count? Its true features lie on a grid as dense as the corner
# spacing allows (6 px: about 1700 a frame); 12 and 18 px hand it about 430 and 195, as many as
# vision tracks. Nominal field, tuning seeds 0..99, the oracle only, not scored (300 episodes,
# about 9 minutes on 2 cores). Result: docs/navigator.md, section 5 ("The oracle's coverage").
name: oracle_coverage
scenarios: [../nominal_field.yaml]
grid:
  nav.corners.min_distance_px: [6, 12, 18]
seeds: 0..99
set: [limits.max_time_s=120, nav.perception=oracle]
timeout_s: 900

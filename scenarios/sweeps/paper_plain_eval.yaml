# The paper's method as printed (nav.preset: paper) on the open plain at 1 and 3 degrees of rms
# slope, evaluation seeds 1000..1039: the `paper` rows beside plain_slopes_eval.yaml's robust
# and oracle rows in the README's table. 80 episodes, about 15 minutes on one core (the paper's
# navigator turns away from nothing, so most episodes run their whole 120 s).
name: paper_plain_eval
scenarios: [../open_plain.yaml]
grid:
  world.terrain.rms_slope_deg: [1, 3]
seeds: 1000..1039
set: [limits.max_time_s=120, nav.preset=paper]
timeout_s: 900
score: true

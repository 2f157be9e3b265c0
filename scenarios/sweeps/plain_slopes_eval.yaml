# Does the navigator turn away from nothing? The robust navigator on its own vision and on the
# oracle (the renderer's true flow, FOE, TTC and obstacles) on the open plain at 1 and 3 degrees
# of rms slope, evaluation seeds 1000..1039 (no test and no tuning run uses them): 160 episodes,
# about 10 minutes on 2 cores. The README's table of where the navigator stands comes from it and
# from field_k_eval.yaml.
name: plain_slopes_eval
scenarios: [../open_plain.yaml]
grid:
  world.terrain.rms_slope_deg: [1, 3]
  nav.perception: [vision, oracle]
seeds: 1000..1039
set: [limits.max_time_s=120]
timeout_s: 900
score: true

# The paper's method as printed (nav.preset: paper) in 10 m of rock field at k = 0.02, 0.05
# (Spirit nominal) and 0.10, evaluation seeds 1000..1039: the `paper` rows beside
# field_k_eval.yaml's robust and oracle rows in the README's table. 120 episodes, about 15
# minutes on one core.
name: paper_field_eval
scenarios: [../nominal_field.yaml]
grid:
  world.rocks.k: [0.02, 0.05, 0.10]
seeds: 1000..1039
set: [limits.max_time_s=120, nav.preset=paper]
timeout_s: 900
score: true

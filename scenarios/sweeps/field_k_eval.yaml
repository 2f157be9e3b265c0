# Does the navigator get through? The robust navigator on its own vision and on the oracle (the
# renderer's true flow, FOE, TTC and obstacles) in 10 m of rock field at k = 0.02, 0.05 (Spirit
# nominal) and 0.10, evaluation seeds 1000..1039 (no test and no tuning run uses them): 240
# episodes, about 15 minutes on 2 cores. A failure the oracle shares is the strategy's; one it
# avoids is the perception's (docs/navigator.md, section 6).
name: field_k_eval
scenarios: [../nominal_field.yaml]
grid:
  world.rocks.k: [0.02, 0.05, 0.10]
  nav.perception: [vision, oracle]
seeds: 1000..1039
set: [limits.max_time_s=120]
timeout_s: 900
score: true

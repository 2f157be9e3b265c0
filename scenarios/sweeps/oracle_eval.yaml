# Perception or strategy? The robust navigator's behaviours fed by its own vision and by the
# oracle (the renderer's true flow, FOE, TTC and obstacles), on the open plain and the nominal
# field, evaluation seeds 1000..1039 (no test and no tuning run uses them): 160 episodes, about
# 10 minutes on 2 cores. A failure the oracle shares is the strategy's; one it avoids
# is the perception's (docs/navigator.md, section 6).
name: oracle_eval
scenarios: [../open_plain.yaml, ../nominal_field.yaml]
grid:
  nav.perception: [vision, oracle]
seeds: 1000..1039
set: [limits.max_time_s=120]
timeout_s: 900
score: true

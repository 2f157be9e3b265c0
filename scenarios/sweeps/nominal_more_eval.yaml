# The nominal field's row of field_k_eval.yaml on 80 more evaluation seeds, 1040..1119 (no test
# and no tuning run uses them): the robust navigator on its own vision and on the oracle, 160
# episodes, about 10 minutes on 2 cores. With field_k_eval.yaml's 40 it gives the k = 0.05 rates
# over 120 seeds (README, "Where it stands").
name: nominal_more_eval
scenarios: [../nominal_field.yaml]
grid:
  nav.perception: [vision, oracle]
seeds: 1040..1119
set: [limits.max_time_s=120]
timeout_s: 900
score: true

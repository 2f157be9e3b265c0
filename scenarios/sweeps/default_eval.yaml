# The main job's scenario (scenarios/default.yaml: 20 m of the nominal field, 240 s) on the
# evaluation seeds 1000..1039 (no test and no tuning run uses them): the robust navigator on its
# own vision and on the oracle, 80 episodes, about 12 minutes on 2 cores (README, "Where it
# stands").
name: default_eval
scenarios: [../default.yaml]
grid:
  nav.perception: [vision, oracle]
seeds: 1000..1039
timeout_s: 900

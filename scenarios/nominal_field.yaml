# The nominal field (k = 0.05, Spirit/Gusev): drive 10 m.
base: common/field.yaml
name: nominal_field
seed: 32
world:
  rocks: {k: 0.05}
# measured on seeds 0..199 (robust preset): 152 of 200 succeed, 47 collide, 1 gets stuck; 1.35 false alarms per 10 m
expect: {seeds: 0..49, baseline_seeds: 0..199, false_alarms_per_10m: {max: 3}}

# The nominal field (k = 0.05, Spirit/Gusev): drive 10 m.
base: common/field.yaml
name: nominal_field
seed: 32
world:
  rocks: {k: 0.05}
# measured on seeds 0..199 (robust preset): 154 of 200 succeed, 43 collide, 2 get stuck, 1 tips over; 1.66 false alarms per 10 m
expect: {seeds: 0..49, baseline_seeds: 0..199, false_alarms_per_10m: {max: 3}}

# A rocky field (k = 0.16, Viking 2): failure is an acceptable, recorded outcome.
base: common/field.yaml
name: rocky_field
seed: 33
world:
  rocks: {k: 0.16}
# measured on seeds 0..7 (robust preset): 0 of 8 succeed, 8 collide; 0.0 false alarms per 10 m
expect: {seeds: 0..7, false_alarms_per_10m: {max: 5}}

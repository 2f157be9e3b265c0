# A rocky field (k = 0.16, Viking 2): failure is an acceptable, recorded outcome.
base: common/field.yaml
name: rocky_field
seed: 33
world:
  rocks: {k: 0.16}
# measured on seeds 0..7 (robust preset): 1 of 8 succeeds, 7 collide; 1.39 false alarms per 10 m
expect: {seeds: 0..7, false_alarms_per_10m: {max: 5}}

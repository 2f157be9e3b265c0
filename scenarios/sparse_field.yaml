# A sparse Golombek-Rapp field (k = 0.02, Phoenix-like): drive 10 m.
base: common/field.yaml
name: sparse_field
seed: 31
world:
  rocks: {k: 0.02}
# measured on seeds 0..7 (robust preset): 7 of 8 succeed, 1 collides
expect: {seeds: 0..7, success_rate: {min: 0.75}}

# Open plain, no rocks: cross the line 8 m ahead.
base: common/course.yaml
name: open_plain
seed: 21
goal: {kind: line, x_m: 3, heading_deg: 0}
# measured on seeds 0..199 (robust preset): 200 of 200 succeed; 0.07 false alarms per 10 m
expect: {seeds: 0..39, baseline_seeds: 0..199, success_rate: {min: 0.75}, false_alarms_per_10m: {max: 2}}

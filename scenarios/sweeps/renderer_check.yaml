# Does a change to the camera change how often the navigator gets through? The nominal field at
# two rock abundances, 12 seeds each (24 episodes, ~2 minutes on 2 cores), with the scorecard
# (false alarms judged against the ground truth).
name: renderer_check
scenarios: [../nominal_field.yaml]
grid:
  world.rocks.k: [0.02, 0.05]
seeds: 0..11
set: [limits.max_time_s=120]
timeout_s: 600
score: true  # false alarms per 10 m in summary.csv

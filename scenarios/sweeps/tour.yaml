# The README's tour: does one rock dead ahead get avoided, by avoidance TTC threshold?
# 3 configurations x 6 seeds = 18 short episodes (about half a minute on 2 cores). The exit
# trigger is off, so that the threshold alone decides (with it on, its 1.4 s get the rover past
# the rock in 5 of 6 at 1.5 s, 4 of 6 at 3 s and 6 of 6 at 4.5 s).
name: tour
scenarios: [../rock_ahead.yaml]
grid:
  nav.avoid.ttc_threshold_s: [1.5, 3, 4.5]
seeds: 0..5
set: [nav.avoid.exit_time_s=0]
timeout_s: 300

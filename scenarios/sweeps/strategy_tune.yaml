# The strategy's own knobs, with the oracle's perception so that only the strategy is judged:
# the avoidance threshold, the straight leg after a manoeuvre and the turn's hold, one at a time
# against the robust preset's values, at k = 0.10 on tuning seeds 0..29 (120 episodes, about
# 20 minutes on one core). Result: docs/navigator.md, section 6.
name: strategy_tune
scenarios: [../nominal_field.yaml]
zip:
  - nav.avoid.ttc_threshold_s: [3, 4.5, 3, 3]
    nav.heading.clear_frames: [14, 14, 35, 14]
    nav.avoid.hold_frames: [3, 3, 3, 8]
seeds: 0..29
set: [limits.max_time_s=120, world.rocks.k=0.10, nav.perception=oracle]
timeout_s: 900
score: true

# The straight leg after a manoeuvre and the turn back to the goal heading, with vision: the
# preset's 14 frames and 1.5 per radian against a shorter leg, two longer ones and a gentler
# return. Nominal field, tuning seeds 0..99, not scored (500 episodes, about 16 minutes on 2
# cores). Result: docs/navigator.md, section 5 ("The straight leg and the turn back").
name: straight_leg
scenarios: [../nominal_field.yaml]
zip:
  - nav.heading.clear_frames: [14, 7, 21, 28, 14]
    nav.heading.gain_per_rad: [1.5, 1.5, 1.5, 1.5, 0.75]
seeds: 0..99
set: [limits.max_time_s=120]
timeout_s: 900

# What an episode costs besides its frames: 20 episodes of 1 s (7 frames) on the open plain.
# `time ./build/roverloop sweep scenarios/sweeps/bench_setup.yaml --jobs 1`, against the same with
# ROVERLOOP_EPISODE_EXEC=1 (docs/benchmarks.md, set-up per episode).
name: bench_setup
scenarios: [../open_plain.yaml]
grid:
  nav.perception: [vision]
seeds: 0..19
set: [limits.max_time_s=1]

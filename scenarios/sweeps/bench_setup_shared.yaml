# What an episode's set-up costs when the configurations of a sweep share a world: 10 seeds of 1 s
# (7 frames) on the open plain and the default rock field, each with the vision and the oracle
# navigator. `time ./build/roverloop sweep scenarios/sweeps/bench_setup_shared.yaml --jobs 1`,
# against the same with --no-bake-cache (docs/benchmarks.md, set-up per episode).
name: bench_setup_shared
scenarios: [../open_plain.yaml, ../default.yaml]
grid:
  nav.perception: [vision, oracle]
seeds: 0..9
set: [limits.max_time_s=1]

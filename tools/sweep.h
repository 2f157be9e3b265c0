// Parameter sweeps: a sweep file names base scenarios, a grid of dotted parameter paths (and
// optional zipped axes) and seeds; every (configuration, seed) is one episode, run isolated in
// its own `roverloop run` process. Results are appended durably to episodes.jsonl; a summary per
// configuration gives the success rate with its 95 % Wilson interval.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "tools/stats.h"

namespace roverloop {

// Parameter overrides: (dotted path, value) pairs.
using Overrides = std::vector<std::pair<std::string, std::string>>;
// Replaces `combos` by every combination of one of them with one entry of `axis` (in order:
// the earlier axes vary slowest). `record --vary` and the sweep grid use it.
void extend_product(std::vector<Overrides>& combos, const std::vector<Overrides>& axis);

struct SweepConfig {  // one combination of parameters on one base scenario
  int id = 0;
  std::string scenario;                                     // file path
  std::vector<std::pair<std::string, std::string>> params;  // path, value (the swept ones)
  // the fully resolved scenario (seed aside) and how it runs: an episode's record carries it,
  // so a result is never counted for a configuration that has changed since it ran
  std::string hash;
};

struct SweepEpisode {
  int index = 0;  // position in the full, deterministic episode order
  int config = 0;
  int seed = 0;
  std::string key() const;  // "c0003-s0012"
};

// What the command line adds to a sweep file: overrides applied after the file's own `set`, and
// seeds in place of the file's. They are part of the sweep's identity (its hash), so a resumed
// run or a merge of shards must give the same.
struct SweepCli {
  std::vector<std::string> set;  // path.to.field=value
  std::string seeds;             // "A..B" or "a,b,c"; empty: the file's
};

struct SweepSpec {
  std::string file, name, hash;  // hash of the spec's text and of cli (identity for resume and
                                 // merge)
  SweepCli cli;                  // the command line's additions
  std::vector<std::string> set;  // fixed overrides for every episode, the file's then cli's
  std::vector<SweepConfig> configs;
  std::vector<int> seeds;
  std::vector<std::string> axes;  // swept parameter paths, grid first, in file order
  size_t last_group = 1;          // the last entries of axes that move together: 1 for a grid
                                  // axis, a zip group's size when the last axis is one of it
  // wall-time limit of one episode's process, s: an episode still running then is a "hang"
  static constexpr double kMinTimeoutS = 1;       // shorter: every episode would "hang" in set-up
  static constexpr double kMaxTimeoutS = 604800;  // one week
  double timeout_s = 600;                         // kMinTimeoutS .. kMaxTimeoutS
  // a sweep's size: every configuration is loaded (about a millisecond each) and every episode
  // listed before anything runs; a million episodes are months of machine time
  static constexpr double kMaxConfigurations = 100000;
  static constexpr double kMaxEpisodes = 1000000;
  bool score = false;     // episodes run with the perception scorecard (run --score)
  double max_time_s = 0;  // the longest episode limit over the configurations (for --plan)
  // the episode folders of every episode run to its time limit, MB (an upper bound: episodes
  // that end early write less)
  double log_mb = 0;
  // an episode's perception.jsonl per simulated minute, MB, as measured on the rock field with
  // the scorecard (docs/sweeps.md; without it an episode writes about four fifths of that): the
  // navigator's own features, and the oracle's denser grid
  static constexpr double kLogMbPerMin = 8, kOracleLogMbPerMin = 80;
  // the rest of an episode's folder (its map.png, trajectory and summary), MB
  static constexpr double kEpisodeFolderMb = 1;
  std::vector<SweepEpisode> episodes() const;
};

// Reads and validates the sweep file: unknown keys, an empty grid, a bad seed range, a
// parameter path the scenarios do not have or a scenario that fails to load are InputErrors
// naming the file and the fix. Every configuration is loaded once here, before anything runs.
// `cli` adds overrides and replaces the seeds; its errors name the option.
SweepSpec load_sweep(const std::string& path, const SweepCli& cli = {});

// "A..B" or a YAML list of integers.
std::vector<int> parse_seeds(const std::string& text, const std::string& where);
// "A..B" or "a,b,c" (whole numbers 0 .. 2^31 - 1, each once), as the command line gives them.
std::vector<int> parse_seed_option(const std::string& text, const std::string& where);

// The per-configuration summary of the episode records (one JSON object per episode), as CSV
// rows in configuration order; identical for the same records in any order.
std::string summary_csv(const SweepSpec& spec, const std::vector<nlohmann::json>& records);
// Each configuration against its base, seed by seed: the base is the configuration with the same
// scenario, the same values on every axis but the last (a zip group counts as one axis), and the
// last axis's first value (so a sweep compares along its last axis: put the parameter under test
// last). Only seeds whose episodes both ran to an outcome of the simulation count (a crash or a
// hang is no evidence about the navigator). `won` and `lost` are the seeds that succeed in one
// of the two only; `p` is the two-sided exact sign test on them (McNemar's): how likely a split
// at least this uneven is when the two have one success rate.
struct PairedComparison {
  int base = -1;  // -1: this configuration is a base itself
  int seeds = 0;  // seeds run in both
  std::vector<int> won, lost;
  double p = 1.0;
};
std::vector<PairedComparison> paired_comparisons(const SweepSpec& spec,
                                                 const std::vector<nlohmann::json>& records);

// The same as a table for the terminal, with the paired comparisons under it.
std::string summary_table(const SweepSpec& spec, const std::vector<nlohmann::json>& records);

// Whether an episode record is of a simulation that ran to its outcome: a process that crashed,
// hung, ran out of memory or failed (a full disk, say) carries no metrics.
bool ran_to_outcome(const nlohmann::json& record);
// "" when every episode ran to its outcome; otherwise what did not, by kind, with one episode's
// message (the first line of its stderr, or its cause) and the fix.
std::string unfinished_note(const std::vector<nlohmann::json>& records);

}  // namespace roverloop

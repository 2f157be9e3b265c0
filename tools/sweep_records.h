// The episode log of a sweep, episodes.jsonl: one JSON record per finished episode, appended
// durably as each one ends. `sweep --resume` and `sweep merge` read it back; every record is
// checked against the sweep as it resolves now, so results are never counted twice, never
// mixed from two versions of a sweep file or base scenario, and never relabelled.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "tools/sweep.h"

namespace roverloop {

struct EpisodeLog {
  std::vector<nlohmann::json> records;  // in file order, one per episode key
  std::vector<size_t> lines;            // each record's line in the file (from 1)
  size_t duplicates = 0;                // later records of a key already read: dropped
  size_t torn_bytes = 0;                // an unfinished last line (a kill mid-write): cut off
};

// Parses the text of an episode log. A complete line that is not a record of the expected
// shape (a JSON object with key, index, config, seed, outcome and config_hash, metrics and
// score as `sweep` writes them) is an InputError naming `file`, the line and the fix.
EpisodeLog parse_episode_log(std::string_view text, const std::string& file);

// Reads the log at `path` (none there: empty). With `repair`, a torn last line is cut off the
// file and dropped duplicates are removed from it (rewritten atomically).
EpisodeLog read_episode_log(const std::filesystem::path& path, bool repair);

// Writes `records` to `path` as the whole log, one line each, atomically.
void write_episode_log(const std::filesystem::path& path,
                       const std::vector<nlohmann::json>& records);

// Every record must be an episode of `spec` that ran with the configuration it resolves to now
// (its config_hash): otherwise an InputError naming the file and line, the episode, the base
// scenario and the fix (the sweep file or a base scenario changed since it ran, or the folder
// holds another sweep's results).
void check_episode_log(const SweepSpec& spec, const EpisodeLog& log, const std::string& file);

}  // namespace roverloop

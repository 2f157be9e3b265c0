// Baselines of a regression run: what one keeps (counts, per-seed outcomes and frame hashes),
// reading one back checked, and comparing a run with it (a drop of a success rate, a rise of
// the false alarms, and with --exact any episode whose frames differ).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tools/regress_case.h"

namespace roverloop {

// The baseline file's content for a run: per scenario its counts and, per seed, the outcome and
// (for the gate's seeds) the per-frame hashes.
nlohmann::json baseline_json(const std::vector<Case>& cases);

// The baseline at `path`; an InputError for a file that cannot be read or is not a baseline.
nlohmann::json read_baseline(const std::string& path);

// Compares each case with the baseline `b` (read from `path`), prints a line per case, and fails
// the case on a significant drop of its success rate (one-sided Fisher exact test at its level)
// or rise of its false alarms per distance; with `exact`, on any episode whose frames differ,
// naming the first differing frame.
void compare_with_baseline(const std::string& path, bool exact, const nlohmann::json& b,
                           std::vector<Case>& cases);

}  // namespace roverloop

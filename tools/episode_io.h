// The files of one episode: summary.json (outcome, cause, metrics, scenario hash, versions) and
// trajectory.csv (one row per camera frame). `run`, `regress` and `sweep` share them.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "sim/episode.h"
#include "sim/scorecard.h"

namespace roverloop {

// The deterministic part (outcome, cause, metrics) under "outcome"/"cause"/"metrics"; wall-clock
// figures under "timing"; provenance under "scenario" and "versions".
nlohmann::json summary_json(const sim::EpisodeResult& r, const sim::Scenario& s,
                            const std::string& scenario_file);

// The perception scorecard's summary (summary.json "score", meta.json "score") and one frame's
// score (perception.jsonl "score").
nlohmann::json score_json(const sim::ScoreSummary& s);
nlohmann::json frame_score_json(const sim::FrameScore& f);
// The score's headline figures in a few lines on stdout.
void print_score(const nlohmann::json& score);

// Written whole or not at all (tools/output_file.h); throws InputError naming the file when it
// cannot be written.
void write_trajectory_csv(const std::string& path, const std::vector<sim::TrajectoryRow>& rows);
void write_json(const std::string& path, const nlohmann::json& j);

// roverloop's version and the git commit it was configured from ("unknown" outside a checkout).
const char* roverloop_version();
const char* roverloop_git();
nlohmann::json library_versions(const std::string& gl_info);

}  // namespace roverloop

// The regression suite's report: one self-contained HTML page a reviewer reads in a minute.
// Per scenario: pass or fail, the expectation and what was measured, the success rate with its
// Wilson interval drawn against the bound and the baseline, a thumbnail of an episode's map
// (the first that did not succeed, else the first), links to the episodes that did not succeed
// (their summary, map and, with `regress --videos`, overlay video), and the seeds whose
// outcome changed from the baseline. Thumbnails are embedded; links are relative to the page,
// into the suite's output folder.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace roverloop {

// Text made safe inside XML or HTML elements and double-quoted attributes.
std::string markup_escape(const std::string& s);

// `results`: regress.json's array; `baseline`: a --save-baseline file's JSON (null: none);
// `out`: the suite's output folder (the episodes' folders). Writes `dir`/index.html.
void write_regress_report(const std::filesystem::path& dir, const nlohmann::json& results,
                          const nlohmann::json& baseline, const std::filesystem::path& out);

}  // namespace roverloop

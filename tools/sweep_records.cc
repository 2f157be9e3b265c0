#include "tools/sweep_records.h"

#include <fstream>
#include <map>
#include <set>

#include "tools/input_error.h"
#include "tools/output_file.h"

namespace roverloop {
namespace fs = std::filesystem;

namespace {

// What is wrong with a record's shape ("" when nothing): the fields summary_csv reads, with
// the types `sweep` writes.
std::string shape_error(const nlohmann::json& r) {
  if (!r.is_object()) return "not a JSON object";
  for (const char* k : {"key", "outcome", "config_hash"})
    if (!r.contains(k) || !r[k].is_string()) return std::string("no text field '") + k + "'";
  for (const char* k : {"index", "config", "seed"})
    if (!r.contains(k) || !r[k].is_number_integer() || r[k].get<long long>() < 0)
      return std::string("no whole-number field '") + k + "'";
  if (r.contains("metrics") && !r["metrics"].is_null()) {
    if (!r["metrics"].is_object()) return "'metrics' is not an object";
    for (const char* k : {"distance_m", "speed_m_per_h", "path_ratio"})
      if (!r["metrics"].contains(k) || !r["metrics"][k].is_number())
        return std::string("metrics has no number '") + k + "'";
  }
  if (r.contains("score") && !r["score"].is_null()) {
    if (!r["score"].is_object()) return "'score' is not an object";
    for (const char* k : {"false_alarms", "missed_hazards"})
      if (!r["score"].contains(k) || !r["score"][k].is_number_integer())
        return std::string("score has no whole number '") + k + "'";
    if (!r["score"].contains("flow_over_3px") || !r["score"]["flow_over_3px"].is_number())
      return "score has no number 'flow_over_3px'";
  }
  return "";
}

}  // namespace

EpisodeLog parse_episode_log(std::string_view text, const std::string& file) {
  EpisodeLog log;
  const size_t end = text.rfind('\n');
  const size_t keep = end == std::string_view::npos ? 0 : end + 1;
  log.torn_bytes = text.size() - keep;
  std::set<std::string> keys;
  size_t line = 0;
  for (size_t a = 0; a < keep;) {
    const size_t b = text.find('\n', a);
    const std::string_view l = text.substr(a, b - a);
    a = b + 1;
    ++line;
    if (l.empty()) continue;
    nlohmann::json r;
    std::string problem;
    try {
      r = nlohmann::json::parse(l);
      problem = shape_error(r);
    } catch (const nlohmann::json::exception&) {
      problem = "not JSON";
    }
    if (!problem.empty())
      throw InputError(file + ":" + std::to_string(line) + ": not an episode record (" + problem +
                       "); delete this line (its episode runs again on --resume) or choose "
                       "another --out");
    if (!keys.insert(r["key"].get<std::string>()).second) {
      ++log.duplicates;
      continue;
    }
    log.records.push_back(std::move(r));
    log.lines.push_back(line);
  }
  return log;
}

EpisodeLog read_episode_log(const fs::path& path, bool repair) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  in.close();
  EpisodeLog log = parse_episode_log(text, path.string());
  if (repair && log.duplicates > 0) {
    write_episode_log(path, log.records);
  } else if (repair && log.torn_bytes > 0) {
    fs::resize_file(path, text.size() - log.torn_bytes);
  }
  return log;
}

void write_episode_log(const fs::path& path, const std::vector<nlohmann::json>& records) {
  OutputFile out(path.string());
  for (const nlohmann::json& r : records) out << r.dump() << "\n";
  out.commit();
}

void check_episode_log(const SweepSpec& spec, const EpisodeLog& log, const std::string& file) {
  std::map<std::string, SweepEpisode> episodes;
  for (const SweepEpisode& e : spec.episodes()) episodes[e.key()] = e;
  for (size_t i = 0; i < log.records.size(); ++i) {
    const nlohmann::json& r = log.records[i];
    const std::string at =
        file + ":" + std::to_string(log.lines[i]) + ": episode " + r["key"].get<std::string>();
    const auto it = episodes.find(r["key"]);
    if (it == episodes.end() || r["index"] != it->second.index ||
        r["config"] != it->second.config || r["seed"] != it->second.seed)
      throw InputError(at + " is not an episode of " + spec.file +
                       ": the folder holds another sweep's results; choose another --out");
    const SweepConfig& c = spec.configs[static_cast<size_t>(it->second.config)];
    if (r["config_hash"] != c.hash)
      throw InputError(at + " ran with another configuration (" +
                       r["config_hash"].get<std::string>() + ", now " + c.hash + "): " + spec.file +
                       " or its base scenario " + c.scenario +
                       " changed since, or the folder holds another sweep's results; restore "
                       "the files, or choose another --out to run the sweep as it is now");
  }
}

}  // namespace roverloop

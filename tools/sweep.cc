#include "tools/sweep.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "sim/scenario_file.h"
#include "tools/input_error.h"
#include "tools/scenario_io.h"

namespace roverloop {
namespace fs = std::filesystem;

std::string SweepEpisode::key() const {
  char b[32];
  std::snprintf(b, sizeof b, "c%04d-s%04d", config, seed);
  return b;
}

std::vector<SweepEpisode> SweepSpec::episodes() const {
  std::vector<SweepEpisode> v;
  for (const SweepConfig& c : configs)
    for (int s : seeds) v.push_back({static_cast<int>(v.size()), c.id, s});
  return v;
}

namespace {
// A seed written out: a whole number 0 .. 2^31 - 1; -1 for anything else.
int whole_seed(const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno == ERANGE || v < 0 ||
      v > std::numeric_limits<int>::max())
    return -1;
  return static_cast<int>(v);
}
}  // namespace

std::vector<int> parse_seeds(const std::string& text, const std::string& where) {
  const size_t dots = text.find("..");
  if (dots == std::string::npos)
    throw InputError(where + ": seeds must be A..B (integers, A <= B) or a list of integers");
  try {
    size_t ua = 0, ub = 0;
    const std::string a = text.substr(0, dots), b = text.substr(dots + 2);
    const long lo = std::stol(a, &ua), hi = std::stol(b, &ub);
    if (ua != a.size() || ub != b.size() || lo < 0 || hi < lo || hi > 2147483647 ||
        hi - lo >= 1000000)
      throw std::invalid_argument("range");
    std::vector<int> v;
    for (long i = lo; i <= hi; ++i) v.push_back(static_cast<int>(i));
    return v;
  } catch (const std::exception&) {
    throw InputError(where + ": seeds '" + text +
                     "' is not a range: write A..B with 0 <= A <= B (at most 10^6 seeds)");
  }
}

std::vector<int> parse_seed_option(const std::string& text, const std::string& where) {
  if (text.find("..") != std::string::npos) return parse_seeds(text, where);
  std::vector<int> v;
  std::set<int> distinct;
  std::istringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    const int n = whole_seed(item);
    if (n < 0)
      throw InputError(where + " '" + text + "': '" + item +
                       "' is not a seed; give A..B or a,b,c with whole numbers 0 .. 2147483647");
    if (!distinct.insert(n).second)
      throw InputError(where + " '" + text + "': seed " + item + " is given twice");
    v.push_back(n);
  }
  if (v.empty() || text.back() == ',')
    throw InputError(where + " '" + text + "': give A..B or a,b,c");
  return v;
}

void extend_product(std::vector<Overrides>& combos, const std::vector<Overrides>& axis) {
  std::vector<Overrides> next;
  for (const Overrides& c : combos)
    for (const Overrides& a : axis) {
      next.push_back(c);
      next.back().insert(next.back().end(), a.begin(), a.end());
    }
  combos = std::move(next);
}

namespace {

std::string scalar_text(const YAML::Node& n) { return n.IsScalar() ? n.Scalar() : ""; }

// the values of one axis: a YAML list of scalars
std::vector<std::string> axis_values(const YAML::Node& n, const std::string& file,
                                     const std::string& path) {
  std::vector<std::string> v;
  if (!n.IsSequence())
    throw InputError(sim::where(file, n) + ": " + path + " needs a list of values, e.g. [1, 2, 3]");
  for (const YAML::Node& x : n) {
    if (!x.IsScalar())
      throw InputError(sim::where(file, x) + ": " + path + ": each value must be a number or word");
    v.push_back(x.Scalar());
  }
  if (v.empty())
    throw InputError(sim::where(file, n) + ": " + path + " has no values: the grid is empty");
  return v;
}

// timeout_s: a number of seconds within SweepSpec's documented range
double timeout_value(const YAML::Node& n, const std::string& file) {
  double v = std::nan("");
  if (n.IsScalar()) {
    char* end = nullptr;
    v = std::strtod(n.Scalar().c_str(), &end);
    if (n.Scalar().empty() || *end != '\0') v = std::nan("");
  }
  if (!(v >= SweepSpec::kMinTimeoutS && v <= SweepSpec::kMaxTimeoutS)) {
    std::ostringstream os;
    os << sim::where(file, n) << ": timeout_s = " << (n.IsScalar() ? n.Scalar() : "(not a value)")
       << " is not a wall-time limit: give seconds from " << SweepSpec::kMinTimeoutS << " to "
       << SweepSpec::kMaxTimeoutS;
    throw InputError(os.str());
  }
  return v;
}

// refuses a grid that an axis of `values` would grow past SweepSpec::kMaxConfigurations,
// before the product is built
void check_grid_size(size_t configurations, size_t values, const YAML::Node& at,
                     const std::string& file) {
  if (static_cast<double>(configurations) * static_cast<double>(values) <=
      SweepSpec::kMaxConfigurations)
    return;
  std::ostringstream os;
  os << sim::where(file, at) << ": the grid grows past " << SweepSpec::kMaxConfigurations
     << " configurations here (" << configurations << " x " << values
     << "); split the sweep into several files, or use fewer values";
  throw InputError(os.str());
}

// one seed of a seeds list: a whole number 0 .. 2^31 - 1
int seed_value(const YAML::Node& n, const std::string& file) {
  const int v = n.IsScalar() ? whole_seed(n.Scalar()) : -1;
  if (v < 0)
    throw InputError(sim::where(file, n) + ": seeds: '" + (n.IsScalar() ? n.Scalar() : "") +
                     "' is not a seed: give whole numbers 0 .. 2147483647");
  return v;
}

}  // namespace

namespace {

// The scenario files (relative to the sweep file's folder) and the seeds.
void read_scenarios_and_seeds(const YAML::Node& root, const std::string& path, SweepSpec& spec,
                              std::vector<std::string>& scenarios) {
  if (!root["scenarios"] || !root["scenarios"].IsSequence() || root["scenarios"].size() == 0)
    throw InputError(path + ": 'scenarios' must list one or more scenario files");
  for (const YAML::Node& s : root["scenarios"]) {
    if (!s.IsScalar())
      throw InputError(sim::where(path, s) + ": scenarios: each item is a scenario file name");
    fs::path p = s.Scalar();
    if (p.is_relative()) p = fs::path(path).parent_path() / p;
    scenarios.push_back(p.lexically_normal().string());
  }
  if (!root["seeds"]) throw InputError(path + ": 'seeds' is required, e.g. seeds: 0..99");
  if (root["seeds"].IsSequence()) {
    for (const YAML::Node& s : root["seeds"]) spec.seeds.push_back(seed_value(s, path));
    if (spec.seeds.empty()) throw InputError(sim::where(path, root["seeds"]) + ": no seeds");
    const std::set<int> distinct(spec.seeds.begin(), spec.seeds.end());
    if (distinct.size() != spec.seeds.size())
      throw InputError(sim::where(path, root["seeds"]) +
                       ": a seed appears twice in the list; give each once");
  } else {
    spec.seeds = parse_seeds(root["seeds"].Scalar(), sim::where(path, root["seeds"]));
  }
}

// Where a swept path is given ("file:line: grid" or "... zip"), and its group: a grid axis is
// a group of its own, a zip group's paths share one.
struct AxisPlace {
  std::string where;
  int group = 0;
};
using AxisPlaces = std::map<std::string, AxisPlace>;

// The combinations: grid axes (product) then zip groups (paired values, product with the rest).
std::vector<Overrides> read_combinations(const YAML::Node& root, const std::string& path,
                                         SweepSpec& spec, AxisPlaces& axis_where) {
  std::vector<Overrides> combos{{}};
  const YAML::Node grid = root["grid"];
  if (grid && !grid.IsMap())
    throw InputError(sim::where(path, grid) + ": grid maps paths to lists");
  if (grid)
    for (const auto& kv : grid) {
      const std::string p = kv.first.Scalar();
      std::vector<Overrides> axis;
      for (const std::string& v : axis_values(kv.second, path, p)) axis.push_back({{p, v}});
      spec.axes.push_back(p);
      if (p == "seed")
        throw InputError(sim::where(path, kv.first) +
                         ": the seed is not an axis: give the seeds with seeds:");
      axis_where[p] = {sim::where(path, kv.first) + ": grid", static_cast<int>(axis_where.size())};
      spec.last_group = 1;
      check_grid_size(combos.size(), axis.size(), kv.second, path);
      extend_product(combos, axis);
    }
  if (root["zip"] && !root["zip"].IsSequence())
    throw InputError(sim::where(path, root["zip"]) +
                     ": zip is a list of groups, each mapping paths to lists of one length");
  if (root["zip"])
    for (const YAML::Node& group : root["zip"]) {
      const int zip_group = static_cast<int>(axis_where.size());  // a number no group has yet
      if (!group.IsMap())
        throw InputError(sim::where(path, group) + ": each zip group maps paths to lists");
      size_t len = 0;
      std::vector<std::pair<std::string, std::vector<std::string>>> cols;
      for (const auto& kv : group) {
        cols.push_back({kv.first.Scalar(), axis_values(kv.second, path, kv.first.Scalar())});
        if (len && cols.back().second.size() != len)
          throw InputError(sim::where(path, kv.second) + ": zipped lists must have one length");
        len = cols.back().second.size();
        spec.axes.push_back(kv.first.Scalar());
        if (kv.first.Scalar() == "seed")
          throw InputError(sim::where(path, kv.first) +
                           ": the seed is not an axis: give the seeds with seeds:");
        axis_where[kv.first.Scalar()] = {sim::where(path, kv.first) + ": zip", zip_group};
      }
      spec.last_group = cols.size();
      std::vector<Overrides> axis(len);
      for (size_t i = 0; i < len; ++i)
        for (const auto& [p, vals] : cols) axis[i].push_back({p, vals[i]});
      check_grid_size(combos.size(), axis.size(), group, path);
      if (!axis.empty()) extend_product(combos, axis);
    }
  if (spec.axes.empty())
    throw InputError(path + ": the grid is empty: give grid: {path.to.field: [v1, v2]} (or zip)");

  return combos;
}

// Whether one dotted path holds the other (or is it): an override of either touches both.
bool overlaps(const std::string& a, const std::string& b) {
  const std::string& shorter = a.size() <= b.size() ? a : b;
  const std::string& longer = a.size() <= b.size() ? b : a;
  return longer.compare(0, shorter.size(), shorter) == 0 &&
         (longer.size() == shorter.size() || longer[shorter.size()] == '.');
}

// Each episode's overrides are the fixed ones, then its configuration's values, then its seed: a
// fixed override of a swept field (or of a section that holds one) or of the seed would be
// replaced without a word.
void check_set_against_axes(const SweepSpec& spec, const std::vector<std::string>& set_where,
                            const AxisPlaces& axis_where, const std::string& path) {
  for (size_t i = 0; i < spec.set.size(); ++i) {
    const std::string field = spec.set[i].substr(0, spec.set[i].find('='));
    if (field == "seed")
      throw InputError(set_where[i] + ": each episode's seed is one of the sweep's seeds, which " +
                       "would replace this one; give the seeds with seeds: in " + path +
                       " or with --seeds");
    for (const auto& [axis, place] : axis_where)
      if (overlaps(field, axis))
        throw InputError(set_where[i] + ": " + axis + " is swept (" + place.where +
                         "), whose values would replace this one; keep one of the two");
  }
}

// Counted before anything is built: configurations x scenarios x seeds.
void check_sweep_size(size_t combos, size_t scenarios, size_t seeds, const std::string& path) {
  const double episodes =
      static_cast<double>(combos) * static_cast<double>(scenarios) * static_cast<double>(seeds);
  if (static_cast<double>(combos) * static_cast<double>(scenarios) >
          SweepSpec::kMaxConfigurations ||
      episodes > SweepSpec::kMaxEpisodes) {
    std::ostringstream os;
    os << path << ": " << combos * scenarios << " configurations x " << seeds
       << " seeds = " << episodes << " episodes; a sweep has at most "
       << SweepSpec::kMaxConfigurations << " configurations and " << SweepSpec::kMaxEpisodes
       << " episodes: split it into several sweep files, or use fewer values or seeds";
    throw InputError(os.str());
  }
}

// A configuration that does not load, said of the grid's value (or the zip group's values) that
// breaks it when the fixed overrides load by themselves (a field the scenario does not have, a
// value out of range); otherwise of the configuration as a whole.
[[noreturn]] void configuration_error(const std::string& scenario, const Overrides& c,
                                      const std::string& error, const SweepSpec& spec,
                                      const AxisPlaces& axis_where, const std::string& path) {
  const std::string configuration =
      path + ": configuration " + std::to_string(spec.configs.size()) + " does not load: ";
  try {
    load_scenario(scenario, spec.set, true);
  } catch (const InputError&) {
    throw InputError(configuration + error);  // the fixed overrides' own fault
  }
  std::map<int, Overrides> groups;  // the configuration's values, a zip group's together
  for (const auto& [p, v] : c) groups[axis_where.at(p).group].push_back({p, v});
  for (const auto& [group, values] : groups) {
    std::vector<std::string> set = spec.set;
    std::string told;
    for (const auto& [p, v] : values) {
      set.push_back(p + "=" + v);
      told += (told.empty() ? "" : ", ") + p + ": " + v;
    }
    try {
      load_scenario(scenario, set, true);
    } catch (const InputError& e) {
      // the message of an override names the scenario file "(a --set override)": here it is
      // the grid's value
      std::string why = e.what();
      const std::string mark = "(a --set override): ";
      if (const size_t at = why.find(mark); at != std::string::npos)
        why = why.substr(at + mark.size());
      throw InputError(axis_where.at(values.front().first).where + ": " + told +
                       " does not load in " + scenario + ": " + why);
    }
  }
  throw InputError(configuration + error);  // only values of several axes together fail
}

// Every configuration must load: unknown paths and bad values are found now.
void resolve_configurations(const std::vector<std::string>& scenarios,
                            const std::vector<Overrides>& combos, const std::string& path,
                            const AxisPlaces& axis_where, SweepSpec& spec) {
  for (const std::string& sc : scenarios)
    for (const auto& c : combos) {
      std::vector<std::string> set = spec.set;
      for (const auto& [p, v] : c) set.push_back(p + "=" + v);
      sim::Scenario s;
      try {
        s = load_scenario(sc, set, true);
      } catch (const InputError& e) {
        configuration_error(sc, c, e.what(), spec, axis_where, path);
      }
      spec.max_time_s = std::max(spec.max_time_s, s.limits.max_time_s);
      spec.log_mb += static_cast<double>(spec.seeds.size()) *
                     (s.limits.max_time_s / 60 *
                          (s.nav.perception == "oracle" ? SweepSpec::kOracleLogMbPerMin
                                                        : SweepSpec::kLogMbPerMin) +
                      SweepSpec::kEpisodeFolderMb);
      s.seed = 0;  // each episode sets its own
      const std::string hash =
          hash_hex(sim::dump_scenario(s) + (spec.score ? "run: --score\n" : "run:\n"));
      spec.configs.push_back({static_cast<int>(spec.configs.size()), sc, c, hash});
    }
}

SweepSpec read_sweep(const std::string& path, const SweepCli& cli) {
  SweepSpec spec;
  spec.file = path;
  spec.cli = cli;
  if (fs::is_directory(path))
    throw InputError(path + ": is a folder; give a sweep file (e.g. scenarios/sweeps/*.yaml)");
  if (!fs::exists(path))
    throw InputError(path + ": no such sweep file (sweep files live in scenarios/sweeps/)");
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot read the sweep file");
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  // the command line's additions count in the identity; without them it is the file's alone
  std::string identity = text;
  for (const std::string& o : cli.set) identity += "\n--set " + o;
  if (!cli.seeds.empty()) identity += "\n--seeds " + cli.seeds;
  spec.hash = hash_hex(identity);
  YAML::Node root;
  try {
    root = sim::parse_yaml_document(text, path);
  } catch (const sim::ScenarioError& e) {
    throw InputError(e.what());
  }
  if (!root.IsMap()) throw InputError(path + ": a sweep file is a YAML mapping");
  const std::set<std::string> known = {"name",  "scenarios", "grid",      "zip",
                                       "seeds", "set",       "timeout_s", "score"};
  for (const auto& kv : root)
    if (!known.count(kv.first.Scalar()))
      throw InputError(sim::where(path, kv.first) + ": unknown key '" + kv.first.Scalar() +
                       "'; allowed: name, scenarios, grid, zip, seeds, set, timeout_s, score");
  spec.name = root["name"] ? scalar_text(root["name"]) : fs::path(path).stem().string();
  if (root["timeout_s"]) spec.timeout_s = timeout_value(root["timeout_s"], path);
  if (root["score"]) {
    try {
      spec.score = root["score"].as<bool>();
    } catch (const YAML::Exception&) {
      throw InputError(sim::where(path, root["score"]) + ": score must be true or false");
    }
  }
  // where each of spec.set's entries comes from: the file's line, or the command line
  std::vector<std::string> set_where;
  if (root["set"] && !root["set"].IsSequence())
    throw InputError(sim::where(path, root["set"]) +
                     ": set is a list: set: [path.to.field=value, ...]");
  if (root["set"])
    for (const YAML::Node& s : root["set"]) {
      if (!s.IsScalar())
        throw InputError(sim::where(path, s) + ": set: each item is one path.to.field=value");
      spec.set.push_back(s.Scalar());
      set_where.push_back(sim::where(path, s) + ": set: '" + s.Scalar() + "'");
    }
  for (const std::string& o : cli.set) {
    const size_t eq = o.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InputError("--set '" + o + "': give path.to.field=value");
    spec.set.push_back(o);
    set_where.push_back("--set '" + o + "'");
  }

  std::vector<std::string> scenarios;
  read_scenarios_and_seeds(root, path, spec, scenarios);
  if (!cli.seeds.empty()) spec.seeds = parse_seed_option(cli.seeds, "--seeds");
  AxisPlaces axis_where;
  const std::vector<Overrides> combos = read_combinations(root, path, spec, axis_where);
  check_set_against_axes(spec, set_where, axis_where, path);
  check_sweep_size(combos.size(), scenarios.size(), spec.seeds.size(), path);
  resolve_configurations(scenarios, combos, path, axis_where, spec);
  return spec;
}

}  // namespace

SweepSpec load_sweep(const std::string& path, const SweepCli& cli) {
  try {
    return read_sweep(path, cli);
  } catch (const YAML::Exception& e) {  // a value where a list or mapping belongs, or the reverse
    throw InputError(path + (e.mark.line >= 0 ? ":" + std::to_string(e.mark.line + 1) : "") +
                     ": not the structure of a sweep file (" + e.msg +
                     "); see scenarios/sweeps/ for examples");
  }
}

bool ran_to_outcome(const nlohmann::json& j) {
  return j.contains("metrics") && j["metrics"].is_object();
}

std::string unfinished_note(const std::vector<nlohmann::json>& records) {
  std::map<std::string, int> kinds;
  const nlohmann::json* first = nullptr;
  for (const nlohmann::json& r : records) {
    if (ran_to_outcome(r)) continue;
    ++kinds[r["outcome"].get<std::string>()];
    if (!first || r["index"].get<int>() < (*first)["index"].get<int>()) first = &r;
  }
  if (!first) return "";
  int n = 0;
  std::string by_kind;
  for (const auto& [kind, count] : kinds) {
    n += count;
    by_kind.append(by_kind.empty() ? "" : ", ").append(kind + " " + std::to_string(count));
  }
  // the episode's own words: the first line of its stderr that says what went wrong
  std::string message = first->value("cause", "");
  std::istringstream err(first->value("stderr", ""));
  for (std::string l; std::getline(err, l);)
    if (l.find("error") != std::string::npos) {
      message = l;
      break;
    }
  std::ostringstream o;
  o << "sweep: " << n << " of " << records.size() << " episodes did not run to an outcome ("
    << by_kind << "); the rates above count them as failures.\n"
    << "  " << (*first)["key"].get<std::string>() << ": " << message << "\n"
    << "  Fix the cause and run the same command with --resume: it runs them again.\n";
  return o.str();
}

namespace {

struct Row {
  int n = 0, success = 0, collision = 0, timeout = 0, stuck = 0, other = 0;
  double distance = 0, speed = 0, path_ratio = 0;
  int speed_n = 0;
  // the scorecard's (episodes run with score: true)
  int scored = 0, false_alarms = 0, missed = 0;
  double scored_distance = 0, flow_over_3px = 0;
};

std::vector<Row> rows(const SweepSpec& spec, const std::vector<nlohmann::json>& records) {
  std::vector<Row> r(spec.configs.size());
  // records sorted by episode index: sums in one order whatever the order of completion
  std::vector<const nlohmann::json*> sorted;
  for (const auto& j : records) sorted.push_back(&j);
  std::sort(sorted.begin(), sorted.end(), [](const nlohmann::json* a, const nlohmann::json* b) {
    return (*a)["index"].get<int>() < (*b)["index"].get<int>();
  });
  for (const nlohmann::json* j : sorted) {
    Row& x = r.at(static_cast<size_t>((*j)["config"].get<int>()));
    const std::string o = (*j)["outcome"];
    ++x.n;
    x.success += o == "success";
    x.collision += o == "collision";
    x.timeout += o == "timeout";
    x.stuck += o == "stuck";
    x.other += o != "success" && o != "collision" && o != "timeout" && o != "stuck";
    if (ran_to_outcome(*j)) {
      const auto& m = (*j)["metrics"];
      x.distance += m["distance_m"].get<double>();
      x.speed += m["speed_m_per_h"].get<double>();
      x.path_ratio += m["path_ratio"].get<double>();
      ++x.speed_n;
      if (j->contains("score") && (*j)["score"].is_object()) {
        const auto& sc = (*j)["score"];
        ++x.scored;
        x.false_alarms += sc["false_alarms"].get<int>();
        x.missed += sc["missed_hazards"].get<int>();
        x.flow_over_3px += sc["flow_over_3px"].get<double>();
        x.scored_distance += m["distance_m"].get<double>();
      }
    }
  }
  return r;
}

std::string fmt(double v, int prec) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

// The paths of the sweep's last axis: one grid path, or every path of the last zip group.
std::vector<std::string> last_axis(const SweepSpec& spec) {
  const size_t n = std::min(spec.last_group, spec.axes.size());
  return {spec.axes.end() - static_cast<std::ptrdiff_t>(n), spec.axes.end()};
}

// A p-value with four significant digits (a small one is not 0.0000).
std::string p_value(double p) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", p);
  return b;
}

// The seeds of a list, at most `most` of them, then how many more.
std::string seed_list(const std::vector<int>& seeds, size_t most) {
  std::string s;
  for (size_t i = 0; i < seeds.size() && i < most; ++i)
    s.append(i ? " " : "").append(std::to_string(seeds[i]));
  if (seeds.size() > most) s.append(" and " + std::to_string(seeds.size() - most) + " more");
  return s.empty() ? "-" : s;
}

}  // namespace

std::vector<PairedComparison> paired_comparisons(const SweepSpec& spec,
                                                 const std::vector<nlohmann::json>& records) {
  std::vector<PairedComparison> out(spec.configs.size());
  const std::vector<std::string> axis = last_axis(spec);
  const std::set<std::string> last(axis.begin(), axis.end());
  // the first configuration of each (scenario, values off the last axis) is the base of the rest
  std::map<std::string, int> bases;
  for (const SweepConfig& c : spec.configs) {
    std::string key = c.scenario;
    for (const auto& [path, value] : c.params)
      if (!last.count(path)) key.append(1, '\0').append(path).append(1, '=').append(value);
    const auto [it, first] = bases.emplace(key, c.id);
    if (!first) out[static_cast<size_t>(c.id)].base = it->second;
  }
  // seed -> success, per configuration, for the episodes that ran to an outcome
  std::vector<std::map<int, bool>> success(spec.configs.size());
  for (const auto& j : records)
    if (ran_to_outcome(j))
      success.at(static_cast<size_t>(j["config"].get<int>()))[j["seed"].get<int>()] =
          j["outcome"] == "success";
  for (const SweepConfig& c : spec.configs) {
    PairedComparison& pc = out[static_cast<size_t>(c.id)];
    if (pc.base < 0) continue;
    const auto& base = success[static_cast<size_t>(pc.base)];
    for (const auto& [seed, ok] : success[static_cast<size_t>(c.id)]) {
      const auto it = base.find(seed);
      if (it == base.end()) continue;
      ++pc.seeds;
      if (ok && !it->second) pc.won.push_back(seed);
      if (!ok && it->second) pc.lost.push_back(seed);
    }
    const int n = static_cast<int>(pc.won.size() + pc.lost.size());
    const int k = static_cast<int>(std::min(pc.won.size(), pc.lost.size()));
    pc.p = n ? std::min(1.0, 2 * binomial_cdf(k, n, 0.5)) : 1.0;
  }
  return out;
}

std::string summary_csv(const SweepSpec& spec, const std::vector<nlohmann::json>& records) {
  std::ostringstream o;
  o << "config,scenario";
  for (const std::string& a : spec.axes) o << ',' << a;
  o << ",episodes,success_rate,success_low95,success_high95,collision_rate,timeout_rate,"
       "stuck_rate,other_rate,distance_between_collisions_m,mean_speed_m_per_h,mean_path_ratio,"
       "false_alarms_per_10m,missed_hazards_per_episode,mean_flow_over_3px,paired_with,"
       "paired_seeds,seeds_won,seeds_lost,paired_p\n";
  const std::vector<Row> r = rows(spec, records);
  const std::vector<PairedComparison> pcs = paired_comparisons(spec, records);
  for (const SweepConfig& c : spec.configs) {
    const Row& x = r[static_cast<size_t>(c.id)];
    o << c.id << ',' << fs::path(c.scenario).stem().string();
    for (const std::string& a : spec.axes) {
      std::string v;
      for (const auto& [p, val] : c.params)
        if (p == a) v = val;
      o << ',' << v;
    }
    const double n = std::max(1, x.n);
    const Wilson w = wilson_interval(x.success, x.n);
    o << ',' << x.n << ',' << fmt(x.success / n, 4) << ',' << fmt(w.low, 4) << ',' << fmt(w.high, 4)
      << ',' << fmt(x.collision / n, 4) << ',' << fmt(x.timeout / n, 4) << ','
      << fmt(x.stuck / n, 4) << ',' << fmt(x.other / n, 4) << ','
      << (x.collision ? fmt(x.distance / x.collision, 3) : "") << ','
      << (x.speed_n ? fmt(x.speed / x.speed_n, 1) : "") << ','
      << (x.speed_n ? fmt(x.path_ratio / x.speed_n, 3) : "") << ','
      << (x.scored && x.scored_distance > 0 ? fmt(10 * x.false_alarms / x.scored_distance, 3) : "")
      << ',' << (x.scored ? fmt(static_cast<double>(x.missed) / x.scored, 3) : "") << ','
      << (x.scored ? fmt(x.flow_over_3px / x.scored, 4) : "");
    const PairedComparison& pc = pcs[static_cast<size_t>(c.id)];
    if (pc.base >= 0)
      o << ',' << pc.base << ',' << pc.seeds << ',' << pc.won.size() << ',' << pc.lost.size() << ','
        << p_value(pc.p) << '\n';
    else
      o << ",,,,,\n";
  }
  return o.str();
}

std::string summary_table(const SweepSpec& spec, const std::vector<nlohmann::json>& records) {
  std::ostringstream o;
  const std::vector<Row> r = rows(spec, records);
  char line[512];
  std::snprintf(line, sizeof line, "%-4s %-52s %5s %-22s %6s %6s %6s %6s %9s %8s\n", "cfg",
                "parameters", "n", "success (95 % CI)", "coll", "tmout", "stuck", "other", "m/coll",
                "m/h");
  o << line;
  for (const SweepConfig& c : spec.configs) {
    const Row& x = r[static_cast<size_t>(c.id)];
    std::string params = fs::path(c.scenario).stem().string();
    for (const auto& [p, v] : c.params) {
      params.append(" ").append(p, p.rfind('.') + 1, std::string::npos);
      params.append("=").append(v);
    }
    const double n = std::max(1, x.n);
    const Wilson w = wilson_interval(x.success, x.n);
    char ci[64];
    std::snprintf(ci, sizeof ci, "%3.0f %% [%3.0f, %3.0f]", 100 * x.success / n, 100 * w.low,
                  100 * w.high);
    std::snprintf(line, sizeof line,
                  "%-4d %-52.52s %5d %-22s %5.0f%% %5.0f%% %5.0f%% %5.0f%% %9s %8s\n", c.id,
                  params.c_str(), x.n, ci, 100 * x.collision / n, 100 * x.timeout / n,
                  100 * x.stuck / n, 100 * x.other / n,
                  x.collision ? fmt(x.distance / x.collision, 1).c_str() : "-",
                  x.speed_n ? fmt(x.speed / x.speed_n, 0).c_str() : "-");
    o << line;
  }
  const std::vector<PairedComparison> pcs = paired_comparisons(spec, records);
  bool header = false;
  for (const SweepConfig& c : spec.configs) {
    const PairedComparison& pc = pcs[static_cast<size_t>(c.id)];
    if (pc.base < 0) continue;
    if (!header) {
      std::string axis;
      for (const std::string& path : last_axis(spec))
        axis.append(axis.empty() ? "" : " + ").append(path);
      o << "paired seed by seed with the first " << axis
        << " (won, lost: seeds only one of the two got through; p: exact sign test):\n";
      header = true;
    }
    std::snprintf(line, sizeof line,
                  "cfg %d against %d, %d seeds: won %zu (%s), lost %zu (%s), p = %.2g\n", c.id,
                  pc.base, pc.seeds, pc.won.size(), seed_list(pc.won, 10).c_str(), pc.lost.size(),
                  seed_list(pc.lost, 10).c_str(), pc.p);
    o << line;
  }
  return o.str();
}

}  // namespace roverloop

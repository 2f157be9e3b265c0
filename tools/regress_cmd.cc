// `roverloop regress [DIR]`: the regression suite. Runs every scenario of DIR that has an
// `expect:` — one episode for an expected outcome, every seed of the range for rate
// expectations — each episode as its own `roverloop run` process, in parallel. A rate fails only
// when it is significantly worse than its bound (a one-sided test at expect.level). Prints a
// table, writes regress.json and optionally JUnit XML, and exits 1 when a scenario fails.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sim/random.h"
#include "tools/cli_checks.h"
#include "tools/commands.h"
#include "tools/episode_io.h"
#include "tools/episode_runner.h"
#include "tools/input_error.h"
#include "tools/output_file.h"
#include "tools/regress_baseline.h"
#include "tools/regress_report.h"
#include "tools/scenario_io.h"
#include "tools/stats.h"
#include "tools/sweep.h"

namespace roverloop {
namespace fs = std::filesystem;

namespace {

struct RegressOptions {
  std::string dir = "scenarios";
  std::string out = "runs/regress";
  std::string junit;
  int jobs = 0;
  int seeds = 0;  // > 0: at most this many seeds per rate expectation
  double timeout_s = 900;
  std::vector<std::string> set;
  std::string save_baseline, baseline;
  std::string report;   // folder for the HTML report
  bool videos = false;  // write each episode's overlay video
  bool exact = false;
  std::string launcher;  // a command each episode runs under
};

std::string frame_hashes(const fs::path& dir) {
  std::ifstream traj(dir / "trajectory.csv"), perc(dir / "perception.jsonl");
  std::string row, line, out;
  std::getline(traj, row);  // the header
  while (std::getline(traj, row)) {
    if (!std::getline(perc, line)) line.clear();
    char h[9];
    const uint64_t v = sim::fnv1a(row) ^ (sim::fnv1a(line) * 0x100000001b3ull);
    std::snprintf(h, sizeof h, "%08x", static_cast<unsigned>(v ^ (v >> 32)));
    out += h;
  }
  return out;
}

// The rate tests of a case whose episodes have all finished.
void judge(Case& c) {
  const sim::ExpectParams& e = c.expect;
  const int n = static_cast<int>(c.episodes.size());
  auto share = [&](const char* name, int k, const sim::RateBound& b) {
    if (b.min >= 0) {
      const double p = p_below_min(k, n, b.min);
      c.tests.push_back(
          {std::string(name) + " >= " + fmt("%g", b.min), double(k) / n, p, p >= e.level});
    }
    if (b.max >= 0) {
      const double p = p_above_max(k, n, b.max);
      c.tests.push_back(
          {std::string(name) + " <= " + fmt("%g", b.max), double(k) / n, p, p >= e.level});
    }
  };
  share("success_rate", c.successes, e.success_rate);
  share("collision_rate", c.collisions, e.collision_rate);
  const sim::RateBound& fa = e.false_alarms_per_10m;
  const double exposure = c.distance_m / 10.0;
  const double rate = exposure > 0 ? c.false_alarms / exposure : 0.0;
  if (fa.max >= 0) {
    const double p = p_count_above_max(c.false_alarms, exposure, fa.max);
    c.tests.push_back({"false_alarms_per_10m <= " + fmt("%g", fa.max), rate, p, p >= e.level});
  }
  if (fa.min >= 0) {
    const double p = poisson_cdf(c.false_alarms, fa.min * exposure);
    c.tests.push_back({"false_alarms_per_10m >= " + fmt("%g", fa.min), rate, p, p >= e.level});
  }
  c.pass = c.error.empty() &&
           std::all_of(c.tests.begin(), c.tests.end(), [](const RateTest& t) { return t.pass; });
}

std::string expectation_text(const Case& c) {
  if (c.seeds.empty()) return c.expect.outcome;
  std::string s;
  for (const RateTest& t : c.tests) s += (s.empty() ? "" : ", ") + t.what;
  // the seeds that ran: the expectation's, the baseline's, or cut by --seeds
  return s + " (seeds " + std::to_string(c.seeds.front()) + ".." + std::to_string(c.seeds.back()) +
         ")";
}

std::string measured_text(const Case& c) {
  if (!c.error.empty()) return "error: " + c.error;
  std::string tail;
  for (const std::string& b : c.against_baseline) tail += "; " + b;
  if (c.seeds.empty())
    return (c.episodes.empty() ? "" : c.episodes.front()["outcome"].get<std::string>()) + tail;
  std::string s;
  const int n = static_cast<int>(c.episodes.size());
  for (const RateTest& t : c.tests) {
    std::string m;
    if (t.what.rfind("false_alarms", 0) == 0) {
      m = fmt("%.2f", t.measured) + " (" + std::to_string(c.false_alarms) + " in " +
          fmt("%.0f m", c.distance_m) + ")";
    } else {
      const int k = static_cast<int>(std::lround(t.measured * n));
      const Wilson w = wilson_interval(k, n);
      m = std::to_string(k) + "/" + std::to_string(n) + " = " + fmt("%.2f", t.measured) + " [" +
          fmt("%.2f", w.low) + ", " + fmt("%.2f", w.high) + "]";
    }
    s += (s.empty() ? "" : "; ") + m + " p " + fmt("%.3f", t.p_value);
  }
  return s + tail;
}

void write_junit(const std::string& path, const std::vector<Case>& cases, int failed,
                 double total_wall) {
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<testsuites><testsuite name=\"roverloop.regress\" tests=\"" << cases.size()
    << "\" failures=\"" << failed << "\" time=\"" << total_wall << "\">\n";
  for (const Case& c : cases) {
    x << "  <testcase classname=\"roverloop.regress\" name=\"" << markup_escape(c.name)
      << "\" time=\"" << c.wall_s << "\">";
    if (!c.pass)
      x << "<failure message=\""
        << markup_escape("expected " + expectation_text(c) + ", measured " + measured_text(c))
        << "\"/>";
    x << "<system-out>";
    for (const auto& ep : c.episodes)
      x << markup_escape("seed " + std::to_string(ep["seed"].get<int>()) + ": " +
                         ep["outcome"].get<std::string>() + " - " + ep["cause"].get<std::string>())
        << "\n";
    x << "</system-out></testcase>\n";
  }
  x << "</testsuite></testsuites>\n";
  write_file(path, x.str());
}

// Every file is loaded first: a broken scenario stops the suite before anything runs.
std::vector<Case> load_cases(const RegressOptions& o) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(o.dir))
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::vector<Case> cases;
  for (const fs::path& f : files) {
    const sim::Scenario s = load_scenario(f.string(), o.set, true);
    if (s.expect.outcome.empty() && s.expect.seeds.empty()) continue;
    Case c;
    c.file = f.string();
    c.scenario = s;
    c.name = s.name.empty() ? f.stem().string() : s.name;
    c.expect = s.expect;
    // a baseline may hold more seeds than the gate runs: a sharper rate to compare against
    c.seeds =
        o.save_baseline.empty() ? sim::expected_seeds(s.expect) : sim::baseline_seeds(s.expect);
    if (o.seeds > 0 && static_cast<int>(c.seeds.size()) > o.seeds) c.seeds.resize(o.seeds);
    cases.push_back(c);
  }
  if (cases.empty()) throw InputError(o.dir + ": no scenario with an expect:");
  return cases;
}

// Runs every episode of every case as its own process, `jobs` at a time, and adds each result
// to its case as it comes in.
void run_cases(const RegressOptions& o, std::vector<Case>& cases) {
  const std::vector<std::string> launcher = parse_launcher(o.launcher);
  const int jobs = episode_parallelism(o.jobs);
  std::vector<sim::Scenario> scenarios;
  for (const Case& c : cases) scenarios.push_back(c.scenario);
  prepare_episodes(scenarios, launcher);
  std::vector<Job> list;
  std::vector<EpisodeSpec> specs;
  std::vector<std::pair<size_t, int>> owner;  // per job: case index, seed (-1: the scenario's)
  for (size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    const bool score =
        c.expect.false_alarms_per_10m.min >= 0 || c.expect.false_alarms_per_10m.max >= 0;
    const std::vector<int> seeds = c.seeds.empty() ? std::vector<int>{-1} : c.seeds;
    for (int seed : seeds) {
      EpisodeSpec e;
      e.scenario = c.file;
      e.set = o.set;
      if (seed >= 0) e.set.push_back("seed=" + std::to_string(seed));
      e.dir = fs::path(o.out) / c.name;
      if (seed >= 0) e.dir /= "seed-" + std::to_string(seed);
      e.score = score;
      e.video = o.videos;  // the report links a failing episode's video when there is one
      e.timeout_s = o.timeout_s;
      e.launcher = launcher;
      list.push_back(episode_job(e));
      specs.push_back(e);
      owner.push_back({i, seed});
    }
  }
  std::printf("regress: %zu scenarios, %zu episodes from %s, %d at a time (LP_NUM_THREADS=%s)\n",
              cases.size(), list.size(), o.dir.c_str(), jobs,
              std::getenv("LP_NUM_THREADS") ? std::getenv("LP_NUM_THREADS") : "unset");
  size_t finished = 0;
  run_jobs(list, jobs, [&](size_t j, const ProcessResult& r) {
    Case& c = cases[owner[j].first];
    const int seed = owner[j].second;
    nlohmann::json rec = episode_record(specs[j], r);
    rec["seed"] = seed;
    rec["frames_hash"] = frame_hashes(specs[j].dir);
    c.wall_s += r.wall_s;
    const std::string outcome = rec["outcome"];
    const bool ran = rec.contains("metrics");
    const std::string seed_text = seed >= 0 ? "seed " + std::to_string(seed) : "";
    if (!ran)
      c.error = (seed >= 0 ? seed_text + ": " : "") + outcome + " (" +
                rec["cause"].get<std::string>() + "; see " + list[j].stderr_path + ")";
    c.successes += outcome == "success";
    c.collisions += outcome == "collision";
    if (ran) c.distance_m += rec["metrics"]["distance_m"].get<double>();
    if (rec.contains("score")) c.false_alarms += rec["score"]["false_alarms"].get<int>();
    c.episodes.push_back(rec);
    ++finished;
    std::fprintf(stderr, "  [%zu/%zu] %-16s %s%s\n", finished, list.size(), c.name.c_str(),
                 seed >= 0 ? (seed_text + " ").c_str() : "", outcome.c_str());
  });
  for (Case& c : cases) {
    std::sort(c.episodes.begin(), c.episodes.end(), [](const auto& a, const auto& b) {
      return a["seed"].template get<int>() < b["seed"].template get<int>();
    });
    if (c.seeds.empty())
      c.pass = c.error.empty() &&
               sim::outcome_expected(c.expect, c.episodes.front()["outcome"].get<std::string>());
    else
      judge(c);
  }
}

// The table on stdout; returns the number of failed cases.
int print_table(const std::vector<Case>& cases) {
  int failed = 0;
  std::printf("\n%-16s %-6s %s\n", "scenario", "result", "expected -> measured");
  for (const Case& c : cases) {
    failed += !c.pass;
    std::printf("%-16s %-6s %s -> %s\n", c.name.c_str(), c.pass ? "ok" : "FAIL",
                expectation_text(c).c_str(), measured_text(c).c_str());
  }
  std::printf(
      "\n%zu scenarios, %d failed (rates: one-sided tests; a scenario fails when its rate "
      "is significantly worse than the bound)\n",
      cases.size(), failed);
  return failed;
}

// regress.json: per case its expectation, tests, verdict and episodes.
nlohmann::json results_json(const std::vector<Case>& cases) {
  nlohmann::json j = nlohmann::json::array();
  for (const Case& c : cases) {
    nlohmann::json tests = nlohmann::json::array();
    for (const RateTest& t : c.tests)
      tests.push_back({{"test", t.what},
                       {"measured", t.measured},
                       {"p_value", t.p_value},
                       {"level", c.expect.level},
                       {"pass", t.pass}});
    j.push_back({{"scenario", c.name},
                 {"file", c.file},
                 {"expect", expectation_text(c)},
                 {"success_rate_min", c.seeds.empty() ? -1.0 : c.expect.success_rate.min},
                 {"measured", measured_text(c)},
                 {"tests", tests},
                 {"error", c.error},
                 {"pass", c.pass},
                 {"wall_s", c.wall_s},
                 {"episodes", c.episodes}});
  }
  return j;
}

int run_regress(const RegressOptions& o) {
  if (o.exact && o.baseline.empty()) throw InputError("--exact needs --baseline FILE");
  if (!fs::is_directory(o.dir)) throw InputError(o.dir + ": not a folder of scenario files");
  if (o.seeds < 0) throw InputError("--seeds must be 1 or more (0: each scenario's own range)");
  parse_launcher(o.launcher);
  std::vector<Case> cases = load_cases(o);
  // the baseline too is read before anything runs: a wrong path costs no suite run
  const nlohmann::json baseline = o.baseline.empty() ? nlohmann::json() : read_baseline(o.baseline);
  make_output_folder(o.out);
  // the reports' places too: a typo there must not cost a whole suite's run
  if (!o.junit.empty()) check_writable(o.junit);
  if (!o.save_baseline.empty()) check_writable(o.save_baseline);
  if (!o.report.empty()) check_writable((fs::path(o.report) / "index.html").string());
  run_cases(o, cases);
  if (!o.baseline.empty()) compare_with_baseline(o.baseline, o.exact, baseline, cases);
  const int failed = print_table(cases);
  const nlohmann::json j = results_json(cases);
  write_json((fs::path(o.out) / "regress.json").string(), j);
  if (!o.report.empty()) {
    write_regress_report(o.report, j, baseline, o.out);
    std::printf("wrote the report %s/index.html\n", o.report.c_str());
  }
  double total_wall = 0;
  for (const Case& c : cases) total_wall += c.wall_s;
  if (!o.junit.empty()) write_junit(o.junit, cases, failed, total_wall);
  if (!o.save_baseline.empty()) {
    write_json(o.save_baseline, baseline_json(cases));
    std::printf("wrote the baseline %s\n", o.save_baseline.c_str());
  }
  std::printf("wrote %s/regress.json%s%s\n", o.out.c_str(), o.junit.empty() ? "" : " and ",
              o.junit.c_str());
  return failed ? 1 : 0;
}

}  // namespace

void add_regress_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<RegressOptions>();
  CLI::App* c = app.add_subcommand(
      "regress",
      "Run the regression scenarios in parallel: expected outcomes, and rates over seeds tested "
      "against their bounds");
  c->add_option("dir", o->dir, "folder of scenario files")->capture_default_str();
  c->add_option("--out", o->out, "folder for each episode's files and regress.json")
      ->capture_default_str();
  c->add_option("--junit", o->junit, "write a JUnit XML report here");
  c->add_option("-j,--jobs", o->jobs, "episodes at once (default: all cores)")
      ->check(finite_in(0, kMaxJobs));
  c->add_option("--seeds", o->seeds,
                "run at most this many seeds of each rate expectation (a quick local run)");
  c->add_option("--set", o->set,
                "override a field in every scenario: path.to.field=value (repeatable)");
  c->add_option("--timeout", o->timeout_s, "wall-time limit per episode, s")
      ->capture_default_str()
      ->check(finite_in(SweepSpec::kMinTimeoutS, SweepSpec::kMaxTimeoutS));
  c->add_option("--save-baseline", o->save_baseline,
                "run each scenario over expect.baseline_seeds (default: expect.seeds) and store "
                "its rates and the gate seeds' per-frame hashes here");
  c->add_option("--baseline", o->baseline,
                "compare with a stored baseline: fail on a significant drop of a success rate");
  c->add_option("--report", o->report,
                "write a self-contained HTML report (index.html) into this folder");
  c->add_flag("--videos", o->videos,
              "write each episode's overlay.mp4 (the report links them; the suite takes about "
              "twice as long)");
  c->add_option("--launcher", o->launcher,
                "run each episode under this command, split at spaces (e.g. 'nice -n 10')");
  c->add_flag("--exact", o->exact,
              "with --baseline: fail on any episode whose frames differ, naming the first");
  c->callback([o, &exit_code] { exit_code = run_regress(*o); });
}

}  // namespace roverloop

// `roverloop regress [DIR]`: the regression suite. Runs every scenario of DIR that has an
// `expect:` (each as its own `roverloop run` process, in parallel), prints a table, writes JSON
// and optionally JUnit XML, and exits 1 when any outcome differs from its expectation.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "tools/commands.h"
#include "tools/episode_io.h"
#include "tools/input_error.h"
#include "tools/scenario_io.h"
#include "tools/subprocess.h"

namespace roverloop {
namespace fs = std::filesystem;

namespace {

struct RegressOptions {
  std::string dir = "scenarios";
  std::string out = "runs/regress";
  std::string junit;
  int jobs = 0;
  double timeout_s = 900;
};

struct Case {
  std::string file, name, expect;
  // filled when it ran
  std::string outcome, cause, error;
  double wall_s = 0, sim_s = 0;
  nlohmann::json summary;
  bool pass = false;
};

std::string xml_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '&':
        o += "&amp;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

int run_regress(const RegressOptions& o) {
  if (!fs::is_directory(o.dir)) throw InputError(o.dir + ": not a folder of scenario files");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(o.dir))
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  // every file is loaded first: a broken scenario stops the suite before anything runs
  std::vector<Case> cases;
  for (const fs::path& f : files) {
    const sim::Scenario s = load_scenario(f.string(), {}, true);
    if (s.expect.outcome.empty()) continue;
    Case c;
    c.file = f.string();
    c.name = s.name.empty() ? f.stem().string() : s.name;
    c.expect = s.expect.outcome;
    cases.push_back(c);
  }
  if (cases.empty()) throw InputError(o.dir + ": no scenario with an expect: outcome");
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) throw InputError(o.out + ": cannot create the output folder");

  const int jobs = o.jobs > 0 ? o.jobs : std::max(1u, std::thread::hardware_concurrency());
  // one episode per core: llvmpipe renders fastest on the calling thread (README, benchmarks);
  // a value the user set is kept
  setenv("LP_NUM_THREADS", "0", 0);
  std::vector<Job> list;
  for (const Case& c : cases) {
    const fs::path dir = fs::path(o.out) / c.name;
    fs::create_directories(dir, ec);
    list.push_back({{self_path(), "run", c.file, "--no-video", "-q", "--out", dir.string()},
                    (dir / "stdout.txt").string(),
                    (dir / "stderr.txt").string(),
                    o.timeout_s});
  }
  std::printf("regress: %zu scenarios from %s, %d at a time (LP_NUM_THREADS=%s)\n", cases.size(),
              o.dir.c_str(), jobs,
              std::getenv("LP_NUM_THREADS") ? std::getenv("LP_NUM_THREADS") : "unset");
  size_t finished = 0;
  run_jobs(list, jobs, [&](size_t i, const ProcessResult& r) {
    Case& c = cases[i];
    c.wall_s = r.wall_s;
    const fs::path summary = fs::path(o.out) / c.name / "summary.json";
    if (r.timed_out) {
      c.error = "timed out after " + std::to_string(o.timeout_s) + " s";
    } else if (r.signal) {
      c.error = "killed by signal " + std::to_string(r.signal);
    } else if (r.exit_code != 0) {
      c.error = "exit code " + std::to_string(r.exit_code) + " (see " + list[i].stderr_path + ")";
    } else {
      std::ifstream in(summary);
      try {
        c.summary = nlohmann::json::parse(in);
        c.outcome = c.summary.at("outcome");
        c.cause = c.summary.at("cause");
        c.sim_s = c.summary.at("end_time_s");
      } catch (const std::exception& e) {
        c.error = summary.string() + ": unreadable (" + e.what() + ")";
      }
    }
    c.pass = c.error.empty() && sim::outcome_expected(sim::ExpectParams{c.expect}, c.outcome);
    ++finished;
    std::fprintf(stderr, "  [%zu/%zu] %-16s %s\n", finished, cases.size(), c.name.c_str(),
                 c.error.empty() ? c.outcome.c_str() : c.error.c_str());
  });

  int failed = 0;
  double total_wall = 0;
  std::printf("\n%-16s %-28s %-14s %8s %8s  %s\n", "scenario", "expected", "outcome", "sim s",
              "wall s", "result");
  for (const Case& c : cases) {
    failed += !c.pass;
    total_wall += c.wall_s;
    std::printf("%-16s %-28s %-14s %8.1f %8.1f  %s\n", c.name.c_str(), c.expect.c_str(),
                c.error.empty() ? c.outcome.c_str() : "error", c.sim_s, c.wall_s,
                c.pass ? "ok" : "FAIL");
  }
  std::printf("\n%zu scenarios, %d failed\n", cases.size(), failed);

  nlohmann::json j = nlohmann::json::array();
  for (const Case& c : cases)
    j.push_back({{"scenario", c.name},
                 {"file", c.file},
                 {"expect", c.expect},
                 {"outcome", c.outcome},
                 {"cause", c.cause},
                 {"error", c.error},
                 {"pass", c.pass},
                 {"wall_s", c.wall_s},
                 {"summary", c.summary}});
  write_json((fs::path(o.out) / "regress.json").string(), j);
  if (!o.junit.empty()) {
    std::ofstream x(o.junit);
    if (!x) throw InputError(o.junit + ": cannot write the JUnit file");
    x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<testsuites><testsuite name=\"roverloop.regress\" tests=\"" << cases.size()
      << "\" failures=\"" << failed << "\" time=\"" << total_wall << "\">\n";
    for (const Case& c : cases) {
      x << "  <testcase classname=\"roverloop.regress\" name=\"" << xml_escape(c.name)
        << "\" time=\"" << c.wall_s << "\">";
      if (!c.pass)
        x << "<failure message=\""
          << xml_escape(c.error.empty() ? "expected " + c.expect + ", got " + c.outcome : c.error)
          << "\">" << xml_escape(c.cause) << "</failure>";
      x << "</testcase>\n";
    }
    x << "</testsuite></testsuites>\n";
  }
  std::printf("wrote %s/regress.json%s%s\n", o.out.c_str(), o.junit.empty() ? "" : " and ",
              o.junit.c_str());
  return failed ? 1 : 0;
}

}  // namespace

void add_regress_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<RegressOptions>();
  CLI::App* c = app.add_subcommand(
      "regress", "Run the regression scenarios in parallel and compare outcomes with expect:");
  c->add_option("dir", o->dir, "folder of scenario files")->capture_default_str();
  c->add_option("--out", o->out, "folder for each episode's files and regress.json")
      ->capture_default_str();
  c->add_option("--junit", o->junit, "write a JUnit XML report here");
  c->add_option("-j,--jobs", o->jobs, "episodes at once (default: all cores)");
  c->add_option("--timeout", o->timeout_s, "wall-time limit per episode, s")->capture_default_str();
  c->callback([o, &exit_code] { exit_code = run_regress(*o); });
}

}  // namespace roverloop

#include "tools/regress_baseline.h"

#include <algorithm>
#include <cstdio>
#include <fstream>

#include "tools/input_error.h"
#include "tools/stats.h"

namespace roverloop {

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

namespace {

// False alarms per distance against the baseline's (scenarios that run the scorecard): a
// significant rise fails the case (exact conditional test of two Poisson rates).
void compare_false_alarms(Case& c, const nlohmann::json& s) {
  const sim::RateBound& fa = c.expect.false_alarms_per_10m;
  if ((fa.min < 0 && fa.max < 0) || !s.contains("false_alarms") || !s.contains("distance_m"))
    return;
  const int bk = s["false_alarms"], k = c.false_alarms;
  const double bd = s["distance_m"].get<double>() / 10, d = c.distance_m / 10;
  if (bd <= 0 || d <= 0) return;
  const double p = p_rise_poisson(bk, bd, k, d), p_down = p_rise_poisson(k, d, bk, bd);
  std::string verdict = "same";
  if (p < c.expect.level) {
    verdict = "ROSE";
    c.pass = false;
    c.tests.push_back(
        {"false_alarms_per_10m not above the baseline's " + fmt("%.2f", bk / bd), k / d, p, false});
  } else if (p_down < c.expect.level) {
    verdict = "improved";
  }
  std::printf("  %-16s false alarms %.2f per 10 m, baseline %.2f: %s (p %.3f)\n", c.name.c_str(),
              k / d, bk / bd, verdict.c_str(), verdict == "improved" ? p_down : p);
}

}  // namespace

// What a baseline keeps of a suite's run: per scenario its counts and, per seed, the outcome
// and the per-frame hashes.
nlohmann::json baseline_json(const std::vector<Case>& cases) {
  nlohmann::json b = {{"format", "roverloop-baseline-1"}, {"scenarios", nlohmann::json::object()}};
  for (const Case& c : cases) {
    nlohmann::json eps = nlohmann::json::object();
    // frame hashes only for the gate's seeds: --exact compares those; the rest are counts
    const std::vector<int> gate = sim::expected_seeds(c.expect);
    for (const auto& e : c.episodes) {
      const int seed = e["seed"].get<int>();
      nlohmann::json& ep = eps[std::to_string(seed)] = {{"outcome", e["outcome"]}};
      if (gate.empty() || std::find(gate.begin(), gate.end(), seed) != gate.end())
        ep["frames_hash"] = e["frames_hash"];
    }
    b["scenarios"][c.name] = {{"episodes_run", c.episodes.size()}, {"successes", c.successes},
                              {"collisions", c.collisions},        {"false_alarms", c.false_alarms},
                              {"distance_m", c.distance_m},        {"episodes", eps}};
  }
  return b;
}

// Compares each case with the baseline: a significant drop of its success rate fails it (one-
// sided Fisher exact test at its level); with --exact, any episode whose frames differ fails it,
// naming the first differing frame. Improvements are listed.
nlohmann::json read_baseline(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot read the baseline (make one with --save-baseline)");
  nlohmann::json b;
  try {
    b = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw InputError(path + ": not a baseline file (" + e.what() + ")");
  }
  if (b.value("format", "") != "roverloop-baseline-1")
    throw InputError(path + ": not a roverloop baseline (format roverloop-baseline-1)");
  return b;
}

void compare_with_baseline(const std::string& path, bool exact, const nlohmann::json& b,
                           std::vector<Case>& cases) {
  std::printf("\nagainst the baseline %s:\n", path.c_str());
  for (Case& c : cases) {
    if (!b["scenarios"].contains(c.name)) {
      std::printf("  %-16s new (not in the baseline)\n", c.name.c_str());
      continue;
    }
    const nlohmann::json& s = b["scenarios"][c.name];
    const int bk = s["successes"], bn = static_cast<int>(s["episodes_run"].get<size_t>());
    const int k = c.successes, n = static_cast<int>(c.episodes.size());
    const double p = p_drop_fisher(bk, bn, k, n), p_up = p_drop_fisher(n - k, n, bn - bk, bn);
    std::string verdict = "same";
    if (p < c.expect.level) {
      verdict = "DROP";
      c.pass = false;
      c.tests.push_back(
          {"success_rate not below the baseline " + std::to_string(bk) + "/" + std::to_string(bn),
           n ? double(k) / n : 0.0, p, false});
    } else if (p_up < c.expect.level) {
      verdict = "improved";
    }
    std::printf("  %-16s success %d/%d, baseline %d/%d: %s (p %.3f)\n", c.name.c_str(), k, n, bk,
                bn, verdict.c_str(), verdict == "improved" ? p_up : p);
    compare_false_alarms(c, s);
    if (!exact) continue;
    for (const auto& e : c.episodes) {
      const std::string seed = std::to_string(e["seed"].get<int>());
      if (!s["episodes"].contains(seed) || !s["episodes"][seed].contains("frames_hash")) continue;
      const std::string a = s["episodes"][seed]["frames_hash"], h = e["frames_hash"];
      if (a == h) continue;
      size_t f = 0;
      while (8 * f + 8 <= std::min(a.size(), h.size()) && a.compare(8 * f, 8, h, 8 * f, 8) == 0)
        ++f;
      const std::string what = "seed " + seed + ": first differing frame " + std::to_string(f) +
                               " (baseline " + std::to_string(a.size() / 8) + " frames, now " +
                               std::to_string(h.size() / 8) + ")";
      std::printf("  %-16s NOT EXACT, %s\n", c.name.c_str(), what.c_str());
      c.pass = false;
      c.against_baseline.push_back("not exact, " + what);
    }
  }
}

}  // namespace roverloop

// One scenario of a regression run (a case): its expectation, the episodes it ran, its tests
// and its verdict; what regress, its baseline comparison and its report share.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sim/scenario.h"

namespace roverloop {

// One test of a rate against a bound.
struct RateTest {
  std::string what;  // e.g. "success_rate >= 0.6"
  double measured = 0, p_value = 1;
  bool pass = true;
};

struct Case {
  std::string file, name;
  sim::Scenario scenario;  // as loaded, with the run's --set
  sim::ExpectParams expect;
  std::vector<int> seeds;                // empty: one episode at the scenario's seed
  std::vector<nlohmann::json> episodes;  // per seed: seed, outcome, cause, metrics (, score)
  std::vector<RateTest> tests;
  std::string error;                          // an episode that did not finish (crash, hang, error)
  std::vector<std::string> against_baseline;  // what failed against the baseline
  int successes = 0, collisions = 0, false_alarms = 0;
  double distance_m = 0, wall_s = 0;
  bool pass = false;
};

// printf-formats one number
std::string fmt(const char* f, double v);

}  // namespace roverloop

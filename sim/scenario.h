// One whole episode as a scenario file describes it: the world's sections (world, rover,
// physics, camera; WorldScenario) plus the navigator's parameters, the goal, the limits, the closed
// loop's timing and the expected outcome for regression. This is the closed-loop runner's own type,
// the one place where sim/ uses nav/.
#pragma once

#include <string>
#include <vector>

#include "nav/navigator.h"
#include "sim/world_params.h"

namespace roverloop::sim {

// What the rover is asked to do, and its success test.
//   circle:   reach the circle (x_m, y_m, radius_m) without collision
//   line:     cross the line through (x_m, y_m) perpendicular to heading_deg, moving along it
//   distance: drive distance_m (path length) without collision
//   target:   track rock `target_rock` (its first image position is projected into the first
//             frame, as an operator's click) and stop within stop_within_m of its edge
//   stop:     stop in front of an obstacle (nav.avoid.stop_ttc_s) without touching it
struct GoalParams {
  std::string kind;  // required for `run`: circle, line, distance, target or stop
  double x_m = 0.0, y_m = 0.0;
  double radius_m = 1.0;
  double heading_deg = 0.0;
  double distance_m = 10.0;
  int target_rock = 0;
  double stop_within_m = 1.0;
};
template <class V>
void visit_fields(GoalParams& p, V& v) {
  v.field({"kind", 0, 0, "", "circle, line, distance, target or stop"}, p.kind);
  v.field({"x_m", -1000, 1000, "m", "circle centre / a point of the line, x"}, p.x_m);
  v.field({"y_m", -1000, 1000, "m", "circle centre / a point of the line, y"}, p.y_m);
  v.field({"radius_m", 0.05, 100, "m", "circle radius"}, p.radius_m);
  v.field({"heading_deg", -360, 360, "deg", "line: direction in which it is crossed"},
          p.heading_deg);
  v.field({"distance_m", 0.1, 10000, "m", "distance goal: path length"}, p.distance_m);
  v.field({"target_rock", 0, 65000, "", "target goal: rock id (explicit rocks are 1, 2, ...)"},
          p.target_rock);
  v.field({"stop_within_m", 0.01, 100, "m", "target goal: largest stopping gap to its edge"},
          p.stop_within_m);
}

struct LimitsParams {
  double max_time_s = 240.0;     // simulated time; then the outcome is timeout
  double hazard_height_m = 0.0;  // touching a rock taller than this is a collision; 0 = the
                                 // rover's ground clearance (rover.clearance_m)
  double rest_speed_mps = 0.02;  // the rover is at rest under this speed ...
  double rest_time_s = 1.0;      // ... for this long (stop and target goals)
  double memory_mb = 4096;       // a scenario whose estimated memory (estimated_memory_mb) is
                                 // larger is refused before anything is built
};
template <class V>
void visit_fields(LimitsParams& p, V& v) {
  v.field({"max_time_s", 1, 1e5, "s", "simulated time limit"}, p.max_time_s);
  v.field({"hazard_height_m", 0, 10, "m", "collision rock height (0 = rover clearance)"},
          p.hazard_height_m);
  v.field({"rest_speed_mps", 0.001, 1, "m/s", "speed under which the rover is at rest"},
          p.rest_speed_mps);
  v.field({"rest_time_s", 0, 60, "s", "time at rest that counts as stopped"}, p.rest_time_s);
  v.field({"memory_mb", 256, 1e7, "MB", "refuse a world estimated to need more memory"},
          p.memory_mb);
}

// The loop's timing and the track controller.
struct LoopParams {
  double nav_latency_s = 0.0;  // a decision reaches the tracks this long after its frame
  double turn_ratio = 1.0;     // belt speed difference per unit turn command, in max speeds
};
template <class V>
void visit_fields(LoopParams& p, V& v) {
  v.field({"nav_latency_s", 0, 10, "s", "processing latency of the navigator"}, p.nav_latency_s);
  v.field({"turn_ratio", 0, 2, "", "belt speed difference per unit turn, in max speeds"},
          p.turn_ratio);
}

// Who drives: the navigator (the closed loop) or a script of timed commands, for datasets with
// a chosen path. A script command holds from its t_s until the next one's.
struct ScriptCommand {
  double t_s = 0.0;
  double forward = 0.0;  // as the navigator's commands: [0, 1] (negative: reverse)
  double turn = 0.0;     // [-1, 1], + = left
};
template <class V>
void visit_fields(ScriptCommand& p, V& v) {
  v.field({"t_s", 0, 1e6, "s", "time from which this command holds"}, p.t_s);
  v.field({"forward", -1, 1, "", "forward command"}, p.forward);
  v.field({"turn", -1, 1, "", "turn command, + = left"}, p.turn);
}
struct DriveParams {
  std::string mode = "navigator";  // navigator, script or python
  std::vector<ScriptCommand> script;
  std::string python;  // module:function, for mode python
};
template <class V>
void visit_fields(DriveParams& p, V& v) {
  v.field({"mode", 0, 0, "",
           "navigator (closed loop), script (drive.script commands) or python (drive.python)"},
          p.mode);
  v.list("script", p.script);
  v.field({"python", 0, 0, "",
           "module:function called with each frame's observation, returning (forward, turn); "
           "the module is looked up next to the scenario file, then on Python's path"},
          p.python);
}

// A bound on a rate measured over seeds; -1 = no bound on that side.
struct RateBound {
  double min = -1;
  double max = -1;
};
template <class V>
void visit_fields(RateBound& p, V& v) {
  v.field({"min", -1, 1e6, "", "fail when significantly under this (-1 = none)"}, p.min);
  v.field({"max", -1, 1e6, "", "fail when significantly over this (-1 = none)"}, p.max);
}

// What `regress` expects of a scenario: either one episode's outcome (the scenario's seed), or
// rates over the episodes of a seed range, each tested one-sided at `level`
// (docs/regression.md).
struct ExpectParams {
  std::string outcome;             // expected outcome for `regress`; alternatives with '|', e.g.
                                   // "success|collision"; empty = no expectation
  std::string seeds;               // "A..B": the rate expectations run every seed of the range
  std::string baseline_seeds;      // "A..B" containing `seeds`: the seeds `regress
                                   // --save-baseline` runs (more seeds make a sharper baseline to
                                   // compare the gate's run with); empty = `seeds`
  RateBound success_rate;          // share of episodes that succeed
  RateBound collision_rate;        // share of episodes that end in a collision
  RateBound false_alarms_per_10m;  // avoidance manoeuvres without a hazard, per 10 m driven
                                   // (the episodes run with the perception scorecard)
  double level = 0.05;             // one-sided significance level of each rate test
};
template <class V>
void visit_fields(ExpectParams& p, V& v) {
  v.field({"outcome", 0, 0, "", "expected outcome(s), '|'-separated"}, p.outcome);
  v.field({"seeds", 0, 0, "", "A..B: expect rates over these seeds"}, p.seeds);
  v.field({"baseline_seeds", 0, 0, "",
           "A..B containing seeds: what --save-baseline runs (default: seeds)"},
          p.baseline_seeds);
  v.group("success_rate", p.success_rate);
  v.group("collision_rate", p.collision_rate);
  v.group("false_alarms_per_10m", p.false_alarms_per_10m);
  v.field({"level", 0.0001, 0.5, "", "one-sided significance level of the rate tests"}, p.level);
}

struct Scenario : WorldScenario {
  nav::NavParams nav;
  GoalParams goal;
  LimitsParams limits;
  LoopParams loop;
  DriveParams drive;
  ExpectParams expect;
};
template <class V>
void visit_fields(Scenario& p, V& v) {
  visit_fields(static_cast<WorldScenario&>(p), v);
  v.group("nav", p.nav);
  v.group("goal", p.goal);
  v.group("limits", p.limits);
  v.group("loop", p.loop);
  v.group("drive", p.drive);
  v.group("expect", p.expect);
}

// The height over which touching a rock is a collision: limits.hazard_height_m, or the rover's
// ground clearance when that is 0.
inline double hazard_height_m(const Scenario& s) {
  return s.limits.hazard_height_m > 0 ? s.limits.hazard_height_m : s.rover.clearance_m;
}

// The alternatives of an expectation ("success|collision" -> {success, collision}).
std::vector<std::string> expected_outcomes(const ExpectParams& e);
// Whether `outcome` is one of the expected ones.
bool outcome_expected(const ExpectParams& e, const std::string& outcome);
// The seeds of a rate expectation (empty when there is none). Throws std::invalid_argument for
// a range that is not A..B with 0 <= A <= B.
std::vector<int> expected_seeds(const ExpectParams& e);
// The seeds a baseline of the scenario holds: `baseline_seeds`, or else `seeds`.
std::vector<int> baseline_seeds(const ExpectParams& e);
// The peak memory an episode of the scenario is estimated to need, MB: a base plus a cost per
// terrain height cell (physics, render mesh, LOD), measured (docs/measured.md).
double estimated_memory_mb(const Scenario& s);
// Whether any rate bound is set.
bool has_rate_bounds(const ExpectParams& e);

// The outcomes an episode can end with.
inline constexpr const char* kOutcomes[] = {"success", "collision",   "timeout",       "stuck",
                                            "tipped",  "target_lost", "stopped_short", "sim_error"};

// Ranges and cross-field rules of the world part and the navigator; with `episode`, also the goal
// and expectation rules `run` needs. Throws std::invalid_argument naming the field.
void check(const Scenario& s, bool episode);

}  // namespace roverloop::sim

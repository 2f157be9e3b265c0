#include "tools/episode_io.h"

#include <LinearMath/btScalar.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <opencv2/core/version.hpp>

#include "tools/input_error.h"
#include "tools/output_file.h"
#include "tools/scenario_io.h"

namespace roverloop {

const char* roverloop_version() { return ROVERLOOP_VERSION; }
const char* roverloop_git() { return ROVERLOOP_GIT; }

nlohmann::json library_versions(const std::string& gl_info) {
  return {{"roverloop", ROVERLOOP_VERSION},
          {"git", ROVERLOOP_GIT},
          {"bullet",
           std::to_string(BT_BULLET_VERSION / 100) + "." + std::to_string(BT_BULLET_VERSION % 100)},
          {"opencv", CV_VERSION},
          {"gl", gl_info}};
}

nlohmann::json summary_json(const sim::EpisodeResult& r, const sim::Scenario& s,
                            const std::string& scenario_file) {
  const sim::Metrics& m = r.metrics;
  const sim::Timing& t = r.timing;
  nlohmann::json j;
  j["outcome"] = r.outcome;
  j["cause"] = r.cause;
  j["end_time_s"] = r.end_time_s;
  if (r.collision_rock) j["collision_rock"] = r.collision_rock;
  j["metrics"] = {{"distance_m", m.distance_m},
                  {"path_ratio", m.path_ratio},
                  {"duration_s", m.duration_s},
                  {"speed_m_per_h", m.speed_m_per_h},
                  {"min_clearance_m",  // null: no rock taller than the hazard height
                   m.min_clearance_m < 0 ? nlohmann::json() : nlohmann::json(m.min_clearance_m)},
                  {"avoidance_manoeuvres", m.avoidance_manoeuvres},
                  {"frames", m.frames}};
  j["timing"] = {{"wall_s", t.wall_s},
                 {"physics_s", t.physics_s},
                 {"render_s", t.render_s},
                 {"nav_s", t.nav_s},
                 {"other_s", std::max(0.0, t.wall_s - t.physics_s - t.render_s - t.nav_s)},
                 {"realtime_factor", t.realtime_factor},
                 {"nav_ms_per_frame", t.nav_ms_per_frame},
                 {"light_cached", t.light_cached}};
  j["scenario"] = {{"name", s.name},
                   {"file", scenario_file},
                   {"seed", s.seed},
                   {"hash", scenario_hash(s)},
                   {"expect", s.expect.outcome}};
  j["versions"] = library_versions(r.gl_info);
  return j;
}

namespace {

double r4(double v) { return std::round(v * 1e4) / 1e4; }

nlohmann::json band_json(const sim::FlowStats::Band& b) {
  return {{"rows", {b.row0, b.row1}},     {"vectors", b.vectors},
          {"median_px", r4(b.median_px)}, {"p90_px", r4(b.p90_px)},
          {"over_1px", r4(b.over_close)}, {"over_3px", r4(b.over_wrong)}};
}

nlohmann::json flow_json(const sim::FlowStats::Band& all,
                         const std::vector<sim::FlowStats::Band>& bands) {
  nlohmann::json j = band_json(all);
  j.erase("rows");
  j["bands"] = nlohmann::json::array();
  for (const auto& b : bands) j["bands"].push_back(band_json(b));
  return j;
}

}  // namespace

nlohmann::json score_json(const sim::ScoreSummary& s) {
  nlohmann::json j;
  j["flow"] = flow_json(s.flow, s.flow_bands);
  j["flow"]["skyline_vectors"] = s.skyline;
  j["fresh_corners"] = {{"tracked", s.fresh},
                        {"wrong_share", s.fresh ? r4(double(s.fresh_wrong) / s.fresh) : 0.0}};
  if (s.has_camera) {
    j["camera_reference"] = flow_json(s.camera, s.camera_bands);
    j["camera_reference"]["skyline_vectors"] = s.camera_skyline;
  }
  j["foe"] = {{"frames", s.foe_frames},
              {"median_error_px", r4(s.foe_median_px)},
              {"p90_error_px", r4(s.foe_p90_px)}};
  j["ttc"] = {{"clusters", s.ttc_clusters}, {"median_rel_error", r4(s.ttc_median_rel_error)}};
  j["triggers"] = s.triggers;
  j["false_triggers"] = s.false_triggers;
  j["alarms"] = s.alarms;
  j["false_alarms"] = s.false_alarms;
  j["false_alarms_per_10m"] = r4(s.false_alarms_per_10m);
  j["missed_hazards"] = s.missed_hazards;
  return j;
}

nlohmann::json frame_score_json(const sim::FrameScore& f) {
  nlohmann::json errors = nlohmann::json::array();
  for (float e : f.errors)  // null: not scored; "skyline": scored apart
    errors.push_back(std::isnan(e)   ? nlohmann::json()
                     : std::isinf(e) ? nlohmann::json("skyline")
                                     : nlohmann::json(r4(e)));
  nlohmann::json ttc = nlohmann::json::array();
  for (double e : f.cluster_ttc_error)
    ttc.push_back(std::isnan(e) ? nlohmann::json() : nlohmann::json(r4(e)));
  nlohmann::json true_ttc = nlohmann::json::array();
  for (float t : f.true_ttc_s)
    true_ttc.push_back(std::isfinite(t) ? nlohmann::json(r4(t)) : nlohmann::json());
  nlohmann::json j = {
      {"flow_error_px", std::move(errors)},
      {"flow_true_ttc_s", std::move(true_ttc)},
      {"flow_instance", f.instance},
      {"scored", f.scored},
      {"wrong", f.wrong},
      {"skyline", f.skyline},
      {"median_error_px", r4(f.median_error_px)},
      {"foe_error_px", f.foe_error_px ? nlohmann::json(r4(*f.foe_error_px)) : nlohmann::json()},
      {"cluster_ttc_rel_error", std::move(ttc)},
      {"trigger", f.trigger},
      {"trigger_true", f.trigger_true},
      {"alarm", f.alarm},
      {"hazard_in_reach", f.hazard_in_reach}};
  if (f.reference_scored)
    j["camera_reference"] = {{"scored", f.reference_scored}, {"wrong", f.reference_wrong}};
  return j;
}

void print_score(const nlohmann::json& s) {
  auto flow_line = [](const char* who, const nlohmann::json& f) {
    std::printf(
        "%s: %zu vectors, median error %.2f px, p90 %.2f px, %.1f %% > 1 px, %.1f %% > 3 px\n", who,
        f["vectors"].get<size_t>(), f["median_px"].get<double>(), f["p90_px"].get<double>(),
        100 * f["over_1px"].get<double>(), 100 * f["over_3px"].get<double>());
  };
  flow_line("score: navigator's flow", s["flow"]);
  if (s.contains("camera_reference")) flow_line("score: stock LK (camera)", s["camera_reference"]);
  std::printf(
      "score: FOE error %.1f px (median of %d frames)   cluster TTC error %.0f %% (median)   "
      "alarms %d, false %d (%.2f per 10 m)   missed hazards %d\n",
      s["foe"]["median_error_px"].get<double>(), s["foe"]["frames"].get<int>(),
      100 * s["ttc"]["median_rel_error"].get<double>(), s["alarms"].get<int>(),
      s["false_alarms"].get<int>(), s["false_alarms_per_10m"].get<double>(),
      s["missed_hazards"].get<int>());
}

void write_json(const std::string& path, const nlohmann::json& j) {
  write_file(path, j.dump(2) + "\n");
}

void write_trajectory_csv(const std::string& path, const std::vector<sim::TrajectoryRow>& rows) {
  OutputFile f(path);
  f.write(
      "frame,t_s,x_m,y_m,z_m,yaw_deg,pitch_deg,roll_deg,speed_mps,cmd_forward,cmd_turn,"
      "belt_left_mps,belt_right_mps,behaviour\n");
  char line[512];
  for (const sim::TrajectoryRow& r : rows) {
    std::snprintf(line, sizeof line,
                  "%lld,%.6f,%.6f,%.6f,%.6f,%.4f,%.4f,%.4f,%.5f,%.4f,%.4f,%.5f,%.5f,%s\n",
                  static_cast<long long>(r.frame), r.t_s, r.x_m, r.y_m, r.z_m, r.yaw_deg,
                  r.pitch_deg, r.roll_deg, r.speed_mps, r.cmd_forward, r.cmd_turn, r.belt_left_mps,
                  r.belt_right_mps, nav::to_string(r.behaviour));
    f.write(line);
  }
  f.commit();
}

}  // namespace roverloop

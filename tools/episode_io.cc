#include "tools/episode_io.h"

#include <LinearMath/btScalar.h>

#include <cstdio>
#include <fstream>
#include <opencv2/core/version.hpp>

#include "tools/input_error.h"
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
                 {"nav_ms_per_frame", t.nav_ms_per_frame}};
  j["scenario"] = {{"name", s.name},
                   {"file", scenario_file},
                   {"seed", s.seed},
                   {"hash", scenario_hash(s)},
                   {"expect", s.expect.outcome}};
  j["versions"] = library_versions(r.gl_info);
  return j;
}

void write_json(const std::string& path, const nlohmann::json& j) {
  std::ofstream out(path);
  out << j.dump(2) << '\n';
  if (!out) throw InputError(path + ": cannot write");
}

void write_trajectory_csv(const std::string& path, const std::vector<sim::TrajectoryRow>& rows) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw InputError(path + ": cannot write");
  std::fprintf(f,
               "frame,t_s,x_m,y_m,z_m,yaw_deg,pitch_deg,roll_deg,speed_mps,cmd_forward,cmd_turn,"
               "belt_left_mps,belt_right_mps,behaviour\n");
  for (const sim::TrajectoryRow& r : rows)
    std::fprintf(f, "%lld,%.6f,%.6f,%.6f,%.6f,%.4f,%.4f,%.4f,%.5f,%.4f,%.4f,%.5f,%.5f,%s\n",
                 static_cast<long long>(r.frame), r.t_s, r.x_m, r.y_m, r.z_m, r.yaw_deg,
                 r.pitch_deg, r.roll_deg, r.speed_mps, r.cmd_forward, r.cmd_turn, r.belt_left_mps,
                 r.belt_right_mps, nav::to_string(r.behaviour));
  if (std::fclose(f) != 0) throw InputError(path + ": writing failed");
}

}  // namespace roverloop

// `roverloop run [SCENARIO]`: the main job. One closed-loop episode — physics, camera and
// navigator — with a progress line, a summary, and its files in --out.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "config/fields.h"
#include "nav/overlay.h"
#include "sim/episode.h"
#include "sim/scenario_file.h"
#include "tools/commands.h"
#include "tools/episode_io.h"
#include "tools/input_error.h"
#include "tools/map_view.h"
#include "tools/output_file.h"
#include "tools/perception_log.h"
#include "tools/python_policy.h"
#include "tools/run_status.h"
#include "tools/scenario_io.h"
#include "tools/video_writer.h"

namespace roverloop {
namespace fs = std::filesystem;

namespace {

struct RunOptions {
  std::string scenario = "scenarios/default.yaml";
  std::vector<std::string> set;
  std::string out;
  bool no_video = false;
  bool dump_config = false;
  bool quiet = false;
  bool score = false;
  std::string bake_cache;      // folder of baked light shared by episodes of the same world
  bool no_bake_cache = false;  // bake the light afresh, keep nothing
};

// The scorecard's marks over the overlay: wrong vectors red, a false trigger named.
void mark_score(const nav::Decision& d, const sim::FrameScore& f, const sim::ScoreParams& p,
                int image_width, cv::Mat& overlay) {
  const float s = static_cast<float>(overlay.cols) / static_cast<float>(image_width);
  for (size_t i = 0; i < f.errors.size() && i < d.flow.size(); ++i)
    if (std::isfinite(f.errors[i]) && f.errors[i] > p.wrong_px)
      cv::circle(overlay, d.flow[i].to * s, 5, cv::Scalar(0, 0, 255), 2, cv::LINE_AA);
  if (f.trigger)
    cv::putText(overlay, f.trigger_true ? "true trigger" : "FALSE TRIGGER", {8, 40},
                cv::FONT_HERSHEY_SIMPLEX, 0.6,
                f.trigger_true ? cv::Scalar(0, 200, 0) : cv::Scalar(0, 0, 255), 2, cv::LINE_AA);
}

// The episode's output folder, created and cleared of an earlier run's files (summary.json
// first: no summary, no claim that the folder is complete).
std::string prepare_output(const RunOptions& o, const sim::Scenario& sc) {
  const std::string out =
      o.out.empty() ? "runs/" + (sc.name.empty() ? fs::path(o.scenario).stem().string() : sc.name) +
                          "-" + std::to_string(sc.seed)
                    : o.out;
  refuse_other_outputs(out, "run", {kRecordingFolder});
  make_output_folder(out);
  const int removed = remove_earlier_outputs(
      out, {"summary.json", "trajectory.csv", "perception.jsonl", "map.png", "overlay.mp4",
            "overlay.avi", "overlay.part.mp4", "overlay.part.avi"});
  if (removed && !o.quiet)
    std::fprintf(stderr, "run: removed %d file(s) of an earlier run from %s\n", removed,
                 out.c_str());
  return out;
}

// What the run writes while the episode goes: perception.jsonl, the overlay video, the path
// for map.png, the scorecard. An observer: read-only, it sees each frame after the navigator.
class EpisodeFiles {
 public:
  EpisodeFiles(const RunOptions& o, const sim::Scenario& sc, const fs::path& dir)
      : sc_(sc), perception_((dir / "perception.jsonl").string()) {
    if (!o.no_video)
      video_ = std::make_unique<VideoWriter>((dir / "overlay.mp4").string(), sc.camera.fps);
    if (o.score) score_ = std::make_unique<sim::Scorecard>(sc);
  }

  // One frame; false when a stop signal asks the episode to end.
  bool observe(const sim::FrameView& v) {
    const sim::FrameScore* fs = score_ ? &score_->add(v) : nullptr;
    nlohmann::json pj = perception_json(v.decision);
    if (fs) pj["score"] = frame_score_json(*fs);
    perception_ << pj.dump() << '\n';
    path_.push_back(v.row);
    if (!big_map_) {
      big_map_ = std::make_unique<MapView>(v.world, sc_, 900);
      if (video_) map_ = std::make_unique<MapView>(v.world, sc_, 2 * sc_.camera.height_px);
    }
    if (video_) {
      nav::draw_overlay(v.image.gray, v.decision, overlay_);
      if (fs) mark_score(v.decision, *fs, score_->params(), v.image.gray.cols, overlay_);
      map_img_ = map_->draw(path_, v.world.rover().X_WB);
      cv::hconcat(overlay_, map_img_, side_);
      char text[96];
      std::snprintf(text, sizeof text, "t %.1f s  %s", v.row.t_s, nav::to_string(v.row.behaviour));
      cv::putText(side_, text, {overlay_.cols + 6, side_.rows - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
                  cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
      video_->write(side_);
    }
    return stop_signal() == 0;
  }

  const sim::TrajectoryRow* last_row() const { return path_.empty() ? nullptr : &path_.back(); }
  bool has_video() const { return video_ != nullptr; }
  const sim::Scorecard* score() const { return score_.get(); }

  void close_video() {
    if (video_) video_->close();
  }

  // perception.jsonl committed, trajectory.csv and map.png written (summary.json is the caller's,
  // last of all).
  void finish(const sim::EpisodeResult& res, const fs::path& dir) {
    perception_.commit();
    write_trajectory_csv((dir / "trajectory.csv").string(), res.trajectory);
    if (big_map_ && !path_.empty()) {
      const sim::TrajectoryRow& r = path_.back();
      const Eigen::Isometry3d last =
          Eigen::Translation3d(r.x_m, r.y_m, r.z_m) *
          Eigen::AngleAxisd(r.yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ());
      write_image((dir / "map.png").string(), big_map_->draw(path_, last), kPngFast,
                  Sync::kDurable);
    }
  }

 private:
  const sim::Scenario& sc_;
  OutputFile perception_;
  std::unique_ptr<VideoWriter> video_;
  std::unique_ptr<MapView> map_, big_map_;  // the video's and map.png's (built on frame one)
  std::unique_ptr<sim::Scorecard> score_;
  std::vector<sim::TrajectoryRow> path_;
  cv::Mat overlay_, map_img_, side_;
};

void print_result(const sim::EpisodeResult& res, const sim::Scenario& sc,
                  const nlohmann::json& summary, const std::string& out, bool video) {
  const sim::Metrics& m = res.metrics;
  std::printf("scenario: %s (seed %d)   GL: %s\n", sc.name.c_str(), sc.seed, res.gl_info.c_str());
  std::printf("outcome: %s — %s (t = %.1f s)\n", res.outcome.c_str(), res.cause.c_str(),
              res.end_time_s);
  std::printf(
      "distance %.2f m   path ratio %.2f   speed %.0f m/h   min clearance %.2f m   avoidance "
      "manoeuvres %d   frames %lld\n",
      m.distance_m, m.path_ratio, m.speed_m_per_h, m.min_clearance_m, m.avoidance_manoeuvres,
      static_cast<long long>(m.frames));
  const sim::Timing& t = res.timing;
  std::printf(
      "wall %.2f s (physics %.2f, render %.2f, navigator %.2f = %.2f ms/frame)   %.1fx real time\n",
      t.wall_s, t.physics_s, t.render_s, t.nav_s, t.nav_ms_per_frame, t.realtime_factor);
  if (summary.contains("score")) print_score(summary["score"]);
  std::printf("wrote %s/ (summary.json trajectory.csv perception.jsonl map.png%s)\n", out.c_str(),
              video ? " overlay.mp4" : "");
}

// The user's cache of baked light, shared by the runs of one world: $XDG_CACHE_HOME/roverloop/bake
// or ~/.cache/roverloop/bake (as Mesa keeps its shader cache); none without a home folder.
fs::path user_bake_cache() {
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return fs::path(x) / "roverloop/bake";
  if (const char* h = std::getenv("HOME"); h && *h) return fs::path(h) / ".cache/roverloop/bake";
  return {};
}

// `out_dir` is set once the output folder exists (so that an error after it marks it failed).
int run_run(const RunOptions& o, std::string& out_dir) {
  const sim::Scenario sc = load_scenario(o.scenario, o.set, true);
  if (o.dump_config) {
    std::cout << sim::dump_scenario(sc);
    return 0;
  }
  const std::string out = prepare_output(o, sc);
  const fs::path cache = o.no_bake_cache        ? fs::path()
                         : o.bake_cache.empty() ? user_bake_cache()
                                                : fs::path(o.bake_cache);
  if (!o.bake_cache.empty()) make_output_folder(o.bake_cache);  // the user's own: must work
  if (!cache.empty()) sim::Renderer::use_bake_cache(cache);
  const fs::path dir(out);
  out_dir = out;
  install_stop_handlers();  // SIGINT, SIGTERM: the episode ends after the frame under way
  EpisodeFiles files(o, sc, dir);
  std::unique_ptr<PythonPolicy> policy;
  const bool tty = isatty(fileno(stderr));
  double next_report = 0;
  auto progress = [&](double t) {
    const sim::TrajectoryRow* r = files.last_row();
    if (o.quiet || t < next_report || !r) return;
    next_report = t + 5.0;
    std::fprintf(stderr,
                 tty ? "\rrun: t %6.1f / %.0f s  x %6.2f y %6.2f  %-8s"
                     : "run: t %.1f / %.0f s  x %.2f y %.2f  %s\n",
                 t, sc.limits.max_time_s, r->x_m, r->y_m, nav::to_string(r->behaviour));
  };
  sim::EpisodeResult res;
  try {
    res = sim::run_episode(
        sc, [&](const sim::FrameView& v) { return files.observe(v); }, progress,
        o.score ? sim::Renderer::Outputs::kGroundTruth : sim::Renderer::Outputs::kColour,
        python_policy(sc, o.scenario, policy));
  } catch (const InputError&) {  // names its file already (the Python driver, the outputs)
    throw;
  } catch (const std::invalid_argument& e) {  // bad parameters found while building the world
    throw InputError(o.scenario + ": " + e.what());
  } catch (const std::runtime_error& e) {  // no OSMesa, unreadable asset
    throw InputError(o.scenario + ": " + e.what());
  }
  if (tty && !o.quiet) std::fprintf(stderr, "\n");
  files.close_video();

  // a signal that came with the episode's last frame changes nothing: it ended anyway
  const int stopped_by =
      res.cause.rfind("the observer ended", 0) == 0 ? stop_signal() : 0;  // (sim/episode.cc)
  if (stopped_by) {
    res.outcome = "interrupted";
    res.cause = std::string("interrupted by ") + signal_name(stopped_by) +
                " at t = " + config::number_text(res.end_time_s, 6) + " s";
  }
  nlohmann::json summary = summary_json(res, sc, o.scenario);
  summary["status"] = stopped_by ? kStatusInterrupted : kStatusComplete;
  if (stopped_by) summary["interrupted_by"] = signal_name(stopped_by);
  if (files.score()) summary["score"] = score_json(files.score()->summary(res.metrics.distance_m));
  files.finish(res, dir);
  // last: a summary.json is there only when everything else of the episode is
  write_json((dir / "summary.json").string(), summary);

  print_result(res, sc, summary, out, files.has_video());
  if (stopped_by) {
    std::printf("interrupted by %s: the files hold the episode up to t = %.1f s\n",
                signal_name(stopped_by), res.end_time_s);
    return kInterruptedStatusBase + stopped_by;
  }
  return 0;
}

}  // namespace

void add_run_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* c = app.add_subcommand(
      "run", "Run one closed-loop episode (physics, camera, navigator) and write its results");
  c->add_option("scenario", o->scenario, "scenario file")->capture_default_str();
  c->add_option("--set", o->set, "override a field: path.to.field=value (repeatable)");
  c->add_option("--out", o->out, "output folder (default runs/<scenario>-<seed>/)");
  c->add_flag("--no-video", o->no_video, "do not write overlay.mp4");
  c->add_flag("--dump-config", o->dump_config, "print the fully resolved scenario and exit");
  c->add_flag("-q,--quiet", o->quiet, "no progress line");
  c->add_flag("--score", o->score,
              "judge each perception stage against the renderer's ground truth (summary.json "
              "score, perception.jsonl, overlay marks)");
  CLI::Option* cache =
      c->add_option("--bake-cache", o->bake_cache,
                    "folder where episodes of the same world and sun share the camera's baked "
                    "light, the same bit for bit (default ~/.cache/roverloop/bake, or under "
                    "$XDG_CACHE_HOME; `sweep` passes its own)");
  c->add_flag("--no-bake-cache", o->no_bake_cache,
              "bake the camera's light afresh and keep nothing (the frames are the same)")
      ->excludes(cache);
  c->callback([o, &exit_code] {
    std::string out_dir;
    try {
      exit_code = run_run(*o, out_dir);
    } catch (const std::exception& e) {
      if (!out_dir.empty()) mark_failed((fs::path(out_dir) / "summary.json").string(), e.what());
      throw;
    }
  });
}

}  // namespace roverloop

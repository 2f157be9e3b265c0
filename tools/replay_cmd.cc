// `roverloop replay`: the navigator on a video, a folder of images, image files, or the
// built-in synthetic sequence. Writes perception.jsonl, overlay.mp4 (and PNGs) and a summary.
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <opencv2/core/persistence.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "config/fields.h"
#include "nav/navigator.h"
#include "nav/overlay.h"
#include "sim/scenario_file.h"
#include "tools/cli_checks.h"
#include "tools/commands.h"
#include "tools/frame_source.h"
#include "tools/output_file.h"
#include "tools/perception_log.h"
#include "tools/run_status.h"
#include "tools/scenario_io.h"
#include "tools/synthetic.h"
#include "tools/video_writer.h"

namespace roverloop {
namespace fs = std::filesystem;

namespace {

class SyntheticSource : public FrameSource {
 public:
  SyntheticSource(int side, int frames)
      : renderer_(synth::rock_on_left_scene(side)), frames_(frames), side_(side) {}
  bool next(SourceFrame& out) override {
    if (i_ >= frames_) return false;
    out.gray = renderer_.render(i_);
    cv::cvtColor(out.gray, out.bgr, cv::COLOR_GRAY2BGR);
    out.t_s = i_ / renderer_.scene().fps;
    out.name = "synthetic:" + std::to_string(i_);
    ++i_;
    return true;
  }
  std::string describe() const override {
    return std::string("built-in synthetic sequence: driving at 0.3 m/s towards a rock on the ") +
           (side_ < 0 ? "left" : "right") + " (" + std::to_string(frames_) + " frames, 7 fps)";
  }
  cv::Size size() const override { return renderer_.scene().size; }

 private:
  synth::SceneRenderer renderer_;
  int frames_, i_ = 0, side_;
};

struct ReplayOptions {
  std::vector<std::string> inputs;
  std::string scenario;  // its nav section
  std::vector<std::string> set;
  std::string camera;  // camera.yaml: intrinsics
  std::string gyro;    // gyro.csv: t_s,wx_radps,wy_radps,wz_radps
  std::string synthetic = "left";
  std::vector<double> target;
  double fps = 7.0;
  std::string out = "runs/replay";
  bool frames_png = false;
  bool no_video = false;
  int max_frames = 0;
};

// What the replay saw, for its printout.
struct ReplayStats {
  std::map<std::string, int> behaviours;
  int frames = 0, foe_ok = 0, avoid_starts = 0;
  long tracked = 0;
  double nav_us = 0;
  bool was_avoiding = false, lost = false, reached = false;

  void add(const nav::Decision& d) {
    ++behaviours[nav::to_string(d.behaviour)];
    foe_ok += d.foe.ok;
    tracked += static_cast<long>(d.flow.size());
    nav_us += d.times.total_us;
    if (d.behaviour == nav::Behaviour::kAvoid && !was_avoiding) ++avoid_starts;
    was_avoiding = d.behaviour == nav::Behaviour::kAvoid;
    lost |= d.target.lost;
    reached |= d.target.reached;
    ++frames;
  }

  void print(const nav::Decision& last) const {
    std::fprintf(stdout, "frames: %d   FOE found: %d (%.0f %%)   mean tracked features: %.1f\n",
                 frames, foe_ok, 100.0 * foe_ok / frames, static_cast<double>(tracked) / frames);
    std::ostringstream b;
    for (const auto& [k, v] : behaviours) b << k << " " << v << "  ";
    std::fprintf(stdout, "behaviours (frames): %s\n", b.str().c_str());
    std::fprintf(stdout, "avoidance manoeuvres: %d   final command: %s fwd %.2f turn %+.2f\n",
                 avoid_starts, nav::to_string(last.behaviour), last.command.forward,
                 last.command.turn);
    if (last.target.designated)
      std::fprintf(stdout, "target: %s\n",
                   reached ? "reached (stop issued)"
                   : lost  ? "lost"
                           : "tracked");
    std::fprintf(stdout, "navigator: %.3f ms per frame (mean, this machine)\n",
                 nav_us / frames / 1000.0);
  }
};

std::unique_ptr<FrameSource> replay_source(const ReplayOptions& o) {
  if (!o.inputs.empty()) return open_source(o.inputs, o.fps);
  if (o.synthetic != "left" && o.synthetic != "right")
    throw InputError("--synthetic must be left or right (got '" + o.synthetic + "')");
  return std::make_unique<SyntheticSource>(o.synthetic == "left" ? -1 : 1, 40);
}

void set_target(const ReplayOptions& o, cv::Size size, nav::Navigator& navigator) {
  if (o.target.empty()) return;
  if (o.target.size() != 2) throw InputError("--target takes X,Y (two numbers)");
  if (o.target[0] < 0 || o.target[1] < 0 || o.target[0] > size.width - 1 ||
      o.target[1] > size.height - 1)
    throw InputError("--target " + config::number_text(o.target[0]) + "," +
                     config::number_text(o.target[1]) + " lies outside the " +
                     std::to_string(size.width) + "x" + std::to_string(size.height) +
                     " image; give a pixel of the first frame");
  navigator.set_target(
      cv::Point2f(static_cast<float>(o.target[0]), static_cast<float>(o.target[1])));
}

// What replay reads of a scenario file: its nav section only.
struct NavOnly {
  nav::NavParams nav;
};
template <class V>
void visit_fields(NavOnly& p, V& v) {
  v.group("nav", p.nav);
}

// The navigator's parameters: the paper's defaults, or the --scenario file's nav section, then
// the nav.* overrides, checked.
nav::NavParams replay_params(const ReplayOptions& o) {
  for (const std::string& s : o.set)
    if (s.rfind("nav.", 0) != 0)
      throw InputError("--set " + s + ": replay runs the navigator alone and takes nav.* only");
  nav::NavParams nav;
  if (!o.scenario.empty()) {
    nav = load_scenario(o.scenario, o.set, false).nav;
  } else {
    try {
      const std::vector<sim::ScenarioLayer> defaults{{"replay", YAML::Node(YAML::NodeType::Map)}};
      NavOnly p = sim::read_scenario<NavOnly>(sim::apply_overrides(defaults, o.set), "replay");
      nav::check(p.nav, "nav");
      nav = p.nav;
    } catch (const sim::ScenarioError& e) {
      throw InputError(e.what());
    } catch (const std::invalid_argument& e) {
      throw InputError(std::string("--set: ") + e.what());
    }
  }
  if (nav.perception != "vision")
    throw InputError("nav.perception = " + nav.perception +
                     ": replay has no ground truth to feed an oracle; use nav.perception=vision");
  return nav;
}

// --camera: the intrinsics in the camera.yaml format that `record` writes (OpenCV FileStorage:
// image_width, image_height, camera_matrix).
void read_camera(const std::string& path, cv::Size image, nav::CameraParams& cam) {
  if (path.empty()) return;
  const std::string fix = " (give the camera.yaml that `roverloop record` writes, or one like it)";
  if (!fs::is_regular_file(path)) throw InputError(path + ": no such camera file" + fix);
  cv::Mat K;
  int width = 0, height = 0;
  try {
    cv::FileStorage in(path, cv::FileStorage::READ);
    in["camera_matrix"] >> K;
    in["image_width"] >> width;
    in["image_height"] >> height;
  } catch (const cv::Exception&) {
    throw InputError(path + ": not an OpenCV YAML camera file" + fix);
  }
  if (K.rows != 3 || K.cols != 3 || K.depth() != CV_64F)
    throw InputError(path + ": camera_matrix is missing or not 3x3" + fix);
  if (width != image.width || height != image.height)
    throw InputError(path + ": the camera is " + std::to_string(width) + "x" +
                     std::to_string(height) + " but the images are " + std::to_string(image.width) +
                     "x" + std::to_string(image.height));
  cam.fx_px = K.at<double>(0, 0);
  cam.fy_px = K.at<double>(1, 1);
  cam.cx_px = K.at<double>(0, 2);
  cam.cy_px = K.at<double>(1, 2);
  if (!(cam.fx_px > 0) || !(cam.fy_px > 0) || !std::isfinite(cam.cx_px) ||
      !std::isfinite(cam.cy_px))
    throw InputError(path + ": camera_matrix needs positive, finite focal lengths" + fix);
}

// --gyro: a rate gyro's samples in the camera frame (x right, y down, z forward), in time order.
struct GyroSample {
  double t_s;
  cv::Vec3d w;
};

std::vector<GyroSample> read_gyro(const std::string& path) {
  std::vector<GyroSample> v;
  if (path.empty()) return v;
  std::ifstream in(path);
  if (!in) throw InputError(path + ": no such gyro file (CSV: t_s,wx_radps,wy_radps,wz_radps)");
  std::string line;
  int n = 0;
  const std::string header = "t_s,wx_radps,wy_radps,wz_radps";
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (n == 1) {
      if (line != header)
        throw InputError(path + ":1: the header must be " + header + " (got '" + line + "')");
      continue;
    }
    if (line.empty()) continue;
    std::array<double, 4> x{};
    std::istringstream row(line);
    bool ok = true;
    for (size_t i = 0; i < x.size() && ok; ++i) {
      std::string cell;
      ok = static_cast<bool>(std::getline(row, cell, ','));
      size_t used = 0;
      try {
        x[i] = std::stod(cell, &used);
      } catch (const std::exception&) {
        ok = false;
      }
      ok = ok && used == cell.size() && std::isfinite(x[i]);
    }
    std::string rest;
    if (!ok || std::getline(row, rest))
      throw InputError(path + ":" + std::to_string(n) + ": '" + line +
                       "' is not four finite numbers t_s,wx_radps,wy_radps,wz_radps");
    if (!v.empty() && x[0] <= v.back().t_s)
      throw InputError(path + ":" + std::to_string(n) + ": t_s " + std::to_string(x[0]) +
                       " must be later than the row before it");
    v.push_back({x[0], cv::Vec3d(x[1], x[2], x[3])});
  }
  if (v.empty()) throw InputError(path + ": no samples after the header");
  return v;
}

// The gyro's mean rate over a frame interval (t0, t1], as an integrating gyro reports it; the
// sample nearest t1 when none falls inside. The samples are in time order: binary searches.
cv::Vec3d mean_rate(const std::vector<GyroSample>& g, double t0, double t1) {
  const auto later = [](double t, const GyroSample& s) { return t < s.t_s; };
  const auto first = std::upper_bound(g.begin(), g.end(), t0, later);
  const auto end = std::upper_bound(first, g.end(), t1, later);
  if (first != end) {
    cv::Vec3d sum(0, 0, 0);
    for (auto s = first; s != end; ++s) sum += s->w;
    return sum / static_cast<double>(end - first);
  }
  if (end == g.end()) return g.back().w;
  if (end == g.begin()) return g.front().w;
  return t1 - (end - 1)->t_s <= end->t_s - t1 ? (end - 1)->w : end->w;
}

int run_replay(const ReplayOptions& o) {
  nav::NavParams params = replay_params(o);
  const std::vector<GyroSample> gyro = read_gyro(o.gyro);
  const std::unique_ptr<FrameSource> src = replay_source(o);
  read_camera(o.camera, src->size(), params.camera);
  nav::Navigator navigator(params);
  set_target(o, src->size(), navigator);

  refuse_other_outputs(o.out, "replay", {kEpisodeFolder, kRecordingFolder});
  make_output_folder(o.out);
  // an earlier replay's log, video or overlay frames would pass for this one's
  remove_earlier_outputs(o.out, {"perception.jsonl", "overlay.mp4", "overlay.avi",
                                 "overlay.part.mp4", "overlay.part.avi", "overlay"});
  if (o.frames_png) make_output_folder((fs::path(o.out) / "overlay").string());
  const fs::path log_path = fs::path(o.out) / "perception.jsonl";
  OutputFile log(log_path.string());
  VideoWriter video((fs::path(o.out) / "overlay.mp4").string(), o.fps);

  std::fprintf(stdout, "input: %s\n", src->describe().c_str());
  ReplayStats stats;
  SourceFrame f;
  cv::Mat overlay;
  const bool tty = isatty(fileno(stderr));
  double prev_t = 0;
  while ((o.max_frames <= 0 || stats.frames < o.max_frames) && src->next(f)) {
    nav::Frame frame{f.gray, f.t_s, std::nullopt, std::nullopt, std::nullopt};
    if (!gyro.empty() && stats.frames > 0) frame.gyro_radps = mean_rate(gyro, prev_t, f.t_s);
    prev_t = f.t_s;
    const nav::Decision& d = navigator.step(frame);
    log << perception_json(d).dump() << '\n';
    if (!o.no_video || o.frames_png) {
      nav::draw_overlay(f.bgr, d, overlay);
      if (!o.no_video) video.write(overlay);
      if (o.frames_png) {
        char name[32];
        std::snprintf(name, sizeof name, "%06d.png", stats.frames);
        write_image((fs::path(o.out) / "overlay" / name).string(), overlay);
      }
    }
    stats.add(d);
    if (stats.frames % 100 == 0)
      std::fprintf(stderr, tty ? "\rreplay: %d frames" : "replay: %d frames\n", stats.frames);
  }
  if (tty && stats.frames >= 100) std::fprintf(stderr, "\n");
  video.close();
  if (stats.frames == 0) throw InputError(src->describe() + ": no frame could be read");
  log.commit();

  stats.print(navigator.last());
  std::fprintf(stdout, "wrote: %s", log_path.string().c_str());
  if (!o.no_video) std::fprintf(stdout, ", %s (%s)", video.path().c_str(), video.codec().c_str());
  if (o.frames_png) std::fprintf(stdout, ", %s/", (fs::path(o.out) / "overlay").string().c_str());
  std::fprintf(stdout, "\n");
  return 0;
}

}  // namespace

void add_replay_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<ReplayOptions>();
  CLI::App* c = app.add_subcommand(
      "replay",
      "Run the navigator on a video file, a folder of images (sorted by name) or "
      "image files; with no input, on a built-in synthetic sequence");
  c->add_option("inputs", o->inputs, "a video file, a folder of images, or two or more images");
  c->add_option("--scenario", o->scenario,
                "take the navigator's parameters from this scenario file's nav section "
                "(default: the paper's values)");
  c->add_option("--set", o->set,
                "override a navigator field: nav.path.to.field=value (repeatable)");
  c->add_option("--camera", o->camera,
                "camera.yaml with the intrinsics (the format `record` writes; default: "
                "nav.camera's)");
  c->add_option("--gyro", o->gyro,
                "gyro.csv with columns t_s,wx_radps,wy_radps,wz_radps in the camera frame (x "
                "right, y down, z forward), for de-rotation (nav.derotate)");
  c->add_option("--synthetic", o->synthetic,
                "with no input: the built-in sequence's rock side (left or right)")
      ->capture_default_str();
  c->add_option("--target", o->target, "target pixel X,Y in the first frame (an operator's click)")
      ->delimiter(',')
      ->expected(2);
  c->add_option("--fps", o->fps, "frame rate of images (and of videos that carry none)")
      ->capture_default_str();
  c->add_option("--out", o->out, "output folder")->capture_default_str();
  c->add_option("--max-frames", o->max_frames, "stop after this many frames (0: all)")
      ->capture_default_str()
      ->check(finite_in(0, std::numeric_limits<int>::max()));
  c->add_flag("--frames-png", o->frames_png, "also write every overlay frame as a PNG");
  c->add_flag("--no-video", o->no_video, "do not write overlay.mp4");
  c->callback([o, &exit_code] { exit_code = run_replay(*o); });
}

}  // namespace roverloop

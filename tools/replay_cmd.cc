// `roverloop replay`: the navigator on a video, a folder of images, image files, or the
// built-in synthetic sequence. Writes perception.jsonl, overlay.mp4 (and PNGs) and a summary.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "nav/navigator.h"
#include "nav/overlay.h"
#include "tools/cli_checks.h"
#include "tools/commands.h"
#include "tools/frame_source.h"
#include "tools/output_file.h"
#include "tools/perception_log.h"
#include "tools/run_status.h"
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
    throw InputError("--target " + std::to_string(o.target[0]) + "," + std::to_string(o.target[1]) +
                     " lies outside the " + std::to_string(size.width) + "x" +
                     std::to_string(size.height) + " image; give a pixel of the first frame");
  navigator.set_target(
      cv::Point2f(static_cast<float>(o.target[0]), static_cast<float>(o.target[1])));
}

int run_replay(const ReplayOptions& o) {
  const std::unique_ptr<FrameSource> src = replay_source(o);
  nav::Navigator navigator(nav::NavParams{});
  set_target(o, src->size(), navigator);

  fs::create_directories(o.out);
  // an earlier replay's log, video or overlay frames would pass for this one's
  remove_earlier_outputs(o.out, {"perception.jsonl", "overlay.mp4", "overlay.avi",
                                 "overlay.part.mp4", "overlay.part.avi", "overlay"});
  if (o.frames_png) fs::create_directories(fs::path(o.out) / "overlay");
  const fs::path log_path = fs::path(o.out) / "perception.jsonl";
  OutputFile log(log_path.string());
  VideoWriter video((fs::path(o.out) / "overlay.mp4").string(), o.fps);

  std::fprintf(stdout, "input: %s\n", src->describe().c_str());
  ReplayStats stats;
  SourceFrame f;
  cv::Mat overlay;
  const bool tty = isatty(fileno(stderr));
  while ((o.max_frames <= 0 || stats.frames < o.max_frames) && src->next(f)) {
    const nav::Decision& d =
        navigator.step({f.gray, f.t_s, std::nullopt, std::nullopt, std::nullopt});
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

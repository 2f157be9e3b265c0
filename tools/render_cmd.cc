// `roverloop render`: what the rover's camera sees — the start view, or N frames while driving
// straight ahead at top speed — with depth, instance ids, poses and intrinsics.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/core/persistence.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sim/renderer.h"
#include "sim/world.h"
#include "tools/commands.h"
#include "tools/input_error.h"
#include "tools/scenario_io.h"

namespace roverloop {
namespace fs = std::filesystem;

namespace {

struct RenderOptions {
  std::string scenario = "scenarios/default.yaml";
  std::vector<std::string> set;
  std::string out = "runs/render";
  int frames = 1;
};

cv::Mat colourise_depth(const cv::Mat& d) {
  cv::Mat n, c;
  d.convertTo(n, CV_8U, 255.0 / 20.0);  // 0..20 m
  cv::applyColorMap(n, c, cv::COLORMAP_TURBO);
  c.setTo(cv::Scalar(0, 0, 0), d == 0);
  return c;
}

cv::Mat colourise_ids(const cv::Mat& ids) {
  cv::Mat c(ids.size(), CV_8UC3);
  for (int r = 0; r < ids.rows; ++r)
    for (int k = 0; k < ids.cols; ++k) {
      const uint32_t id = ids.at<uint16_t>(r, k);
      const uint32_t h = id * 2654435761u;
      c.at<cv::Vec3b>(r, k) = id == 0 ? cv::Vec3b(60, 60, 60)
                              : id == sim::kSkyId
                                  ? cv::Vec3b(0, 0, 0)
                                  : cv::Vec3b(h & 255, (h >> 8) & 255, (h >> 16) & 255);
    }
  return c;
}

int run_render(const RenderOptions& o) {
  if (o.frames < 1) throw InputError("--frames must be 1 or more");
  const sim::WorldScenario sc = load_world_scenario(o.scenario, o.set);
  std::unique_ptr<sim::World> world;
  std::unique_ptr<sim::Renderer> cam;
  try {
    world = std::make_unique<sim::World>(sc);
    cam = std::make_unique<sim::Renderer>(sc.camera, *world, static_cast<uint64_t>(sc.seed));
  } catch (const std::exception& e) {  // bad parameters, unreadable assets, no OSMesa
    throw InputError(o.scenario + ": " + e.what());
  }
  std::printf("GL: %s\n", cam->gl_info().c_str());
  for (const char* d : {"rgb", "gray", "depth", "instances"})
    fs::create_directories(fs::path(o.out) / d);
  std::ofstream poses(fs::path(o.out) / "poses.txt");
  poses << "# timestamp tx ty tz qx qy qz qw (camera in world, TUM format)\n";
  const Eigen::Isometry3d X_BC = sim::camera_in_body(sc.camera);
  const int ticks_per_frame =
      std::max(1, static_cast<int>(std::lround(sc.physics.rate_hz / sc.camera.fps)));
  sim::CameraImage img;
  std::vector<cv::Mat> sheet_rows;
  for (int f = 0; f < o.frames; ++f) {
    if (f > 0)
      for (int t = 0; t < ticks_per_frame; ++t) {
        world->set_tracks(sc.rover.max_speed_mps, sc.rover.max_speed_mps);
        world->step();
      }
    const Eigen::Isometry3d X_WB = world->rover().X_WB;
    const Eigen::Isometry3d X_WC = X_WB * X_BC;
    cam->render(X_WC, X_WB, img);
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", f);
    cv::Mat bgr;
    cv::cvtColor(img.rgb, bgr, cv::COLOR_RGB2BGR);
    cv::imwrite((fs::path(o.out) / "rgb" / name).string(), bgr);
    cv::imwrite((fs::path(o.out) / "gray" / name).string(), img.gray);
    cv::Mat mm;
    img.depth_m.convertTo(mm, CV_16U, 1000.0);
    cv::imwrite((fs::path(o.out) / "depth" / name).string(), mm);
    cv::imwrite((fs::path(o.out) / "instances" / name).string(), img.instances);
    const Eigen::Quaterniond q(X_WC.rotation());
    char line[256];
    std::snprintf(line, sizeof line, "%.6f %.6f %.6f %.6f %.9f %.9f %.9f %.9f\n", world->time_s(),
                  X_WC.translation().x(), X_WC.translation().y(), X_WC.translation().z(), q.x(),
                  q.y(), q.z(), q.w());
    poses << line;
    if (f == 0 || f == o.frames - 1 || sheet_rows.size() < 3) {
      cv::Mat row;
      cv::hconcat(
          std::vector<cv::Mat>{bgr, colourise_depth(img.depth_m), colourise_ids(img.instances)},
          row);
      if (sheet_rows.size() < 3 || f == o.frames - 1) sheet_rows.push_back(row);
    }
  }
  const sim::Intrinsics& K = cam->intrinsics();
  cv::FileStorage fsw((fs::path(o.out) / "camera.yaml").string(), cv::FileStorage::WRITE);
  fsw << "image_width" << K.width << "image_height" << K.height;
  fsw << "camera_matrix" << (cv::Mat_<double>(3, 3) << K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1);
  fsw << "distortion_coefficients" << cv::Mat::zeros(1, 5, CV_64F);
  fsw.release();
  cv::Mat sheet;
  cv::vconcat(sheet_rows, sheet);
  cv::imwrite((fs::path(o.out) / "contact_sheet.png").string(), sheet);
  std::printf(
      "wrote %d frames to %s (rgb/ gray/ depth/ instances/ poses.txt camera.yaml "
      "contact_sheet.png)\n",
      o.frames, o.out.c_str());
  return 0;
}

}  // namespace

void add_render_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<RenderOptions>();
  CLI::App* c = app.add_subcommand("render",
                                   "Render what the rover's camera sees (OSMesa, headless): "
                                   "RGB, grey, depth, instance ids, poses, intrinsics");
  c->add_option("scenario", o->scenario, "scenario file")->capture_default_str();
  c->add_option("--set", o->set, "override a field: path.to.field=value (repeatable)");
  c->add_option("--out", o->out, "output folder")->capture_default_str();
  c->add_option("--frames", o->frames, "frames to render while driving straight at top speed")
      ->capture_default_str();
  c->callback([o, &exit_code] { exit_code = run_render(*o); });
}

}  // namespace roverloop
